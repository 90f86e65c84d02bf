// The case loader's state while it reads one case, and its readers, one file per part of a case:
// load_geometry.cpp, load_structures.cpp (BLASes, instances, the TLAS), load_rays.cpp,
// load_sbt_check.cpp, load_cross_checks.cpp (what needs several parts), load_values.cpp (values
// every part uses) and load_keys.cpp (the keys of each object). case_loader.cpp reads the files.
// Internal to the model stage.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/json_reader.hpp"
#include "model/case_loader.hpp"
#include "model/case_model.hpp"
#include "model/generator_specs.hpp"

namespace asb::model::load {

using io::json::NonFinite;
using io::json::Value;

// One file of the case: the case file or an included one.
struct Source {
    Source(std::string file_label, std::filesystem::path folder, io::json::Document parsed,
           std::vector<io::json::Problem>& problems)
        : label(std::move(file_label)),
          dir(std::move(folder)),
          document(std::move(parsed)),
          sink(label, document, problems) {}
    Source(const Source&) = delete;
    Source& operator=(const Source&) = delete;

    std::string label;          // file name in diagnostics
    std::filesystem::path dir;  // relative paths in it are resolved against this
    io::json::Document document;
    mutable io::json::CollectingSink sink;  // mutable: readers report through const Sources

    Value root() const { return Value(sink, document.root, ""); }
};

// Where an item of the merged case came from.
struct Origin {
    const Source* source = nullptr;
    std::string pointer;
    bool valid = true;  // false: reading it failed; cross checks skip it

    // A problem at pointer + sub_pointer in the item's file.
    void fail(std::string_view sub_pointer, std::string message) const {
        source->sink.report(pointer + std::string(sub_pointer), io::json::Anchor::value, std::move(message));
    }
};

// The case being read, where each of its items came from, and every problem found.
struct CaseBuilder {
    Case result;
    std::vector<std::unique_ptr<Source>> sources;  // the case file first, then includes as read
    std::vector<io::json::Problem> problems;
    std::vector<io::json::Problem> warnings;  // load_observability.cpp
    std::vector<std::string> include_stack;
    bool root_ok = true;
    bool saw_blases = false, saw_instances = false;
    std::vector<Origin> geometry_origins, blas_origins, instance_origins, batch_origins;
    std::vector<bool> instance_blas_given;
    // Where each stated expectation is: a batch's (ray empty) or one ray's (load_expect.cpp).
    struct ExpectationSite {
        std::size_t batch = 0;
        std::optional<uint32_t> ray;
        Origin origin;  // of the "expect" object
    };
    std::vector<ExpectationSite> expectation_sites;
};

// ---- keys (load_keys.cpp) ----

// Each key of `v` not accepted for `kind` is reported, with a hint where the key belongs to a
// related kind; false when `v` is not an object.
bool check_object(const Value& v, std::string_view kind, std::string_view what);

// ---- values every part uses (load_values.cpp) ----

bool valid_name(std::string_view name);
std::optional<std::string> read_name(const Value& v, std::string_view what);
// 12 numbers, or 3 rows of 4; with allow_parts also {"translate", "rotate_degrees", "scale"}.
std::optional<Matrix3x4> read_transform(const Value& v, bool allow_parts);
// "" when fine, else why the first three columns are not invertible.
std::string transform_problem(const Matrix3x4& m);
// An inline array of [x, y, z], or a binary file reference (load_binary.cpp).
bool read_positions(const Source& s, const Value& v, std::vector<Vec3>& out);
std::optional<GeneratorCall> read_generator(const Value& v, GeneratorUse use);

// ---- arrays in binary files (load_binary.cpp) ----

// Whether v is a reference to a binary file ({"file": ...}) rather than an inline array.
bool is_binary_reference(const Value& v);
// float32 (N, 3).
bool read_binary_positions(const Source& s, const Value& v, std::vector<Vec3>& out);
// uint32 or uint16, (N,) or (N, 3).
bool read_binary_indices(const Source& s, const Value& v, std::vector<uint32_t>& out);
// float32 (N, 6): origin, direction, with the batch's tmin and tmax; or (N, 8): origin,
// direction, tmin, tmax.
bool read_binary_rays(const Source& s, const Value& v, std::optional<float> tmin, std::optional<float> tmax,
                      std::vector<Ray>& out);

// ---- the parts ----

void read_geometry(CaseBuilder& b, const Source& s, const Value& v);
void read_blas(CaseBuilder& b, const Source& s, const Value& v);
void read_instance(CaseBuilder& b, const Source& s, const Value& v);
// The TLAS members besides "instances" (the case file's TLAS only).
void read_tlas_rest(CaseBuilder& b, const Source& s, const Value& v);
void read_ray_batch(CaseBuilder& b, const Source& s, const Value& v);
// The batch's flags' combinations, cull_mask, sbt_offset, sbt_stride, miss_index,
// "raw_arguments" and "per_ray" (load_ray_arguments.cpp); after its pipeline_flags.
void read_trace_arguments(const Value& v, Origin& origin, RayBatch& batch);
// The batch's miss indices and SBT record offset / stride pairs its rays may trace with, masked
// to their widths, each with the pointer (under the batch) of the value that chose it.
struct TraceChoice {
    uint32_t value = 0;
    std::string pointer;
};
std::vector<TraceChoice> miss_index_choices(const RayBatch& batch);
std::vector<std::pair<TraceChoice, TraceChoice>> sbt_choices(const RayBatch& batch);
// The batch's "launch" (load_launch.cpp); read after its rays.
void read_launch(const Value& v, Origin& origin, RayBatch& batch);
void read_sbt(CaseBuilder& b, const Value& v);
void read_check(CaseBuilder& b, const Value& v);
void read_stress(CaseBuilder& b, const Value& v);

// ---- custom procedural reports (load_reports.cpp) ----

bool read_reports(const Value& v, AabbGeometry& a);
void check_reports(const Origin& o, const AabbGeometry& a);

// ---- stated expectations (load_expect.cpp) ----

std::optional<Expectation> read_expectation(const Value& v);
void check_ray_expectation(const Value& v, const Ray& ray, const Expectation& e);
// What needs the whole case (APIs, geometry flags, the SBT); called by cross_check.
void check_expectations(CaseBuilder& b);

// ---- after reading (load_cross_checks.cpp) ----

// The BLASes and instances a case gets when it names none, and each instance's implicit BLAS.
void apply_defaults(CaseBuilder& b);
// Names, references between parts and the hit groups rays reach.
void cross_check(CaseBuilder& b);
// check.probes "positions": every BLAS of triangles built with allow_data_access (load_positions.cpp).
void check_positions(CaseBuilder& b);
// Warnings where check.probes cannot observe what the case's flags ask for (load_observability.cpp).
void check_observability(CaseBuilder& b);

}  // namespace asb::model::load
