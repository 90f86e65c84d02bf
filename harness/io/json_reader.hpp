// Typed readers of values in a parsed JSON document, each problem named by the JSON pointer of
// the value at fault. Problems go to a Sink: a CollectingSink keeps every one with its
// file:line:column (from the positions io/json_document.hpp records), so that one pass reports
// all of a file's problems; a ThrowingSink stops at the first (io::json::FieldError).
//
// A reader returns the value, or nullopt after reporting why not. Messages name the value by
// the caller's `what` ("the geometry name") and describe what was found instead.
//
// Internal to the stages that read JSON files: it includes nlohmann/json, which their public
// headers keep out.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/json_document.hpp"
#include "io/json_pointer.hpp"
#include "io/name_table.hpp"

namespace asb::io::json {

using Json = nlohmann::json;

// A problem with its place: the member's key (unknown or duplicate keys) or its value;
// value_file: at the value, about the content of a file it names (a binary array), which may
// change without the text changing.
enum class Anchor { value, key, value_file };

class Sink {
  public:
    virtual void report(const std::string& pointer, Anchor anchor, std::string message) = 0;

  protected:
    ~Sink() = default;
};

struct Problem {
    std::string file;
    TextPosition position;
    std::string pointer;
    std::string message;
    bool in_named_file = false;  // Anchor::value_file
};

// Appends each problem, placed with the document's positions (the nearest ancestor's when the
// pointer names a value the document lacks), to a list that may gather several files.
class CollectingSink final : public Sink {
  public:
    CollectingSink(std::string file, const Document& document, std::vector<Problem>& problems)
        : file_(std::move(file)), document_(document), problems_(problems) {}

    void report(const std::string& pointer, Anchor anchor, std::string message) override;

  private:
    std::string file_;
    const Document& document_;
    std::vector<Problem>& problems_;
};

// Throws FieldError("file: /pointer: message") at the first problem.
class ThrowingSink final : public Sink {
  public:
    explicit ThrowingSink(std::string file) : file_(std::move(file)) {}

    [[noreturn]] void report(const std::string& pointer, Anchor anchor, std::string message) override;

  private:
    std::string file_;
};

// "null", "true", "the string \"x\"", "the number 3", "an array of 2 elements", "an object", ...
// (a packed array's placeholder is "an array of N elements")
std::string describe(const Json& value);

// Numbers that may also be spelled "nan", "inf" and "-inf" (see io/json_double.hpp).
enum class NonFinite { rejected, spelled };

// For an unknown key of an object: the hint to give instead of the usual suggestion, or "".
using KeyHint = std::function<std::string(std::string_view key)>;

// A value of a document with its pointer, and where problems with it go.
class Value {
  public:
    Value(Sink& sink, const Json& json, std::string pointer)
        : sink_(&sink), json_(&json), pointer_(std::move(pointer)) {}

    const Json& json() const { return *json_; }
    const std::string& pointer() const { return pointer_; }
    Sink& sink() const { return *sink_; }

    bool has(std::string_view key) const { return json_->is_object() && json_->contains(key); }
    // A member that is there (see has) and an element within size().
    Value operator[](std::string_view key) const;
    Value operator[](std::size_t index) const;
    std::size_t size() const;

    void fail(std::string message) const { sink_->report(pointer_, Anchor::value, std::move(message)); }
    void fail_at_key(std::string message) const { sink_->report(pointer_, Anchor::key, std::move(message)); }
    void fail_in_named_file(std::string message) const {
        sink_->report(pointer_, Anchor::value_file, std::move(message));
    }
    // At pointer() + sub_pointer ("/range/primitive_offset"), which need not exist.
    void fail_at(std::string_view sub_pointer, std::string message) const;

    // An object: false after "expected <what> (an object), found ...".
    bool object(std::string_view what) const;
    // An object whose keys are all in `keys`; each other key is reported at the key, with
    // `hint` or a suggestion. False only when it is not an object.
    bool object(std::string_view what, std::span<const std::string_view> keys,
                const KeyHint& hint = {}) const;
    // An array: false after "expected <expected>, found ...".
    bool array(std::string_view expected) const;
    // An array, each element passed to visit(Value); false when it is not an array.
    template <class Visit>
    bool for_each_element(std::string_view expected, Visit&& visit) const {
        if (!array(expected)) return false;
        for (std::size_t i = 0; i < size(); ++i) visit((*this)[i]);
        return true;
    }

    std::optional<std::string> string(std::string_view what) const;
    std::optional<bool> boolean(std::string_view what) const;
    // An integer in [min_value, max_value] (a number with no fraction counts); `limit` explains
    // the maximum ("8 bits").
    std::optional<uint64_t> unsigned_integer(std::string_view what, uint64_t min_value, uint64_t max_value,
                                             std::string_view limit = {}) const;
    // As unsigned_integer; the limit defaults to "32 bits".
    std::optional<uint32_t> u32(std::string_view what, uint32_t min_value = 0,
                                uint32_t max_value = 0xFFFFFFFFu, std::string_view limit = {}) const;
    std::optional<double> number(std::string_view what, NonFinite non_finite) const;
    // A number a 32-bit float holds: beyond FLT_MAX by more than rounding is an error.
    std::optional<float> float32(std::string_view what, NonFinite non_finite) const;
    // Exactly N numbers, each read by float32 as "component".
    template <std::size_t N>
    std::optional<std::array<float, N>> floats(std::string_view what, NonFinite non_finite) const {
        if (!json_->is_array() || size() != N) {
            fail("expected " + std::string(what) + " (an array of " + std::to_string(N) +
                 " numbers), found " + describe(*json_));
            return std::nullopt;
        }
        std::array<float, N> out{};
        bool ok = true;
        for (std::size_t i = 0; i < N; ++i) {
            if (auto x = (*this)[i].float32("component", non_finite))
                out[i] = *x;
            else
                ok = false;
        }
        if (!ok) return std::nullopt;
        return out;
    }
    // A name from `table`: its value.
    std::optional<uint32_t> enumerator(std::string_view what, std::span<const NamedValue> table) const;
    // An array of names from `table`, each at most once: their values in order.
    std::optional<std::vector<uint32_t>> enumerators(std::string_view what,
                                                     std::span<const NamedValue> table) const;
    // As enumerators, or-ed together.
    std::optional<uint32_t> flag_bits(std::string_view what, std::span<const NamedValue> table) const;

  private:
    Sink* sink_;
    const Json* json_;
    std::string pointer_;
    // An element of a packed array (io/json_document.hpp), made when asked for; json_ points at it.
    std::shared_ptr<const Json> element_;
};

}  // namespace asb::io::json
