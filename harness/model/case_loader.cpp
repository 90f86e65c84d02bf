// The case loader's entry points and what it reads first: the files (the case file and its
// includes), the case's own keys, and the order in which the parts are read. The parts
// themselves are read in load_*.cpp (see load_context.hpp).
#include "model/case_loader.hpp"

#include "io/bounded_read.hpp"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>

#include "io/text_format.hpp"
#include "model/load_context.hpp"
#include "model/load_tables.hpp"

namespace asb::model {

namespace fs = std::filesystem;

namespace {

using io::quote_text;
using load::CaseBuilder;
using load::check_object;
using load::Source;
using load::Value;

// Arrays of at least this many numbers (positions, indices, boxes) are read packed: a number
// costs 16 bytes instead of a JSON value and a pointer entry (io/json_document.hpp).
constexpr std::size_t packed_array_numbers = 1024;

class Loader {
  public:
    // `owned`: the text's storage, freed once it is parsed (a big case's text and its model are
    // then never in memory together).
    LoadResult load(std::string_view text, const std::string& label, const fs::path& base_dir,
                    std::string* owned = nullptr) {
        const Source* root = parse_source(text, label, base_dir);
        if (owned != nullptr) std::string().swap(*owned);
        if (root != nullptr) {
            b_.result.file = label;
            read_case(*root);
            if (b_.root_ok) {
                load::apply_defaults(b_);
                load::cross_check(b_);
                load::check_positions(b_);
                load::check_observability(b_);
            }
        }
        LoadResult result;
        for (auto& problem : b_.problems)
            result.errors.push_back(Diagnostic{std::move(problem.file), problem.position.line,
                                               problem.position.column, std::move(problem.pointer),
                                               std::move(problem.message), problem.in_named_file});
        std::stable_sort(result.errors.begin(), result.errors.end(),
                         [&](const Diagnostic& a, const Diagnostic& b) {
                             if (a.file != b.file) return file_rank(a.file) < file_rank(b.file);
                             if (a.line != b.line) return a.line < b.line;
                             return a.column < b.column;
                         });
        for (auto& w : b_.warnings) {
            result.warnings.push_back(Diagnostic{std::move(w.file), w.position.line, w.position.column,
                                                 std::move(w.pointer), std::move(w.message), false, true});
            b_.result.load_warnings.push_back(format_diagnostic(result.warnings.back()));
        }
        if (result.errors.empty()) result.value = std::move(b_.result);
        return result;
    }

  private:
    std::size_t file_rank(const std::string& file) const {
        for (std::size_t i = 0; i < b_.sources.size(); ++i)
            if (b_.sources[i]->label == file) return i;
        return b_.sources.size();
    }

    // Parses one file; nullptr (after reporting why) when it is not JSON.
    const Source* parse_source(std::string_view text, const std::string& label, const fs::path& dir) {
        auto read = io::json::read_document(text, {.pack_numeric_arrays_from = packed_array_numbers});
        for (const auto& e : read.errors)
            b_.problems.push_back(io::json::Problem{label, e.position, e.pointer, e.message});
        if (!read.document) return nullptr;
        b_.sources.push_back(std::make_unique<Source>(label, dir, std::move(*read.document), b_.problems));
        return b_.sources.back().get();
    }

    void read_case(const Source& s) {
        const Value root = s.root();
        Case& c = b_.result;
        if (!check_object(root, "case", "a case")) {
            b_.root_ok = false;
            return;
        }
        if (root.has("name")) {
            if (auto name = load::read_name(root["name"], "the case name")) c.name = *name;
        } else {
            c.name = fs::path(s.label).stem().string();
            if (!load::valid_name(c.name)) {
                root.fail("the case has no \"name\" and its file name " + quote_text(c.name) +
                          " is not a valid name (use letters, digits, '_', '-' or '.')");
            }
        }
        if (root.has("description"))
            if (auto d = root["description"].string("the description")) c.description = *d;
        if (root.has("tags")) read_tags(root["tags"]);
        if (root.has("tier"))
            if (auto t = root["tier"].enumerator("tier", tier_names)) c.tier = static_cast<Tier>(*t);
        if (root.has("requires")) {
            if (auto list = root["requires"].enumerators("feature", feature_names))
                for (auto f : *list) c.requires_features.push_back(static_cast<Feature>(f));
        }
        b_.include_stack.push_back(s.label);
        read_contents(s, root, true);
        b_.include_stack.pop_back();
        if (root.has("sbt")) load::read_sbt(b_, root["sbt"]);
        if (root.has("check")) load::read_check(b_, root["check"]);
        if (root.has("stress")) load::read_stress(b_, root["stress"]);
    }

    void read_tags(const Value& v) {
        if (!v.array("tags (an array of strings)")) return;
        std::set<std::string> seen;
        for (std::size_t i = 0; i < v.size(); ++i) {
            auto tag = load::read_name(v[i], "a tag");
            if (!tag) continue;
            if (!seen.insert(*tag).second) {
                v[i].fail("tag " + quote_text(*tag) + " is listed twice");
                continue;
            }
            b_.result.tags.push_back(*tag);
        }
    }

