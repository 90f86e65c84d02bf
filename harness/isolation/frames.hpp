// Frames on a worker's socket: "ASBF <kind> <bytes>\n<payload>". Private to harness/isolation.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace asb::isolation {

struct Frame {
    std::string kind;     // "device", "size", "round", "results", "error"; to the worker "case", "go", "stop"
    std::string payload;  // text; "results" holds results.json
};

// Writes frames in the worker (blocking); throws on a broken socket.
class FrameWriter {
  public:
    explicit FrameWriter(int fd) : fd_(fd) {}
    void send(std::string_view kind, std::string_view payload) const;

  private:
    int fd_;
};

// Takes every complete frame off the front of `buffer`; lines that are not frames are dropped.
void parse_frames(std::string& buffer, std::vector<Frame>& frames);
const Frame* find_frame(const std::vector<Frame>& frames, std::string_view kind);

// Blocking, in the worker: the next frame from the parent, or nothing once the parent has closed
// its end. The parent sends one command and waits for its answer: two at once is an error.
std::optional<Frame> receive_frame(int fd, std::string& buffer);

// In the parent (non-blocking socket): false when the worker's end is gone.
bool send_frame(int fd, std::string_view kind, std::string_view payload);

// Reads what is available into `buffer`; false at end of file.
bool drain(int fd, std::string& buffer);

}  // namespace asb::isolation
