// cases/schema.json agrees with the loader: every case validates against it (with a small
// checker for the subset of JSON Schema the file uses), and the keys of every object kind and
// every generator are the same in both.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/case_loader.hpp"
#include "model/generator_specs.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace asb::model;

const fs::path cases_dir = ASBENCH_CASES_DIR;
const fs::path test_dir = ASBENCH_MODEL_TEST_DIR;

json read_json(const fs::path& path) {
    std::ifstream in(path);
    std::stringstream buffer;
    buffer << in.rdbuf();
    return json::parse(buffer.str());
}

const std::set<std::string> supported_keywords = {"$schema",
                                                  "$id",
                                                  "$defs",
                                                  "$ref",
                                                  "title",
                                                  "description",
                                                  "default",
                                                  "type",
                                                  "properties",
                                                  "required",
                                                  "enum",
                                                  "items",
                                                  "minItems",
                                                  "maxItems",
                                                  "minimum",
                                                  "exclusiveMinimum",
                                                  "maximum",
                                                  "oneOf",
                                                  "anyOf",
                                                  "additionalProperties"};

// Collects keywords the checker does not implement.
void find_unsupported(const json& schema, const std::string& where, std::vector<std::string>& out) {
    if (!schema.is_object()) return;
    for (const auto& [key, value] : schema.items()) {
        if (!supported_keywords.count(key)) out.push_back(where + "/" + key);
        if (key == "properties" || key == "$defs") {
            for (const auto& [name, sub] : value.items())
                find_unsupported(sub, where + "/" + key + "/" + name, out);
        } else if (key == "items") {
            find_unsupported(value, where + "/items", out);
        } else if (key == "oneOf" || key == "anyOf") {
            for (std::size_t i = 0; i < value.size(); ++i) find_unsupported(value[i], where + "/" + key, out);
        } else if (key == "additionalProperties" && value != false) {
            out.push_back(where + "/additionalProperties (only false is supported)");
        }
    }
}

class SchemaChecker {
  public:
    explicit SchemaChecker(json root) : root_(std::move(root)) {}

    // Empty when `value` is valid; else the first problems found.
    std::vector<std::string> check(const json& value, const json& schema, const std::string& ptr = "") const {
        std::vector<std::string> problems;
        validate(value, schema, ptr, problems);
        return problems;
    }
    const json& def(const std::string& name) const { return root_["$defs"][name]; }
    const json& root() const { return root_; }

  private:
    static bool has_type(const json& v, const std::string& type) {
        if (type == "object") return v.is_object();
        if (type == "array") return v.is_array();
        if (type == "string") return v.is_string();
        if (type == "boolean") return v.is_boolean();
        if (type == "null") return v.is_null();
        if (type == "number") return v.is_number();
        if (type == "integer")
            return v.is_number_integer() ||
                   (v.is_number_float() && v.get<double>() == std::floor(v.get<double>()));
        return false;
    }

