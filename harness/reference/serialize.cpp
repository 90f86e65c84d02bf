#include <bit>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "reference/memory.hpp"
#include "io/digest.hpp"
#include "reference/reference.hpp"

namespace asb::reference {

namespace {

constexpr uint32_t magic = 0x46455241;  // "AREF"

// Writes into a buffer sized up front (a bound), trimmed at the end: no reallocation, and the
// pages of a large result are faulted in once (as huge pages where the system has them).
struct Writer {
    std::vector<std::byte> out;
    size_t at = 0;
    explicit Writer(size_t bound) {
        reserve_huge(out, bound);
        out.resize(bound);
    }
    template <typename T>
    void put(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        if (at + sizeof(T) > out.size()) throw std::logic_error("ExpectedBatch: size bound too small");
        std::memcpy(out.data() + at, &v, sizeof(T));
        at += sizeof(T);
    }
    template <typename T>
    void field(const T& v) {
        put(v);
    }
    void put_bytes(const void* p, size_t n) {
        if (at + n > out.size()) throw std::logic_error("ExpectedBatch: size bound too small");
        if (n) std::memcpy(out.data() + at, p, n);
        at += n;
    }
    template <typename T>
    void put_vector(const std::vector<T>& v) {
        put(static_cast<uint64_t>(v.size()));
        put_bytes(v.data(), v.size() * sizeof(T));
    }
    void put_string(const std::string& s) {
        put(static_cast<uint64_t>(s.size()));
        put_bytes(s.data(), s.size());
    }
    std::vector<std::byte> finish() {
        out.resize(at);
        return std::move(out);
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

// Format 2, field by field (struct padding never reaches the bytes, so the output is deterministic).
// A ray: its head, then its candidates (first_candidate is implied by the order). Flags that are
// 0/1 are packed into bits; box_entry is stored for AABBs only, watertight_t only when finite.

constexpr uint8_t ray_undefined = 1, ray_miss_allowed = 2, ray_terminate_possible = 4, ray_watertight = 8;
constexpr size_t ray_bytes_max = 4 + 4 + 2 + 4 + 4 + 1 + 8 + 8;
constexpr size_t ray_bytes_min = ray_bytes_max - 8;  // without watertight_t

void write_ray(Writer& w, const ExpectedRay& r) {
    const bool watertight = r.watertight_t != std::numeric_limits<double>::infinity();
    const uint8_t bits = (r.undefined ? ray_undefined : 0) | (r.miss_allowed ? ray_miss_allowed : 0) |
                         (r.terminate_possible ? ray_terminate_possible : 0) |
                         (watertight ? ray_watertight : 0);
    w.put(r.ray), w.put(r.arguments), w.put(static_cast<uint16_t>(r.miss_shader)), w.put(r.candidate_count);
    w.put(r.acceptable_count), w.put(bits), w.put(r.candidates_complete_to);
    if (watertight) w.put(r.watertight_t);
}
void read_ray(Reader& rd, ExpectedRay& r) {
    r.ray = rd.get<uint32_t>(), r.arguments = rd.get<uint32_t>();
    r.miss_shader = rd.get<uint16_t>(), r.candidate_count = rd.get<uint32_t>();
    r.acceptable_count = rd.get<uint32_t>();
    const auto bits = rd.get<uint8_t>();
    r.undefined = (bits & ray_undefined) != 0, r.miss_allowed = (bits & ray_miss_allowed) != 0;
    r.terminate_possible = (bits & ray_terminate_possible) != 0;
    r.candidates_complete_to = rd.get<double>();
    r.watertight_t = bits & ray_watertight ? rd.get<double>() : std::numeric_limits<double>::infinity();
}

// Candidate flag bits (the 0/1 fields) and the small enums in one byte.
constexpr size_t candidate_bytes_max = 5 * 4 + 4 + 2 + 6 * 8;  // hit_kind_mask whole: bit 31 marks an exact kind
constexpr size_t candidate_bytes_min = candidate_bytes_max - 8;  // without box_entry

void write_candidate(Writer& w, const Candidate& c) {
    const uint8_t bits = (c.is_aabb ? 1 : 0) | (c.exists ? 2 : 0) | (c.certain ? 4 : 0) |
                         (c.confirmed ? 8 : 0) | (c.drop_certain ? 16 : 0) |
                         (c.no_duplicate_any_hit ? 32 : 0) | (c.has_closest_hit ? 64 : 0) |
                         (c.acceptable ? 128 : 0);
    const auto enums = static_cast<uint8_t>(static_cast<unsigned>(c.dropped) |
                                            static_cast<unsigned>(c.any_hit) << 3 | c.box_touch << 5);
    w.put(c.instance_id), w.put(c.geometry_index), w.put(c.primitive_id), w.put(c.hit_group);
    w.put(c.watertight_group), w.put(c.hit_kind_mask), w.put(bits), w.put(enums);
    w.put(c.t), w.put(c.t_tol), w.put(c.attr[0]), w.put(c.attr[1]), w.put(c.attr_tol);
    if (c.is_aabb) w.put(c.box_entry);
}
void read_candidate(Reader& rd, Candidate& c) {
    c.instance_id = rd.get<uint32_t>(), c.geometry_index = rd.get<uint32_t>(),
    c.primitive_id = rd.get<uint32_t>();
    c.hit_group = rd.get<uint32_t>(), c.watertight_group = rd.get<uint32_t>();
    c.hit_kind_mask = rd.get<uint32_t>();
    const auto bits = rd.get<uint8_t>(), enums = rd.get<uint8_t>();
    c.is_aabb = bits & 1, c.exists = (bits >> 1) & 1, c.certain = (bits >> 2) & 1,
    c.confirmed = (bits >> 3) & 1;
    c.drop_certain = (bits >> 4) & 1, c.no_duplicate_any_hit = (bits >> 5) & 1;
    c.has_closest_hit = (bits >> 6) & 1, c.acceptable = (bits >> 7) & 1;
    if ((enums & 7) > static_cast<unsigned>(DropReason::no_intersection_shader) ||
        ((enums >> 3) & 3) > static_cast<unsigned>(AnyHitBehaviour::terminate))
        throw std::runtime_error("ExpectedBatch: bad candidate enum");
    c.dropped = static_cast<DropReason>(enums & 7);
    c.any_hit = static_cast<AnyHitBehaviour>((enums >> 3) & 3);
    c.box_touch = (enums >> 5) & 3;
    c.t = rd.get<double>(), c.t_tol = rd.get<double>(), c.attr[0] = rd.get<double>();
    c.attr[1] = rd.get<double>(), c.attr_tol = rd.get<double>();
    c.box_entry = c.is_aabb ? rd.get<double>() : 0.0;
}

template <typename IO, typename I>
void instance_fields(IO& io, I& i) {
    io.field(i.active), io.field(i.mask), io.field(i.custom_index), io.field(i.sbt_offset),
        io.field(i.flags);
    io.field(i.blas);
    for (auto& m : i.o2w) io.field(m);
    io.field(i.o2w_tol);
    for (auto& m : i.w2o) io.field(m);
    for (auto& m : i.w2o_tol) io.field(m);
    io.field(i.kappa), io.field(i.inv_norm);
}
constexpr size_t instance_bytes = 1 + 4 * 4 + 4 + 8 * (12 + 1 + 12 + 12 + 2);
template <typename IO, typename A>
void argument_fields(IO& io, A& a) {
    io.field(a.flags), io.field(a.cull_mask), io.field(a.sbt_offset), io.field(a.sbt_stride),
        io.field(a.miss_index);
    io.field(a.skip_triangles), io.field(a.skip_aabbs);
}
constexpr size_t argument_bytes = 5 * 4 + 2;
template <typename IO, typename T>
void tolerance_fields(IO& io, T& t) {
    io.field(t.k_pos), io.field(t.t_abs), io.field(t.bary_abs), io.field(t.face), io.field(t.strict);
}

}  // namespace

std::vector<std::byte> to_bytes(const ExpectedBatch& b) {
    size_t bound = 256 + b.batch.size() + b.rays.size() * ray_bytes_max +
                   b.candidates.size() * candidate_bytes_max + b.instances.size() * instance_bytes +
                   b.arguments.size() * argument_bytes;
    for (const auto& bl : b.blases) {
        bound += 8;
        for (const auto& g : bl.geometries) bound += 16 + g.inactive.size() * sizeof(uint32_t);
    }
    Writer w(bound);
    w.put(magic);
    w.put(ExpectedBatch::format_version);
    w.put(b.content_key.low), w.put(b.content_key.high);
    w.put_string(b.batch);
    w.put(b.ray_count);
    w.put(b.flags), w.put(b.cull_mask), w.put(b.pipeline_flags), w.put(b.launch_width),
        w.put(b.launch_height);
    w.put(b.miss_shader_count);
    tolerance_fields(w, b.tolerances);
    w.put(static_cast<uint64_t>(b.arguments.size()));
    for (const auto& a : b.arguments) argument_fields(w, a);
    w.put(static_cast<uint64_t>(b.rays.size()));
    uint64_t candidate_total = 0;
    for (const auto& r : b.rays) candidate_total += r.candidate_count;
    w.put(candidate_total);
    for (const auto& r : b.rays) {
        if (uint64_t{r.first_candidate} + r.candidate_count > b.candidates.size())
            throw std::logic_error("ExpectedBatch: candidate range out of bounds");
        write_ray(w, r);
        for (uint32_t k = r.first_candidate; k < r.first_candidate + r.candidate_count; ++k)
            write_candidate(w, b.candidates[k]);
    }
    w.put(static_cast<uint64_t>(b.instances.size()));
    for (const auto& i : b.instances) instance_fields(w, i);
    w.put(static_cast<uint64_t>(b.blases.size()));
    for (const auto& bl : b.blases) {
        w.put(static_cast<uint64_t>(bl.geometries.size()));
        for (const auto& g : bl.geometries) {
            w.put(g.is_aabb), w.put(g.primitive_count);
            w.put_vector(g.inactive);
        }
    }
    return w.finish();
}

ExpectedBatch from_bytes(std::span<const std::byte> bytes) {
    Reader r{bytes};
    if (r.get<uint32_t>() != magic)
        throw std::runtime_error("ExpectedBatch: not a reference cache (bad magic)");
    if (r.get<uint32_t>() != ExpectedBatch::format_version)
        throw std::runtime_error("ExpectedBatch: format version");
    ExpectedBatch b;
    b.content_key.low = r.get<uint64_t>();
    b.content_key.high = r.get<uint64_t>();
    b.batch = r.get_string();
    b.ray_count = r.get<uint64_t>();
    b.flags = r.get<uint32_t>(), b.cull_mask = r.get<uint32_t>(), b.pipeline_flags = r.get<uint32_t>();
    b.launch_width = r.get<uint32_t>(), b.launch_height = r.get<uint32_t>();
    b.miss_shader_count = r.get<uint32_t>();
    tolerance_fields(r, b.tolerances);
    const auto nargs = r.get<uint64_t>();
    if (nargs > bytes.size() / argument_bytes) throw std::runtime_error("ExpectedBatch: bad argument set count");
    b.arguments.resize(nargs);
    for (auto& a : b.arguments) argument_fields(r, a);
    const auto nrays = r.get<uint64_t>();
    const auto ncand = r.get<uint64_t>();
    if (nrays > bytes.size() / ray_bytes_min) throw std::runtime_error("ExpectedBatch: bad ray count");
    if (ncand > bytes.size() / candidate_bytes_min)
        throw std::runtime_error("ExpectedBatch: bad candidate count");
    b.rays.resize(nrays);
    b.candidates.resize(ncand);
    uint64_t next = 0;
    for (auto& ray : b.rays) {
        read_ray(r, ray);
        if (ray.arguments >= b.arguments.size()) throw std::runtime_error("ExpectedBatch: bad argument set");
        if (ray.candidate_count > ncand - next)
            throw std::runtime_error("ExpectedBatch: candidate range out of bounds");
        ray.first_candidate = static_cast<uint32_t>(next);
        for (uint32_t k = 0; k < ray.candidate_count; ++k) read_candidate(r, b.candidates[next + k]);
        next += ray.candidate_count;
    }
    if (next != ncand) throw std::runtime_error("ExpectedBatch: candidate count");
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
            g.is_aabb = r.get<uint8_t>(), g.primitive_count = r.get<uint32_t>();
            g.inactive = r.get_vector<uint32_t>();
        }
    }
    if (r.at != bytes.size()) throw std::runtime_error("ExpectedBatch: trailing bytes");
    return b;
}

namespace {
// A 64-bit content hash (not cryptographic: a cache key). Large blobs go through four independent
// xxHash64-style lanes of 8-byte words, so hashing a million rays costs a few milliseconds.
// The trace's inputs into one digest (io::Digester): each value's bytes, little-endian words.
class Hasher {
  public:
    template <typename T>
    void value(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        bytes(&v, sizeof v);
    }
    void bytes(const void* data, size_t n) { digester_.add_bytes({static_cast<const std::byte*>(data), n}); }
    void blob(const std::vector<std::byte>& v) { digester_.add_bytes(v); }
    io::Digest digest() const { return digester_.finish(); }

