// What needs several parts of a case: the default BLASes and instances, unique names, the
// references between parts and the hit groups that rays reach through the pipeline.
#include <algorithm>
#include <map>
#include <set>

#include "io/text_format.hpp"
#include "model/load_context.hpp"

namespace asb::model::load {

namespace {

using io::quote_text;

// The instance itself, or a generator's prototype (its BLAS, flags, mask, sbt offset).
template <class Entry>
auto& prototype_of(Entry& entry) {
    return std::visit(
        [](auto& item) -> auto& {
            if constexpr (std::is_same_v<std::decay_t<decltype(item)>, Instance>)
                return item;
            else
                return item.prototype;
        },
        entry);
}

std::string name_hint(const std::string& name, const std::vector<std::string>& names) {
    if (names.empty()) return " (there are none)";
    std::vector<std::string_view> views(names.begin(), names.end());
    return io::suggestion(name, views);
}

template <class Item>
void check_unique_names(const std::vector<Item>& items, const std::vector<Origin>& origins,
                        std::string_view what) {
    std::map<std::string, std::size_t> first;
    for (std::size_t i = 0; i < items.size(); ++i) {
        auto [it, inserted] = first.emplace(items[i].name, i);
        if (inserted) continue;
        const Origin& earlier = origins[it->second];
        const auto position = earlier.source->document.position_of(earlier.pointer);
        origins[i].fail("/name", "duplicate " + std::string(what) + " name " + quote_text(items[i].name) +
                                     " (first defined at " + earlier.source->label + ":" +
                                     std::to_string(position.line) + ":" + std::to_string(position.column) +
                                     ")");
    }
}

// Each part's names and where to find them.
struct Names {
    std::map<std::string, std::size_t> geometry_index, blas_index;
    std::vector<std::string> geometries, blases;

