// The reference's scene: its BLASes decoded and their BVHs built, the instances inverted and the
// TLAS built over their world boxes. A rebuild reuses the storage of the last build.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <span>
#include <stdexcept>

#include "reference/memory.hpp"
#include "reference/parallel.hpp"
#include "reference/scene_impl.hpp"

namespace asb::reference {

namespace {

// Decodes one BLAS state (nullptr: an empty BLAS) and builds its BVH over the active,
// non-degenerate primitives, into the storage of `rb`.
void build_blas(const scene::BlasState* state, RefBlas& rb) {
    rb.max_abs = 0;
    for (int a = 0; a < 3; ++a) rb.lo[a] = inf, rb.hi[a] = -inf;
    if (state == nullptr) {
        rb.geometries.clear();
        rb.items.clear();
        rb.bvh.build({});
        return;
    }
    decode_blas(*state, rb.geometries);
    size_t primitives = 0;
    for (const auto& geo : rb.geometries) primitives += geo.primitive_count;
    std::vector<RefBlas::Item>& items = rb.input_items;
    items.clear();
    reserve_huge(items, primitives);
    for (uint32_t g = 0; g < rb.geometries.size(); ++g) {
        const auto& geo = rb.geometries[g];
        for (uint32_t j = 0; j < geo.primitive_count; ++j)
            if (geo.active[j] && !geo.degenerate[j]) items.push_back({g, j});
    }
    // Their boxes and the BLAS bounds, from the decoded geometries' (which hold those of the
    // active, non-degenerate primitives): every primitive of a single geometry is an item as
    // a rule, and then its boxes are the items' as they are.
    for (const auto& geo : rb.geometries) {
        rb.max_abs = std::max(rb.max_abs, geo.max_abs);
        for (int a = 0; a < 3; ++a)
            rb.lo[a] = std::min(rb.lo[a], geo.lo[a]), rb.hi[a] = std::max(rb.hi[a], geo.hi[a]);
    }
    std::span<const BoxF> boxes;
    if (rb.geometries.size() == 1 && items.size() == rb.geometries[0].primitive_count) {
        boxes = rb.geometries[0].boxes;
    } else {
        std::vector<BoxF>& gathered = rb.item_boxes;
        reserve_huge(gathered, items.size());
        gathered.resize(items.size());
        parallel_ranges(items.size(), grain_light, [&](unsigned, size_t first, size_t last) {
            for (size_t i = first; i < last; ++i)
                gathered[i] = rb.geometries[items[i].geometry].boxes[items[i].primitive];
        });
        boxes = gathered;
    }
    rb.bvh.build(boxes);
    reserve_huge(rb.items, items.size());
    rb.items.resize(items.size());
    parallel_ranges(items.size(), grain_light, [&](unsigned, size_t first, size_t last) {
        for (size_t i = first; i < last; ++i) rb.items[i] = items[rb.bvh.items[i]];
    });
}

// Instance i of the TLAS, whose BLAS is `rb`: its transform, the inverse and the condition
// number, and its world box (the 8 transformed corners of the BLAS bounds, rounded outward).
// False when the transform is not invertible.
bool make_instance(const scene::Instance& si, uint32_t i, const RefBlas& rb, RefInstance& ri,
                   BoxF& world_box) {
    ri.index = i;
    ri.blas = &rb;
    for (int k = 0; k < 12; ++k) ri.m[k] = si.transform[k];
    const double* m = ri.m;
    const double a = m[0], b = m[1], c = m[2], d = m[4], e = m[5], f = m[6], g = m[8], h = m[9], k = m[10];
    const double det = a * (e * k - f * h) - b * (d * k - f * g) + c * (d * h - e * g);
    if (det == 0 || !std::isfinite(det)) return false;  // not invertible: invalid usage, never hit
    const double inv[9] = {(e * k - f * h) / det, (c * h - b * k) / det, (b * f - c * e) / det,
                           (f * g - d * k) / det, (a * k - c * g) / det, (c * d - a * f) / det,
                           (d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det};
    std::memcpy(ri.inv, inv, sizeof inv);
    double norm = 0, inv_norm = 0;
    for (int r = 0; r < 3; ++r) {
        norm = std::max(norm, std::abs(m[4 * r]) + std::abs(m[4 * r + 1]) + std::abs(m[4 * r + 2]));
        inv_norm =
            std::max(inv_norm, std::abs(inv[3 * r]) + std::abs(inv[3 * r + 1]) + std::abs(inv[3 * r + 2]));
        ri.inv_t[r] = -(inv[3 * r] * m[3] + inv[3 * r + 1] * m[7] + inv[3 * r + 2] * m[11]);
    }
    ri.kappa = norm * inv_norm;
    ri.inv_norm = inv_norm;
    // World bounds of the 8 transformed corners.
    double lo[3] = {inf, inf, inf}, hi[3] = {-inf, -inf, -inf};
    for (int corner = 0; corner < 8; ++corner) {
        const double p[3] = {corner & 1 ? rb.hi[0] : rb.lo[0], corner & 2 ? rb.hi[1] : rb.lo[1],
                             corner & 4 ? rb.hi[2] : rb.lo[2]};
        for (int r = 0; r < 3; ++r) {
            const double w = m[4 * r] * p[0] + m[4 * r + 1] * p[1] + m[4 * r + 2] * p[2] + m[4 * r + 3];
            lo[r] = std::min(lo[r], w);
            hi[r] = std::max(hi[r], w);
        }
    }
    world_box = outward_box(lo, hi);
    return true;
}

}  // namespace

ReferenceScene::ReferenceScene(const SceneState& state) : impl_(std::make_unique<Impl>()) {
    rebuild(state);
}

void ReferenceScene::rebuild(const SceneState& state) {
    if (state.scene == nullptr || state.instances == nullptr)
        throw std::invalid_argument("reference: incomplete SceneState");
    Impl& im = *impl_;
    im.scene = state.scene;
    im.raw_instances = *state.instances;
    im.blases.resize(state.blas_states.size());
    for (size_t b = 0; b < state.blas_states.size(); ++b) build_blas(state.blas_states[b], im.blases[b]);
    std::vector<BoxF> boxes;
    std::vector<RefInstance> instances;
    im.instances.clear();
    for (uint32_t i = 0; i < im.raw_instances.size(); ++i) {
        const auto& si = im.raw_instances[i];
        if (si.blas < 0 || static_cast<size_t>(si.blas) >= im.blases.size()) continue;
        const RefBlas& rb = im.blases[static_cast<size_t>(si.blas)];
        if (rb.empty()) continue;
        RefInstance ri;
        BoxF world_box;
        if (!make_instance(si, i, rb, ri, world_box)) continue;
        boxes.push_back(world_box);
        instances.push_back(ri);
    }
    im.tlas.build(boxes);
    im.instance_slot.assign(im.raw_instances.size(), -1);
    for (size_t i = 0; i < instances.size(); ++i) {
        im.instances.push_back(instances[im.tlas.items[i]]);
        im.instance_slot[im.instances.back().index] = static_cast<int32_t>(i);
    }
}

ReferenceScene::~ReferenceScene() = default;

uint64_t ReferenceScene::active_primitive_count() const {
    uint64_t n = 0;
    for (const auto& b : impl_->blases) n += b.items.size();
    return n;
}

}  // namespace asb::reference