  private:
    io::Digester digester_;
};
}  // namespace

io::Digest content_key(const SceneState& state, const scene::RayBatch& batch, const TraceOptions& options) {
    Hasher f;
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
                f.value(g.aabbs.reports.size());
                for (const auto& list : g.aabbs.reports) {
                    f.value(list.size());
                    for (const auto& r : list)
                        f.value(r.t), f.value(r.hit_kind), f.value(r.after_any_hit.has_value()),
                            f.value(r.after_any_hit.value_or(model::AnyHitAction::accept));
                }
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
    if (batch.per_ray()) {
        f.value(batch.argument_sets.size());
        for (const auto& a : batch.argument_sets)
            f.value(a.flags), f.value(a.cull_mask), f.value(a.sbt_offset), f.value(a.sbt_stride), f.value(a.miss_index);
        f.bytes(batch.argument_of_ray.data(), batch.argument_of_ray.size() * sizeof(uint32_t));
    }
    const ResolvedTolerances t = resolve(options.tolerances);
    f.value(t.k_pos), f.value(t.t_abs), f.value(t.bary_abs), f.value(t.face), f.value(t.strict);
    f.value(options.sample.has_value());
    f.value(options.sample.value_or(0)), f.value(options.sample_seed);
    return f.digest();
}

}  // namespace asb::reference
