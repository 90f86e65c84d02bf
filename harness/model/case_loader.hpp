// Case files (JSON) -> model::Case. Every problem is reported as a Diagnostic naming
// file:line:column and the JSON pointer of the value at fault; all problems of a file are
// collected, not just the first. Nothing here throws. The format is described in cases/README.md
// and cases/schema.json.
#pragma once

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "model/case_model.hpp"
#include "model/generator_specs.hpp"

namespace asb::model {

struct Diagnostic {
    std::string file;     // as given (the case file, or the included file at fault)
    int line = 0;         // 1-based; 0 when the problem has no place in the text (unreadable file)
    int column = 0;       // 1-based, in code points
    std::string pointer;  // JSON pointer ("" is the whole document)
    std::string message;
    // About a file the case names (a binary array: missing, changed, short), not the case's text:
    // a run reports the case as an error and runs the others.
    bool in_named_file = false;
    bool warning = false;  // a LoadResult::warnings entry

    bool operator==(const Diagnostic&) const = default;
};

// "file:line:column: error: /json/pointer: message" (the root pointer is written "/").
// Without a line: "file: error: message".
std::string format_diagnostic(const Diagnostic& diagnostic);

struct LoadResult {
    std::optional<Case> value;       // set iff errors is empty
    std::vector<Diagnostic> errors;  // in file order
    // What the case's check cannot observe (a valid case; also in Case::load_warnings).
    std::vector<Diagnostic> warnings;
};

// Reads and checks a case file. Relative include and mesh paths are resolved against its folder.
LoadResult load_case_file(const std::filesystem::path& path);

// As load_case_file for text already in memory: `file_label` names it in diagnostics and
// becomes Case::file; includes are resolved against base_dir.
LoadResult load_case_text(std::string_view text, const std::string& file_label,
                          const std::filesystem::path& base_dir);

// The keys the loader accepts in each kind of object. Kind names equal the $defs names of
// cases/schema.json ("case", "triangle_geometry", ...). Generator parameters are not listed here:
// they come from generator_specs().
struct ObjectKeys {
    std::string_view object_kind;
    std::span<const std::string_view> keys;
};
std::span<const ObjectKeys> accepted_keys();

// Keys every generator object accepts besides its parameters ("kind", "seed"), and the extra
// key of the aimed ray generators ("geometry").
std::span<const std::string_view> generator_common_keys();
inline constexpr std::string_view generator_target_key = "geometry";
bool generator_takes_target(GeneratorUse use, std::string_view kind);

}  // namespace asb::model
