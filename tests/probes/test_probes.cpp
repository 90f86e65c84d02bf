// The probe variants a case compiles follow from what it needs, and the AABB table the
// intersection probe reads matches the scene's boxes.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "probes/shader_variants.hpp"
#include "probes/tracer.hpp"

namespace asb::probes {
namespace {

model::Case triangle_case() {
    model::Case c;
    c.sbt.hit_groups = {model::HitGroup{}};
    c.ray_batches.push_back(model::RayBatch{});
    return c;
}

TEST(ShaderVariants, PlainCaseCompilesThreeModulesAndNoAnyHitOrIntersection) {
    auto needs = probe_needs(triangle_case(), false, true);
    auto set = shader_set(needs);
    EXPECT_EQ(set.raygen, "probe.rgen");
    EXPECT_EQ(set.miss, "probe.rmiss");
    EXPECT_EQ(set.closest_hit, "probe.rchit");
    EXPECT_FALSE(set.any_hit.has_value());
    EXPECT_FALSE(set.intersection.has_value());
    EXPECT_EQ(set.all().size(), 3u);
}

TEST(ShaderVariants, IntersectionOnlyWhenTheSceneHasAabbs) {
    auto c = triangle_case();
    c.sbt.hit_groups[0].intersection = true;
    EXPECT_FALSE(shader_set(probe_needs(c, false, false)).intersection.has_value());
    EXPECT_EQ(shader_set(probe_needs(c, true, false)).intersection.value(), "probe.rint");
}

TEST(ShaderVariants, BuiltinsAndLogSelectTheirVariants) {
    auto c = triangle_case();
    c.check.probes = {model::ProbeSet::builtins, model::ProbeSet::any_hit_log};
    c.sbt.hit_groups[0].any_hit = true;
    auto with_m1 = shader_set(probe_needs(c, false, true));
    EXPECT_EQ(with_m1.raygen, "probe.rgen.builtins");
    EXPECT_EQ(with_m1.closest_hit, "probe.rchit.builtins.cullmask");
    EXPECT_EQ(with_m1.any_hit.value(), "probe.rahit.builtins.cullmask.log");
    auto without_m1 = shader_set(probe_needs(c, false, false));
    EXPECT_EQ(without_m1.closest_hit, "probe.rchit.builtins");
    EXPECT_EQ(without_m1.any_hit.value(), "probe.rahit.builtins.log");
}

TEST(ShaderVariants, PositionsSelectTheFetchingHitShadersOnly) {
    auto c = triangle_case();
    c.check.probes = {model::ProbeSet::hit, model::ProbeSet::positions};
    c.sbt.hit_groups[0].any_hit = true;
    const auto s = shader_set(probe_needs(c, false, true));
    EXPECT_EQ(s.raygen, "probe.rgen");
    EXPECT_EQ(s.miss, "probe.rmiss");
    EXPECT_EQ(s.closest_hit, "probe.rchit.positions");
    EXPECT_EQ(s.any_hit.value(), "probe.rahit.positions");
}

TEST(ShaderVariants, SkipFlagsNeedTheCullingRaygen) {
    auto c = triangle_case();
    c.ray_batches[0].flags = model::ray_flag::skip_aabbs;
    auto needs = probe_needs(c, false, false);
    EXPECT_TRUE(needs.primitive_culling);
    EXPECT_EQ(shader_set(needs).raygen, "probe.rgen.culling");
}

#ifdef ASBENCH_SPIRV_DIR
TEST(ShaderVariants, EveryNameTheSelectorCanProduceWasBuilt) {
    for (int mask = 0; mask < 128; ++mask) {
        ProbeNeeds n;
        n.positions = mask & 64;
        n.builtins = mask & 1;
        n.log = mask & 2;
        n.cull_mask = n.builtins && (mask & 4);
        n.primitive_culling = mask & 8;
        n.any_hit = mask & 16;
        n.intersection = mask & 32;
        for (const auto& name : shader_set(n).all())
            EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(ASBENCH_SPIRV_DIR) / (name + ".spv")))
                << name;
    }
}

