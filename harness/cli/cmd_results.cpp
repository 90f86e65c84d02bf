// The subcommands that read what runs wrote, or describe the machine: devices, validate, report,
// merge and curve.
#include <algorithm>
#include <cstdio>

#include "cli/cmd_run.hpp"
#include "io/atomic_file.hpp"
#include "io/bounded_read.hpp"
#include "model/case_loader.hpp"
#include "model/load_tables.hpp"
#include "report/report.hpp"
#include "report/run_folder.hpp"
#include "runner/device_pool.hpp"
#include "scene/mesh_file.hpp"

namespace asb::cli {
namespace fs = std::filesystem;

namespace {

const char* yes(bool b) {
    return b ? "yes" : "no";
}

// The spec's required limits for ray tracing (vulkan/required_limits.hpp), one line each, and
// every violation named. A violation is the device's, not an input error: devices still exits 0.
void print_limit_checks(const vk::RayTracingLimits& limits) {
    const auto checks = vk::check_required_limits(limits);
    size_t violations = 0;
    std::printf("    required limits (Vulkan specification, Required Limits table):\n");
    for (const auto& l : checks) {
        const bool relation = l.kind.starts_with("at least") || l.kind == "power of two";
        if (relation)
            std::printf("      %-60s %-12llu %s: %s\n", l.name.c_str(),
                        static_cast<unsigned long long>(l.reported), l.kind.c_str(),
                        l.ok ? "ok" : "VIOLATION");
        else
            std::printf("      %-60s %-12llu %s %llu: %s\n", l.name.c_str(),
                        static_cast<unsigned long long>(l.reported), l.kind.c_str(),
                        static_cast<unsigned long long>(l.required), l.ok ? "ok" : "VIOLATION");
        if (!l.ok) ++violations;
    }
    std::printf("    limit violations: %zu of %zu checks\n", violations, checks.size());
}

}  // namespace

std::vector<result::RunResult> read_runs(const std::vector<std::string>& inputs) {
    std::vector<result::RunResult> runs;
    for (const auto& input : inputs) {
        size_t dropped = 0;
        runs.push_back(report::read_run(input, &dropped));
        if (dropped > 0)
            std::fprintf(stderr, "asbench: %s: %zu torn journal line(s) dropped (the run was killed while writing)\n",
                         input.c_str(), dropped);
    }
    return runs;
}

int cmd_devices() {
    vk::Instance instance(false);
    const auto& devices = instance.physical_devices();
    if (devices.empty()) {
        std::fprintf(stderr, "asbench: no Vulkan 1.2 device is visible\n");
        return exit_device;
    }
    for (size_t i = 0; i < devices.size(); ++i) {
        const auto& c = devices[i].caps;
        std::printf("[%zu] %s\n", i, c.device_name.c_str());
        std::printf("    driver: %s %s (%s), Vulkan %s, vendor 0x%04x device 0x%04x\n", c.driver_name.c_str(),
                    c.driver_version.c_str(), c.driver_info.c_str(), c.api_version.c_str(), c.vendor_id, c.device_id);
        std::printf("    baseline key: %s\n", runner::baseline_key(c).c_str());
        std::printf("    acceleration structure: %s, ray tracing pipeline: %s, ray query: %s\n",
                    yes(c.acceleration_structure), yes(c.ray_tracing_pipeline), yes(c.ray_query));
        std::printf("    position fetch: %s, ray tracing maintenance1: %s, primitive culling: %s, host commands: %s\n",
                    yes(c.position_fetch), yes(c.maintenance1), yes(c.primitive_culling), yes(c.host_commands));
        std::printf("    shader group handle size %u, handle alignment %u, base alignment %u, max recursion depth %u\n",
                    c.shader_group_handle_size, c.shader_group_handle_alignment, c.shader_group_base_alignment,
                    c.max_ray_recursion_depth);
        std::printf("    scratch offset alignment %u, max primitives %llu, max instances %llu, max geometries %llu\n",
                    c.min_scratch_offset_alignment, static_cast<unsigned long long>(c.max_primitive_count),
                    static_cast<unsigned long long>(c.max_instance_count),
                    static_cast<unsigned long long>(c.max_geometry_count));
        std::printf("    timestamp period %g ns, valid bits %u\n", static_cast<double>(c.timestamp_period),
                    c.timestamp_valid_bits);
        std::printf("    accelerationStructureHostCommands: %s, accelerationStructureIndirectBuild: %s\n",
                    yes(c.host_commands), yes(c.indirect_build));
        std::printf(
            "    rayTracingPipelineTraceRaysIndirect: %s, rayTracingPipelineTraceRaysIndirect2: %s, "
            "nullDescriptor (VK_EXT_robustness2): %s\n",
            yes(c.trace_rays_indirect), yes(c.trace_rays_indirect2), yes(c.null_descriptor));
        std::string formats;
        for (const auto& info : model::vertex_format_infos) {
            const auto value = static_cast<uint32_t>(info.format);
            const bool has =
                std::find(c.vertex_formats.begin(), c.vertex_formats.end(), value) != c.vertex_formats.end();
            formats += (formats.empty() ? "" : ", ") + std::string(info.name) + (has ? "" : " (no)");
        }
        std::printf("    acceleration-structure vertex formats "
                    "(VK_FORMAT_FEATURE_ACCELERATION_STRUCTURE_VERTEX_BUFFER_BIT_KHR): %s\n",
                    formats.c_str());
        if (c.acceleration_structure && c.ray_tracing_pipeline) print_limit_checks(c.limits);
    }
    return exit_ok;
}

namespace {

// The mesh files a valid case names: readable regular files of a format the scene reads, or
// (optional ones) absent. Problems are printed; the count of errors is returned.
size_t check_mesh_files(const fs::path& case_file, const model::Case& c) {
    size_t bad = 0;
    for (size_t g = 0; g < c.geometries.size(); ++g) {
        const auto* triangles = std::get_if<model::TriangleGeometry>(&c.geometries[g].data);
        const auto* mesh = triangles ? std::get_if<model::MeshFile>(&triangles->source) : nullptr;
        if (!mesh) continue;
        const fs::path path = scene::mesh_file_path(*mesh, case_file.parent_path());
        const std::string where = case_file.string() + ": /geometries/" + std::to_string(g) + "/mesh/path";
        const std::string problem = io::input_file_problem(path);
        if (!problem.empty() && io::is_absent(problem) && mesh->optional) {
            std::printf("%s: optional mesh file %s is not installed here: the case will be skipped\n", where.c_str(),
                        path.c_str());
        } else if (!problem.empty()) {
            std::fprintf(stderr, "%s: error: mesh file %s: %s\n", where.c_str(), path.c_str(), problem.c_str());
            ++bad;
        } else if (!scene::is_mesh_file_format(path)) {
            std::fprintf(stderr, "%s: error: mesh file %s: unknown format (%s)\n", where.c_str(), path.c_str(),
                         scene::mesh_file_formats().c_str());
            ++bad;
        }
    }
    return bad;
}

}  // namespace

int cmd_validate(const std::vector<std::string>& args) {
    std::vector<std::string> errors;
    auto files = collect_cases(args, errors);
    for (const auto& e : errors) std::fprintf(stderr, "%s\n", e.c_str());
    size_t bad = 0;
    for (const auto& f : files) {
        auto result = model::load_case_file(f);
        if (result.errors.empty() && check_mesh_files(f, *result.value) > 0) {
            ++bad;
        } else if (result.errors.empty()) {
            for (const auto& w : result.warnings) std::fprintf(stderr, "%s\n", model::format_diagnostic(w).c_str());
            std::printf("%s: ok (%s)\n", f.string().c_str(), result.value->name.c_str());
        } else {
            ++bad;
            for (const auto& d : result.errors) std::fprintf(stderr, "%s\n", model::format_diagnostic(d).c_str());
        }
    }
    return (bad > 0 || !errors.empty()) ? exit_input : exit_ok;
}

int cmd_report(const std::vector<std::string>& inputs, const std::string& output) {
    const auto runs = read_runs(inputs);
    io::write_file_atomically(output, report::report_html(runs));
    std::printf("wrote %s (%zu run(s))\n", output.c_str(), runs.size());
    return exit_ok;
}

int cmd_merge(const std::vector<std::string>& inputs, const std::string& reports_dir) {
    std::vector<std::string> notes;
    auto merged = report::merge_runs(read_runs(inputs), &notes);
    auto folder = report::write_report_folder(reports_dir, merged);
    for (const auto& note : notes) std::fprintf(stderr, "asbench: %s\n", note.c_str());
    std::printf("merged %zu shard(s) into %s%s\n", inputs.size(), folder.string().c_str(),
                merged.complete ? "" : " (incomplete)");
    // Like the run it stands for: 1 when incomplete or when a case failed or regressed.
    return result::fails_run(merged) ? exit_failed : exit_ok;
}

int cmd_curve(const std::string& input, const std::string& case_name) {
    const auto runs = read_runs({input});
    for (const auto& c : runs.front().cases) {
        if (c.name != case_name) continue;
        if (c.timings.empty()) std::printf("%s times nothing (check.timed is empty)\n", c.name.c_str());
        for (const auto& [metric, t] : c.timings) {
            std::printf("%s: median %.6g s, 95%% interval [%.6g, %.6g], %zu samples, %.3g s spent (%s, %u a "
                        "submission, warm-up %u submissions%s)\n",
                        metric.c_str(), t.median, t.ci_low, t.ci_high, t.samples.size(), t.time_spent,
                        t.method.kind.c_str(), t.method.repetitions_per_submission, t.method.warmup_submissions,
                        t.method.settled ? ", settled" : "");
            std::printf("  %11s %12s %15s\n", "repetitions", "time spent", "relative error");
            for (const auto& p : t.error_curve)
                std::printf("  %11u %11.3fs %14.2f%%\n", p.repetitions, p.time_spent, 100.0 * p.relative_error);
        }
        return exit_ok;
    }
    std::fprintf(stderr, "asbench: %s has no case %s\n", input.c_str(), case_name.c_str());
    return exit_input;
}

}  // namespace asb::cli
