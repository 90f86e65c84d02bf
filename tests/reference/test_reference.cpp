#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <random>

#include "reference/bvh.hpp"
#include "reference/decode.hpp"
#include "reference/reference.hpp"
#include "scene_builders.hpp"

namespace asb {
namespace {

using namespace asb::testing;
using reference::Candidate;
using reference::ExpectedBatch;

constexpr uint32_t front = reference::hit_kind_front_facing;
constexpr uint32_t back = reference::hit_kind_back_facing;

ExpectedBatch trace(const scene::Scene& s, const scene::RayBatch& b, reference::TraceOptions opt = {}) {
    reference::ReferenceScene ref(reference::initial_state(s));
    return ref.trace(b, opt);
}

std::vector<const Candidate*> acceptable(const ExpectedBatch& e, size_t ray) {
    std::vector<const Candidate*> out;
    for (uint32_t a : reference::acceptable(e, e.rays.at(ray))) out.push_back(&e.candidates[a]);
    return out;
}

// The one acceptable hit of an unambiguous ray.
Candidate only_hit(const ExpectedBatch& e, size_t ray) {
    const auto acc = acceptable(e, ray);
    EXPECT_EQ(acc.size(), 1u) << "ray " << ray;
    EXPECT_FALSE(e.rays.at(ray).miss_allowed) << "ray " << ray;
    return acc.empty() ? Candidate{} : *acc[0];
}

bool certain_miss(const ExpectedBatch& e, size_t ray) {
    return e.rays.at(ray).miss_allowed && reference::acceptable(e, e.rays.at(ray)).empty();
}

// CCW in xy at z = 5: seen from +z looking down -z it is front facing (CTS convention).
scene::Geometry unit_triangle(uint32_t flags = model::geometry_flag::opaque, float z = 5.0f) {
    return triangles({{0, 0, z}, {1, 0, z}, {0, 1, z}}, {0, 1, 2}, flags);
}

TEST(Reference, TriangleStraightOn) {
    auto s = make_scene({{unit_triangle()}}, {instance(0)});
    auto b = batch({ray({0.25f, 0.5f, 10}, {0, 0, -1}), ray({2, 2, 10}, {0, 0, -1}),
                    ray({0.25f, 0.5f, 10}, {0, 0, -2}), ray({0.25f, 0.5f, 0}, {0, 0, 1})});
    auto e = trace(s, b);
    const Candidate& h = only_hit(e, 0);
    EXPECT_NEAR(h.t, 5.0, 1e-12);
    EXPECT_NEAR(h.attr[0], 0.25, 1e-12);  // u weights vertex 1 (x)
    EXPECT_NEAR(h.attr[1], 0.5, 1e-12);   // v weights vertex 2 (y)
    EXPECT_TRUE(reference::accepts_hit_kind(h.hit_kind_mask, front));
    EXPECT_FALSE(reference::accepts_hit_kind(h.hit_kind_mask, back));
    EXPECT_EQ(h.primitive_id, 0u);
    EXPECT_TRUE(certain_miss(e, 1));
    EXPECT_NEAR(only_hit(e, 2).t, 2.5, 1e-12);  // t is parametric in the unnormalized direction
    const Candidate& from_below = only_hit(e, 3);
    EXPECT_TRUE(reference::accepts_hit_kind(from_below.hit_kind_mask, back));
    EXPECT_FALSE(reference::accepts_hit_kind(from_below.hit_kind_mask, front));
}

TEST(Reference, StrictTriangleBoundsAndAmbiguity) {
    auto s = make_scene({{unit_triangle()}}, {instance(0)});
    auto b =
        batch({ray({0.25f, 0.25f, 10}, {0, 0, -1}, 0, 5.0f), ray({0.25f, 0.25f, 10}, {0, 0, -1}, 0, 4.9f),
               ray({0.25f, 0.25f, 10}, {0, 0, -1}, 5.0f, 5.0f), ray({0.5f, 0.5f, 10}, {0, 0, -1})});
    auto e = trace(s, b);
    // t == tmax: both outcomes acceptable (R1.3 + band).
    EXPECT_TRUE(e.rays[0].miss_allowed);
    EXPECT_EQ(reference::acceptable(e, e.rays[0]).size(), 1u);
    EXPECT_TRUE(certain_miss(e, 1));
    EXPECT_TRUE(e.rays[2].miss_allowed);
    // Exactly on the hypotenuse: edge-ambiguous, hit or miss.
    EXPECT_TRUE(e.rays[3].miss_allowed);
    EXPECT_EQ(reference::acceptable(e, e.rays[3]).size(), 1u);
}

TEST(Reference, UndefinedRaysAreMarked) {
    auto s = make_scene({{unit_triangle()}}, {instance(0)});
    auto b =
        batch({ray({0, 0, NAN}, {0, 0, -1}), ray({0, 0, 1}, {0, 0, 0}), ray({0, 0, 1}, {0, 0, -1}, -1.0f),
               ray({0, 0, 1}, {0, 0, -1}, 2.0f, 1.0f), ray({0.2f, 0.2f, 10}, {0, 0, -1}, 0, INFINITY)});
    auto e = trace(s, b);
    for (int i = 0; i < 4; ++i) EXPECT_TRUE(e.rays[i].undefined) << i;
    EXPECT_FALSE(e.rays[4].undefined);  // tmax = +inf is valid
    EXPECT_NEAR(only_hit(e, 4).t, 5.0, 1e-12);
}

TEST(Reference, InstanceTransforms) {
    // Scale by 2 then translate by (10, 0, 0): the triangle covers x in [10, 12], z = 10.
    const model::Matrix3x4 scale_translate = {2, 0, 0, 10, 0, 2, 0, 0, 0, 0, 2, 0};
    // Rotation by 90 degrees about z: (x, y) -> (-y, x).
    const model::Matrix3x4 rotate = {0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0};
    // Mirror x: a negative determinant instance transform does not flip facing (R2.2).
    const model::Matrix3x4 mirror = {-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    auto s = make_scene({{unit_triangle()}}, {instance(0, scale_translate, 7), instance(0, rotate, 8, 0, 0x2),
                                              instance(0, mirror, 9, 0, 0x4)});
    auto b1 = batch({ray({10.5f, 1, 20}, {0, 0, -1})});
    b1.cull_mask = 0x1;
    auto e1 = trace(s, b1);
    const Candidate& h1 = only_hit(e1, 0);
    EXPECT_EQ(h1.instance_id, 0u);
    EXPECT_NEAR(h1.t, 10.0, 1e-9);  // world z = 10
    EXPECT_NEAR(h1.attr[0], 0.25, 1e-9);
    EXPECT_NEAR(h1.attr[1], 0.5, 1e-9);
    const auto oray = reference::object_ray(e1.instances[0], b1.rays[0]);
    EXPECT_NEAR(oray.origin[0], 0.25, 1e-12);
    EXPECT_NEAR(oray.origin[2], 10.0, 1e-12);
    EXPECT_NEAR(oray.direction[2], -0.5, 1e-12);
    EXPECT_NEAR(e1.instances[0].w2o[3], -5.0, 1e-12);
    EXPECT_NEAR(e1.instances[0].kappa, 1.0, 1e-12);

    auto b2 = batch({ray({-0.5f, 0.25f, 10}, {0, 0, -1})});
    b2.cull_mask = 0x2;
    auto e2 = trace(s, b2);
    const Candidate& h2 = only_hit(e2, 0);
    EXPECT_EQ(h2.instance_id, 1u);
    EXPECT_NEAR(h2.attr[0], 0.25, 1e-9);  // object point (0.25, 0.5)
    EXPECT_NEAR(h2.attr[1], 0.5, 1e-9);
    EXPECT_TRUE(reference::accepts_hit_kind(h2.hit_kind_mask, front));

    auto b3 = batch({ray({-0.25f, 0.5f, 10}, {0, 0, -1})});
    b3.cull_mask = 0x4;
    auto e3 = trace(s, b3);
    const Candidate& h3 = only_hit(e3, 0);
    EXPECT_EQ(h3.instance_id, 2u);
    EXPECT_TRUE(reference::accepts_hit_kind(h3.hit_kind_mask, front));  // mirror instance: still front
    EXPECT_NEAR(h3.attr[0], 0.25, 1e-9);
}

TEST(Reference, GeometryTransformMirrorFlipsFacing) {
    auto g = unit_triangle();
    set_geometry_transform(g, {-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0});
    auto s = make_scene({{g}}, {instance(0)});
    auto e = trace(s, batch({ray({-0.25f, 0.5f, 10}, {0, 0, -1})}));
    const Candidate& h = only_hit(e, 0);
    EXPECT_TRUE(reference::accepts_hit_kind(h.hit_kind_mask, back));
    EXPECT_FALSE(reference::accepts_hit_kind(h.hit_kind_mask, front));
}

TEST(Reference, FaceCullingFlagsAndInstanceFlags) {
    auto s = make_scene(
        {{unit_triangle()}},
        {instance(0, model::identity_3x4, 0, 0, 0x1),
         instance(0, model::identity_3x4, 0, model::instance_flag::triangle_facing_cull_disable, 0x2),
         instance(0, model::identity_3x4, 0, model::instance_flag::triangle_flip_facing, 0x4)});
    auto down = [](uint32_t flags, uint32_t mask) {
        auto b = batch({ray({0.25f, 0.25f, 10}, {0, 0, -1})}, flags);
        b.cull_mask = mask;
        return b;
    };
    using namespace model::ray_flag;
    EXPECT_FALSE(only_hit(trace(s, down(cull_back_facing_triangles, 1)), 0).dropped !=
                 reference::DropReason::none);
    EXPECT_TRUE(certain_miss(trace(s, down(cull_front_facing_triangles, 1)), 0));
    only_hit(trace(s, down(cull_front_facing_triangles, 2)), 0);                  // culling disabled
    EXPECT_TRUE(certain_miss(trace(s, down(cull_back_facing_triangles, 4)), 0));  // flipped: back face
    const Candidate& flipped = only_hit(trace(s, down(0, 4)), 0);
    EXPECT_TRUE(reference::accepts_hit_kind(flipped.hit_kind_mask, back));
    // The culled candidate is listed with its reason (for rule naming).
    auto e = trace(s, down(cull_front_facing_triangles, 1));
    ASSERT_EQ(e.rays[0].candidate_count, 1u);
    EXPECT_EQ(e.candidates[0].dropped, reference::DropReason::face_culled);
}

TEST(Reference, OpacityPrecedenceAndCulling) {
    // Hit group 0 has an ignoring any-hit: a non-opaque candidate is ignored, an opaque one commits.
    using namespace model::ray_flag;
    using namespace model::instance_flag;
    auto s = make_scene(
        {{unit_triangle(0)}, {unit_triangle(model::geometry_flag::opaque)}},
        {instance(0, model::identity_3x4, 0, 0, 0x1), instance(0, model::identity_3x4, 0, force_opaque, 0x2),
         instance(1, model::identity_3x4, 0, force_no_opaque, 0x4),
         instance(1, model::identity_3x4, 0, 0, 0x8)});
    s.sbt.hit_groups = {model::HitGroup{true, true, model::AnyHitAction::ignore, false}};
    auto run = [&](uint32_t flags, uint32_t mask) {
        auto b = batch({ray({0.25f, 0.25f, 10}, {0, 0, -1})}, flags);
        b.cull_mask = mask;
        return trace(s, b);
    };
    EXPECT_TRUE(certain_miss(run(0, 1), 0));  // non-opaque geometry, any-hit ignores
    EXPECT_EQ(run(0, 1).candidates[0].dropped, reference::DropReason::ignored);
    EXPECT_EQ(only_hit(run(0, 2), 0).any_hit, reference::AnyHitBehaviour::not_run);  // instance force opaque
    EXPECT_TRUE(certain_miss(run(0, 4), 0));          // instance force no-opaque over an opaque geometry
    only_hit(run(opaque, 4), 0);                      // ray Opaque beats the instance flag
    EXPECT_TRUE(certain_miss(run(no_opaque, 2), 0));  // ray NoOpaque beats instance force opaque
    EXPECT_TRUE(certain_miss(run(cull_opaque, 8), 0));
    only_hit(run(cull_no_opaque, 8), 0);
    EXPECT_EQ(run(cull_opaque, 8).candidates[0].dropped, reference::DropReason::opacity_culled);
}

TEST(Reference, SkipFlagsFromRayAndPipeline) {
    auto s = make_scene({{unit_triangle(), aabbs({{0, 0, 1, 1, 1, 2}})}}, {instance(0)});
    // Geometry g uses hit group g (stride 1): group 1 has the intersection shader.
    s.sbt.hit_groups = {model::HitGroup{}, model::HitGroup{true, false, model::AnyHitAction::accept, true}};
    auto b = batch({ray({0.25f, 0.25f, 10}, {0, 0, -1})});
    auto e = trace(s, b);
    EXPECT_EQ(only_hit(e, 0).is_aabb, 0);  // triangle at t = 5 is in front of the box (t = 8)
    b.flags = model::ray_flag::skip_triangles;
    const Candidate& box = only_hit(trace(s, b), 0);
    EXPECT_EQ(box.is_aabb, 1);
    EXPECT_NEAR(box.t, 8.0, 1e-9);
    b.flags = 0;
    b.pipeline_flags = model::pipeline_flag::skip_triangles;
    EXPECT_EQ(only_hit(trace(s, b), 0).is_aabb, 1);
    b.pipeline_flags = model::pipeline_flag::skip_aabbs;
    b.rays[0] = ray({0.75f, 0.75f, 10}, {0, 0, -1});  // misses the triangle, would hit the box
    EXPECT_TRUE(certain_miss(trace(s, b), 0));
    b.pipeline_flags = 0;
    b.flags = model::ray_flag::skip_aabbs;
    EXPECT_TRUE(certain_miss(trace(s, b), 0));
}

TEST(Reference, TerminateOnFirstHitAcceptsAnyConfirmedCandidate) {
    auto s = make_scene(
        {{unit_triangle(model::geometry_flag::opaque, 5), unit_triangle(model::geometry_flag::opaque, 7)}},
        {instance(0)});
    s.sbt.hit_groups.resize(2);
    auto b = batch({ray({0.25f, 0.25f, 10}, {0, 0, -1})});
    const Candidate& h = only_hit(trace(s, b), 0);
    EXPECT_NEAR(h.t, 3.0, 1e-12);
    EXPECT_EQ(h.geometry_index, 1u);
    b.flags = model::ray_flag::terminate_on_first_hit;
    auto e = trace(s, b);
    EXPECT_EQ(reference::acceptable(e, e.rays[0]).size(), 2u);
    EXPECT_TRUE(e.rays[0].terminate_possible);
    EXPECT_FALSE(e.rays[0].miss_allowed);
}

TEST(Reference, EmptyAndInactiveContent) {
    std::vector<P3> nan_tri = {{NAN, 0, 5}, {1, 0, 5}, {0, 1, 5}};
    auto inactive = triangles(nan_tri, {0, 1, 2});
    auto degenerate = triangles({{0, 0, 5}, {1, 1, 5}, {2, 2, 5}}, {0, 1, 2});
    auto repeated = triangles({{0, 0, 5}, {1, 0, 5}}, {0, 1, 1});
    auto zero_count = unit_triangle();
    zero_count.primitive_count = 0;
    auto nan_box = aabbs({{NAN, 0, 0, 1, 1, 1}});
    auto r = [] { return batch({ray({0.25f, 0.25f, 10}, {0, 0, -1}), ray({0.5f, 0.5f, 10}, {0, 0, -1})}); };
    const std::vector<std::vector<scene::Geometry>> cases = {{},           {zero_count}, {inactive},
                                                             {degenerate}, {repeated},   {nan_box}};
    for (size_t i = 0; i < cases.size(); ++i) {
        auto s = make_scene({cases[i]}, {instance(0)});
        s.sbt.hit_groups = {model::HitGroup{true, false, model::AnyHitAction::accept, true}};
        auto e = trace(s, r());
        EXPECT_TRUE(certain_miss(e, 0)) << i;
        EXPECT_TRUE(certain_miss(e, 1)) << i;
    }
    // Null instance, empty TLAS, mask 0, cull mask 0.
    auto s = make_scene({{unit_triangle()}}, {instance(-1)});
    EXPECT_TRUE(certain_miss(trace(s, r()), 0));
    s.tlas.instances.clear();
    EXPECT_TRUE(certain_miss(trace(s, r()), 0));
    s.tlas.instances = {instance(0, model::identity_3x4, 0, 0, 0)};
    EXPECT_TRUE(certain_miss(trace(s, r()), 0));
    s.tlas.instances = {instance(0)};
    auto b = r();
    b.cull_mask = 0x100;  // only the low 8 bits count
    EXPECT_TRUE(certain_miss(trace(s, b), 0));
    // IDs count inactive objects: primitive 1 after an inactive primitive 0, instance 1 after a null
    // instance.
    std::vector<P3> two = {{NAN, 0, 5}, {1, 0, 5}, {0, 1, 5}, {0, 0, 5}, {1, 0, 5}, {0, 1, 5}};
    auto s2 = make_scene({{triangles(two, {})}}, {instance(-1), instance(0, model::identity_3x4, 0x1234567)});
    auto e2 = trace(s2, r());
    const Candidate& h = only_hit(e2, 0);
    EXPECT_EQ(h.primitive_id, 1u);
    EXPECT_EQ(h.instance_id, 1u);
    EXPECT_EQ(e2.instances[1].custom_index, 0x234567u);  // low 24 bits
    ASSERT_EQ(e2.blases[0].geometries[0].inactive.size(), 1u);
    EXPECT_EQ(e2.blases[0].geometries[0].inactive[0], 0u);
}

TEST(Reference, SbtIndexing) {
    auto s = make_scene(
        {{unit_triangle(model::geometry_flag::opaque, 1), unit_triangle(model::geometry_flag::opaque, 5)}},
        {instance(0, model::identity_3x4, 0, 0, 0xFF, 2)});
    s.sbt.hit_groups.resize(16);
    auto b = batch({ray({0.25f, 0.25f, 10}, {0, 0, -1})});
    b.sbt_stride = 0x13;     // low 4 bits: 3
    b.sbt_offset = 0x21;     // low 4 bits: 1
    b.miss_index = 0x10000;  // low 16 bits: 0
    auto e = trace(s, b);
    const Candidate& h = only_hit(e, 0);
    EXPECT_EQ(h.geometry_index, 1u);
    EXPECT_EQ(h.hit_group, 2u + 1u * 3u + 1u);
    EXPECT_EQ(e.rays[0].miss_shader, 0u);
    // An index past the table is invalid usage: the ray is not judged.
    s.sbt.hit_groups.resize(4);
    EXPECT_TRUE(trace(s, b).rays[0].undefined);
    b.miss_index = 3;
    s.sbt.hit_groups.resize(16);
    EXPECT_TRUE(trace(s, b).rays[0].undefined);
}

TEST(Reference, AnyHitActions) {
    // Two non-opaque triangles (primitive 0 at z = 5, primitive 1 at z = 3) in one geometry.
    std::vector<P3> v = {{0, 0, 5}, {1, 0, 5}, {0, 1, 5}, {0, 0, 3}, {1, 0, 3}, {0, 1, 3}};
    auto s = make_scene({{triangles(v, {}, 0)}}, {instance(0)});
    auto b = batch({ray({0.25f, 0.25f, 10}, {0, 0, -1})});
    auto with = [&](model::AnyHitAction a, bool chit = true) {
        s.sbt.hit_groups = {model::HitGroup{chit, true, a, false}};
        return trace(s, b);
    };
    EXPECT_EQ(only_hit(with(model::AnyHitAction::accept), 0).primitive_id, 0u);
    EXPECT_TRUE(certain_miss(with(model::AnyHitAction::ignore), 0));
    EXPECT_EQ(only_hit(with(model::AnyHitAction::ignore_even_primitives), 0).primitive_id, 1u);
    auto term = with(model::AnyHitAction::terminate);
    EXPECT_EQ(reference::acceptable(term, term.rays[0]).size(),
              2u);  // whichever any-hit runs first terminates
    EXPECT_TRUE(term.rays[0].terminate_possible);
    EXPECT_EQ(only_hit(with(model::AnyHitAction::accept, false), 0).has_closest_hit, 0);
    // The any-hit oracle: with the hit at t = 5 committed, the ignored candidate... accept: the
    // farther candidate (t = 7) MAY run, the committed one MUST.
    auto acc = with(model::AnyHitAction::accept);
    const auto& ray0 = acc.rays[0];
    for (uint32_t k = 0; k < ray0.candidate_count; ++k) {
        const Candidate& c = acc.candidates[ray0.first_candidate + k];
        const auto o = reference::any_hit_obligation(ray0, acc, c, 5.0, false);
        EXPECT_EQ(o, reference::Obligation::may) << c.primitive_id;  // t* itself is not < t* - T_t
        EXPECT_EQ(reference::any_hit_obligation(ray0, acc, c, 8.0, false),
                  c.t < 8.0 ? reference::Obligation::must : reference::Obligation::may);
    }
    // ignore_even: primitive 0 (t = 5) is ignored, so with the commit at t = 7 its any-hit MUST have run.
    auto even = with(model::AnyHitAction::ignore_even_primitives);
    for (uint32_t k = 0; k < even.rays[0].candidate_count; ++k) {
        const Candidate& c = even.candidates[even.rays[0].first_candidate + k];
        if (c.primitive_id == 0) {
            EXPECT_EQ(reference::any_hit_obligation(even.rays[0], even, c, 7.0, false),
                      reference::Obligation::must);
        }
    }
}

TEST(Reference, ProceduralBox) {
    auto s = make_scene({{aabbs({{-1, -1, -1, 1, 1, 1}})}}, {instance(0)});
    s.sbt.hit_groups = {model::HitGroup{true, false, model::AnyHitAction::accept, true}};
    auto e = trace(s, batch({ray({0.5f, -0.5f, 5}, {0, 0, -1}), ray({0, 0, 0}, {0, 0, -1}),
                             ray({-5, 0.5f, 0}, {2, 0, 0}), ray({0, 0, 5}, {0, 0, -1}, 0, 3.5f),
                             ray({0, 0, 5}, {0, 0, -1}, 0, 4.0f)}));
    const Candidate& top = only_hit(e, 0);
    EXPECT_NEAR(top.t, 4.0, 1e-12);
    EXPECT_TRUE(reference::accepts_hit_kind(top.hit_kind_mask, 5));  // entered through +Z face
    EXPECT_EQ(std::popcount(top.hit_kind_mask), 1);
    EXPECT_NEAR(top.attr[0], 0.75, 1e-12);  // q.x
    EXPECT_NEAR(top.attr[1], 0.25, 1e-12);  // q.y
    const Candidate& inside = only_hit(e, 1);
    EXPECT_EQ(inside.t, 0.0);
    EXPECT_TRUE(reference::accepts_hit_kind(inside.hit_kind_mask, reference::hit_kind_box_inside));
    EXPECT_EQ(inside.box_touch, 1);
    const Candidate& side = only_hit(e, 2);
    EXPECT_NEAR(side.t, 2.0, 1e-12);
    EXPECT_TRUE(reference::accepts_hit_kind(side.hit_kind_mask, 0));  // -X face
    EXPECT_NEAR(side.attr[0], 0.75, 1e-12);                           // q.y
    EXPECT_NEAR(side.attr[1], 0.5, 1e-12);                            // q.z
    EXPECT_TRUE(certain_miss(e, 3));
    EXPECT_TRUE(e.rays[4].miss_allowed);  // hitT == tmax: inclusive, but at the band
}

TEST(Reference, ProceduralSphere) {
    auto s =
        make_scene({{aabbs({{-1, -1, -1, 1, 1, 3}}, model::AabbShape::sphere)}}, {instance(0)});  // r = 1
    s.sbt.hit_groups = {model::HitGroup{true, false, model::AnyHitAction::accept, true}};
    auto e = trace(
        s, batch({ray({0, 0, 5}, {0, 0, -1}), ray({0, 0, 1}, {0, 0, -1}), ray({0.9f, 0.9f, 5}, {0, 0, -1})}));
    const Candidate& outside = only_hit(e, 0);
    EXPECT_NEAR(outside.t, 3.0, 1e-12);  // centre z = 1, top at z = 2
    EXPECT_TRUE(reference::accepts_hit_kind(outside.hit_kind_mask, 0));
    EXPECT_NEAR(outside.attr[0], 0.0, 1e-12);
    const Candidate& inside = only_hit(e, 1);
    EXPECT_NEAR(inside.t, 1.0, 1e-12);
    EXPECT_TRUE(reference::accepts_hit_kind(inside.hit_kind_mask, 1));
    // Inside the box but outside the sphere: the intersection shader MUST run, nothing is reported.
    EXPECT_TRUE(certain_miss(e, 2));
    ASSERT_EQ(e.rays[2].candidate_count, 1u);
    EXPECT_TRUE(reference::intersection_required(e.rays[2], e.candidates[e.rays[2].first_candidate], INFINITY,
                                                 false));
}

TEST(Reference, WatertightSharedEdgeAndClosedFan) {
    // Two triangles sharing the diagonal of the unit square, consistently wound.
    auto quad = triangles({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {0, 1, 2, 0, 2, 3});
    // A closed fan of 4 triangles around the origin.
    auto fan = triangles({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}},
                         {0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 1});
    auto s = make_scene({{quad}, {fan}}, {instance(0, model::identity_3x4, 0, 0, 1),
                                          instance(1, model::identity_3x4, 0, 0, 2)});
    auto b = batch({ray({0.5f, 0.5f, 1}, {0, 0, -1})});
    b.cull_mask = 1;
    auto e = trace(s, b);
    EXPECT_TRUE(e.rays[0].miss_allowed);  // each triangle alone is edge-ambiguous
    EXPECT_EQ(reference::acceptable(e, e.rays[0]).size(), 2u);
    EXPECT_NEAR(e.rays[0].watertight_t, 1.0, 1e-3);  // but the pair SHOULD give one hit
    EXPECT_NE(e.candidates[reference::acceptable(e, e.rays[0])[0]].watertight_group, 0u);
    b.cull_mask = 2;
    b.rays[0] = ray({0, 0, 1}, {0, 0, -1});
    auto f = trace(s, b);
    EXPECT_EQ(reference::acceptable(f, f.rays[0]).size(), 4u);
    EXPECT_TRUE(std::isfinite(f.rays[0].watertight_t));
    // An open boundary vertex (a single triangle corner) is not covered.
    auto s2 = make_scene({{unit_triangle(model::geometry_flag::opaque, 0)}}, {instance(0)});
    auto g = trace(s2, batch({ray({0, 0, 1}, {0, 0, -1})}));
    EXPECT_FALSE(std::isfinite(g.rays[0].watertight_t));
}

// T_xform (docs/oracle.md, section T): through a translation of 8000 an fp32 implementation may
// move the object ray by up to 4 eps sqrt(3) (|o| + |T|), about 0.0132 here, where T_pos alone is
// 3e-5; so a ray 0.0069 beside the shared diagonal of a quad may hit either triangle, and one
// 0.0276 beside it may not. Without the translation the nearer ray is certain.
TEST(Reference, InstanceTranslationWidensTheEdgeBand) {
    auto quad = triangles({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {0, 1, 2, 0, 2, 3});
    const model::Matrix3x4 far = {1, 0, 0, 8000, 0, 1, 0, 8000, 0, 0, 1, 8000};
    const float step = 1.0f / 2048;  // ulp(8000): every origin below is exact in fp32
    const float near_d = 10 * step, far_d = 40 * step;  // distances d sqrt(2) to the diagonal
    auto translated = make_scene({{quad}}, {instance(0, far)});
    auto e = trace(translated, batch({ray({8000.5f + near_d, 8000.5f - near_d, 8001}, {0, 0, -1}),
                                      ray({8000.5f + far_d, 8000.5f - far_d, 8001}, {0, 0, -1})}));
    EXPECT_EQ(reference::acceptable(e, e.rays[0]).size(), 2u);  // either triangle of the edge
    EXPECT_TRUE(e.rays[0].miss_allowed);                          // (a miss is R2.1's, a SHOULD)
    EXPECT_TRUE(std::isfinite(e.rays[0].watertight_t));
    EXPECT_EQ(only_hit(e, 1).primitive_id, 0u);  // x > y: the triangle (0, 1, 2)
    auto at_origin = make_scene({{quad}}, {instance(0)});
    auto o = trace(at_origin, batch({ray({0.5f + near_d, 0.5f - near_d, 1}, {0, 0, -1})}));
    EXPECT_EQ(only_hit(o, 0).primitive_id, 0u);
}

TEST(Reference, DecodesEveryVertexFormatStrideAndRange) {
    EXPECT_EQ(reference::half_to_float(0x3C00), 1.0f);
    EXPECT_EQ(reference::half_to_float(0xC000), -2.0f);
    EXPECT_EQ(reference::half_to_float(0x0001), std::ldexp(1.0f, -24));
    EXPECT_TRUE(std::isnan(reference::half_to_float(0x7E00)));
    EXPECT_EQ(reference::snorm16_to_float(-32768), -1.0f);
    EXPECT_EQ(reference::snorm16_to_float(32767), 1.0f);
    EXPECT_EQ(reference::snorm16_to_float(16384), 16384.0f / 32767.0f);
    // R16G16B16A16_SFLOAT with stride 10 (4 halves + 2 pad bytes), UINT16 indices, primitive offset
    // and first vertex: triangle 0 reads indices [1..3] + 1.
    scene::Geometry g;
    g.is_triangles = true;
    g.flags = model::geometry_flag::opaque;
    g.triangles.vertex_format = model::VertexFormat::r16g16b16a16_sfloat;
    g.triangles.vertex_stride = 10;
    const uint16_t halves[][3] = {
        {0x7E00, 0, 0}, {0x7E00, 0, 0}, {0x0000, 0x0000, 0x4500}, {0x3C00, 0, 0x4500}, {0, 0x3C00, 0x4500}};
    for (const auto& h : halves) {
        for (uint16_t c : h) append_bytes(g.triangles.vertex_bytes, c);
        append_bytes(g.triangles.vertex_bytes, uint16_t{0x3C00});
        append_bytes(g.triangles.vertex_bytes, uint16_t{0xFFFF});
    }
    g.triangles.index_type = model::IndexType::uint16;
    for (uint16_t i : {uint16_t{9}, uint16_t{1}, uint16_t{2}, uint16_t{3}})
        append_bytes(g.triangles.index_bytes, i);
    g.primitive_offset = 2;
    g.first_vertex = 1;
    g.primitive_count = 1;
    scene::BlasState st{{g}};
    auto dec = reference::decode_blas(st);
    ASSERT_EQ(dec.size(), 1u);
    EXPECT_TRUE(dec[0].active[0]);
    EXPECT_EQ(dec[0].data[2], 5.0);  // 0x4500 = 5
    EXPECT_EQ(dec[0].data[3], 1.0);
    EXPECT_EQ(dec[0].data[7], 1.0);
    // SNORM two-component formats: z = 0, non-indexed with first vertex.
    scene::Geometry n;
    n.is_triangles = true;
    n.triangles.vertex_format = model::VertexFormat::r16g16_snorm;
    n.triangles.vertex_stride = 4;
    n.triangles.index_type = model::IndexType::none;
    for (int16_t c : {int16_t{1}, int16_t{1}, int16_t{-32768}, int16_t{0}, int16_t{32767}, int16_t{0},
                      int16_t{0}, int16_t{32767}})
        append_bytes(n.triangles.vertex_bytes, c);
    n.first_vertex = 1;
    n.primitive_count = 1;
    auto dn = reference::decode_blas(scene::BlasState{{n}});
    EXPECT_EQ(dn[0].data[0], -1.0);
    EXPECT_EQ(dn[0].data[2], 0.0);
    EXPECT_EQ(dn[0].data[3], 1.0);
    EXPECT_EQ(dn[0].data[7], 1.0);
    // R32G32 and R16G16 SFLOAT through a trace: the triangle lies at z = 0.
    scene::Geometry two;
    two.is_triangles = true;
    two.flags = model::geometry_flag::opaque;
    two.triangles.vertex_format = model::VertexFormat::r32g32_sfloat;
    two.triangles.vertex_stride = 8;
    two.triangles.index_type = model::IndexType::none;
    for (float c : {0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 1.0f}) append_bytes(two.triangles.vertex_bytes, c);
    two.primitive_count = 1;
    auto s = make_scene({{two}}, {instance(0)});
    EXPECT_NEAR(only_hit(trace(s, batch({ray({0.25f, 0.25f, 3}, {0, 0, -1})})), 0).t, 3.0, 1e-12);
    // AABB stride 32: two records, the second one 32 bytes on; reading a third is out of range.
    scene::Geometry box = aabbs({});
    box.aabbs.stride = 32;
    for (float c : {9.f, 9.f, 9.f, 9.f, 9.f, 9.f, 0.f, 0.f, -1.f, -1.f, -1.f, 1.f, 1.f, 1.f})
        append_bytes(box.aabbs.aabb_bytes, c);
    box.primitive_count = 2;
    auto db = reference::decode_blas(scene::BlasState{{box}});
    EXPECT_EQ(db[0].data[0], 9.0);
    EXPECT_EQ(db[0].data[6], -1.0);
    EXPECT_EQ(db[0].data[11], 1.0);
    box.primitive_count = 3;
    EXPECT_THROW(reference::decode_blas(scene::BlasState{{box}}), std::out_of_range);
}

TEST(Reference, SerializationRoundTripAndSampling) {
    auto s = make_scene({{grid(8, 8, 8.0f, 1.0f), aabbs({{1, 1, -3, 2, 2, -2}}, model::AabbShape::sphere)}},
                        {instance(0)});
    s.sbt.hit_groups = {model::HitGroup{true, true, model::AnyHitAction::ignore_even_primitives, true}};
    std::vector<scene::Ray> rays;
    for (int i = 0; i < 300; ++i) rays.push_back(ray({0.013f * i, 0.027f * i, 5}, {0, 0, -1}));
    auto b = batch(rays);
    auto e = trace(s, b);
    e.content_key = reference::content_key(reference::initial_state(s), b, {});
    auto bytes = reference::to_bytes(e);
    auto restored = reference::from_bytes(bytes);
    EXPECT_EQ(reference::to_bytes(restored), bytes);
    EXPECT_EQ(restored.content_key, e.content_key);
    EXPECT_EQ(restored.rays.size(), 300u);
    EXPECT_EQ(restored.candidates.size(), e.candidates.size());
    for (size_t i = 0; i < e.candidates.size(); ++i)
        EXPECT_EQ(restored.candidates[i].hit_kind_mask, e.candidates[i].hit_kind_mask) << i;
    // A custom report's exact hit kind (bit 31 with the kind in the low 8 bits) survives the cache.
    ASSERT_FALSE(e.candidates.empty());
    e.candidates[0].hit_kind_mask = reference::hit_kind_exact | 0x7E;
    const auto exact = reference::from_bytes(reference::to_bytes(e));
    EXPECT_EQ(exact.candidates[0].hit_kind_mask, reference::hit_kind_exact | 0x7Eu);
    auto truncated = bytes;
    truncated.resize(bytes.size() - 3);
    EXPECT_THROW(reference::from_bytes(truncated), std::runtime_error);
    auto bad = bytes;
    bad[0] = std::byte{0};
    EXPECT_THROW(reference::from_bytes(bad), std::runtime_error);
    // Content key changes with the rays and the options.
    auto b2 = b;
    b2.rays[5].origin[0] += 1.0f;
    EXPECT_NE(reference::content_key(reference::initial_state(s), b2, {}), e.content_key);
    reference::TraceOptions sampled;
    sampled.sample = 50;
    sampled.sample_seed = 7;
    EXPECT_NE(reference::content_key(reference::initial_state(s), b, sampled), e.content_key);
    auto e1 = trace(s, b, sampled), e2 = trace(s, b, sampled);
    ASSERT_EQ(e1.rays.size(), 50u);
    for (size_t i = 0; i < 50; ++i) EXPECT_EQ(e1.rays[i].ray, e2.rays[i].ray);
    EXPECT_TRUE(
        std::is_sorted(e1.rays.begin(), e1.rays.end(), [](auto& x, auto& y) { return x.ray < y.ray; }));
    sampled.sample_seed = 8;
    auto e3 = trace(s, b, sampled);
    bool differs = false;
    for (size_t i = 0; i < 50; ++i) differs = differs || e3.rays[i].ray != e1.rays[i].ray;
    EXPECT_TRUE(differs);
}

// ---- Property test: the BVH reference against a brute force written here (no shared code). ----

struct BruteHit {
    bool hit = false;
    double t = 0;
    uint32_t instance = 0, primitive = 0;
    double margin = 0;  // smallest barycentric of the hit, scaled
};

BruteHit brute_force(const std::vector<std::array<double, 9>>& tris,
                     const std::vector<model::Matrix3x4>& xforms, const scene::Ray& r) {
    BruteHit best;
    best.t = INFINITY;
    for (uint32_t i = 0; i < xforms.size(); ++i) {
        const auto& m = xforms[i];
        // World-space vertices (the transform is applied to the vertices, not to the ray).
        for (uint32_t p = 0; p < tris.size(); ++p) {
            double w[9];
            for (int k = 0; k < 3; ++k)
                for (int row = 0; row < 3; ++row)
                    w[3 * k + row] = m[4 * row] * tris[p][3 * k] + m[4 * row + 1] * tris[p][3 * k + 1] +
                                     m[4 * row + 2] * tris[p][3 * k + 2] + m[4 * row + 3];
            // Moller-Trumbore.
            const double e1[3] = {w[3] - w[0], w[4] - w[1], w[5] - w[2]},
                         e2[3] = {w[6] - w[0], w[7] - w[1], w[8] - w[2]};
            const double d[3] = {r.direction[0], r.direction[1], r.direction[2]};
            const double pv[3] = {d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2],
                                  d[0] * e2[1] - d[1] * e2[0]};
            const double det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
            if (std::abs(det) < 1e-12) continue;
            const double tv[3] = {r.origin[0] - w[0], r.origin[1] - w[1], r.origin[2] - w[2]};
            const double u = (tv[0] * pv[0] + tv[1] * pv[1] + tv[2] * pv[2]) / det;
            const double qv[3] = {tv[1] * e1[2] - tv[2] * e1[1], tv[2] * e1[0] - tv[0] * e1[2],
                                  tv[0] * e1[1] - tv[1] * e1[0]};
            const double v = (d[0] * qv[0] + d[1] * qv[1] + d[2] * qv[2]) / det;
            const double t = (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]) / det;
            if (u < 0 || v < 0 || u + v > 1 || t <= r.tmin || t >= r.tmax) continue;
            if (t < best.t) best = {true, t, i, p, std::min({u, v, 1 - u - v})};
        }
    }
    return best;
}

TEST(ReferenceProperty, BvhAgreesWithBruteForceOnRandomScenes) {
    for (uint64_t seed = 1; seed <= 6; ++seed) {
        std::mt19937_64 rng(seed);
        std::uniform_real_distribution<float> pos(-10, 10), small(-1.5f, 1.5f), unit(-1, 1);
        std::vector<P3> verts;
        std::vector<std::array<double, 9>> tris;
        const int n = 300;
        for (int i = 0; i < n; ++i) {
            const P3 c = {pos(rng), pos(rng), pos(rng)};
            std::array<double, 9> t{};
            for (int k = 0; k < 3; ++k) {
                const P3 p = {c[0] + small(rng), c[1] + small(rng), c[2] + small(rng)};
                verts.push_back(p);
                for (int a = 0; a < 3; ++a) t[3 * k + a] = p[a];
            }
            tris.push_back(t);
        }
        std::vector<scene::Instance> insts;
        std::vector<model::Matrix3x4> xforms;
        for (int i = 0; i < 3; ++i) {
            const double angle = unit(rng) * 3.14159, sc = 0.5 + 0.5 * (unit(rng) + 1);
            const float c = static_cast<float>(std::cos(angle) * sc),
                        sn = static_cast<float>(std::sin(angle) * sc);
            model::Matrix3x4 m = {c,       -sn, 0, pos(rng), sn, c, 0, pos(rng), 0, 0, static_cast<float>(sc),
                                  pos(rng)};
            if (i == 2) m[10] = -m[10];  // a mirror
            xforms.push_back(m);
            insts.push_back(instance(0, m, static_cast<uint32_t>(i)));
        }
        auto s = make_scene({{triangles(verts, {})}}, insts);
        std::vector<scene::Ray> rays;
        for (int i = 0; i < 2000; ++i) {
            P3 d = {unit(rng), unit(rng), unit(rng)};
            rays.push_back(
                ray({pos(rng) * 2, pos(rng) * 2, pos(rng) * 2}, d, 0.0f, i % 3 == 0 ? 15.0f : 1e30f));
        }
        auto b = batch(rays);
        reference::TraceOptions opt;
        opt.threads = 2;
        auto e = trace(s, b, opt);
        size_t hits = 0;
        for (size_t i = 0; i < rays.size(); ++i) {
            const BruteHit bf = brute_force(tris, xforms, rays[i]);
            const auto& er = e.rays[i];
            if (!bf.hit) {
                // The brute force saw nothing: the reference must allow a miss.
                EXPECT_TRUE(er.miss_allowed) << "seed " << seed << " ray " << i;
                continue;
            }
            ++hits;
            bool found = false;
            for (uint32_t a : reference::acceptable(e, er)) {
                const Candidate& c = e.candidates[a];
                if (c.instance_id == bf.instance && c.primitive_id == bf.primitive) {
                    found = true;
                    EXPECT_NEAR(c.t, bf.t, 1e-6 * (1 + bf.t)) << "seed " << seed << " ray " << i;
                }
            }
            if (bf.margin > 1e-4) {
                EXPECT_TRUE(found) << "seed " << seed << " ray " << i;
            }
            if (bf.margin > 1e-4 && bf.t > 1e-3 && (rays[i].tmax > 1e29f || bf.t < rays[i].tmax - 1e-3)) {
                // A robust hit: the reference must not allow a miss, unless a nearer ambiguity exists.
                bool nearer_ambiguous = false;
                for (uint32_t a : reference::acceptable(e, er))
                    nearer_ambiguous = nearer_ambiguous || !e.candidates[a].certain;
                if (!nearer_ambiguous) {
                    EXPECT_FALSE(er.miss_allowed) << "seed " << seed << " ray " << i;
                }
            }
        }
        EXPECT_GT(hits, 50u) << seed;
    }
}

// Axis-aligned rays (zero direction components: the BVH's box test must neither lose nor invent
// boxes through them) over a grid large enough for the parallel build and several trace chunks:
// every ray over the grid has an acceptable hit, and the result is the same, byte for byte, for
// any thread count.
TEST(ReferenceProperty, AxisAlignedRaysAndResultIndependentOfThreadCount) {
    const auto s = make_scene({{grid(100, 100, 10.0f, 0.0f)}}, {instance(0)});  // 20,000 triangles
    std::vector<scene::Ray> rays;
    for (uint32_t y = 0; y < 96; ++y)
        for (uint32_t x = 0; x < 96; ++x) {
            const float px = 10.0f * (static_cast<float>(x) + 0.5f) / 96,
                        py = 10.0f * (static_cast<float>(y) + 0.5f) / 96;
            rays.push_back(ray({px, py, 5.0f}, {0.0f, 0.0f, -1.0f}, 0.0f, 1e30f));   // x and y zero
            rays.push_back(ray({px, py, -5.0f}, {0.0f, -0.0f, 1.0f}, 0.0f, 1e30f));  // from below, -0
        }
    const auto b = batch(rays);
    reference::TraceOptions one, three;
    one.threads = 1;
    three.threads = 3;
    const auto e1 = trace(s, b, one);
    const auto e3 = trace(s, b, three);
    ASSERT_EQ(e1.rays.size(), rays.size());
    size_t certain = 0;  // rays on a quad's diagonal or edge are ambiguous (a miss is allowed there)
    for (const auto& r : e1.rays) {
        EXPECT_GE(r.acceptable_count, 1u) << "ray " << r.ray;
        certain += r.miss_allowed ? 0 : 1;
    }
    EXPECT_GT(certain, rays.size() * 9 / 10);
    EXPECT_EQ(reference::to_bytes(e1), reference::to_bytes(e3));
}

// A direction component too small for its reciprocal to be an fp32 number (the BVH tests boxes
// in fp32) while the ray still moves along it: over t = 2.5e38 a component of 2.5e-39 carries the
// ray 0.625 across the grid. Every ray must find the quad below where it really lands.
TEST(ReferenceProperty, DirectionComponentWhoseReciprocalOverflowsFp32) {
    const auto s = make_scene({{grid(100, 100, 10.0f, 0.0f)}}, {instance(0)});
    std::vector<scene::Ray> rays;
    for (uint32_t y = 0; y < 40; ++y)
        for (uint32_t x = 0; x < 40; ++x) {
            const float px = 0.5f + 8.0f * (static_cast<float>(x) + 0.37f) / 40,
                        py = 0.5f + 9.0f * (static_cast<float>(y) + 0.61f) / 40;
            rays.push_back(ray({px, py, 5.0f}, {2.5e-39f, 0.0f, -2e-38f}, 0.0f, 3e38f));
        }
    const auto e = trace(s, batch(rays), {});
    ASSERT_EQ(e.rays.size(), rays.size());
    size_t certain = 0;
    for (const auto& r : e.rays) {
        const double expected_t = 5.0 / double{2e-38f};
        bool found = false;
        for (uint32_t a : reference::acceptable(e, r)) {
            const Candidate& c = e.candidates[a];
            const double hit_x = double{rays[r.ray].origin[0]} + c.t * double{2.5e-39f};
            // The quad the candidate belongs to (two triangles per quad, row by row) holds the hit.
            const double quad_x = 0.1 * static_cast<double>(c.primitive_id / 2 % 100);
            found = found || (std::abs(c.t - expected_t) < 1e-6 * expected_t && hit_x >= quad_x - 1e-3 &&
                              hit_x <= quad_x + 0.1 + 1e-3);
        }
        EXPECT_TRUE(found) << "ray " << r.ray;
        certain += r.miss_allowed ? 0 : 1;
    }
    EXPECT_GT(certain, rays.size() * 8 / 10);
}

// ---- The BVH: every item in exactly one leaf, and every box holds what lies below it. ----

TEST(ReferenceBvh, LeavesCoverEveryItemAndBoxesAreConservative) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> pos(-1e3, 1e3), size(0, 3);
    for (size_t n : {size_t{1}, size_t{3}, size_t{100}, size_t{5000}}) {
        std::vector<std::array<double, 6>> exact(n);
        std::vector<reference::BoxF> boxes(n);
        for (size_t i = 0; i < n; ++i) {
            for (int a = 0; a < 3; ++a) {
                // Half of the items share one centre (equal Morton codes); all are rounded in fp32.
                exact[i][a] = i % 2 ? 0.1 : pos(rng) / 3;
                exact[i][3 + a] = exact[i][a] + size(rng) / 7;
            }
            boxes[i] = reference::outward_box(exact[i].data(), exact[i].data() + 3);
            for (int a = 0; a < 3; ++a) {
                EXPECT_LE(double{boxes[i].lo[a]}, exact[i][a]);
                EXPECT_GE(double{boxes[i].hi[a]}, exact[i][3 + a]);
            }
        }
        reference::Bvh bvh;
        bvh.build(boxes);
        ASSERT_EQ(bvh.items.size(), n);
        std::vector<int> seen(n, 0);
        auto inside = [](const float* lo, const float* hi, const reference::BoxF& outer) {
            for (int a = 0; a < 3; ++a)
                if (lo[a] < outer.lo[a] || hi[a] > outer.hi[a]) return false;
            return true;
        };
        struct Visit {
            reference::Bvh::Ref ref;
            reference::BoxF box;  // the box the parent holds for it
            uint32_t parent;
            int depth;
        };
        std::vector<Visit> todo{{bvh.root, bvh.root_box, 0, 1}};
        while (!todo.empty()) {
            const Visit v = todo.back();
            todo.pop_back();
            ASSERT_LE(v.depth, reference::Bvh::max_depth);
            if (v.ref.count == 0) {
                ASSERT_LT(v.ref.first, bvh.nodes.size());
                if (v.depth > 1) {
                    ASSERT_GT(v.ref.first, v.parent);  // children after their parent
                }
                const auto& node = bvh.nodes[v.ref.first];
                for (int c = 0; c < 2; ++c) {
                    reference::BoxF child;
                    for (int a = 0; a < 3; ++a)
                        child.lo[a] = node.box[a][0][c], child.hi[a] = node.box[a][1][c];
                    EXPECT_TRUE(inside(child.lo, child.hi, v.box));
                    todo.push_back({node.child[c], child, v.ref.first, v.depth + 1});
                }
                continue;
            }
            EXPECT_LE(v.ref.count, reference::Bvh::leaf_size);
            for (uint32_t i = v.ref.first; i < v.ref.first + v.ref.count; ++i) {
                ASSERT_LT(i, n);
                const uint32_t item = bvh.items[i];
                ASSERT_LT(item, n);
                ++seen[item];
                EXPECT_TRUE(inside(boxes[item].lo, boxes[item].hi, v.box));
            }
        }
        EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), static_cast<long>(n));
        // The same boxes give the same tree, also when built over the storage of another tree.
        reference::Bvh again;
        again.build(boxes);
        EXPECT_EQ(again.items, bvh.items);
        reference::Bvh reused;
        reused.build(std::vector<reference::BoxF>(boxes.begin(), boxes.begin() + (n + 1) / 2));
        reused.build(boxes);
        EXPECT_EQ(reused.items, bvh.items);
        ASSERT_EQ(reused.nodes.size(), bvh.nodes.size());
        ASSERT_EQ(reused.wide.size(), bvh.wide.size());
        auto same_bytes = [](const auto& a, const auto& b) {  // (no memcmp of empty vectors' null data)
            return a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0;
        };
        EXPECT_TRUE(same_bytes(reused.nodes, bvh.nodes));
        EXPECT_TRUE(same_bytes(reused.wide, bvh.wide));
    }
}

