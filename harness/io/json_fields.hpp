// One description of a struct's JSON fields that drives both writing and reading it, in the
// manner of Boost.Serialization's serialize(Archive&, T&) and cereal: each struct has a
//
//     template <class V> void describe(V& v, T& t) {
//         v.field("name", t.name);                  // required (a std::optional: absent or null is none)
//         v.defaulted("warnings", t.warnings);      // absent (or null) in older files: the default stays
//         v.named("verdict", t.verdict, to_string, from_string, "verdict");  // an enum by its name
//         v.object("device", t.device, describe_other);  // a nested struct with another description
//     }
//
// in the struct's namespace (found by argument-dependent lookup), listing each field once, in the
// order files hold them. Writer<Json> turns it into a JSON object; Reader<Cursor> fills the struct
// from a parsed value, through a Cursor that knows the file's error style (JSON pointers for
// results.json, dotted paths for baselines) and throws at the first problem. Members the
// description does not name are ignored when reading, as before.
//
// Field types: std::string, bool, int, uint32_t, uint64_t, double (non-finite as the strings of
// io/json_double.hpp), std::optional, std::vector, std::map<std::string, T>, std::variant (written
// only; a cursor reads it with a read(T&) member, which serves any type it has), and any struct
// with a describe(). A field's reading returns false when the value was absent.
//
// Why not NLOHMANN_DEFINE_TYPE_*: its from_json throws nlohmann's type_error without the path of
// the value ("[json.exception.type_error.302] type must be string"), treats every field as
// required (or, WITH_DEFAULT, every one as optional), and cannot name enums with the project's
// names or spell non-finite doubles; the cursors keep the messages that users and tests rely on.
//
// Header only and generic in the JSON type (as io/json_double.hpp): asb_io needs no JSON library.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "io/json_double.hpp"

namespace asb::io::fields {

namespace detail {
template <class T>
inline constexpr bool is_optional = false;
template <class T>
inline constexpr bool is_optional<std::optional<T>> = true;
template <class T>
inline constexpr bool is_vector = false;
template <class T, class A>
inline constexpr bool is_vector<std::vector<T, A>> = true;
template <class T>
inline constexpr bool is_string_map = false;
template <class T, class C, class A>
inline constexpr bool is_string_map<std::map<std::string, T, C, A>> = true;
template <class T>
inline constexpr bool is_variant = false;
template <class... T>
inline constexpr bool is_variant<std::variant<T...>> = true;
template <class T>
inline constexpr bool is_scalar = std::is_same_v<T, std::string> || std::is_same_v<T, bool> ||
                                  std::is_same_v<T, int> || std::is_same_v<T, uint32_t> ||
                                  std::is_same_v<T, uint64_t>;

// The default description: the struct's own describe(), found by argument-dependent lookup.
struct Describe {};
}  // namespace detail

// Writes the described fields into a JSON object, in description order.
template <class Json>
class Writer {
  public:
    static constexpr bool reading = false;

    template <class T>
    bool field(const char* name, const T& value) {
        out_[name] = to_json(value);
        return true;
    }
    template <class T>
    bool defaulted(const char* name, const T& value) {
        return field(name, value);
    }
    template <class E, class ToName, class FromName>
    bool named(const char* name, const E& value, ToName to_name, FromName, std::string_view) {
        out_[name] = std::string(to_name(value));
        return true;
    }
    template <class T, class Description>
    bool object(const char* name, const T& value, Description description) {
        out_[name] = to_json(value, description);
        return true;
    }

    // A value of a field type as JSON; with a description, the object it describes (whatever the
    // type: a vector may be described as an object that holds it). A description only reads its
    // struct when writing: the const_cast lets one non-const describe() serve both directions (as
    // Boost.Serialization does).
    template <class T, class Description = detail::Describe>
    static Json to_json(const T& value, Description description = {}) {
        if constexpr (!std::is_same_v<Description, detail::Describe>) {
            Writer writer;
            description(writer, const_cast<T&>(value));
            return std::move(writer.out_);
        } else if constexpr (std::is_same_v<T, double>) {
            return io::double_to_json<Json>(value);
        } else if constexpr (detail::is_scalar<T>) {
            return Json(value);
        } else if constexpr (detail::is_optional<T>) {
            return value ? to_json(*value) : Json(nullptr);
        } else if constexpr (detail::is_vector<T>) {
            Json array = Json::array();
            for (const auto& element : value) array.push_back(to_json(element));
            return array;
        } else if constexpr (detail::is_string_map<T>) {
            Json object = Json::object();
            for (const auto& [key, element] : value) object[key] = to_json(element);
            return object;
        } else if constexpr (detail::is_variant<T>) {
            return std::visit([](const auto& held) { return to_json(held); }, value);
        } else {
            Writer writer;
            describe(writer, const_cast<T&>(value));
            return std::move(writer.out_);
        }
    }

