#include "isolation/frames.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace asb::isolation {
namespace {

std::string frame_text(std::string_view kind, std::string_view payload) {
    std::string frame = "ASBF " + std::string(kind) + " " + std::to_string(payload.size()) + "\n";
    frame.append(payload);
    return frame;
}

}  // namespace

void FrameWriter::send(std::string_view kind, std::string_view payload) const {
    const std::string frame = frame_text(kind, payload);
    const char* p = frame.data();
    size_t left = frame.size();
    while (left > 0) {
        ssize_t n = ::write(fd_, p, left);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) throw std::runtime_error(std::string("worker pipe: ") + std::strerror(errno));
        p += n;
        left -= static_cast<size_t>(n);
    }
}

void parse_frames(std::string& buffer, std::vector<Frame>& frames) {
    for (;;) {
        size_t eol = buffer.find('\n');
        if (eol == std::string::npos) return;
        std::istringstream header(buffer.substr(0, eol));
        std::string magic, kind;
        size_t bytes = 0;
        if (!(header >> magic >> kind >> bytes) || magic != "ASBF") {
            // Not ours: drop the line so a stray write cannot wedge the parser.
            buffer.erase(0, eol + 1);
            continue;
        }
        if (buffer.size() < eol + 1 + bytes) return;
        frames.push_back({kind, buffer.substr(eol + 1, bytes)});
        buffer.erase(0, eol + 1 + bytes);
    }
}

const Frame* find_frame(const std::vector<Frame>& frames, std::string_view kind) {
    for (const auto& f : frames)
        if (f.kind == kind) return &f;
    return nullptr;
}

std::optional<Frame> receive_frame(int fd, std::string& buffer) {
    std::vector<Frame> frames;
    for (;;) {
        parse_frames(buffer, frames);
        if (!frames.empty()) {
            if (frames.size() > 1) throw std::runtime_error("worker: two commands at once");
            return frames.front();
        }
        char chunk[4096];
        ssize_t n = ::read(fd, chunk, sizeof chunk);
        if (n > 0) buffer.append(chunk, static_cast<size_t>(n));
        if (n == 0) return std::nullopt;
        if (n < 0 && errno != EINTR) throw std::runtime_error(std::string("worker socket: ") + std::strerror(errno));
    }
}

bool send_frame(int fd, std::string_view kind, std::string_view payload) {
    const std::string frame = frame_text(kind, payload);
    size_t sent = 0;
    while (sent < frame.size()) {
        ssize_t n = ::send(fd, frame.data() + sent, frame.size() - sent, MSG_NOSIGNAL);
        if (n > 0) {
            sent += static_cast<size_t>(n);
            continue;
        }
        if (n < 0 && errno == EINTR) continue;
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
            pollfd pfd{fd, POLLOUT, 0};
            ::poll(&pfd, 1, 100);
            continue;
        }
        return false;
    }
    return true;
}

bool drain(int fd, std::string& buffer) {
    char chunk[65536];
    for (;;) {
        ssize_t n = ::read(fd, chunk, sizeof chunk);
        if (n > 0) {
            buffer.append(chunk, static_cast<size_t>(n));
            continue;
        }
        if (n == 0) return false;
        if (errno == EINTR) continue;
        return true;  // EAGAIN: nothing more for now
    }
}

}  // namespace asb::isolation