// The SPIR-V words of a built module.
std::vector<uint32_t> spirv_words(const std::string& name) {
    std::ifstream in(std::filesystem::path(ASBENCH_SPIRV_DIR) / (name + ".spv"), std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::vector<uint32_t> words(bytes.size() / 4);
    std::memcpy(words.data(), bytes.data(), words.size() * 4);
    return words;
}

// What shaders/position_fetch.py must have written: the capability, the built-in decoration
// (hit shaders) or the instruction (ray query), the extension; and nothing of it elsewhere.
struct FetchWords {
    bool tracing_capability = false, query_capability = false, built_in = false, extension = false;
    int instructions = 0;  // OpRayQueryGetIntersectionTriangleVertexPositionsKHR
};
FetchWords fetch_words(const std::string& name) {
    const auto w = spirv_words(name);
    FetchWords f;
    EXPECT_GT(w.size(), 5u) << name;
    if (w.size() <= 5) return f;
    EXPECT_EQ(w[0], 0x07230203u) << name;
    size_t i = 5;
    while (i < w.size()) {
        const uint32_t count = w[i] >> 16, op = w[i] & 0xFFFF;
        if (count == 0 || i + count > w.size()) {
            ADD_FAILURE() << name << ": malformed instruction at word " << i;
            break;
        }
        if (op == 17 && w[i + 1] == 5336) f.tracing_capability = true;                 // OpCapability
        if (op == 17 && w[i + 1] == 5391) f.query_capability = true;
        if (op == 71 && count == 4 && w[i + 2] == 11 && w[i + 3] == 5335) f.built_in = true;  // OpDecorate BuiltIn
        if (op == 5340 && count == 5) ++f.instructions;
        if (op == 10 && std::string(reinterpret_cast<const char*>(&w[i + 1])) == "SPV_KHR_ray_tracing_position_fetch")
            f.extension = true;
        i += count;
    }
    EXPECT_EQ(i, w.size()) << name << ": the last instruction overruns the module";
    return f;
}

TEST(ShaderVariants, PositionVariantsFetchThroughTheExtensionAndOthersDoNot) {
    for (const char* name : {"probe.rchit.positions", "probe.rahit.positions", "probe.rahit.builtins.cullmask.log.positions"}) {
        const auto f = fetch_words(name);
        EXPECT_TRUE(f.tracing_capability && f.built_in && f.extension) << name;
        EXPECT_FALSE(f.query_capability || f.instructions > 0) << name;
    }
    for (const char* name : {"probe.comp.positions", "probe.comp.log.positions", "query_fragment.frag.positions"}) {
        const auto f = fetch_words(name);
        // The six getters of fetchPositionsStandIn, each its own instruction (a raw-word
        // instruction in the text would have been read as operands of the one before it).
        EXPECT_TRUE(f.query_capability && f.extension) << name;
        EXPECT_EQ(f.instructions, 6) << name;
        EXPECT_FALSE(f.tracing_capability || f.built_in) << name;
    }
    for (const char* name : {"probe.rchit", "probe.rahit", "probe.comp"}) {
        const auto f = fetch_words(name);
        EXPECT_FALSE(f.tracing_capability || f.query_capability || f.built_in || f.instructions > 0 || f.extension) << name;
    }
}
#endif

scene::Geometry aabb_geometry(std::vector<std::array<float, 6>> boxes, uint32_t offset, uint32_t stride,
                              model::AabbShape shape) {
    scene::Geometry g;
    g.is_triangles = false;
    g.aabbs.stride = stride;
    g.aabbs.shape = shape;
    g.primitive_offset = offset;
    g.primitive_count = static_cast<uint32_t>(boxes.size());
    g.aabbs.aabb_bytes.assign(offset + boxes.size() * stride, std::byte{0x7f});
    for (size_t i = 0; i < boxes.size(); ++i)
        std::memcpy(g.aabbs.aabb_bytes.data() + offset + i * stride, boxes[i].data(), 24);
    return g;
}

float word_as_float(uint32_t w) {
    float f;
    std::memcpy(&f, &w, 4);
    return f;
}

TEST(AabbTable, InstancesFindTheirGeometryBoxesThroughOffsetsAndStrides) {
    scene::BlasState triangles;
    triangles.geometries.push_back(scene::Geometry{});  // a triangle geometry: no boxes
    scene::BlasState boxes;
    boxes.geometries.push_back(
        aabb_geometry({{0, 0, 0, 1, 1, 1}, {2, 2, 2, 3, 4, 5}}, 16, 32, model::AabbShape::box));
    boxes.geometries.push_back(aabb_geometry({{-1, -1, -1, 1, 1, 1}}, 0, 24, model::AabbShape::sphere));
    std::vector<scene::Instance> instances(3);
    instances[0].blas = 1;
    instances[1].blas = -1;
    instances[2].blas = 0;
    auto words = aabb_table_words({&triangles, &boxes}, instances);

    uint32_t base = words[0];
    // geometry 0 of the AABB BLAS: second box, fourth float = maxX = 3
    uint32_t g0 = words[base];
    EXPECT_EQ(words[base + 1], 0u);  // box
    EXPECT_EQ(word_as_float(words[g0 + 6 + 3]), 3.0f);
    EXPECT_EQ(word_as_float(words[g0 + 6 + 5]), 5.0f);
    uint32_t g1 = words[base + 2];
    EXPECT_EQ(words[base + 3], 1u);  // sphere
    EXPECT_EQ(word_as_float(words[g1]), -1.0f);
    EXPECT_EQ(words[1], 0u);    // null instance
    EXPECT_NE(words[2], base);  // the triangle BLAS has its own table
}

}  // namespace
}  // namespace asb::probes