// The wide nodes: every one holds, lane for lane, the subtrees two levels below its binary node
// (one level for a leaf child) with their boxes bit for bit, and nothing else.
TEST(ReferenceBvh, WideNodesHoldTheSubtreesTwoLevelsDown) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> pos(-50, 50), size(0, 2);
    for (size_t n : {size_t{3}, size_t{5}, size_t{9}, size_t{777}, size_t{20000}}) {
        std::vector<reference::BoxF> boxes(n);
        for (auto& b : boxes) {
            double lo[3], hi[3];
            for (int a = 0; a < 3; ++a) lo[a] = pos(rng), hi[a] = lo[a] + size(rng);
            b = reference::outward_box(lo, hi);
        }
        reference::Bvh bvh;
        bvh.build(boxes);
        if (bvh.root.count != 0) {
            EXPECT_TRUE(bvh.wide.empty());
            continue;
        }
        std::vector<int> visited(bvh.wide.size(), 0);
        std::vector<std::pair<uint32_t, uint32_t>> todo{{0u, 0u}};  // (binary node, wide node)
        size_t leaf_items = 0;
        while (!todo.empty()) {
            const auto [node_index, wide_index] = todo.back();
            todo.pop_back();
            ASSERT_LT(wide_index, bvh.wide.size());
            ++visited[wide_index];
            const auto& node = bvh.nodes[node_index];
            const auto& w = bvh.wide[wide_index];
            for (int c = 0; c < 2; ++c) {
                // The lanes of child c and the binary node holding their boxes and references.
                const bool interior = node.child[c].count == 0;
                const auto& holder = interior ? bvh.nodes[node.child[c].first] : node;
                for (int k = 0; k < 2; ++k) {
                    const int lane = 2 * c + k;
                    const int held = interior ? k : c;
                    if (!interior && lane != 3 * c) {
                        EXPECT_EQ(w.child[lane].count, reference::Bvh::unused_lane);
                        continue;
                    }
                    for (int a = 0; a < 3; ++a)
                        for (int side = 0; side < 2; ++side)
                            EXPECT_EQ(std::bit_cast<uint32_t>(w.box[a][side][lane]),
                                      std::bit_cast<uint32_t>(holder.box[a][side][held]));
                    const auto ref = holder.child[held];
                    ASSERT_EQ(w.child[lane].count, ref.count);
                    if (ref.count == 0) {
                        EXPECT_GT(w.child[lane].first, wide_index);  // children after their parent
                        todo.push_back({ref.first, w.child[lane].first});
                    } else {
                        EXPECT_EQ(w.child[lane].first, ref.first);
                        leaf_items += ref.count;
                    }
                }
            }
        }
        EXPECT_EQ(leaf_items, n);
        EXPECT_EQ(std::count(visited.begin(), visited.end(), 1), static_cast<long>(visited.size()));
    }
}

