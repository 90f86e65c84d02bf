#include <cstring>
#include <stdexcept>

#include "reference/reference.hpp"

namespace asb::reference {

namespace {

constexpr uint32_t magic = 0x46455241;  // "AREF"

struct Writer {
    std::vector<std::byte> out;
    template <typename T>
    void put(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        const auto* p = reinterpret_cast<const std::byte*>(&v);
        out.insert(out.end(), p, p + sizeof(T));
    }
    template <typename T>
    void put_vector(const std::vector<T>& v) {
        put(static_cast<uint64_t>(v.size()));
        const auto* p = reinterpret_cast<const std::byte*>(v.data());
        out.insert(out.end(), p, p + v.size() * sizeof(T));
    }
    template <typename T>
    void field(const T& v) {
        put(v);
    }
    void put_string(const std::string& s) {
        put(static_cast<uint64_t>(s.size()));
        const auto* p = reinterpret_cast<const std::byte*>(s.data());
        out.insert(out.end(), p, p + s.size());
    }
};

struct Reader {
    std::span<const std::byte> in;
    size_t at = 0;
    void need(size_t n) const {
        if (at + n > in.size() || at + n < at) throw std::runtime_error("ExpectedBatch: truncated input");
    }
    template <typename T>
    T get() {
        need(sizeof(T));
        T v;
        std::memcpy(&v, in.data() + at, sizeof(T));
        at += sizeof(T);
        return v;
    }
    template <typename T>
    std::vector<T> get_vector() {
        const auto n = get<uint64_t>();
        if (n > in.size() / std::max<size_t>(sizeof(T), 1))
            throw std::runtime_error("ExpectedBatch: bad length");
        need(n * sizeof(T));
        std::vector<T> v(n);
        if (n) std::memcpy(v.data(), in.data() + at, n * sizeof(T));
        at += n * sizeof(T);
        return v;
    }
    template <typename T>
    void field(T& v) {
        v = get<T>();
    }
    std::string get_string() {
        const auto n = get<uint64_t>();
        need(n);
        std::string s(reinterpret_cast<const char*>(in.data() + at), n);
        at += n;
        return s;
    }
};

// Field by field, so struct padding never reaches the bytes (the output is deterministic).
template <typename IO, typename C>
void candidate_fields(IO& io, C& c) {
    io.field(c.instance_id), io.field(c.geometry_index), io.field(c.primitive_id), io.field(c.hit_group);
    io.field(c.hit_kind_mask), io.field(c.watertight_group), io.field(c.is_aabb), io.field(c.exists);
    io.field(c.certain), io.field(c.confirmed), io.field(c.dropped), io.field(c.drop_certain),
        io.field(c.any_hit);
    io.field(c.no_duplicate_any_hit), io.field(c.has_closest_hit), io.field(c.box_touch),
        io.field(c.acceptable);
    io.field(c.t), io.field(c.t_tol), io.field(c.attr[0]), io.field(c.attr[1]), io.field(c.attr_tol);
    io.field(c.box_entry);
}
template <typename IO, typename I>
void instance_fields(IO& io, I& i) {
    io.field(i.active), io.field(i.visible), io.field(i.custom_index), io.field(i.sbt_offset),
        io.field(i.flags);
    io.field(i.blas);
    for (auto& m : i.o2w) io.field(m);
    io.field(i.o2w_tol);
    for (auto& m : i.w2o) io.field(m);
    for (auto& m : i.w2o_tol) io.field(m);
    io.field(i.kappa), io.field(i.inv_norm);
}
template <typename IO, typename T>
void tolerance_fields(IO& io, T& t) {
    io.field(t.k_pos), io.field(t.t_abs), io.field(t.bary_abs), io.field(t.face), io.field(t.strict);
}

// Fixed-layout mirror of ExpectedRay.
struct RayHead {
    uint32_t ray, miss_shader, first_candidate, candidate_count;
    uint8_t undefined, miss_allowed, terminate_possible, pad;
    uint32_t acceptable_count;
    double watertight_t, candidates_complete_to;
};
static_assert(sizeof(RayHead) == 40, "RayHead has no implicit padding (its bytes are deterministic)");

}  // namespace

std::vector<std::byte> to_bytes(const ExpectedBatch& b) {
    Writer w;
    w.put(magic);
    w.put(ExpectedBatch::format_version);
    w.put(b.content_key);
    w.put_string(b.batch);
    w.put(b.ray_count);
    w.put(b.flags), w.put(b.cull_mask), w.put(b.pipeline_flags), w.put(b.launch_width),
        w.put(b.launch_height);
    w.put(b.miss_shader_count);
    tolerance_fields(w, b.tolerances);
    w.put(static_cast<uint64_t>(b.rays.size()));
    for (const auto& r : b.rays) {
        RayHead h{};
        h.ray = r.ray, h.miss_shader = r.miss_shader, h.first_candidate = r.first_candidate;
        h.candidate_count = r.candidate_count;
        h.undefined = r.undefined, h.miss_allowed = r.miss_allowed,
        h.terminate_possible = r.terminate_possible;
        h.acceptable_count = r.acceptable_count;
        h.watertight_t = r.watertight_t, h.candidates_complete_to = r.candidates_complete_to;
        w.put(h);
    }
    w.put(static_cast<uint64_t>(b.candidates.size()));
    for (const auto& c : b.candidates) candidate_fields(w, c);
    w.put(static_cast<uint64_t>(b.instances.size()));
    for (const auto& i : b.instances) instance_fields(w, i);
    w.put(static_cast<uint64_t>(b.blases.size()));
    for (const auto& bl : b.blases) {
        w.put(static_cast<uint64_t>(bl.geometries.size()));
        for (const auto& g : bl.geometries) {
            w.put(g.is_aabb), w.put(g.reachable), w.put(g.primitive_count);
            w.put_vector(g.inactive);
        }
    }
    return w.out;
}

ExpectedBatch from_bytes(std::span<const std::byte> bytes) {
    Reader r{bytes};
    if (r.get<uint32_t>() != magic)
        throw std::runtime_error("ExpectedBatch: not a reference cache (bad magic)");
    if (r.get<uint32_t>() != ExpectedBatch::format_version)
        throw std::runtime_error("ExpectedBatch: format version");
    ExpectedBatch b;
    b.content_key = r.get<uint64_t>();
    b.batch = r.get_string();
    b.ray_count = r.get<uint64_t>();
    b.flags = r.get<uint32_t>(), b.cull_mask = r.get<uint32_t>(), b.pipeline_flags = r.get<uint32_t>();
    b.launch_width = r.get<uint32_t>(), b.launch_height = r.get<uint32_t>();
    b.miss_shader_count = r.get<uint32_t>();
    tolerance_fields(r, b.tolerances);
    const auto nrays = r.get<uint64_t>();
    if (nrays > bytes.size() / sizeof(RayHead)) throw std::runtime_error("ExpectedBatch: bad ray count");
    b.rays.resize(nrays);
    for (auto& ray : b.rays) {
        const auto h = r.get<RayHead>();
        ray.ray = h.ray, ray.miss_shader = h.miss_shader, ray.first_candidate = h.first_candidate;
        ray.candidate_count = h.candidate_count;
        ray.undefined = h.undefined, ray.miss_allowed = h.miss_allowed,
        ray.terminate_possible = h.terminate_possible;
        ray.watertight_t = h.watertight_t, ray.candidates_complete_to = h.candidates_complete_to;
        ray.acceptable_count = h.acceptable_count;
    }
    const auto ncand = r.get<uint64_t>();
    if (ncand > bytes.size()) throw std::runtime_error("ExpectedBatch: bad candidate count");
    b.candidates.resize(ncand);
    for (auto& c : b.candidates) candidate_fields(r, c);
    const auto ninst = r.get<uint64_t>();
    if (ninst > bytes.size()) throw std::runtime_error("ExpectedBatch: bad instance count");
    b.instances.resize(ninst);
    for (auto& i : b.instances) instance_fields(r, i);
    const auto nblas = r.get<uint64_t>();
    if (nblas > bytes.size()) throw std::runtime_error("ExpectedBatch: bad BLAS count");
    b.blases.resize(nblas);
    for (auto& bl : b.blases) {
        const auto ng = r.get<uint64_t>();
        if (ng > bytes.size()) throw std::runtime_error("ExpectedBatch: bad geometry count");
        bl.geometries.resize(ng);
        for (auto& g : bl.geometries) {
            g.is_aabb = r.get<uint8_t>(), g.reachable = r.get<uint8_t>(),
            g.primitive_count = r.get<uint32_t>();
            g.inactive = r.get_vector<uint32_t>();
        }
    }
    for (const auto& ray : b.rays)
        if (uint64_t{ray.first_candidate} + ray.candidate_count > b.candidates.size())
            throw std::runtime_error("ExpectedBatch: candidate range out of bounds");
    if (r.at != bytes.size()) throw std::runtime_error("ExpectedBatch: trailing bytes");
    return b;
}

namespace {
struct Fnv {
    uint64_t h = 0xcbf29ce484222325ull;
    void bytes(const void* p, size_t n) {
        const auto* c = static_cast<const unsigned char*>(p);
        for (size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 0x100000001b3ull;
    }
    template <typename T>
    void value(const T& v) {
        bytes(&v, sizeof v);
    }
    void blob(const std::vector<std::byte>& v) {
        value(v.size());
        bytes(v.data(), v.size());
    }
};
}  // namespace

uint64_t content_key(const SceneState& state, const scene::RayBatch& batch, const TraceOptions& options) {
    Fnv f;
    f.value(ExpectedBatch::format_version);
    f.value(state.blas_states.size());
    for (const auto* bs : state.blas_states) {
        f.value(bs != nullptr);
        if (!bs) continue;
        f.value(bs->geometries.size());
        for (const auto& g : bs->geometries) {
            f.value(g.is_triangles), f.value(g.flags), f.value(g.primitive_count),
                f.value(g.primitive_offset);
            f.value(g.first_vertex), f.value(g.transform_offset);
            if (g.is_triangles) {
                f.value(g.triangles.vertex_format), f.value(g.triangles.vertex_stride),
                    f.value(g.triangles.index_type);
                f.blob(g.triangles.vertex_bytes), f.blob(g.triangles.index_bytes),
                    f.blob(g.triangles.transform_bytes);
            } else {
                f.value(g.aabbs.stride), f.value(g.aabbs.shape);
                f.blob(g.aabbs.aabb_bytes);
            }
        }
    }
    if (state.instances) {
        f.value(state.instances->size());
        for (const auto& i : *state.instances) {
            f.value(i.transform), f.value(i.custom_index), f.value(i.mask), f.value(i.sbt_offset),
                f.value(i.flags);
            f.value(i.blas);
        }
    }
    if (state.scene) {
        f.value(state.scene->sbt.miss_shaders);
        for (const auto& hg : state.scene->sbt.hit_groups)
            f.value(hg.closest_hit), f.value(hg.any_hit), f.value(hg.any_hit_action),
                f.value(hg.intersection);
    }
    f.value(batch.rays.size());
    f.bytes(batch.rays.data(), batch.rays.size() * sizeof(scene::Ray));
    f.value(batch.launch_width), f.value(batch.launch_height), f.value(batch.flags), f.value(batch.cull_mask);
    f.value(batch.sbt_offset), f.value(batch.sbt_stride), f.value(batch.miss_index),
        f.value(batch.pipeline_flags);
    const ResolvedTolerances t = resolve(options.tolerances);
    f.value(t.k_pos), f.value(t.t_abs), f.value(t.bary_abs), f.value(t.face), f.value(t.strict);
    f.value(options.sample.has_value());
    f.value(options.sample.value_or(0)), f.value(options.sample_seed);
    return f.h;
}

}  // namespace asb::reference
