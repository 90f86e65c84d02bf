#include "probes/tracer.hpp"

#include <cstring>
#include <fstream>
#include <stdexcept>

namespace asb::probes {

const vk::ShaderModule& SpirvLibrary::module(vk::Device& device, const std::string& name) {
    auto it = modules_.find(name);
    if (it != modules_.end()) return *it->second;
    auto path = dir_ / (name + ".spv");
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in)
        throw std::runtime_error("cannot read SPIR-V module " + path.string() +
                                 " (build the asb_spirv target)");
    auto size = static_cast<size_t>(in.tellg());
    if (size == 0 || size % 4 != 0)
        throw std::runtime_error("SPIR-V module " + path.string() + " is malformed");
    std::vector<uint32_t> words(size / 4);
    in.seekg(0);
    in.read(reinterpret_cast<char*>(words.data()), static_cast<std::streamsize>(size));
    auto m = std::make_unique<vk::ShaderModule>(device, words);
    ++created_;
    return *modules_.emplace(name, std::move(m)).first->second;
}

namespace {

// AabbShape::reports (aabb_table.glsl): a directory of one word per primitive, the word where its
// list starts: its count, then per report its t (bits), hit kind and after-any-hit code (0: the
// hit group's action, 1 accept, 2 ignore, 3 terminate).
void append_report_lists(const scene::Geometry& geom, std::vector<uint32_t>& words) {
    const auto& lists = geom.aabbs.reports;
    const size_t directory = words.size();
    words.resize(words.size() + geom.primitive_count, 0);
    std::vector<uint32_t> list_at;
    for (const auto& list : lists) {
        list_at.push_back(static_cast<uint32_t>(words.size()));
        words.push_back(static_cast<uint32_t>(list.size()));
        for (const auto& r : list) {
            uint32_t t_bits;
            std::memcpy(&t_bits, &r.t, sizeof t_bits);
            words.push_back(t_bits);
            words.push_back(r.hit_kind);
            words.push_back(r.after_any_hit ? 1 + any_hit_action_code(*r.after_any_hit) : 0u);
        }
    }
    if (list_at.empty()) {  // no lists: every primitive reports nothing
        list_at.push_back(static_cast<uint32_t>(words.size()));
        words.push_back(0);
    }
    for (uint32_t p = 0; p < geom.primitive_count; ++p)
        words[directory + p] = list_at.size() == 1 ? list_at[0] : list_at[std::min<size_t>(p, list_at.size() - 1)];
}

}  // namespace

std::vector<uint32_t> aabb_table_words(const std::vector<const scene::BlasState*>& blas_states,
                                       const std::vector<scene::Instance>& instances) {
    std::vector<uint32_t> words(std::max<size_t>(instances.size(), 1), 0);
    std::vector<uint32_t> blas_base(blas_states.size(), 0);
    for (size_t b = 0; b < blas_states.size(); ++b) {
        if (!blas_states[b]) continue;
        const auto& geoms = blas_states[b]->geometries;
        blas_base[b] = static_cast<uint32_t>(words.size());
        size_t table = words.size();
        words.resize(words.size() + 2 * geoms.size(), 0);
        for (size_t g = 0; g < geoms.size(); ++g) {
            const auto& geom = geoms[g];
            words[table + 2 * g] = static_cast<uint32_t>(words.size());
            words[table + 2 * g + 1] = geom.is_triangles ? 0u : static_cast<uint32_t>(geom.aabbs.shape);
            if (geom.is_triangles) continue;
            if (geom.aabbs.shape == model::AabbShape::reports) {
                append_report_lists(geom, words);
                continue;
            }
            for (uint32_t p = 0; p < geom.primitive_count; ++p) {
                size_t at = geom.primitive_offset + static_cast<size_t>(p) * geom.aabbs.stride;
                uint32_t box[6];
                std::memcpy(box, geom.aabbs.aabb_bytes.data() + at, sizeof box);
                words.insert(words.end(), box, box + 6);
            }
        }
    }
    for (size_t i = 0; i < instances.size(); ++i)
        if (instances[i].blas >= 0) words[i] = blas_base.at(static_cast<size_t>(instances[i].blas));
    return words;
}

