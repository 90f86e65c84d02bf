#include "fuzz/signature.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <regex>

#include "fuzz/geometry_math.hpp"
#include "model/load_tables.hpp"

namespace asb::fuzz {
namespace {

// failed and expected_failure are one symptom: the baseline's list does not change the bug.
std::string verdict_name(result::Verdict v) {
    return std::string(result::to_string(v == result::Verdict::expected_failure ? result::Verdict::failed : v));
}

std::string api_of(const std::string& batch) {
    return batch.ends_with(" [ray_query]") ? "ray_query" : "pipeline";
}

Symptom symptom_of_mismatch(const result::CaseResult& r, const compare::BatchVerdict& b,
                            const compare::Mismatch& m) {
    Symptom s;
    s.verdict = verdict_name(r.verdict);
    s.rule = m.rule;
    s.stage = m.stage;
    s.field = m.field;
    s.outcome = m.observed == "miss" ? "miss" : m.expected == "miss" || m.expected.starts_with("miss") ? "hit" : "value";
    s.api = api_of(b.batch);
    return s;
}

bool failing(result::Verdict v) {
    using result::Verdict;
    return v == Verdict::failed || v == Verdict::expected_failure || v == Verdict::crashed ||
           v == Verdict::timed_out || v == Verdict::error;
}

// A failure's reason without the parts that change from case to case (names, numbers, paths):
// the oracle rule it cites with the words before " of " ("serialization header of b0 violates
// R7.6" -> "R7.6 serialization header"), or else its first words with digits masked.
std::string reason_class(const std::string& reason) {
    static const std::regex rule_id(R"(\bR[0-9]+(\.[0-9]+)?\b)");
    std::smatch id;
    const std::string head = reason.substr(0, reason.find_first_of(":(;\n"));
    if (std::regex_search(head, id, rule_id)) return id.str() + " " + head.substr(0, head.find(" of "));
    std::string out;
    for (char ch : head) out += std::isdigit(static_cast<unsigned char>(ch)) ? '#' : ch;
    return out;
}

void add_flags(std::set<std::string>& out, const char* prefix, std::span<const io::NamedValue> table, uint32_t bits) {
    for (const auto& entry : table)
        if (bits & entry.value) out.insert(std::string(prefix) + std::string(entry.name));
}

void geometry_features(std::set<std::string>& f, const model::Geometry& g) {
    using namespace model;
    add_flags(f, "geometry_flag:", geometry_flag_names, g.flags);
    if (g.range.primitive_count && *g.range.primitive_count < primitives_in_data(g)) f.insert("primitive_count");
    if (g.range.primitive_offset) f.insert("primitive_offset");
    for (const auto& p : built_primitives(g))
        if (p.empty()) f.insert("inactive_primitive");
    if (const auto* t = std::get_if<TriangleGeometry>(&g.data)) {
        if (t->vertex_format != VertexFormat::r32g32b32_sfloat)
            f.insert("vertex_format:" + std::string(name_of(vertex_format_names, static_cast<uint32_t>(t->vertex_format))));
        if (t->index_type != IndexType::none) f.insert("indexed");
        if (t->index_type == IndexType::uint16) f.insert("index_type:uint16");
        if (t->vertex_stride) f.insert("vertex_stride");
        if (t->transform) f.insert("geometry_transform");
        if (g.range.first_vertex) f.insert("first_vertex");
        if (g.range.transform_offset) f.insert("transform_offset");
    } else {
        const auto& a = std::get<AabbGeometry>(g.data);
        f.insert("aabbs");
        if (a.shape == AabbShape::sphere) f.insert("aabb_shape:sphere");
        if (a.stride != 24) f.insert("aabb_stride");
    }
}

void instance_features(std::set<std::string>& f, const model::Instance& i) {
    if (!i.blas) f.insert("null_instance");
    add_flags(f, "instance_flag:", model::instance_flag_names, i.flags);
    if (i.mask != 0xFF) f.insert("instance_mask");
    if (i.custom_index) f.insert("custom_index");
    if (i.sbt_offset) f.insert("instance_sbt_offset");
    const auto& m = i.transform;
    const bool linear_identity =
        m[0] == 1 && m[1] == 0 && m[2] == 0 && m[4] == 0 && m[5] == 1 && m[6] == 0 && m[8] == 0 && m[9] == 0 && m[10] == 1;
    const double det = double(m[0]) * (double(m[5]) * m[10] - double(m[6]) * m[9]) -
                       double(m[1]) * (double(m[4]) * m[10] - double(m[6]) * m[8]) +
                       double(m[2]) * (double(m[4]) * m[9] - double(m[5]) * m[8]);
    if (!linear_identity) f.insert(det < 0 ? "instance_transform:mirrored" : "instance_transform:linear");
    if (std::abs(det) < 0.05) f.insert("instance_transform:near_singular");
    if (m[3] != 0 || m[7] != 0 || m[11] != 0) f.insert("instance_transform:translated");
    if (std::max({std::abs(m[3]), std::abs(m[7]), std::abs(m[11])}) >= 1000) f.insert("instance_transform:far");
}

void batch_features(std::set<std::string>& f, const model::RayBatch& b, uint32_t miss_shaders) {
    add_flags(f, "ray_flag:", model::ray_flag_names, b.flags);
    add_flags(f, "pipeline_flag:", model::pipeline_flag_names, b.pipeline_flags);
    if (b.cull_mask != 0xFF) f.insert("cull_mask");
    if (b.sbt_offset) f.insert("ray_sbt_offset");
    if (b.sbt_stride != 1) f.insert("ray_sbt_stride:" + std::to_string(std::min<uint32_t>(b.sbt_stride, 2)));
    if (b.miss_index) f.insert("miss_index");
    if (miss_shaders > 1) f.insert("miss_shaders");
    if (const auto* rays = std::get_if<std::vector<model::Ray>>(&b.rays))
        for (const auto& r : *rays) {
            if (r.tmin != 0) f.insert("ray_tmin");
            if (r.tmax < 1e30f) f.insert("ray_tmax");
        }
}

}  // namespace

std::string to_string(const Symptom& s) {
    std::string text = s.verdict + " " + s.rule;
    if (!s.field.empty()) text += ", " + s.stage + "." + s.field + ", " + s.outcome + ", " + s.api;
    return text;
}

std::optional<Symptom> symptom_of(const result::CaseResult& r) {
    if (!failing(r.verdict)) return std::nullopt;
    for (const auto& b : r.batches)
        for (const auto& m : b.first_mismatches)
            if (m.severity == compare::Severity::failure) return symptom_of_mismatch(r, b, m);
    Symptom s;  // no failing check: a crash, a timeout, an error, a validation message, a header rule
    s.verdict = verdict_name(r.verdict);
    s.rule = reason_class(r.reason);
    return s;
}

bool shows(const result::CaseResult& r, const Symptom& s) {
    if (!failing(r.verdict)) return false;
    for (const auto& b : r.batches)
        for (const auto& m : b.first_mismatches)
            if (m.severity == compare::Severity::failure && symptom_of_mismatch(r, b, m) == s) return true;
    const auto own = symptom_of(r);
    return own && own->field.empty() && *own == s;
}

std::set<std::string> case_features(const model::Case& c) {
    std::set<std::string> f;
    for (const auto& g : c.geometries) geometry_features(f, g);
    for (const auto& b : c.blases) {
        add_flags(f, "build_flag:", model::build_flag_names, b.build_flags & ~model::build_flag::prefer_fast_trace);
        if (b.compact) f.insert("compaction");
        if (b.serialize) f.insert("serialization");
        if (!b.updates.empty()) f.insert("update");
        if (b.geometries.size() > 1) f.insert("several_geometries");
    }
    if (c.blases.size() > 1) f.insert("several_blases");
    add_flags(f, "tlas_build_flag:", model::build_flag_names, c.tlas.build_flags & ~model::build_flag::prefer_fast_trace);
    if (!c.tlas.frames.empty()) f.insert(c.tlas.frames_as_update ? "tlas_frames:update" : "tlas_frames:rebuild");
    if (c.tlas.instances.size() > 1) f.insert("several_instances");
    for (const auto& entry : c.tlas.instances)
        if (const auto* i = std::get_if<model::Instance>(&entry)) instance_features(f, *i);
    for (const auto& b : c.ray_batches) batch_features(f, b, c.sbt.miss_shaders);
    for (const auto& h : c.sbt.hit_groups) {
        if (!h.closest_hit) f.insert("no_closest_hit");
        if (h.any_hit)
            f.insert("any_hit:" + std::string(name_of(model::any_hit_action_names, static_cast<uint32_t>(h.any_hit_action))));
    }
    for (auto p : c.check.probes)
        if (p != model::ProbeSet::hit) f.insert("probe:" + std::string(name_of(model::probe_names, static_cast<uint32_t>(p))));
    for (auto a : c.check.apis) f.insert("api:" + std::string(name_of(model::api_names, static_cast<uint32_t>(a))));
    return f;
}

std::string to_string(const Signature& s) {
    std::string text = to_string(s.symptom) + " [";
    bool first = true;
    for (const auto& f : s.features) {
        text += (first ? "" : " ") + f;
        first = false;
    }
    return text + "]";
}

}  // namespace asb::fuzz
