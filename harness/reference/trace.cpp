// ReferenceScene::trace: the batch's record and tables, and its rays traced in chunks on the
// worker threads (parallel.hpp's ordered_chunks), the candidates in ray order.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "reference/memory.hpp"
#include "reference/parallel.hpp"
#include "reference/sample.hpp"
#include "reference/scene_impl.hpp"

namespace asb::reference {

using Impl = ReferenceScene::Impl;

namespace {

// What the rays of one argument set share: their flags' consequences (R5.3 SkipTriangles /
// SkipAABBs, of the ray or the pipeline) and whether t_far may shrink past a certain hit (not when
// a first hit may terminate the ray: any candidate may then be the committed one).
Impl::TraceContext make_context(const scene::RayBatch& batch, const scene::RayArguments& args, uint32_t set,
                                const ResolvedTolerances& tol, const model::ShaderBindingTable& sbt) {
    Impl::TraceContext ctx{};
    ctx.batch = &batch;
    ctx.tol = tol;
    ctx.args = args;
    ctx.argument_set = set;
    ctx.skip_triangles = (args.flags & model::ray_flag::skip_triangles) ||
                         (batch.pipeline_flags & model::pipeline_flag::skip_triangles);
    ctx.skip_aabbs = (args.flags & model::ray_flag::skip_aabbs) ||
                     (batch.pipeline_flags & model::pipeline_flag::skip_aabbs);
    ctx.no_shrink = args.flags & model::ray_flag::terminate_on_first_hit;
    for (const auto& hg : sbt.hit_groups)
        if (hg.any_hit && hg.any_hit_action == model::AnyHitAction::terminate) ctx.no_shrink = true;
    return ctx;
}

// One context per argument set of the batch (its own arguments when it has no per-ray ones).
std::vector<Impl::TraceContext> make_contexts(const scene::RayBatch& batch, const ResolvedTolerances& tol,
                                              const model::ShaderBindingTable& sbt) {
    std::vector<Impl::TraceContext> out;
    if (!batch.per_ray()) {
        out.push_back(make_context(batch, batch.batch_arguments(), 0, tol, sbt));
        return out;
    }
    for (uint32_t k = 0; k < batch.argument_sets.size(); ++k)
        out.push_back(make_context(batch, batch.argument_sets[k], k, tol, sbt));
    return out;
}

ExpectedArguments expected_arguments(const Impl::TraceContext& ctx) {
    ExpectedArguments a;
    a.flags = ctx.args.flags, a.cull_mask = ctx.args.cull_mask, a.sbt_offset = ctx.args.sbt_offset;
    a.sbt_stride = ctx.args.sbt_stride, a.miss_index = ctx.args.miss_index;
    a.skip_triangles = ctx.skip_triangles, a.skip_aabbs = ctx.skip_aabbs;
    return a;
}

// The instance table's entry of instance `si` (`ref`: its traced instance, nullptr when it is
// inactive, empty or not invertible).
ExpectedInstance expected_instance(const scene::Instance& si, const RefInstance* ref) {
    ExpectedInstance ei;
    ei.active = si.blas >= 0;
    ei.mask = si.mask & instance_mask_mask;
    ei.custom_index = si.custom_index & instance_custom_index_mask;
    ei.sbt_offset = si.sbt_offset & instance_sbt_offset_mask;
    ei.flags = si.flags & instance_flags_mask;
    ei.blas = si.blas;
    double max_m = 0;
    for (int k = 0; k < 12; ++k) ei.o2w[k] = si.transform[k], max_m = std::max(max_m, std::abs(ei.o2w[k]));
    ei.o2w_tol = o2w_ulps * max_m * eps32;
    if (ref != nullptr) {
        const RefInstance& ri = *ref;
        ei.kappa = ri.kappa;
        ei.inv_norm = ri.inv_norm;
        double tmag = std::max({std::abs(ri.m[3]), std::abs(ri.m[7]), std::abs(ri.m[11])});
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) ei.w2o[4 * r + c] = ri.inv[3 * r + c];
            ei.w2o[4 * r + 3] = ri.inv_t[r];
        }
        const double scale = t_mat_scale * ri.kappa * ri.inv_norm;
        for (int k = 0; k < 12; ++k) ei.w2o_tol[k] = std::max(scale * (k % 4 == 3 ? tmag : 1.0), t_mat_floor);
    }
    return ei;
}

// The BLAS table's entry of one traced BLAS state.
ExpectedBlas expected_blas(const RefBlas& rb) {
    ExpectedBlas eb;
    for (const auto& g : rb.geometries) {
        ExpectedGeometry eg;
        eg.is_aabb = g.is_aabb;
        eg.primitive_count = g.primitive_count;
        for (uint32_t j = 0; j < g.primitive_count; ++j)
            if (!g.active[j]) eg.inactive.push_back(j);
        eb.geometries.push_back(std::move(eg));
    }
    return eb;
}