    explicit Names(const Case& c) {
        for (std::size_t i = 0; i < c.geometries.size(); ++i) geometry_index.emplace(c.geometries[i].name, i);
        for (std::size_t i = 0; i < c.blases.size(); ++i) blas_index.emplace(c.blases[i].name, i);
        for (const auto& g : c.geometries) geometries.push_back(g.name);
        for (const auto& b : c.blases) blases.push_back(b.name);
    }
};

// What the hit group checks need to know of each BLAS.
struct BlasFacts {
    std::vector<bool> is_aabbs, ok;
};

// The BLAS's geometries exist and are of one type; sets facts.is_aabbs[bi] and facts.ok[bi].
void check_blas_geometries(const CaseBuilder& b, const Names& names, std::size_t bi, BlasFacts& facts) {
    const Blas& blas = b.result.blases[bi];
    const Origin& o = b.blas_origins[bi];
    std::optional<bool> first_type;
    for (std::size_t k = 0; k < blas.geometries.size(); ++k) {
        const std::string sub = "/geometries/" + std::to_string(k);
        auto it = names.geometry_index.find(blas.geometries[k]);
        if (it == names.geometry_index.end()) {
            o.fail(sub, "no geometry is named " + quote_text(blas.geometries[k]) +
                            name_hint(blas.geometries[k], names.geometries));
            facts.ok[bi] = false;
            continue;
        }
        const bool is_aabbs = std::holds_alternative<AabbGeometry>(b.result.geometries[it->second].data);
        if (!first_type) {
            first_type = is_aabbs;
        } else if (*first_type != is_aabbs) {
            o.fail(sub, "geometry " + quote_text(blas.geometries[k]) + " is " +
                            (is_aabbs ? "AABBs" : "triangles") + " but the BLAS's first geometry is " +
                            (*first_type ? "AABBs" : "triangles") + "; a BLAS holds one geometry type");
            facts.ok[bi] = false;
        }
    }
    facts.is_aabbs[bi] = first_type.value_or(false);
}

// Each update of the BLAS names one of its geometries, and new positions keep the vertex count.
void check_blas_updates(const CaseBuilder& b, const Names& names, std::size_t bi) {
    const Blas& blas = b.result.blases[bi];
    const Origin& o = b.blas_origins[bi];
    for (std::size_t step = 0; step < blas.updates.size(); ++step) {
        for (std::size_t u = 0; u < blas.updates[step].geometries.size(); ++u) {
            const GeometryUpdate& update = blas.updates[step].geometries[u];
            const std::string sub = "/updates/" + std::to_string(step) + "/geometries/" + std::to_string(u);
            if (std::find(blas.geometries.begin(), blas.geometries.end(), update.geometry) ==
                blas.geometries.end()) {
                o.fail(sub + "/geometry", "geometry " + quote_text(update.geometry) +
                                              " is not a geometry of BLAS " + quote_text(blas.name) +
                                              name_hint(update.geometry, blas.geometries));
                continue;
            }
            auto it = names.geometry_index.find(update.geometry);
            if (it == names.geometry_index.end()) continue;
            const Geometry& g = b.result.geometries[it->second];
            const auto* positions = std::get_if<std::vector<Vec3>>(&update.change);
            if (positions == nullptr) continue;
            if (positions->empty() && update.transform) continue;  // a transform-only update
            const auto* t = std::get_if<TriangleGeometry>(&g.data);
            if (t == nullptr) {
                o.fail(sub + "/positions", "geometry " + quote_text(g.name) +
                                               " is AABBs; new positions are for triangle geometry "
                                               "(use \"deform\")");
                continue;
            }
            if (const auto* data = std::get_if<InlineTriangles>(&t->source);
                data != nullptr && data->positions.size() != positions->size())
                o.fail(sub + "/positions", "an update must keep the vertex count: geometry " +
                                               quote_text(g.name) + " has " +
                                               std::to_string(data->positions.size()) + " positions, found " +
                                               std::to_string(positions->size()));
        }
    }
}

// The BLAS each valid instance refers to (none for an inactive or unresolved one).
std::vector<std::optional<std::size_t>> resolve_instances(const CaseBuilder& b, const Names& names) {
    const auto& instances = b.result.tlas.instances;
    std::vector<std::optional<std::size_t>> instance_blas(instances.size());
    for (std::size_t i = 0; i < instances.size(); ++i) {
        if (!b.instance_origins[i].valid) continue;
        const Instance& instance = prototype_of(instances[i]);
        if (!instance.blas) continue;
        auto it = names.blas_index.find(*instance.blas);
        if (it == names.blas_index.end()) {
            b.instance_origins[i].fail("/blas", "no BLAS is named " + quote_text(*instance.blas) +
                                                    name_hint(*instance.blas, names.blases));
            continue;
        }
        instance_blas[i] = it->second;
    }
    return instance_blas;
}

// Ray generator targets exist, and miss indices are within the sbt's miss shaders.
void check_ray_batches(const CaseBuilder& b, const Names& names) {
    const Case& c = b.result;
    for (std::size_t bi = 0; bi < c.ray_batches.size(); ++bi) {
        const auto* call = std::get_if<GeneratorCall>(&c.ray_batches[bi].rays);
        if (call == nullptr || call->target_geometry.empty()) continue;
        if (names.geometry_index.count(call->target_geometry) == 0)
            b.batch_origins[bi].fail("/generator/geometry",
                                     "no geometry is named " + quote_text(call->target_geometry) +
                                         name_hint(call->target_geometry, names.geometries));
    }
    for (std::size_t bi = 0; bi < c.ray_batches.size(); ++bi) {
        const RayBatch& batch = c.ray_batches[bi];
        for (const TraceChoice& miss : miss_index_choices(batch)) {
            if (miss.value < c.sbt.miss_shaders) continue;
            b.batch_origins[bi].fail(miss.pointer, "miss_index " + std::to_string(miss.value) +
                                                       (batch.raw_arguments ? " (its low 16 bits)" : "") +
                                                       " is beyond the " + std::to_string(c.sbt.miss_shaders) +
                                                       " miss shader(s) of the sbt");
            break;
        }
        // A launch is a pipeline's: ray queries are dispatched one invocation a ray.
        const bool pipeline_only = c.check.apis.size() == 1 && c.check.apis[0] == Api::pipeline;
        if (batch.launch != Launch{} && !pipeline_only)
            b.batch_origins[bi].fail("/launch",
                                     "a launch (trace command and size) applies to ray-tracing "
                                     "pipelines only: check.apis must be [\"pipeline\"]");
    }
}

// Every hit group a ray batch reaches through instance i exists and fits its geometry type;
// only the first problem of the instance is reported.
void check_instance_hit_groups(const CaseBuilder& b, std::size_t i, std::size_t blas_index, bool is_aabbs) {
    const Case& c = b.result;
    const Instance& instance = prototype_of(c.tlas.instances[i]);
    const Blas& blas = c.blases[blas_index];
    const std::size_t group_count = c.sbt.hit_groups.size();
    const Origin& o = b.instance_origins[i];
    for (std::size_t bi = 0; bi < c.ray_batches.size(); ++bi) {
        const RayBatch& batch = c.ray_batches[bi];
        // With per-ray or raw arguments, the value that chose the pair is named (masked, R5.6).
        const bool name_value = batch.raw_arguments || !batch.per_ray.empty();
        for (const auto& [offset, stride] : sbt_choices(batch))
        for (std::size_t g = 0; g < blas.geometries.size(); ++g) {
            const uint64_t index = uint64_t{instance.sbt_offset} + g * stride.value + offset.value;
            const std::string context = "instance " + std::to_string(i) + " (BLAS " + quote_text(blas.name) +
                                        ") traced by ray batch " + quote_text(batch.name) + " (sbt_offset " +
                                        std::to_string(offset.value) + ", sbt_stride " +
                                        std::to_string(stride.value) + (batch.raw_arguments ? ", masked" : "") +
                                        "): geometry " + std::to_string(g);
            if (index >= group_count) {
                const std::string message = context + " reaches hit group " + std::to_string(index) +
                                            ", but the sbt has " + std::to_string(group_count) + " hit group(s)";
                if (name_value)
                    b.batch_origins[bi].fail(offset.pointer, message + " (with the sbt_stride at " +
                                                                 b.batch_origins[bi].pointer + stride.pointer + ")");
                else
                    o.fail("", message);
                return;
            }
            const HitGroup& group = c.sbt.hit_groups[index];
            if (is_aabbs && !group.intersection) {
                o.fail("", context + " is AABB geometry and reaches hit group " + std::to_string(index) +
                               ", which has no intersection shader (add a hit group with "
                               "\"intersection\": true)");
                return;
            }
            if (!is_aabbs && group.intersection) {
                o.fail("", context + " is triangle geometry and reaches hit group " + std::to_string(index) +
                               ", a procedural group (intersection: true)");
                return;
            }
        }
    }
}

}  // namespace

void apply_defaults(CaseBuilder& b) {
    Case& c = b.result;
    // No BLASes anywhere: one BLAS per geometry, named after it.
    if (!b.saw_blases) {
        std::set<std::string> named;
        for (std::size_t i = 0; i < c.geometries.size(); ++i) {
            if (!named.insert(c.geometries[i].name).second) continue;  // reported as a duplicate
            Blas blas;
            blas.name = c.geometries[i].name;
            blas.geometries = {c.geometries[i].name};
            c.blases.push_back(std::move(blas));
            b.blas_origins.push_back(b.geometry_origins[i]);
        }
    }
    // No instances anywhere: one identity instance of each BLAS.
    if (!b.saw_instances) {
        for (std::size_t i = 0; i < c.blases.size(); ++i) {
            Instance instance;
            instance.blas = c.blases[i].name;
            c.tlas.instances.emplace_back(std::move(instance));
            b.instance_origins.push_back(b.blas_origins[i]);
            b.instance_origins.back().valid = true;
            b.instance_blas_given.push_back(true);
        }
    }
    // An instance without "blas" refers to the only BLAS.
    for (std::size_t i = 0; i < c.tlas.instances.size(); ++i) {
        if (b.instance_blas_given[i]) continue;
        Instance& instance = prototype_of(c.tlas.instances[i]);
        if (c.blases.size() == 1) {
            instance.blas = c.blases[0].name;
        } else {
            b.instance_origins[i].fail("",
                                       "the instance needs \"blas\" (a BLAS name, or null for an inactive "
                                       "instance): the case has " +
                                           std::to_string(c.blases.size()) + " BLASes");
            b.instance_origins[i].valid = false;
        }
    }
}

// check.query_readback reads compacted_size of the structures built with allow_compaction that the
// build's structure still stands for (a compaction, serialization or clone replaces a BLAS's):
// the query needs that flag (VUID-vkCmdWriteAccelerationStructuresPropertiesKHR-accelerationStructures-03431).
void check_query_readback(const CaseBuilder& b) {
    const Case& c = b.result;
    const auto& queries = c.check.query_readback;
    if (std::find(queries.begin(), queries.end(), StructureQuery::compacted_size) == queries.end()) return;
    bool eligible = (c.tlas.build_flags & build_flag::allow_compaction) != 0;
    for (const auto& blas : c.blases)
        eligible = eligible || ((blas.build_flags & build_flag::allow_compaction) && !blas.compact && !blas.serialize &&
                                !blas.ops.clone);
    if (!eligible && !b.sources.empty())
        Origin{b.sources.front().get(), "/check", true}.fail(
            "/query_readback", "query_readback names compacted_size, but no structure is built with "
                               "\"allow_compaction\" (a BLAS's without compact, serialize or clone, or the TLAS's)");
}

void cross_check(CaseBuilder& b) {
    const Case& c = b.result;
    check_unique_names(c.geometries, b.geometry_origins, "geometry");
    check_unique_names(c.blases, b.blas_origins, "BLAS");
    check_unique_names(c.ray_batches, b.batch_origins, "ray batch");

    const Names names(c);
    BlasFacts facts{std::vector<bool>(c.blases.size(), false), std::vector<bool>(c.blases.size(), true)};
    for (std::size_t bi = 0; bi < c.blases.size(); ++bi) {
        check_blas_geometries(b, names, bi, facts);
        check_blas_updates(b, names, bi);
    }
    const auto instance_blas = resolve_instances(b, names);
    check_ray_batches(b, names);
    check_expectations(b);
    check_query_readback(b);

    // Hit groups reached through the pipeline.
    if (std::find(c.check.apis.begin(), c.check.apis.end(), Api::pipeline) == c.check.apis.end()) return;
    for (std::size_t i = 0; i < c.tlas.instances.size(); ++i) {
        if (!instance_blas[i] || !facts.ok[*instance_blas[i]]) continue;
        check_instance_hit_groups(b, i, *instance_blas[i], facts.is_aabbs[*instance_blas[i]]);
    }
}

}  // namespace asb::model::load