    void validate(const json& v, const json& schema, const std::string& ptr,
                  std::vector<std::string>& out) const {
        if (schema.contains("$ref")) {
            const std::string ref = schema["$ref"];
            const std::string prefix = "#/$defs/";
            if (ref.rfind(prefix, 0) != 0 || !root_["$defs"].contains(ref.substr(prefix.size()))) {
                out.push_back(ptr + ": unresolvable $ref " + ref);
                return;
            }
            validate(v, root_["$defs"][ref.substr(prefix.size())], ptr, out);
        }
        if (schema.contains("type")) {
            const auto& t = schema["type"];
            bool ok = false;
            if (t.is_string())
                ok = has_type(v, t);
            else
                for (const auto& one : t) ok = ok || has_type(v, one);
            if (!ok) {
                out.push_back(ptr + ": not of type " + t.dump());
                return;
            }
        }
        if (schema.contains("enum")) {
            const auto& e = schema["enum"];
            if (std::find(e.begin(), e.end(), v) == e.end())
                out.push_back(ptr + ": " + v.dump() + " not in enum");
        }
        if (v.is_number()) {
            if (schema.contains("minimum") && v.get<double>() < schema["minimum"].get<double>())
                out.push_back(ptr + ": below minimum");
            if (schema.contains("exclusiveMinimum") && v.get<double>() <= schema["exclusiveMinimum"].get<double>())
                out.push_back(ptr + ": not above exclusiveMinimum");
            if (schema.contains("maximum") && v.get<double>() > schema["maximum"].get<double>())
                out.push_back(ptr + ": above maximum");
        }
        if (v.is_array()) {
            if (schema.contains("minItems") && v.size() < schema["minItems"].get<std::size_t>())
                out.push_back(ptr + ": too few items");
            if (schema.contains("maxItems") && v.size() > schema["maxItems"].get<std::size_t>())
                out.push_back(ptr + ": too many items");
            if (schema.contains("items"))
                for (std::size_t i = 0; i < v.size(); ++i)
                    validate(v[i], schema["items"], ptr + "/" + std::to_string(i), out);
        }
        if (v.is_object()) {
            if (schema.contains("required"))
                for (const auto& key : schema["required"])
                    if (!v.contains(key.get<std::string>())) out.push_back(ptr + ": missing " + key.dump());
            const json empty = json::object();
            const json& properties = schema.contains("properties") ? schema["properties"] : empty;
            for (const auto& [key, value] : v.items()) {
                if (properties.contains(key))
                    validate(value, properties[key], ptr + "/" + key, out);
                else if (schema.contains("additionalProperties") && schema["additionalProperties"] == false)
                    out.push_back(ptr + ": unknown key " + key);
            }
        }
        for (const char* combinator : {"oneOf", "anyOf"}) {
            if (!schema.contains(combinator)) continue;
            int passing = 0;
            std::vector<std::string> first_failure;
            for (const auto& alternative : schema[combinator]) {
                std::vector<std::string> problems;
                validate(v, alternative, ptr, problems);
                if (problems.empty())
                    ++passing;
                else if (first_failure.empty())
                    first_failure = problems;
            }
            const bool ok = std::string(combinator) == "oneOf" ? passing == 1 : passing >= 1;
            if (!ok)
                out.push_back(ptr + ": " + combinator + " matched " + std::to_string(passing) +
                              " alternatives" +
                              (first_failure.empty() ? "" : " (first failure: " + first_failure[0] + ")"));
        }
    }

    json root_;
};

SchemaChecker load_checker() {
    return SchemaChecker(read_json(cases_dir / "schema.json"));
}

std::vector<fs::path> json_files(const fs::path& dir) {
    std::vector<fs::path> files;
    if (!fs::is_directory(dir)) return files;
    for (const auto& entry : fs::directory_iterator(dir))
        if (entry.is_regular_file() && entry.path().extension() == ".json" &&
            entry.path().filename() != "schema.json")
            files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    return files;
}

std::string join(const std::vector<std::string>& lines) {
    std::string out;
    for (const auto& line : lines) out += line + "\n";
    return out;
}

TEST(Schema, UsesOnlyKeywordsTheCheckerImplements) {
    const SchemaChecker checker = load_checker();
    std::vector<std::string> unsupported;
    find_unsupported(checker.root(), "", unsupported);
    EXPECT_TRUE(unsupported.empty()) << join(unsupported);
}

TEST(Schema, EveryCaseValidates) {
    const SchemaChecker checker = load_checker();
    std::vector<fs::path> files;
    for (const auto& entry : fs::recursive_directory_iterator(cases_dir))
        if (entry.is_regular_file() && entry.path().extension() == ".json" &&
            entry.path().filename() != "schema.json")
            files.push_back(entry.path());
    for (const auto& file : json_files(test_dir / "good_cases")) files.push_back(file);
    for (const auto& file : files) {
        const auto problems = checker.check(read_json(file), checker.def("case"));
        EXPECT_TRUE(problems.empty()) << file << "\n" << join(problems);
        EXPECT_TRUE(checker.check(read_json(file), checker.root()).empty()) << file;
    }
    for (const auto& file : json_files(test_dir / "good_cases" / "parts")) {
        const auto problems = checker.check(read_json(file), checker.def("include_file"));
        EXPECT_TRUE(problems.empty()) << file << "\n" << join(problems);
    }
}

