// The one table of procedural generators: which kinds exist, what each is for and which
// parameters it takes. The loader checks case files against it; the scene stage implements
// each kind. No JSON, no Vulkan.
#pragma once

#include <span>
#include <string_view>

namespace asb::model {

// Where a generator may appear in a case.
enum class GeneratorUse {
    triangles,    // /geometries/N/generator for triangle geometry
    aabbs,        // /geometries/N/generator for AABB geometry
    rays,         // /ray_batches/N/generator
    instances,    // /tlas/instances/N/generator
    deformation,  // /blases/N/updates/K/geometries/M/deform
    motion,       // /tlas/frames/N/motion
};

struct ParamSpec {
    std::string_view name;
    double min_value;
    double max_value;
    double default_value;
    bool integer;
    bool required;
    std::string_view description;
};

struct GeneratorSpec {
    GeneratorUse use;
    std::string_view kind;
    std::string_view description;
    std::span<const ParamSpec> params;
};

std::span<const GeneratorSpec> generator_specs();
const GeneratorSpec* find_generator(GeneratorUse use, std::string_view kind);
std::string_view to_string(GeneratorUse);

}  // namespace asb::model