// With one instance the reference traces rays in groups (their walks in turn); the result must
// be what one ray at a time gives. A second, far instance that no ray meets makes the reference
// trace one ray at a time; every ray's record and candidates must be the same: through grid
// vertices (closed fans) and edges (shared edges), at random, undefined, in a sample, and with
// batch sizes that leave a group of three and a single ray at the end.
TEST(ReferenceScene, RaysTracedInGroupsMatchRaysTracedAlone) {
    const model::Matrix3x4 far = {1, 0, 0, 1e6f, 0, 1, 0, 0, 0, 0, 1, 0};
    auto geometries = std::vector<scene::Geometry>{grid(20, 20, 10.0f, 0.0f), aabbs({{2, 2, -1, 3, 3, 1}})};
    const auto one = make_scene({geometries}, {instance(0)});
    const auto two = make_scene({geometries}, {instance(0), instance(0, far)});
    std::vector<scene::Ray> rays;
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<float> unit(0, 1);
    for (int y = 0; y <= 20; ++y)
        for (int x = 0; x <= 20; ++x) {
            rays.push_back(ray({0.5f * x, 0.5f * y, 4}, {0, 0, -1}));          // a vertex
            rays.push_back(ray({0.5f * x + 0.25f, 0.5f * y, 4}, {0, 0, -1}));  // an edge
        }
    for (int i = 0; i < 1000; ++i)
        rays.push_back(ray({10 * unit(rng), 10 * unit(rng), 4}, {unit(rng) - 0.5f, unit(rng) - 0.5f, -1}));
    rays.insert(rays.begin() + 6, ray({NAN, 1, 4}, {0, 0, -1}));  // undefined, inside a group
    ASSERT_EQ(rays.size() % 4, 3u);
    for (size_t size : {rays.size(), rays.size() - 2}) {
        auto b = batch(std::vector<scene::Ray>(rays.begin(), rays.begin() + static_cast<long>(size)));
        b.launch_width = static_cast<uint32_t>(size);
        for (int sampled = 0; sampled < 2; ++sampled) {
            reference::TraceOptions opt;
            if (sampled) opt.sample = 333;
            auto grouped = trace(one, b, opt);
            auto alone = trace(two, b, opt);
            ASSERT_EQ(grouped.rays.size(), alone.rays.size());
            size_t with_groups = 0;
            for (const auto& c : grouped.candidates) with_groups += c.watertight_group != 0;
            if (!sampled) {
                EXPECT_GT(with_groups, 100u);  // the vertex and edge rays form watertight groups
            }
            grouped.instances.clear(), alone.instances.clear();  // the one difference: the instance table
            EXPECT_EQ(reference::to_bytes(grouped), reference::to_bytes(alone))
                << size << " rays, sampled " << sampled;
        }
    }
}

