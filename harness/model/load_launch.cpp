// A ray batch's "launch" object: the trace command and the launch size (model/launch.hpp).
#include "model/load_context.hpp"
#include "model/load_tables.hpp"

namespace asb::model::load {

void read_launch(const Value& v, Origin& origin, RayBatch& batch) {
    if (!check_object(v, "launch", "a launch")) {
        origin.valid = false;
        return;
    }
    if (v.has("command")) {
        if (auto c = v["command"].enumerator("launch command", launch_command_names))
            batch.launch.command = static_cast<LaunchCommand>(*c);
        else
            origin.valid = false;
    }
    if (v.has("acceleration_structure")) {
        if (auto as = v["acceleration_structure"].string("the traced acceleration structure");
            as && (*as == "tlas" || *as == "null"))
            batch.launch.null_acceleration_structure = *as == "null";
        else if (as)
            v["acceleration_structure"].fail(
                "expected \"tlas\" (the case's TLAS) or \"null\" (a null descriptor), "
                "found \"" +
                *as + "\"");
        else
            origin.valid = false;
    }
    if (!v.has("size")) return;
    const Value size = v["size"];
    if (!size.json().is_array() || size.size() != 3) {
        size.fail("expected the launch size [width, height, depth] (an array of 3 integers)");
        origin.valid = false;
        return;
    }
    std::array<uint32_t, 3> dims{};
    bool ok = true;
    for (std::size_t a = 0; a < 3; ++a) {
        // Far below maxComputeWorkGroupCount x maxComputeWorkGroupSize (VUID-vkCmdTraceRaysKHR-width-03638
        // and its height and depth siblings): the ray count bounds every non-zero launch anyway.
        if (auto d = size[a].u32("launch dimension", 0, 1u << 24, "2^24 here"))
            dims[a] = *d;
        else
            ok = false;
    }
    if (!ok) {
        origin.valid = false;
        return;
    }
    batch.launch.size = dims;
    const uint64_t product = uint64_t{dims[0]} * dims[1] * dims[2];
    const auto* rays = std::get_if<std::vector<Ray>>(&batch.rays);
    if (product != 0 && rays && product != rays->size())
        size.fail("the launch size " + std::to_string(dims[0]) + " x " + std::to_string(dims[1]) + " x " +
                  std::to_string(dims[2]) + " = " + std::to_string(product) +
                  " work items, but the batch has " + std::to_string(rays->size()) +
                  " rays (one work item traces one ray; a size with a 0 is a "
                  "zero-sized launch)");
}

}  // namespace asb::model::load
