// asbench measure: a mesh file's BLAS under each build preference, in one command. Each mesh and
// preference becomes an ordinary case (case JSON, read by the case loader into model::Case, so the
// cases run are exactly the files --emit-case writes), run by run_selected into a normal run
// folder, so results.json, summary.md, report.html and baselines work on it unchanged. The table
// is read back from the run's results: the sizes from the build-size and compacted-size queries,
// and the timed metrics (check.timed: blas_build, compaction, trace) with their intervals.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cinttypes>
#include <cstdio>
#include <set>
#include <stdexcept>

#include "cli/cmd_run.hpp"
#include "io/atomic_file.hpp"
#include "model/case_loader.hpp"
#include "scene/mesh_file.hpp"
#include "scene/scene.hpp"

namespace asb::cli {
namespace fs = std::filesystem;
using ordered_json = nlohmann::ordered_json;

namespace {

// Fast trace and fast build, each without and with compaction, and low memory (issue 24).
const std::vector<std::string> default_preferences = {"prefer_fast_trace", "prefer_fast_trace+allow_compaction",
                                                      "prefer_fast_build", "prefer_fast_build+allow_compaction",
                                                      "low_memory"};
constexpr uint32_t max_checked_rays = 65536;  // more camera rays are checked on a seeded sample of this many
const std::string trace_batch = "camera";

struct CameraSize {
    uint32_t width = 0, height = 0;
};

// "WIDTHxHEIGHT", each 1..4096.
std::optional<CameraSize> parse_camera(const std::string& text) {
    const auto x = text.find('x');
    if (x == std::string::npos) return std::nullopt;
    CameraSize size;
    for (auto [part, out] : {std::pair{text.substr(0, x), &size.width}, std::pair{text.substr(x + 1), &size.height}}) {
        if (part.empty() || part.size() > 4 ||
            !std::all_of(part.begin(), part.end(), [](unsigned char c) { return std::isdigit(c) != 0; }))
            return std::nullopt;
        *out = static_cast<uint32_t>(std::stoul(part));
        if (*out < 1 || *out > 4096) return std::nullopt;
    }
    return size;
}

std::vector<std::string> split_flags(const std::string& preference) {
    std::vector<std::string> flags;
    size_t start = 0;
    while (start <= preference.size()) {
        const size_t end = std::min(preference.find('+', start), preference.size());
        flags.push_back(preference.substr(start, end - start));
        start = end + 1;
    }
    return flags;
}

// Letters, digits, '_', '-' and '.' (the loader's name rule), anything else as '_'.
std::string name_part(const std::string& text) {
    std::string out;
    for (const unsigned char c : text) out += (std::isalnum(c) || c == '_' || c == '-') ? static_cast<char>(c) : '_';
    return out.empty() ? "unnamed" : out.substr(0, 40);
}

// A mesh's parts as case geometries: one per named mesh of the file, or the whole file as one
// geometry where it has one part or a part without a name (which a case cannot pick).
struct MeshParts {
    fs::path path;
    std::vector<std::pair<std::string, std::optional<std::string>>> geometries;  // geometry name, mesh name
};

MeshParts mesh_parts(const std::string& mesh) {
    MeshParts parts;
    if (mesh.empty()) throw std::invalid_argument("an empty mesh path");
    parts.path = fs::absolute(mesh).lexically_normal();
    std::vector<std::string> names;
    try {
        names = scene::mesh_file_part_names(parts.path, "");
    } catch (const scene::SceneError& e) {
        throw std::invalid_argument(e.message);
    }
    const bool whole = names.size() <= 1 || std::count(names.begin(), names.end(), std::string()) > 0;
    if (whole) {
        parts.geometries.emplace_back("mesh", std::nullopt);
        return parts;
    }
    std::set<std::string> used;
    for (size_t i = 0; i < names.size(); ++i) {
        std::string geometry = name_part(names[i]);
        if (!used.insert(geometry).second) geometry = "part" + std::to_string(i) + "_" + geometry;
        used.insert(geometry);
        parts.geometries.emplace_back(geometry, names[i]);
    }
    return parts;
}

std::string case_json(const MeshParts& parts, const std::string& case_name, const std::string& preference,
                      const std::optional<CameraSize>& camera, bool blas_per_part) {
    const std::vector<std::string> flags = split_flags(preference);
    const bool compact = std::find(flags.begin(), flags.end(), "allow_compaction") != flags.end();
    ordered_json c;
    c["name"] = case_name;
    std::string description = "asbench measure: " + parts.path.string() + " (" +
                              std::to_string(parts.geometries.size()) + " geometr" +
                              (parts.geometries.size() == 1 ? "y" : "ies") + ", " +
                              (blas_per_part ? "one BLAS per part" : "one BLAS") + ") built with " + preference +
                              (compact ? " and compacted" : "");
    if (camera)
        description += ", traced by a " + std::to_string(camera->width) + " x " + std::to_string(camera->height) +
                       " camera batch framed on its bounds";
    c["description"] = description + "; the build" + (compact ? ", the compaction copy" : "") +
                       (camera ? " and the trace" : "") + " timed to the target error.";
    c["tier"] = "perf";
    c["tags"] = {"measure", "mesh"};
    ordered_json geometries = ordered_json::array(), blases = ordered_json::array(), one_blas = ordered_json::array();
    for (const auto& [geometry, mesh_name] : parts.geometries) {
        ordered_json file{{"path", parts.path.string()}};
        if (mesh_name) file["mesh"] = *mesh_name;
        geometries.push_back({{"name", geometry}, {"mesh", file}});
        ordered_json blas{{"name", geometry}, {"geometries", {geometry}}, {"build_flags", flags}, {"compact", compact}};
        if (blas_per_part) blases.push_back(blas);
        one_blas.push_back(geometry);
    }
    if (!blas_per_part)
        blases.push_back({{"name", "mesh"}, {"geometries", one_blas}, {"build_flags", flags}, {"compact", compact}});
    c["geometries"] = geometries;
    c["blases"] = blases;
    ordered_json timed = {"blas_build"};
    if (compact) timed.push_back("compaction");
    ordered_json check{{"probes", {"hit"}}};
    if (camera) {
        c["ray_batches"] = ordered_json::array(
            {{{"name", trace_batch},
              {"generator", {{"kind", "camera"}, {"width", camera->width}, {"height", camera->height}}}}});
        timed.push_back("trace");
        if (static_cast<uint64_t>(camera->width) * camera->height > max_checked_rays)
            check["reference_sample"] = max_checked_rays;
    }
    check["timed"] = timed;
    c["check"] = check;
    return c.dump(2) + "\n";
}

struct GeneratedCase {
    fs::path path;  // where --emit-case writes it (or would)
    std::string text;
    std::string mesh, preference;
};

// Every mesh and preference as case text, each checked by the case loader.
std::vector<GeneratedCase> generate(const MeasureArgs& a, const std::optional<CameraSize>& camera,
                                    LoadedCases& loaded, std::vector<std::string>& errors) {
    const std::vector<std::string>& preferences = a.preferences.empty() ? default_preferences : a.preferences;
    std::vector<GeneratedCase> out;
    std::set<std::string> names;
    for (const auto& mesh : a.meshes) {
        MeshParts parts;
        try {
            parts = mesh_parts(mesh);
        } catch (const std::exception& e) {
            errors.push_back(mesh + ": " + e.what());
            continue;
        }
        std::string stem = name_part(parts.path.stem().string());
        // A second mesh of the same stem (Wuson.ply and Wuson.stl) is told apart by its extension.
        if (names.count("measure." + stem + "." + name_part(preferences.front())) && parts.path.has_extension())
            stem += "_" + name_part(parts.path.extension().string().substr(1));
        for (const auto& preference : preferences) {
            std::string case_name = "measure." + stem + "." + name_part(preference);
            for (int k = 2; names.count(case_name); ++k) case_name = "measure." + stem + std::to_string(k) + "." +
                                                                    name_part(preference);
            names.insert(case_name);
            GeneratedCase g{fs::path(case_name + ".json"),
                            case_json(parts, case_name, preference, camera, a.parts == "blas-per-part"), mesh,
                            preference};
            if (!a.emit_case.empty())
                g.path = a.meshes.size() * preferences.size() == 1 ? fs::path(a.emit_case) : a.emit_case / g.path;
            auto result = model::load_case_text(g.text, g.path.string(), g.path.parent_path());
            for (const auto& d : result.errors)
                errors.push_back("--build-flags " + preference + " for " + mesh + ": " + d.pointer + ": " + d.message);
            if (result.value) loaded.emplace_back(g.path, std::move(*result.value));
            out.push_back(std::move(g));
        }
    }
    return out;
}

std::string milliseconds(const measure::TimingStats& t) {
    char text[96];
    std::snprintf(text, sizeof text, "%.3f [%.3f, %.3f]", t.median * 1e3, t.ci_low * 1e3, t.ci_high * 1e3);
    return text;
}

const measure::TimingStats* timing(const result::CaseResult& r, const std::string& name) {
    const auto found = r.timings.find(name);
    return found == r.timings.end() ? nullptr : &found->second;
}

// One row per BLAS of every case: sizes, bytes per triangle, compaction, and the timings with
// their 95% intervals (of the median).
void print_table(const result::RunResult& run, const std::vector<GeneratedCase>& generated, double rays) {
    std::printf("\n| mesh | build flags | BLAS | triangles | size (B) | scratch (B) | B/triangle | compacted (B) | ratio "
                "| build ms [95%% CI] | compaction copy ms [95%% CI] | trace Mrays/s [95%% CI] |\n");
    std::printf("|---|---|---|---:|---:|---:|---:|---:|---:|---|---|---|\n");
    for (const auto& r : run.cases) {
        const auto g = std::find_if(generated.begin(), generated.end(),
                                    [&](const GeneratedCase& c) { return c.path.string() == r.file; });
        const std::string mesh = g == generated.end() ? r.file : fs::path(g->mesh).filename().string();
        const std::string preference = g == generated.end() ? "" : g->preference;
        if (!result::verdict_info(r.verdict).ran) {
            std::printf("| %s | %s | %s: %s |\n", mesh.c_str(), preference.c_str(),
                        std::string(result::verdict_info(r.verdict).name).c_str(), r.reason.c_str());
            continue;
        }
        std::string trace = "-";
        if (const auto* t = timing(r, "trace:" + trace_batch); t && t->median > 0 && t->ci_low > 0) {
            char text[96];
            std::snprintf(text, sizeof text, "%.3f [%.3f, %.3f]", rays / t->median * 1e-6, rays / t->ci_high * 1e-6,
                          rays / t->ci_low * 1e-6);
            trace = text;
        }
        for (const auto& b : r.builds) {
            if (b.operation != "build" || b.structure == "tlas") continue;
            const auto compact = std::find_if(r.builds.begin(), r.builds.end(), [&](const result::BuildRecord& c) {
                return c.operation == "compact" && c.structure == b.structure;
            });
            const bool compacted = compact != r.builds.end() && compact->compacted_size;
            const auto* build = timing(r, "blas_build:" + b.structure);
            const auto* copy = timing(r, "compact:" + b.structure);
            const double per_triangle = b.primitive_count ? static_cast<double>(b.acceleration_structure_size) /
                                                                static_cast<double>(b.primitive_count)
                                                          : 0;
            std::printf("| %s | %s | %s | %" PRIu64 " | %" PRIu64 " | %" PRIu64 " | %.1f | %s | %s | %s | %s | %s |\n",
                        mesh.c_str(), preference.c_str(), b.structure.c_str(), b.primitive_count,
                        b.acceleration_structure_size, b.build_scratch_size, per_triangle,
                        compacted ? std::to_string(*compact->compacted_size).c_str() : "-",
                        compacted ? std::to_string(static_cast<double>(*compact->compacted_size) /
                                                   static_cast<double>(b.acceleration_structure_size))
                                        .substr(0, 5)
                                        .c_str()
                                  : "-",
                        build ? milliseconds(*build).c_str() : "-", copy ? milliseconds(*copy).c_str() : "-",
                        trace.c_str());
        }
    }
}

std::string command_line(const MeasureArgs& a) {
    std::string text = "asbench measure";
    for (const auto& m : a.meshes) text += " " + m;
    for (const auto& p : a.preferences) text += " --build-flags " + p;
    if (!a.trace.empty()) text += " --trace " + a.trace;
    if (a.parts != "one-blas") text += " --parts " + a.parts;
    if (!a.run.device.empty()) text += " --device '" + a.run.device + "'";
    if (a.run.validate) text += " --validate";
    return text;
}

}  // namespace

int cmd_measure(const MeasureArgs& a) {
    std::optional<CameraSize> camera;
    if (!a.trace.empty() && !(camera = parse_camera(a.trace))) {
        std::fprintf(stderr, "asbench measure: --trace %s: expected WIDTHxHEIGHT, each 1 to 4096 (e.g. 256x256)\n",
                     a.trace.c_str());
        return exit_input;
    }
    std::vector<std::string> errors;
    Selected selection;
    const auto generated = generate(a, camera, selection.cases, errors);
    if (!errors.empty()) {
        for (const auto& e : errors) std::fprintf(stderr, "asbench measure: %s\n", e.c_str());
        std::fprintf(stderr, "asbench measure: %zu error(s); nothing was run\n", errors.size());
        return exit_input;
    }
    if (!a.emit_case.empty()) {
        try {
            if (generated.size() > 1) fs::create_directories(a.emit_case);
            for (const auto& g : generated) io::write_file_atomically(g.path, g.text);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "asbench measure: --emit-case: %s\n", e.what());
            return exit_input;
        }
        std::printf("wrote %zu case file(s)%s%s\n", generated.size(), generated.size() > 1 ? " into " : ": ",
                    generated.size() > 1 ? a.emit_case.c_str() : generated.front().path.c_str());
    }
    RunArgs run = a.run;
    // Measured cases are new names to any device baseline: compare only with one named.
    run.no_baseline = run.no_baseline || run.baseline.empty();
    result::RunResult finished;
    const int rc = run_selected(run, selection, command_line(a), &finished);
    print_table(finished, generated, camera ? static_cast<double>(camera->width) * camera->height : 0.0);
    return rc;
}

}  // namespace asb::cli