    // $schema, include, geometries, blases, tlas (instances; the rest only in the case), ray_batches.
    void read_contents(const Source& s, const Value& object, bool is_case) {
        // Where editors find the schema: any string, otherwise ignored.
        if (object.has("$schema")) object["$schema"].string("the $schema reference");
        if (object.has("include")) read_includes(s, object["include"]);
        if (object.has("geometries")) {
            object["geometries"].for_each_element("geometries (an array of geometry objects)",
                                                  [&](const Value& v) { load::read_geometry(b_, s, v); });
        }
        if (object.has("blases")) {
            b_.saw_blases = true;
            object["blases"].for_each_element("blases (an array of BLAS objects)",
                                              [&](const Value& v) { load::read_blas(b_, s, v); });
        }
        if (object.has("tlas")) {
            const Value tlas = object["tlas"];
            if (is_case ? check_object(tlas, "tlas", "the TLAS")
                        : check_object(tlas, "include_tlas", "the TLAS of an included file")) {
                if (tlas.has("instances")) {
                    b_.saw_instances = true;
                    tlas["instances"].for_each_element(
                        "instances (an array of instance objects)",
                        [&](const Value& v) { load::read_instance(b_, s, v); });
                }
                if (is_case) load::read_tlas_rest(b_, s, tlas);
            }
        }
        if (object.has("ray_batches")) {
            object["ray_batches"].for_each_element("ray_batches (an array of ray batch objects)",
                                                   [&](const Value& v) { load::read_ray_batch(b_, s, v); });
        }
    }

    void read_includes(const Source& s, const Value& v) {
        if (!v.array("include (an array of relative file paths)")) return;
        for (std::size_t i = 0; i < v.size(); ++i) {
            const Value element = v[i];
            auto relative = element.string("an included file path");
            if (!relative) continue;
            if (relative->empty()) {
                element.fail("an included file path must not be empty");
                continue;
            }
            const fs::path written(*relative);
            const fs::path full = (s.dir / written).lexically_normal();
            const std::string label =
                (fs::path(s.label).parent_path() / written).lexically_normal().generic_string();
            auto& stack = b_.include_stack;
            if (std::find(stack.begin(), stack.end(), label) != stack.end()) {
                element.fail("include cycle: " + quote_text(label) + " is already being included");
                continue;
            }
            if (stack.size() > 16) {
                element.fail("includes nested deeper than 16 levels");
                continue;
            }
            std::string text;
            if (std::string why = read_file_text(full, text); !why.empty()) {
                element.fail("cannot read included file " + quote_text(full.generic_string()) + ": " + why);
                continue;
            }
            const Source* included = parse_source(text, label, full.parent_path());
            if (included == nullptr) continue;
            const Value included_root = included->root();
            if (!check_object(included_root, "include_file", "an included file")) continue;
            stack.push_back(label);
            read_contents(*included, included_root, false);
            stack.pop_back();
        }
    }

    CaseBuilder b_;
};

}  // namespace

std::string read_file_text(const fs::path& path, std::string& text) {
    return io::read_input_file(path, text);
}

std::string format_diagnostic(const Diagnostic& d) {
    std::string out = d.file;
    if (d.line > 0) {
        // Appended piece by piece: "..." + std::string here trips a false -Wrestrict warning of GCC 12.
        out += ':';
        out += std::to_string(d.line);
        out += ':';
        out += std::to_string(d.column);
    }
    out += d.warning ? ": warning: " : ": error: ";
    if (d.line > 0 || !d.pointer.empty()) out += (d.pointer.empty() ? "/" : d.pointer) + ": ";
    out += d.message;
    return out;
}

namespace {

LoadResult load_guarded(std::string_view text, const std::string& file_label, const fs::path& base_dir,
                        std::string* owned) {
    try {
        Loader loader;
        return loader.load(text, file_label, base_dir, owned);
    } catch (const std::exception& e) {
        LoadResult result;
        result.errors.push_back(
            Diagnostic{file_label, 0, 0, "", std::string("internal error while loading: ") + e.what()});
        return result;
    }
}

}  // namespace

LoadResult load_case_text(std::string_view text, const std::string& file_label, const fs::path& base_dir) {
    return load_guarded(text, file_label, base_dir, nullptr);
}

LoadResult load_case_file(const fs::path& path) {
    std::string text;
    try {
        if (std::string why = read_file_text(path, text); !why.empty()) {
            LoadResult result;
            result.errors.push_back(
                Diagnostic{path.generic_string(), 0, 0, "", "cannot read the case file: " + why});
            return result;
        }
        const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
        return load_guarded(text, path.generic_string(), dir, &text);
    } catch (const std::exception& e) {
        LoadResult result;
        result.errors.push_back(Diagnostic{path.generic_string(), 0, 0, "",
                                           std::string("cannot read the case file: ") + e.what()});
        return result;
    }
}

}  // namespace asb::model
