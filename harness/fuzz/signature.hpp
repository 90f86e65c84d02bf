// What a fuzz failure is, so that one bug gives one reproducer: the symptom (verdict, rule, field,
// stage, outcome class and API of the first failing check) and the case features the shrunk case
// still has (so that two bugs with the same symptom, a wrong t from firstVertex and from a vertex
// format, stay apart). No Vulkan, no JSON.
#pragma once

#include <optional>
#include <set>
#include <string>

#include "model/case_model.hpp"
#include "result/run_result.hpp"

namespace asb::fuzz {

struct Symptom {
    std::string verdict;  // failed, crashed, timed_out, error
    std::string rule;     // "R5.5 closest hit"; for crashes and errors the reason's first words
    std::string stage, field;
    std::string outcome;  // "miss" (the device missed), "hit" (it hit where it must not), "value"
    std::string api;      // pipeline or ray_query
    auto operator<=>(const Symptom&) const = default;
};
std::string to_string(const Symptom&);

// The symptom of a case's result; nullopt when the case shows no failure (passed, warned,
// skipped). Several failing checks: the first in batch and ray order.
std::optional<Symptom> symptom_of(const result::CaseResult& r);
// Whether `r` still shows `s`: any failing check of it, not only the first, has the symptom.
bool shows(const result::CaseResult& r, const Symptom& s);

// The features of a case that a bug may need: "first_vertex", "vertex_format:r16g16b16a16_sfloat",
// "geometry_transform", "aabbs", "inactive_primitive", "ray_flag:cull_opaque", ... Only what
// differs from the simplest case is listed.
std::set<std::string> case_features(const model::Case& c);

struct Signature {
    Symptom symptom;
    std::set<std::string> features;  // of the shrunk reproducer
    auto operator<=>(const Signature&) const = default;
};
std::string to_string(const Signature&);

}  // namespace asb::fuzz
