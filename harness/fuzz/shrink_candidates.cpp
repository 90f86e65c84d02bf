// The one-step simplifications of a case (shrink.hpp), coarse ones first: a candidate that
// removes half the rays comes before one that removes a ray, one that removes an instance before
// one that clears a flag, so that the greedy loop takes big steps while it can.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "fuzz/geometry_math.hpp"
#include "fuzz/shrink.hpp"

namespace asb::fuzz {
namespace {

using model::Case;
using model::Vec3;

class Candidates {
  public:
    explicit Candidates(const Case& c) : base_(c) {}
    // Adds a copy of the case changed by `change`, unless `change` says it changed nothing.
    template <typename F>
    void add(F&& change) {
        Case copy = base_;
        if (change(copy)) out_.push_back(std::move(copy));
    }
    std::vector<Case> take() { return std::move(out_); }
    const Case& base() const { return base_; }

  private:
    const Case& base_;
    std::vector<Case> out_;
};

// The update steps' positions of one geometry, to keep in step with its positions.
std::vector<std::vector<Vec3>*> update_positions(Case& c, const std::string& geometry) {
    std::vector<std::vector<Vec3>*> out;
    for (auto& b : c.blases)
        for (auto& step : b.updates)
            for (auto& u : step.geometries)
                if (u.geometry == geometry)
                    if (auto* p = std::get_if<std::vector<Vec3>>(&u.change)) out.push_back(p);
    return out;
}

// Keeps the primitives of the geometry's data where keep[p]; the rest of the data with them.
void keep_primitives(Case& c, model::Geometry& g, const std::vector<bool>& keep) {
    size_t kept_in_count = 0;
    const size_t count = primitives_built(g);
    for (size_t p = 0; p < keep.size(); ++p) kept_in_count += keep[p] && p < count;
    if (g.range.primitive_count) g.range.primitive_count = static_cast<uint32_t>(kept_in_count);
    if (auto* a = std::get_if<model::AabbGeometry>(&g.data)) {
        auto& boxes = std::get<std::vector<model::Aabb>>(a->source);
        std::vector<model::Aabb> kept;
        for (size_t p = 0; p < boxes.size(); ++p)
            if (keep[p]) kept.push_back(boxes[p]);
        boxes = std::move(kept);
        return;
    }
    auto& t = std::get<model::TriangleGeometry>(g.data);
    auto& data = std::get<model::InlineTriangles>(t.source);
    auto updates = update_positions(c, g.name);
    auto select = [](const std::vector<Vec3>& from, const std::vector<size_t>& which) {
        std::vector<Vec3> out;
        for (size_t i : which) out.push_back(from[i]);
        return out;
    };
    std::vector<size_t> vertices;  // the positions kept, in order
    if (t.index_type == model::IndexType::none) {
        for (size_t p = 0; p < keep.size(); ++p)
            if (keep[p])
                for (size_t k = 0; k < 3; ++k) vertices.push_back(3 * p + k);
    } else {
        std::vector<uint32_t> indices;
        for (size_t p = 0; p < keep.size(); ++p)
            if (keep[p]) indices.insert(indices.end(), data.indices.begin() + 3 * p, data.indices.begin() + 3 * p + 3);
        std::map<uint32_t, uint32_t> remap;  // the vertices still used, in their order
        for (uint32_t i : indices) remap.emplace(i, 0);
        for (auto& [old_index, new_index] : remap) {
            new_index = static_cast<uint32_t>(vertices.size());
            vertices.push_back(old_index);
        }
        for (auto& i : indices) i = remap[i];
        data.indices = std::move(indices);
        // The vertices past the last index that firstVertex needs (the loader's rule: every
        // index + firstVertex names a vertex of the data) stay: the last ones of the data.
        const size_t tail = std::min<size_t>(g.range.first_vertex, data.positions.size());
        for (size_t v = data.positions.size() - tail; v < data.positions.size(); ++v) vertices.push_back(v);
    }
    data.positions = select(data.positions, vertices);
    for (auto* u : updates) *u = select(*u, vertices);
}

// Candidates that keep the first half, the second half, then all but one of `n` things.
template <typename F>
void subsets(Candidates& out, size_t n, F&& keep_only) {
    if (n < 2) return;
    if (n >= 4) {
        std::vector<bool> first(n, false), second(n, false);
        for (size_t i = 0; i < n; ++i) (i < n / 2 ? first : second)[i] = true;
        out.add([&](Case& c) { return keep_only(c, first); });
        out.add([&](Case& c) { return keep_only(c, second); });
    }
    for (size_t i = 0; i < n; ++i) {
        std::vector<bool> keep(n, true);
        keep[i] = false;
        out.add([&](Case& c) { return keep_only(c, keep); });
    }
}

void structure_candidates(Candidates& out, const ShrinkOptions* options) {
    const Case& base = out.base();
    // The rays that failed, alone.
    if (options)
        for (const auto& [batch_name, ray] : options->failing_rays)
            out.add([&](Case& c) {
                auto batch = std::find_if(c.ray_batches.begin(), c.ray_batches.end(),
                                          [&](const model::RayBatch& b) { return b.name == batch_name; });
                if (batch == c.ray_batches.end()) return false;
                auto* rays = std::get_if<std::vector<model::Ray>>(&batch->rays);
                if (!rays || ray >= rays->size() || (rays->size() == 1 && c.ray_batches.size() == 1)) return false;
                *rays = {(*rays)[ray]};
                model::RayBatch kept = std::move(*batch);
                c.ray_batches = {std::move(kept)};
                return true;
            });
    subsets(out, base.ray_batches.size(), [](Case& c, const std::vector<bool>& keep) {
        std::vector<model::RayBatch> kept;
        for (size_t i = 0; i < keep.size(); ++i)
            if (keep[i]) kept.push_back(c.ray_batches[i]);
        c.ray_batches = std::move(kept);
        return true;
    });
    subsets(out, base.tlas.instances.size(), [](Case& c, const std::vector<bool>& keep) {
        decltype(c.tlas.instances) kept;
        for (size_t i = 0; i < keep.size(); ++i)
            if (keep[i]) kept.push_back(c.tlas.instances[i]);
        c.tlas.instances = std::move(kept);
        return true;
    });
    // A BLAS no instance uses, or any BLAS with the instances that use it; geometries no BLAS
    // uses go with it.
    for (size_t b = 0; b < base.blases.size() && base.blases.size() > 1; ++b)
        out.add([&](Case& c) {
            const std::string name = c.blases[b].name;
            c.blases.erase(c.blases.begin() + static_cast<long>(b));
            std::erase_if(c.tlas.instances, [&](const auto& entry) {
                const auto* i = std::get_if<model::Instance>(&entry);
                return i && i->blas == name;
            });
            std::set<std::string> used;
            for (const auto& blas : c.blases) used.insert(blas.geometries.begin(), blas.geometries.end());
            std::erase_if(c.geometries, [&](const model::Geometry& g) { return !used.contains(g.name); });
            return true;
        });
    for (size_t b = 0; b < base.blases.size(); ++b) {
        const auto& names = base.blases[b].geometries;
        subsets(out, names.size(), [b](Case& c, const std::vector<bool>& keep) {
            auto& blas = c.blases[b];
            std::vector<std::string> kept;
            for (size_t i = 0; i < keep.size(); ++i)
                if (keep[i]) kept.push_back(blas.geometries[i]);
                else std::erase_if(c.geometries, [&](const model::Geometry& g) { return g.name == blas.geometries[i]; });
            for (auto& step : blas.updates)
                std::erase_if(step.geometries, [&](const model::GeometryUpdate& u) {
                    return std::find(kept.begin(), kept.end(), u.geometry) == kept.end();
                });
            std::erase_if(blas.updates, [](const model::UpdateStep& s) { return s.geometries.empty(); });
            blas.geometries = std::move(kept);
            return true;
        });
    }
    for (size_t b = 0; b < base.ray_batches.size(); ++b) {
        const auto* rays = std::get_if<std::vector<model::Ray>>(&base.ray_batches[b].rays);
        if (!rays) continue;
        subsets(out, rays->size(), [b](Case& c, const std::vector<bool>& keep) {
            auto& list = std::get<std::vector<model::Ray>>(c.ray_batches[b].rays);
            std::vector<model::Ray> kept;
            for (size_t i = 0; i < keep.size(); ++i)
                if (keep[i]) kept.push_back(list[i]);
            list = std::move(kept);
            return true;
        });
    }
    for (size_t g = 0; g < base.geometries.size(); ++g) {
        const size_t n = primitives_in_data(base.geometries[g]);
        subsets(out, n, [g](Case& c, const std::vector<bool>& keep) {
            keep_primitives(c, c.geometries[g], keep);
            return true;
        });
    }
}

// The layout of one geometry made plainer, its primitives unchanged where the spec reads them.
void layout_candidates(Candidates& out) {
    for (size_t gi = 0; gi < out.base().geometries.size(); ++gi) {
        auto geometry = [gi](Case& c) -> model::Geometry& { return c.geometries[gi]; };
        out.add([&](Case& c) {  // the data past primitive_count dropped
            auto& g = geometry(c);
            if (!g.range.primitive_count) return false;
            std::vector<bool> keep(primitives_in_data(g), false);
            for (size_t p = 0; p < std::min<size_t>(keep.size(), *g.range.primitive_count); ++p) keep[p] = true;
            keep_primitives(c, g, keep);
            g.range.primitive_count.reset();
            return true;
        });
        out.add([&](Case& c) { return std::exchange(geometry(c).range.first_vertex, 0u) != 0; });
        out.add([&](Case& c) { return std::exchange(geometry(c).range.primitive_offset, 0u) != 0; });
        out.add([&](Case& c) { return std::exchange(geometry(c).range.transform_offset, 0u) != 0; });
        out.add([&](Case& c) { return std::exchange(geometry(c).flags, 0u) != 0; });
        if (auto* a = std::get_if<model::AabbGeometry>(&out.base().geometries[gi].data)) {
            (void)a;
            out.add([&](Case& c) { return std::exchange(std::get<model::AabbGeometry>(geometry(c).data).stride, 24u) != 24; });
            out.add([&](Case& c) {
                return std::exchange(std::get<model::AabbGeometry>(geometry(c).data).shape, model::AabbShape::box) !=
                       model::AabbShape::box;
            });
            continue;
        }
        auto triangles = [geometry](Case& c) -> model::TriangleGeometry& {
            return std::get<model::TriangleGeometry>(geometry(c).data);
        };
        out.add([&](Case& c) { return std::exchange(triangles(c).vertex_stride, 0u) != 0; });
        out.add([&](Case& c) {
            return std::exchange(triangles(c).vertex_format, model::VertexFormat::r32g32b32_sfloat) !=
                   model::VertexFormat::r32g32b32_sfloat;
        });
        out.add([&](Case& c) {
            auto& t = triangles(c);
            if (t.index_type != model::IndexType::uint16) return false;
            t.index_type = model::IndexType::uint32;
            auto& offset = geometry(c).range.primitive_offset;
            offset *= 2;  // the same indices skipped
            return true;
        });
        out.add([&](Case& c) {  // indices expanded into the vertices they name
            auto& t = triangles(c);
            if (t.index_type == model::IndexType::none) return false;
            auto& data = std::get<model::InlineTriangles>(t.source);
            auto expand = [&](const std::vector<Vec3>& from) {
                std::vector<Vec3> out_positions;
                for (uint32_t i : data.indices) out_positions.push_back(from[i]);
                return out_positions;
            };
            for (auto* u : update_positions(c, geometry(c).name)) *u = expand(*u);
            data.positions = expand(data.positions);
            data.indices.clear();
            t.index_type = model::IndexType::none;
            geometry(c).range.primitive_offset = 0;
            return true;
        });
        for (bool bake : {true, false})
            out.add([&, bake](Case& c) {  // the geometry transform dropped, baked into the positions or not
                auto& t = triangles(c);
                if (!t.transform) return false;
                if (bake) {
                    for (auto& p : std::get<model::InlineTriangles>(t.source).positions)
                        if (!std::isnan(p[0])) p = transform_point(*t.transform, p);
                    for (auto* u : update_positions(c, geometry(c).name))
                        for (auto& p : *u)
                            if (!std::isnan(p[0])) p = transform_point(*t.transform, p);
                }
                t.transform.reset();
                geometry(c).range.transform_offset = 0;
                return true;
            });
    }
}

// Clears one set bit of `bits` per candidate.
template <typename Get>
void clear_bits(Candidates& out, uint32_t bits, Get&& get) {
    for (uint32_t bit = 1; bit != 0 && bit <= bits; bit <<= 1)
        if (bits & bit)
            out.add([&, bit](Case& c) {
                get(c) &= ~bit;
                return true;
            });
}

void flag_candidates(Candidates& out) {
    const Case& base = out.base();
    for (size_t b = 0; b < base.blases.size(); ++b) {
        out.add([b](Case& c) { return !std::exchange(c.blases[b].updates, {}).empty(); });
        out.add([b](Case& c) { return std::exchange(c.blases[b].compact, false); });
        out.add([b](Case& c) { return std::exchange(c.blases[b].serialize, false); });
        clear_bits(out, base.blases[b].build_flags, [b](Case& c) -> uint32_t& { return c.blases[b].build_flags; });
    }
    out.add([](Case& c) { return !std::exchange(c.tlas.frames, {}).empty(); });
    out.add([](Case& c) { return std::exchange(c.tlas.frames_as_update, false); });
    clear_bits(out, base.tlas.build_flags, [](Case& c) -> uint32_t& { return c.tlas.build_flags; });
    for (size_t i = 0; i < base.tlas.instances.size(); ++i) {
        const auto* instance = std::get_if<model::Instance>(&base.tlas.instances[i]);
        if (!instance) continue;
        auto get = [i](Case& c) -> model::Instance& { return std::get<model::Instance>(c.tlas.instances[i]); };
        clear_bits(out, instance->flags, [get](Case& c) -> uint32_t& { return get(c).flags; });
        out.add([get](Case& c) { return std::exchange(get(c).mask, 0xFFu) != 0xFF; });
        out.add([get](Case& c) { return std::exchange(get(c).custom_index, 0u) != 0; });
    }
    for (size_t b = 0; b < base.ray_batches.size(); ++b) {
        auto get = [b](Case& c) -> model::RayBatch& { return c.ray_batches[b]; };
        clear_bits(out, base.ray_batches[b].flags, [get](Case& c) -> uint32_t& { return get(c).flags; });
        clear_bits(out, base.ray_batches[b].pipeline_flags, [get](Case& c) -> uint32_t& { return get(c).pipeline_flags; });
        out.add([get](Case& c) { return std::exchange(get(c).cull_mask, 0xFFu) != 0xFF; });
        out.add([get](Case& c) { return std::exchange(get(c).miss_index, 0u) != 0; });
    }
    if (base.check.probes.size() > 1)
        out.add([](Case& c) {
            c.check.probes = {model::ProbeSet::hit};
            c.check.any_hit_log_capacity.reset();  // a log's capacity needs the log
            return true;
        });
    if (base.check.apis.size() > 1)
        for (auto api : {model::Api::pipeline, model::Api::ray_query})
            out.add([api](Case& c) {
                c.check.apis = {api};
                return true;
            });
}

// The shader binding table made plainer: every offset and stride 0 and one hit group (the one
// the first instance's first geometry reached), fewer groups and miss shaders, plainer groups.
void sbt_candidates(Candidates& out) {
    const Case& base = out.base();
    out.add([](Case& c) {
        uint32_t first = 0;
        for (const auto& entry : c.tlas.instances)
            if (const auto* i = std::get_if<model::Instance>(&entry); i && i->blas) {
                first = i->sbt_offset + (c.ray_batches.empty() ? 0 : c.ray_batches[0].sbt_offset);
                break;
            }
        if (first >= c.sbt.hit_groups.size()) return false;
        bool changed = c.sbt.hit_groups.size() > 1;
        c.sbt.hit_groups = {c.sbt.hit_groups[first]};
        for (auto& entry : c.tlas.instances)
            if (auto* i = std::get_if<model::Instance>(&entry)) changed |= std::exchange(i->sbt_offset, 0u) != 0;
        for (auto& b : c.ray_batches) {
            changed |= std::exchange(b.sbt_offset, 0u) != 0;
            changed |= std::exchange(b.sbt_stride, 1u) != 1;
        }
        return changed;
    });
    for (size_t b = 0; b < base.ray_batches.size(); ++b)
        out.add([b](Case& c) { return std::exchange(c.ray_batches[b].sbt_stride, 1u) != 1; });
    if (base.sbt.hit_groups.size() > 1)
        out.add([](Case& c) {
            c.sbt.hit_groups.pop_back();
            return true;
        });
    out.add([](Case& c) {
        if (c.sbt.miss_shaders == 1) return false;
        c.sbt.miss_shaders = 1;
        for (auto& b : c.ray_batches) b.miss_index = 0;
        return true;
    });
    for (size_t h = 0; h < base.sbt.hit_groups.size(); ++h) {
        out.add([h](Case& c) { return std::exchange(c.sbt.hit_groups[h].any_hit, false); });
        out.add([h](Case& c) {
            return std::exchange(c.sbt.hit_groups[h].any_hit_action, model::AnyHitAction::accept) !=
                   model::AnyHitAction::accept;
        });
        out.add([h](Case& c) { return !std::exchange(c.sbt.hit_groups[h].closest_hit, true); });
    }
}

// Rounds x to a multiple of `step` (NaN stays NaN).
float round_to(float x, double step) {
    return std::isnan(x) ? x : static_cast<float>(std::round(x / step) * step) + 0.0f;  // no -0
}

void number_candidates(Candidates& out) {
    const Case& base = out.base();
    for (size_t i = 0; i < base.tlas.instances.size(); ++i) {
        if (!std::holds_alternative<model::Instance>(base.tlas.instances[i])) continue;
        auto get = [i](Case& c) -> model::Matrix3x4& { return std::get<model::Instance>(c.tlas.instances[i]).transform; };
        out.add([get](Case& c) { return std::exchange(get(c), model::identity_3x4) != model::identity_3x4; });
        out.add([get](Case& c) {  // the linear part dropped, the translation kept
            auto& m = get(c);
            model::Matrix3x4 plain = model::identity_3x4;
            for (int row = 0; row < 3; ++row) plain[row * 4 + 3] = m[row * 4 + 3];
            return std::exchange(m, plain) != plain;
        });
        for (double step : {1.0, 0.5})
            out.add([get, step](Case& c) {
                auto& m = get(c);
                const auto before = m;
                for (auto& x : m) x = round_to(x, step);
                return m != before;
            });
    }
    for (size_t g = 0; g < base.geometries.size(); ++g)
        for (double step : {1.0, 0.5, 0.25})
            out.add([g, step](Case& c) {
                bool changed = false;
                auto round_all = [&](auto& values) {
                    for (auto& v : values)
                        for (auto& x : v) {
                            const float r = round_to(x, step);
                            changed |= r != x && !std::isnan(x);
                            x = r;
                        }
                };
                auto& geometry = c.geometries[g];
                if (auto* t = std::get_if<model::TriangleGeometry>(&geometry.data)) {
                    round_all(std::get<model::InlineTriangles>(t->source).positions);
                    if (t->transform) {
                        std::vector<model::Matrix3x4> m{*t->transform};
                        round_all(m);
                        t->transform = m[0];
                    }
                } else {
                    auto& boxes = std::get<std::vector<model::Aabb>>(std::get<model::AabbGeometry>(geometry.data).source);
                    for (auto& box : boxes)
                        for (auto& x : box.min_max) {
                            const float r = round_to(x, step);
                            changed |= r != x && !std::isnan(x);
                            x = r;
                        }
                }
                return changed;
            });
    for (size_t b = 0; b < base.ray_batches.size(); ++b) {
        if (!std::holds_alternative<std::vector<model::Ray>>(base.ray_batches[b].rays)) continue;
        auto rays = [b](Case& c) -> std::vector<model::Ray>& { return std::get<std::vector<model::Ray>>(c.ray_batches[b].rays); };
        out.add([rays](Case& c) {
            bool changed = false;
            for (auto& r : rays(c)) {
                changed |= std::exchange(r.tmin, 0.0f) != 0 || std::exchange(r.tmax, 1e30f) != 1e30f;
            }
            return changed;
        });
        for (double step : {1.0, 0.5, 0.25})
            out.add([rays, step](Case& c) {
                bool changed = false;
                for (auto& r : rays(c))
                    for (int axis = 0; axis < 3; ++axis) {
                        const float o = round_to(r.origin[axis], step);
                        changed |= o != r.origin[axis];
                        r.origin[axis] = o;
                    }
                return changed;
            });
        for (double step : {1.0, 0.5, 0.25})
            out.add([rays, step](Case& c) {
                bool changed = false;
                for (auto& r : rays(c)) {
                    Vec3 d{round_to(r.direction[0], step), round_to(r.direction[1], step), round_to(r.direction[2], step)};
                    if (d[0] == 0 && d[1] == 0 && d[2] == 0) continue;
                    changed |= d != r.direction;
                    r.direction = d;
                }
                return changed;
            });
    }
}

}  // namespace

std::vector<model::Case> shrink_candidates_for(const model::Case& c, const ShrinkOptions* options) {
    Candidates out(c);
    structure_candidates(out, options);
    layout_candidates(out);
    flag_candidates(out);
    sbt_candidates(out);
    number_candidates(out);
    return out.take();
}

}  // namespace asb::fuzz
