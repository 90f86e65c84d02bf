// cases/schema.json agrees with the loader: the keys of every object kind and every generator
// are the same in both. Validation itself (every shipped case valid, single-mistake mutants
// rejected) is tests/model/test_schema_mutants.py, with a real validator (python3-jsonschema).
#include <gtest/gtest.h>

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

json read_json(const fs::path& path) {
    std::ifstream in(path);
    std::stringstream buffer;
    buffer << in.rdbuf();
    return json::parse(buffer.str());
}

// The schema file, with its definitions by name.
class Schema {
  public:
    Schema() : root_(read_json(cases_dir / "schema.json")) {}
    const json& def(const std::string& name) const { return root_["$defs"][name]; }
    const json& root() const { return root_; }

  private:
    json root_;
};

Schema load_checker() {
    return Schema();
}

std::set<std::string> property_names(const json& schema) {
    std::set<std::string> names;
    if (schema.contains("properties"))
        for (const auto& [key, value] : schema["properties"].items()) names.insert(key);
    return names;
}

TEST(Schema, ObjectKeysMatchTheLoader) {
    const Schema checker = load_checker();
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
    const Schema checker = load_checker();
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
