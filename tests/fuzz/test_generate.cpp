// The generator: every case it makes is one the loader accepts, a seed always makes the same
// case, and the features the issue lists all occur.
#include <gtest/gtest.h>

#include <set>

#include "fuzz/generate.hpp"
#include "fuzz/signature.hpp"
#include "model/case_loader.hpp"
#include "model/case_writer.hpp"

using namespace asb;

TEST(FuzzGenerate, ThousandSeedsLoad) {
    for (uint64_t seed = 1; seed <= 1000; ++seed) {
        const auto c = fuzz::generate_case(seed);
        const std::string text = model::case_to_json_text(c);
        const auto loaded = model::load_case_text(text, "fuzz.json", ".");
        ASSERT_TRUE(loaded.value) << "seed " << seed << ": " << model::format_diagnostic(loaded.errors.front()) << "\n"
                                  << text;
        EXPECT_EQ(loaded.value->name, c.name);
        EXPECT_EQ(model::case_to_json_text(*loaded.value), text) << "seed " << seed;
    }
}

TEST(FuzzGenerate, SameSeedSameCase) {
    for (uint64_t seed : {1ull, 77ull, 123456789ull}) {
        // (Text, not ==: a NaN position is never equal to itself.)
        EXPECT_EQ(model::case_to_json_text(fuzz::generate_case(seed)), model::case_to_json_text(fuzz::generate_case(seed)));
    }
    EXPECT_NE(model::case_to_json_text(fuzz::generate_case(1)), model::case_to_json_text(fuzz::generate_case(2)));
}

TEST(FuzzGenerate, SeedIsInTheCase) {
    const auto c = fuzz::generate_case(4242);
    EXPECT_EQ(c.name, "fuzz.4242");
    EXPECT_NE(c.description.find("4242"), std::string::npos);
}

TEST(FuzzGenerate, CoversTheModel) {
    std::set<std::string> seen;
    for (uint64_t seed = 1; seed <= 1000; ++seed)
        for (const auto& f : fuzz::case_features(fuzz::generate_case(seed))) seen.insert(f);
    for (const char* f :
         {"aabbs", "aabb_shape:sphere", "aabb_stride", "inactive_primitive", "vertex_format:r32g32_sfloat",
          "vertex_format:r16g16b16a16_sfloat", "vertex_format:r16g16b16a16_snorm", "vertex_format:r16g16_sfloat",
          "vertex_format:r16g16_snorm", "indexed", "index_type:uint16", "vertex_stride", "primitive_offset",
          "first_vertex", "primitive_count", "geometry_transform", "transform_offset", "geometry_flag:opaque",
          "geometry_flag:no_duplicate_any_hit", "build_flag:allow_update", "build_flag:allow_compaction",
          "build_flag:prefer_fast_build", "build_flag:low_memory", "compaction", "serialization", "update",
          "tlas_frames:update", "tlas_frames:rebuild", "null_instance", "instance_flag:triangle_facing_cull_disable",
          "instance_flag:triangle_flip_facing", "instance_flag:force_opaque", "instance_flag:force_no_opaque",
          "instance_mask", "custom_index", "instance_sbt_offset", "instance_transform:mirrored",
          "instance_transform:near_singular", "instance_transform:far", "instance_transform:linear",
          "ray_flag:opaque", "ray_flag:no_opaque", "ray_flag:terminate_on_first_hit",
          "ray_flag:skip_closest_hit_shader", "ray_flag:cull_back_facing_triangles",
          "ray_flag:cull_front_facing_triangles", "ray_flag:cull_opaque", "ray_flag:cull_no_opaque",
          "ray_flag:skip_triangles", "ray_flag:skip_aabbs", "pipeline_flag:skip_triangles",
          "pipeline_flag:skip_aabbs", "cull_mask", "ray_sbt_offset", "ray_sbt_stride:0", "ray_sbt_stride:2",
          "miss_index", "ray_tmin", "ray_tmax", "any_hit:accept", "any_hit:ignore", "any_hit:terminate",
          "any_hit:ignore_even_primitives", "no_closest_hit", "probe:builtins", "probe:any_hit_log",
          "api:ray_query", "several_instances", "several_blases", "several_geometries"})
        EXPECT_TRUE(seen.contains(f)) << f;
}

TEST(FuzzGenerate, BoundsAreOptions) {
    fuzz::GenerateOptions o;
    o.max_instances = 1;
    o.max_rays = 2;
    o.max_primitives = 1;
    o.max_batches = 1;
    o.aabb_weight = 0;
    for (uint64_t seed = 1; seed <= 200; ++seed) {
        const auto c = fuzz::generate_case(seed, o);
        EXPECT_EQ(c.tlas.instances.size(), 1u);
        EXPECT_EQ(c.ray_batches.size(), 1u);
        EXPECT_LE(std::get<std::vector<model::Ray>>(c.ray_batches[0].rays).size(), 2u);
        for (const auto& g : c.geometries) EXPECT_TRUE(std::holds_alternative<model::TriangleGeometry>(g.data));
    }
}