  private:
    Json out_ = Json::object();
};

// Reads the described fields of the object at `Cursor`. A Cursor is a value of the document with
// its place, and throws naming that place:
//   require_object(); has(key); member(key) -> Cursor (missing: an error); is_null();
//   string(); boolean(); integer(); u32(); u64(); real();
//   for_each_element(f(Cursor)); for_each_member(f(key, Cursor)); fail(message) [[noreturn]];
//   optionally read(T&) for types of its own (baseline exact values).
template <class Cursor>
class Reader {
  public:
    static constexpr bool reading = true;

    explicit Reader(const Cursor& object) : object_(object) { object_.require_object(); }

    const Cursor& cursor() const { return object_; }

    template <class T>
    bool field(const char* name, T& value) {
        if constexpr (detail::is_optional<T>) {
            if (!present(name)) {
                value.reset();
                return false;
            }
        }
        read(object_.member(name), value);
        return true;
    }
    template <class T>
    bool defaulted(const char* name, T& value) {
        if (!present(name)) return false;
        read(object_.member(name), value);
        return true;
    }
    template <class E, class ToName, class FromName>
    bool named(const char* name, E& value, ToName, FromName from_name, std::string_view what) {
        const Cursor at = object_.member(name);
        const std::string text = at.string();
        const auto parsed = from_name(text);
        if (!parsed) at.fail("unknown " + std::string(what) + " \"" + text + "\"");
        value = *parsed;
        return true;
    }
    template <class T, class Description>
    bool object(const char* name, T& value, Description description) {
        read(object_.member(name), value, description);
        return true;
    }

    // Fills `value` from the value at `at`; with a description, from the object it describes.
    template <class T, class Description = detail::Describe>
    static void read(const Cursor& at, T& value, Description description = {}) {
        if constexpr (!std::is_same_v<Description, detail::Describe>) {
            Reader reader(at);
            description(reader, value);
        } else if constexpr (requires { at.read(value); }) {
            at.read(value);
        } else if constexpr (std::is_same_v<T, std::string>) {
            value = at.string();
        } else if constexpr (std::is_same_v<T, bool>) {
            value = at.boolean();
        } else if constexpr (std::is_same_v<T, int>) {
            value = at.integer();
        } else if constexpr (std::is_same_v<T, uint32_t>) {
            value = at.u32();
        } else if constexpr (std::is_same_v<T, uint64_t>) {
            value = at.u64();
        } else if constexpr (std::is_same_v<T, double>) {
            value = at.real();
        } else if constexpr (detail::is_optional<T>) {
            if (at.is_null()) {
                value.reset();
            } else {
                typename T::value_type held{};
                read(at, held);
                value = std::move(held);
            }
        } else if constexpr (detail::is_vector<T>) {
            value.clear();
            at.for_each_element([&](const Cursor& element) {
                typename T::value_type held{};
                read(element, held);
                value.push_back(std::move(held));
            });
        } else if constexpr (detail::is_string_map<T>) {
            value.clear();
            at.for_each_member([&](const std::string& key, const Cursor& member) { read(member, value[key]); });
        } else {
            static_assert(!detail::is_variant<T>, "a variant field needs the cursor's read(T&)");
            Reader reader(at);
            describe(reader, value);
        }
    }

  private:
    bool present(const char* name) const { return object_.has(name) && !object_.member(name).is_null(); }

    Cursor object_;
};

// The JSON object of a described struct.
template <class Json, class T, class Description = detail::Describe>
Json write(const T& value, Description description = {}) {
    return Writer<Json>::to_json(value, description);
}

// Fills a described struct (or any field type) from the value at `at`.
template <class Cursor, class T, class Description = detail::Describe>
void read(const Cursor& at, T& value, Description description = {}) {
    Reader<Cursor>::read(at, value, description);
}

}  // namespace asb::io::fields