uint32_t any_hit_action_code(model::AnyHitAction action) {
    switch (action) {
        case model::AnyHitAction::accept:
            return 0;
        case model::AnyHitAction::ignore:
            return 1;
        case model::AnyHitAction::terminate:
            return 2;
        case model::AnyHitAction::ignore_even_primitives:
            return 3;
    }
    return 0;
}

std::vector<uint32_t> ray_query_hit_group_words(const std::vector<model::HitGroup>& groups) {
    std::vector<uint32_t> words;
    for (const auto& g : groups)
        words.push_back((g.closest_hit ? 1u : 0u) | (g.any_hit ? 2u : 0u) |
                        (any_hit_action_code(g.any_hit_action) << 8));
    if (words.empty()) words.push_back(0);
    return words;
}

std::vector<std::byte> ray_buffer_bytes(const scene::RayBatch& batch) {
    const auto* rays = reinterpret_cast<const std::byte*>(batch.rays.data());
    std::vector<std::byte> bytes(rays, rays + batch.rays.size() * sizeof(scene::Ray));
    if (!batch.per_ray()) return bytes;
    bytes.reserve(bytes.size() + batch.rays.size() * sizeof(scene::RayArguments));
    for (size_t i = 0; i < batch.rays.size(); ++i) {
        const scene::RayArguments a = batch.arguments(i);
        const auto* p = reinterpret_cast<const std::byte*>(&a);
        bytes.insert(bytes.end(), p, p + sizeof a);
    }
    return bytes;
}

BatchTracer::BatchTracer(vk::Device& device, vk::Commands& commands, const vk::RayTracingPipeline& pipeline,
                         const scene::RayBatch& batch, const ProbeNeeds& needs, const vk::Buffer* aabb_table)
    : device_(device),
      commands_(commands),
      pipeline_(&pipeline),
      batch_(batch),
      needs_(needs),
      aabb_table_(aabb_table) {
    if (needs.intersection && !aabb_table)
        throw std::logic_error("an intersection probe needs the AABB table");
    bind_records(needs.intersection ? aabb_table : nullptr);
}

BatchTracer::BatchTracer(vk::Device& device, vk::Commands& commands, const QueryProgram& program,
                         const scene::RayBatch& batch, const ProbeNeeds& needs, const vk::Buffer& aabb_table,
                         const vk::Buffer& hit_groups, uint32_t hit_group_count)
    : device_(device),
      commands_(commands),
      query_(program),
      hit_group_count_(hit_group_count),
      batch_(batch),
      needs_(needs),
      aabb_table_(&aabb_table) {
    needs_.builtins = false;  // the built-ins are those of pipeline stages
    bind_records(&aabb_table);
    bindings_.push_back({6, &hit_groups});
    if (program.graphics) {
        // The vertex stage draws in a 1 x 1 area (its rasterization is discarded).
        const auto grid = program.graphics->fragment_probe()
                              ? fragment_grid(static_cast<uint32_t>(batch.rays.size()), batch.launch_width,
                                              batch.launch_height)
                              : PixelGrid{};
        framebuffer_ = std::make_unique<vk::Framebuffer>(device, program.graphics->render_pass(), grid.width,
                                                         grid.height);
    }
}