TEST(Schema, RejectsWhatTheLoaderRejectsForShapeReasons) {
    const SchemaChecker checker = load_checker();
    for (const char* name :
         {"unknown_key_root", "mask_too_big", "tier_unknown", "ray_sbt_stride_too_big",
          "custom_index_too_big", "generator_param_out_of_range", "generator_unknown_param",
          "generator_missing_required", "generator_wrong_use", "aabb_key_in_triangle_geometry",
          "transform_wrong_shape", "ray_flag_unknown", "feature_unknown", "wrong_type_name"}) {
        const json value = read_json(test_dir / "bad_cases" / (std::string(name) + ".json"));
        EXPECT_FALSE(checker.check(value, checker.def("case")).empty()) << name;
    }
}

std::set<std::string> property_names(const json& schema) {
    std::set<std::string> names;
    if (schema.contains("properties"))
        for (const auto& [key, value] : schema["properties"].items()) names.insert(key);
    return names;
}

TEST(Schema, ObjectKeysMatchTheLoader) {
    const SchemaChecker checker = load_checker();
    std::set<std::string> loader_kinds;
    for (const auto& kind : accepted_keys()) {
        const std::string name(kind.object_kind);
        loader_kinds.insert(name);
        ASSERT_TRUE(checker.root()["$defs"].contains(name)) << "schema lacks $defs/" << name;
        const std::set<std::string> loader_keys(kind.keys.begin(), kind.keys.end());
        EXPECT_EQ(property_names(checker.def(name)), loader_keys) << name;
    }
    // Every schema definition with properties is a loader object kind (generators are checked below).
    for (const auto& [name, def] : checker.root()["$defs"].items()) {
        if (def.contains("properties")) {
            EXPECT_TRUE(loader_kinds.count(name)) << "$defs/" << name << " is unknown to the loader";
        }
    }
}

TEST(Schema, GeneratorsMatchTheTable) {
    const SchemaChecker checker = load_checker();
    const std::pair<GeneratorUse, const char*> defs[] = {{GeneratorUse::triangles, "triangle_generator"},
                                                         {GeneratorUse::aabbs, "aabb_generator"},
                                                         {GeneratorUse::rays, "ray_generator"},
                                                         {GeneratorUse::instances, "instance_generator_call"},
                                                         {GeneratorUse::deformation, "deformation_generator"},
                                                         {GeneratorUse::motion, "motion_generator"}};
    std::size_t seen = 0;
    for (const auto& [use, def_name] : defs) {
        const json& alternatives = checker.def(def_name)["oneOf"];
        std::set<std::string> schema_kinds;
        for (const auto& alternative : alternatives) {
            const std::string kind = alternative["properties"]["kind"]["enum"].front();
            schema_kinds.insert(kind);
            const GeneratorSpec* spec = find_generator(use, kind);
            ASSERT_NE(spec, nullptr) << def_name << " has unknown kind " << kind;
            std::set<std::string> expected_keys(generator_common_keys().begin(),
                                                generator_common_keys().end());
            if (generator_takes_target(use, kind)) expected_keys.insert(std::string(generator_target_key));
            std::set<std::string> expected_required{"kind"};
            for (const auto& p : spec->params) {
                expected_keys.insert(std::string(p.name));
                if (p.required) expected_required.insert(std::string(p.name));
                ASSERT_TRUE(alternative["properties"].contains(std::string(p.name)))
                    << def_name << " " << kind << " lacks parameter " << p.name;
                const json& property = alternative["properties"][std::string(p.name)];
                EXPECT_EQ(property["type"], p.integer ? "integer" : "number") << kind << "." << p.name;
                EXPECT_DOUBLE_EQ(property["minimum"].get<double>(), p.min_value) << kind << "." << p.name;
                EXPECT_DOUBLE_EQ(property["maximum"].get<double>(), p.max_value) << kind << "." << p.name;
                EXPECT_DOUBLE_EQ(property["default"].get<double>(), p.default_value) << kind << "." << p.name;
            }
            EXPECT_EQ(property_names(alternative), expected_keys) << kind;
            const std::set<std::string> required(alternative["required"].begin(),
                                                 alternative["required"].end());
            EXPECT_EQ(required, expected_required) << kind;
        }
        std::set<std::string> table_kinds;
        for (const auto& spec : generator_specs())
            if (spec.use == use) table_kinds.insert(std::string(spec.kind));
        EXPECT_EQ(schema_kinds, table_kinds) << def_name;
        seen += table_kinds.size();
    }
    EXPECT_EQ(seen, generator_specs().size());
}

}  // namespace