// Traces the checked rays into out.rays and out.candidates.
void trace_rays(const Impl& im, const std::vector<Impl::TraceContext>& contexts, const scene::RayBatch& batch,
                const TraceOptions& options, ExpectedBatch& out) {
    // The rays to check.
    const auto n = static_cast<uint32_t>(batch.rays.size());
    const bool sampled = options.sample && *options.sample < n;
    const std::vector<uint32_t> sample =
        sampled ? sample_rays(n, *options.sample, options.sample_seed) : std::vector<uint32_t>();
    const size_t checked = sampled ? sample.size() : n;
    // Workers take chunks of rays in turn; each chunk's candidates are appended in chunk order
    // (ordered_chunks), so the result does not depend on the thread count or timing, and
    // candidates are copied once, from a worker's reused buffer into the result.
    constexpr size_t chunk = 2048;
    const size_t chunks = (checked + chunk - 1) / chunk;
    unsigned threads = options.threads ? options.threads : default_thread_count();
    threads = static_cast<unsigned>(std::min<size_t>(threads, std::max<size_t>(chunks, 1)));
    reserve_huge(out.rays, checked);
    out.rays.resize(checked);  // kept elements are overwritten by trace_ray
    reserve_huge(out.candidates, checked + checked / 4);
    bool too_many = false;
    // A chunk's candidates go after those of the chunks before it (ordered_chunks commits them in
    // chunk order): its rays' first_candidate move by what is already there.
    auto append = [&](size_t c, const std::vector<Candidate>& list) {
        if (out.candidates.size() + list.size() > std::numeric_limits<uint32_t>::max()) too_many = true;
        const auto base = static_cast<uint32_t>(out.candidates.size());
        const size_t begin = c * chunk, end = std::min(checked, (c + 1) * chunk);
        for (size_t i = begin; i < end; ++i) out.rays[i].first_candidate += base;
        append_huge(out.candidates, list.data(), list.data() + list.size());
    };
    // With one instance, rays are traced in groups (trace_ray_group), each walk's steps filling the
    // others' waits; the results are trace_ray's.
    const bool groups = im.instances.size() == 1;
    auto trace_chunk = [&](TraceScratch& scratch, size_t c) -> const std::vector<Candidate>& {
        scratch.candidates.clear();
        scratch.edge_info.clear();
        const size_t begin = c * chunk, end = std::min(checked, (c + 1) * chunk);
        auto ray_index = [&](size_t i) { return sampled ? sample[i] : static_cast<uint32_t>(i); };
        auto set_of = [&](size_t i) { return batch.per_ray() ? batch.argument_of_ray[ray_index(i)] : 0u; };
        if (groups)
            // A group is consecutive rays of one argument set.
            for (size_t i = begin; i < end;) {
                const uint32_t set = set_of(i);
                int count = 0;
                uint32_t indices[TraceScratch::group_size];
                while (count < TraceScratch::group_size && i + count < end && set_of(i + count) == set)
                    indices[count] = ray_index(i + count), ++count;
                im.trace_ray_group(contexts[set], indices, &out.rays[i], count, scratch);
                i += count;
            }
        else
            for (size_t i = begin; i < end; ++i)
                im.trace_ray(contexts[set_of(i)], ray_index(i), out.rays[i], scratch);
        return scratch.candidates;
    };
    ordered_chunks<TraceScratch>(chunks, threads, trace_chunk, append);
    if (too_many) throw std::length_error("reference: more than 2^32 candidates in one batch");
}

}  // namespace

ExpectedBatch ReferenceScene::trace(const scene::RayBatch& batch, const TraceOptions& options) const {
    ExpectedBatch out;
    trace(batch, options, out);
    return out;
}

void ReferenceScene::trace(const scene::RayBatch& batch, const TraceOptions& options,
                           ExpectedBatch& out) const {
    out.candidates.clear();
    out.instances.clear();
    out.blases.clear();
    out.content_key = {};
    out.batch = batch.name;
    out.ray_count = batch.rays.size();
    out.flags = batch.flags;
    out.cull_mask = batch.cull_mask;
    out.pipeline_flags = batch.pipeline_flags;
    out.launch_width = batch.launch_width;
    out.launch_height = batch.launch_height;
    out.miss_shader_count = impl_->scene->sbt.miss_shaders;
    out.tolerances = resolve(options.tolerances);
    const std::vector<Impl::TraceContext> contexts = make_contexts(batch, out.tolerances, impl_->scene->sbt);
    out.arguments.clear();
    for (const auto& ctx : contexts) out.arguments.push_back(expected_arguments(ctx));
    for (uint32_t i = 0; i < impl_->raw_instances.size(); ++i) {
        const int32_t slot = impl_->instance_slot[i];
        const RefInstance* ref = slot >= 0 ? &impl_->instances[static_cast<size_t>(slot)] : nullptr;
        out.instances.push_back(expected_instance(impl_->raw_instances[i], ref));
    }
    for (const auto& rb : impl_->blases) out.blases.push_back(expected_blas(rb));
    trace_rays(*impl_, contexts, batch, options, out);
}

}  // namespace asb::reference