void BatchTracer::bind_records(const vk::Buffer* aabb_table) {
    const size_t n = std::max<size_t>(batch_.rays.size(), 1);
    rays_ = vk::make_buffer_with(device_, commands_, ray_buffer_bytes(batch_), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    hits_ = vk::Buffer(device_, n * sizeof(HitRecord), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    bindings_ = {{1, &rays_}, {2, &hits_}};
    if (needs_.builtins) {
        builtins_ = vk::Buffer(device_, n * sizeof(BuiltinsRecord), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
        bindings_.push_back({3, &builtins_});
    }
    if (needs_.log) {
        logs_ = vk::Buffer(device_, log_buffer_bytes(n, needs_.log_capacity), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
        bindings_.push_back({4, &logs_});
    }
    if (aabb_table) bindings_.push_back({5, aabb_table});
    if (needs_.positions) {
        positions_ = vk::Buffer(device_, n * sizeof(PositionRecord), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
        bindings_.push_back({8, &positions_});
    }
}

vk::RepeatedCommand BatchTracer::command(VkAccelerationStructureKHR tlas, uint32_t ray_limit, bool clear_records) {
    // Descriptors are written per trace: the pipeline may be shared with other batches.
    const auto& descriptors = pipeline_ ? pipeline_->descriptors() : query_->descriptors();
    // A batch traced against a null descriptor binds VK_NULL_HANDLE (VK_EXT_robustness2's nullDescriptor).
    descriptors.write(batch_.null_tlas ? VK_NULL_HANDLE : tlas, bindings_);
    if (query_ && query_->trigger) descriptors.write_structure(7, query_->trigger);
    const VkPipelineStageFlags stage =
        pipeline_ ? VkPipelineStageFlags{VK_PIPELINE_STAGE_RAY_TRACING_SHADER_BIT_KHR} : query_pipeline_stage(query_->api);
    vk::RepeatedCommand command;
    // Before each trace: the records cleared (the hit records, read back, only when asked; the
    // invocation logs always, so that every repetition does the same work), then a barrier that
    // orders the trace after the clears and after the structure builds.
    command.prepare = [this, stage, clear_records](VkCommandBuffer cmd) {
        for (const vk::Buffer* b : {&hits_, &builtins_, &positions_})
            if (*b && clear_records) device_.fn().vkCmdFillBuffer(cmd, b->handle(), 0, VK_WHOLE_SIZE, 0);
        // The logs' header holds their capacity, the rest is cleared: two fills of disjoint ranges.
        if (logs_) {
            device_.fn().vkCmdFillBuffer(cmd, logs_.handle(), 0, log_header_bytes, needs_.log_capacity);
            device_.fn().vkCmdFillBuffer(cmd, logs_.handle(), log_header_bytes, VK_WHOLE_SIZE, 0);
        }
        vk::barrier(device_, cmd,
                    VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR,
                    VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_ACCELERATION_STRUCTURE_WRITE_BIT_KHR, stage,
                    VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT |
                        VK_ACCESS_ACCELERATION_STRUCTURE_READ_BIT_KHR);
    };
    const auto batch_rays = static_cast<uint32_t>(batch_.rays.size());
    const bool limited = ray_limit < batch_rays;
    const uint32_t rays = limited ? ray_limit : batch_rays;
    const Launch launch =
        limited ? Launch{rays, 1, 1} : Launch{batch_.launch_width, batch_.launch_height, batch_.launch_depth};
    // A zero-sized launch is issued (nothing may run); an empty batch is not traced at all.
    const bool issue = rays > 0 || (batch_.zero_sized() && batch_rays > 0);
    if (pipeline_ && batch_.launch_command != model::LaunchCommand::trace_rays) {
        write_indirect(launch);
        // The indirect parameters, uploaded by an earlier submission, are read in DRAW_INDIRECT.
        auto earlier = command.prepare;
        command.prepare = [this, earlier](VkCommandBuffer cmd) {
            earlier(cmd);
            vk::barrier(device_, cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                        VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT, VK_ACCESS_INDIRECT_COMMAND_READ_BIT);
        };
    }
    VkDescriptorSet set = descriptors.handle();
    command.record = [this, rays, batch_rays, launch, issue, set](VkCommandBuffer cmd) {
        const auto& fn = device_.fn();
        uint32_t push[8] = {batch_.flags,      batch_.cull_mask,  batch_.sbt_offset,
                            batch_.sbt_stride, batch_.miss_index, rays,
                            hit_group_count_,  launch.width};
        if (pipeline_) {
            // probe.rgen: where the per-ray arguments start, after every ray of the batch (also
            // when this trace launches fewer).
            push[6] = batch_.per_ray() ? 8 * batch_rays : 0u;
            fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, pipeline_->handle());
            fn.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, pipeline_->layout(), 0, 1,
                                       &set, 0, nullptr);
            fn.vkCmdPushConstants(cmd, pipeline_->layout(),
                                  VK_SHADER_STAGE_RAYGEN_BIT_KHR | VK_SHADER_STAGE_MISS_BIT_KHR |
                                      VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR | VK_SHADER_STAGE_ANY_HIT_BIT_KHR |
                                      VK_SHADER_STAGE_INTERSECTION_BIT_KHR,
                                  0, pipeline_push_constant_bytes, push);
            if (issue) trace_rays(cmd, launch);
        } else {
            if (issue) record_query(cmd, push, rays, launch);
        }
    };
    // After each trace: its record writes finished before the next clear and the read-back.
    command.finish = [this, stage](VkCommandBuffer cmd) {
        vk::barrier(device_, cmd, stage, VK_ACCESS_SHADER_WRITE_BIT,
                    VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_HOST_BIT,
                    VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_HOST_READ_BIT);
    };
    command.stage = stage;
    command.what = "vkQueueSubmit (trace rays)";
    return command;
}

void BatchTracer::write_indirect(const Launch& launch) {
    std::vector<std::byte> bytes;
    auto append = [&](const auto& parameters) {
        const auto* p = reinterpret_cast<const std::byte*>(&parameters);
        bytes.assign(p, p + sizeof parameters);
    };
    if (batch_.launch_command == model::LaunchCommand::indirect) {
        append(VkTraceRaysIndirectCommandKHR{launch.width, launch.height, launch.depth});
    } else {
        const auto& rg = pipeline_->raygen_region();
        const auto& ms = pipeline_->miss_region();
        const auto& ht = pipeline_->hit_region();
        const auto& cl = pipeline_->callable_region();
        append(VkTraceRaysIndirectCommand2KHR{rg.deviceAddress, rg.size, ms.deviceAddress, ms.size, ms.stride,
                                              ht.deviceAddress, ht.size, ht.stride, cl.deviceAddress, cl.size,
                                              cl.stride, launch.width, launch.height, launch.depth});
    }
    // VUID-vkCmdTraceRaysIndirectKHR-indirectDeviceAddress-03634/03633: an INDIRECT_BUFFER usage
    // buffer, address a multiple of 4 (buffer addresses are at least that aligned).
    indirect_ =
        vk::make_buffer_with(device_, commands_, bytes,
                             VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT);
}

void BatchTracer::trace_rays(VkCommandBuffer cmd, const Launch& launch) const {
    const auto& fn = device_.fn();
    switch (batch_.launch_command) {
        case model::LaunchCommand::trace_rays:
            fn.vkCmdTraceRaysKHR(cmd, &pipeline_->raygen_region(), &pipeline_->miss_region(),
                                 &pipeline_->hit_region(), &pipeline_->callable_region(), launch.width,
                                 launch.height, launch.depth);
            return;
        case model::LaunchCommand::indirect:
            fn.vkCmdTraceRaysIndirectKHR(cmd, &pipeline_->raygen_region(), &pipeline_->miss_region(),
                                         &pipeline_->hit_region(), &pipeline_->callable_region(),
                                         indirect_.address());
            return;
        case model::LaunchCommand::indirect2:
            fn.vkCmdTraceRaysIndirect2KHR(cmd, indirect_.address());
            return;
    }
}

BatchTracer::Timing BatchTracer::trace(VkAccelerationStructureKHR tlas, uint32_t ray_limit) {
    auto times = vk::run_repetitions(device_, commands_, command(tlas, ray_limit, true), 1);
    timestamps_issued_ += 2;
    return {times.device_seconds.at(0), times.cpu_seconds};
}

vk::RepetitionTimes BatchTracer::repeat(VkAccelerationStructureKHR tlas, uint32_t repetitions) {
    auto times = vk::run_repetitions(device_, commands_, command(tlas, UINT32_MAX, false), repetitions);
    timestamps_issued_ += 2 * repetitions;
    return times;
}

double BatchTracer::plain_loop(VkAccelerationStructureKHR tlas, uint32_t repetitions) {
    timestamps_issued_ += 2;
    return vk::run_plain_loop(device_, commands_, command(tlas, UINT32_MAX, false), repetitions);
}

BatchRecords BatchTracer::read_back() {
    BatchRecords out;
    const size_t n = batch_.rays.size();
    auto copy_into = [&](auto& vec, const vk::Buffer& buffer) {
        auto bytes = vk::download(device_, commands_, buffer);
        vec.resize(n);
        std::memcpy(vec.data(), bytes.data(), n * sizeof(vec[0]));
    };
    copy_into(out.hits, hits_);
    if (builtins_) copy_into(out.builtins, builtins_);
    out.cull_mask_recorded = builtins_ && needs_.cull_mask;
    if (logs_) {
        out.log_capacity = needs_.log_capacity;
        out.logs = read_logs(vk::download(device_, commands_, logs_), n, needs_.log_capacity);
    }
    if (positions_) copy_into(out.positions, positions_);
    return out;
}

}  // namespace asb::probes