// A ReferenceScene rebuilt over the storage of another scene traces exactly as a fresh one.
TEST(ReferenceScene, RebuildMatchesAFreshBuild) {
    const model::Matrix3x4 moved = {1, 0, 0, 3, 0, 1, 0, 1, 0, 0, 1, 2};
    const auto grid_scene = make_scene({{grid(60, 40, 10.0f, 0.5f)}}, {instance(0), instance(0, moved)});
    const auto quad_scene =
        make_scene({{grid(1, 1, 1000.0f, 0.25f), aabbs({{2, 2, -1, 4, 4, 1}})}}, {instance(0)});
    std::vector<scene::Ray> rays;
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<float> unit(-1, 1);
    for (int i = 0; i < 3000; ++i)
        rays.push_back(ray({5 + 5 * unit(rng), 5 + 5 * unit(rng), 6},
                           {0.1f * unit(rng), 0.1f * unit(rng), -1}, 0, 1e30f));
    const auto b = batch(rays);
    reference::TraceOptions opt;
    const auto grid_bytes = reference::to_bytes(trace(grid_scene, b, opt));
    const auto quad_bytes = reference::to_bytes(trace(quad_scene, b, opt));
    reference::ReferenceScene ref(reference::initial_state(grid_scene));
    ref.rebuild(reference::initial_state(quad_scene));
    EXPECT_EQ(reference::to_bytes(ref.trace(b, opt)), quad_bytes);
    ref.rebuild(reference::initial_state(grid_scene));
    reference::ExpectedBatch reused = ref.trace(b, opt);
    EXPECT_EQ(reference::to_bytes(reused), grid_bytes);
    ref.trace(b, opt, reused);  // over its own storage
    EXPECT_EQ(reference::to_bytes(reused), grid_bytes);
}

}  // namespace
}  // namespace asb
