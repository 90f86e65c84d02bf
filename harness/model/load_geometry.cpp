// Geometries: triangles (inline, generated or from a mesh file) and AABBs, with the rules on
// their layout and data that need no other part of the case.
#include <cmath>
#include <limits>

#include "io/text_format.hpp"
#include "model/load_context.hpp"
#include "model/load_tables.hpp"

namespace asb::model::load {

namespace {

namespace fs = std::filesystem;
using io::format_number;
using io::quote_text;

// ---- reading ----

// Inline positions with optional indices; the index type follows from them unless given.
bool read_inline_triangles(const Source& s, const Value& v, bool explicit_index_type, TriangleGeometry& t) {
    InlineTriangles inline_data;
    bool ok = read_positions(s, v["positions"], inline_data.positions);
    if (v.has("indices")) {
        const Value iv = v["indices"];
        if (is_binary_reference(iv)) {
            if (!read_binary_indices(s, iv, inline_data.indices)) ok = false;
        } else if (!iv.array("indices (an array of integers)")) {
            ok = false;
        } else {
            for (std::size_t i = 0; i < iv.size(); ++i) {
                if (auto index = iv[i].u32("an index"))
                    inline_data.indices.push_back(*index);
                else
                    ok = false;
            }
        }
        if (explicit_index_type && t.index_type == IndexType::none) {
            v.fail_at("/index_type", "index_type \"none\" cannot be used with \"indices\"");
            ok = false;
        }
    } else if (!explicit_index_type) {
        t.index_type = IndexType::none;
    } else if (t.index_type != IndexType::none) {
        v.fail_at("/index_type",
                  "index_type " + quote_text(v.json()["index_type"].get<std::string>()) +
                      " needs \"indices\" (inline positions without indices are index_type \"none\")");
        ok = false;
    }
    t.source = std::move(inline_data);
    return ok;
}

std::optional<MeshFile> read_mesh(const CaseBuilder& b, const Source& s, const Value& v) {
    if (!check_object(v, "mesh", "a mesh reference")) return std::nullopt;
    MeshFile mesh;
    if (!v.has("path")) {
        v.fail("a mesh reference needs \"path\"");
        return std::nullopt;
    }
    auto path = v["path"].string("the mesh file path");
    if (!path) return std::nullopt;
    if (path->empty()) {
        v["path"].fail("the mesh file path must not be empty");
        return std::nullopt;
    }
    // Paths are stored relative to the case file's folder, so one written in an included
    // file keeps pointing at the same file.
    fs::path resolved(*path);
    if (resolved.is_relative() && !b.sources.empty() && &s != b.sources.front().get()) {
        resolved = ((s.dir / resolved).lexically_normal()).lexically_relative(b.sources.front()->dir);
    }
    mesh.path = resolved.generic_string();
    if (v.has("mesh")) {
        auto name = v["mesh"].string("the mesh name in the file");
        if (!name) return std::nullopt;
        mesh.mesh_name = *name;
    }
    if (v.has("optional")) {
        auto optional = v["optional"].boolean("optional");
        if (!optional) return std::nullopt;
        mesh.optional = *optional;
    }
    return mesh;
}

bool read_range(const Value& v, bool is_aabbs, RangeInfo& range) {
    if (!check_object(v, is_aabbs ? "aabb_range" : "triangle_range", "a build range")) return false;
    bool ok = true;
    if (v.has("primitive_count")) {
        if (auto c = v["primitive_count"].u32("primitive_count"))
            range.primitive_count = *c;
        else
            ok = false;
    }
    if (v.has("primitive_offset")) {
        if (auto o = v["primitive_offset"].u32("primitive_offset"))
            range.primitive_offset = *o;
        else
            ok = false;
    }
    if (!is_aabbs && v.has("first_vertex")) {
        if (auto f = v["first_vertex"].u32("first_vertex"))
            range.first_vertex = *f;
        else
            ok = false;
    }
    if (!is_aabbs && v.has("transform_offset")) {
        if (auto o = v["transform_offset"].u32("transform_offset"))
            range.transform_offset = *o;
        else
            ok = false;
    }
    return ok;
}

// Exactly one of "positions", "generator" and "mesh"; false after reporting otherwise.
bool check_triangle_source(const Value& v, bool& ok) {
    int sources = 0;
    for (const char* key : {"positions", "generator", "mesh"}) {
        if (!v.has(key)) continue;
        if (++sources == 2) {
            v[key].fail_at_key(
                "a triangle geometry takes exactly one of \"positions\", \"generator\" and \"mesh\"");
            ok = false;
        }
    }
    if (sources == 0) {
        v.fail("a triangle geometry needs one of \"positions\", \"generator\" or \"mesh\"");
        return false;
    }
    return true;
}

// The triangle layout: vertex format and stride, transform, order.
bool read_triangle_layout(const Value& v, TriangleGeometry& t) {
    bool ok = true;
    if (v.has("vertex_format")) {
        if (auto f = v["vertex_format"].enumerator("vertex format", vertex_format_names))
            t.vertex_format = static_cast<VertexFormat>(*f);
        else
            ok = false;
    }
    if (v.has("vertex_stride")) {
        if (auto stride = v["vertex_stride"].u32("vertex_stride"))
            t.vertex_stride = *stride;
        else
            ok = false;
    }
    if (v.has("padding_byte")) {
        if (auto byte = v["padding_byte"].u32("padding_byte", 0, 255, "one byte"))
            t.padding_byte = static_cast<uint8_t>(*byte);
        else
            ok = false;
    }
    if (v.has("transform")) {
        if (auto m = read_transform(v["transform"], false))
            t.transform = *m;
        else
            ok = false;
    }
    if (v.has("order")) {
        if (auto o = v["order"].enumerator("primitive order", order_names))
            t.order = static_cast<PrimitiveOrder>(*o);
        else
            ok = false;
    }
    if (v.has("order_seed")) {
        if (auto seed =
                v["order_seed"].unsigned_integer("order_seed", 0, std::numeric_limits<uint64_t>::max()))
            t.order_seed = *seed;
        else
            ok = false;
    }
    return ok;
}

bool read_triangle_geometry(const CaseBuilder& b, const Source& s, const Value& v, Geometry& g) {
    TriangleGeometry t;
    bool ok = true;
    if (!check_triangle_source(v, ok)) return false;
    if (v.has("indices") && !v.has("positions")) {
        v["indices"].fail_at_key("\"indices\" go with inline \"positions\"");
        ok = false;
    }
    bool explicit_index_type = false;
    if (v.has("index_type")) {
        if (auto it = v["index_type"].enumerator("index type", index_type_names)) {
            t.index_type = static_cast<IndexType>(*it);
            explicit_index_type = true;
        } else {
            ok = false;
        }
    }
    if (v.has("positions")) {
        if (!read_inline_triangles(s, v, explicit_index_type, t)) ok = false;
    } else if (v.has("generator")) {
        if (auto call = read_generator(v["generator"], GeneratorUse::triangles))
            t.source = std::move(*call);
        else
            ok = false;
    } else if (v.has("mesh")) {
        if (auto mesh = read_mesh(b, s, v["mesh"]))
            t.source = std::move(*mesh);
        else
            ok = false;
    }
    if (!read_triangle_layout(v, t)) ok = false;
    if (v.has("range") && !read_range(v["range"], false, g.range)) ok = false;
    g.data = std::move(t);
    return ok;
}

bool read_aabb_geometry(const Value& v, Geometry& g) {
    AabbGeometry a;
    bool ok = true;
    if (v.has("boxes") && v.has("generator")) {
        v["generator"].fail_at_key("an AABB geometry takes exactly one of \"boxes\" and \"generator\"");
        ok = false;
    } else if (!v.has("boxes") && !v.has("generator")) {
        v.fail("an AABB geometry needs \"boxes\" or \"generator\"");
        return false;
    }
    if (v.has("boxes")) {
        const Value bv = v["boxes"];
        std::vector<Aabb> boxes;
        if (!bv.array("boxes (an array of [minX, minY, minZ, maxX, maxY, maxZ])")) {
            ok = false;
        } else {
            for (std::size_t i = 0; i < bv.size(); ++i) {
                if (auto box =
                        bv[i].floats<6>("a box [minX, minY, minZ, maxX, maxY, maxZ]", NonFinite::spelled))
                    boxes.push_back(Aabb{*box});
                else
                    ok = false;
            }
        }
        a.source = std::move(boxes);
    } else if (v.has("generator")) {
        if (auto call = read_generator(v["generator"], GeneratorUse::aabbs))
            a.source = std::move(*call);
        else
            ok = false;
    }
    if (v.has("shape")) {
        if (auto shape = v["shape"].enumerator("AABB shape", shape_names))
            a.shape = static_cast<AabbShape>(*shape);
        else
            ok = false;
    }
    if (v.has("stride")) {
        if (auto stride = v["stride"].u32("stride"))
            a.stride = *stride;
        else
            ok = false;
    }
    if (v.has("reports")) {
        if (!v.has("shape")) a.shape = AabbShape::reports;
        if (!read_reports(v["reports"], a)) ok = false;
    }
    if (v.has("range") && !read_range(v["range"], true, g.range)) ok = false;
    g.data = std::move(a);
    return ok;
}

// ---- per-geometry rules that need no other part of the case ----

void check_boxes(const Origin& o, const AabbGeometry& a, const std::vector<Aabb>& boxes, const RangeInfo& r) {
    static constexpr const char* axis[] = {"x", "y", "z"};
    for (std::size_t i = 0; i < boxes.size(); ++i) {
        const auto& box = boxes[i].min_max;
        if (std::isnan(box[0])) continue;  // inactive
        const std::string box_ptr = "/boxes/" + std::to_string(i);
        bool has_nan = false;
        for (std::size_t k = 1; k < 6; ++k)
            if (std::isnan(box[k])) {
                o.fail(box_ptr + "/" + std::to_string(k),
                       "NaN is only allowed as minX (it makes the box inactive); with minX not NaN "
                       "a NaN component is undefined");
                has_nan = true;
            }
        if (has_nan) continue;
        for (std::size_t k = 0; k < 3; ++k)
            if (box[k] > box[k + 3])
                o.fail(box_ptr, std::string("inverted box: min ") + axis[k] + " " + format_number(box[k]) +
                                    " > max " + axis[k] + " " + format_number(box[k + 3]));
    }
    if (a.stride >= 24 && a.stride % 8 == 0 && r.primitive_offset % 8 == 0) {
        const uint64_t available = uint64_t{a.stride} * boxes.size();
        const uint64_t count = r.primitive_count.value_or(
            r.primitive_offset <= available ? (available - r.primitive_offset) / a.stride : 0);
        if (r.primitive_offset > available ||
            uint64_t{r.primitive_offset} + uint64_t{a.stride} * count > available)
            o.fail("/range", "the range reads " + std::to_string(count) + " boxes from byte " +
                                 std::to_string(r.primitive_offset) + " but the data holds " +
                                 std::to_string(boxes.size()) + " boxes of stride " +
                                 std::to_string(a.stride));
    }
}

void check_aabb_geometry(const Origin& o, const AabbGeometry& a, const RangeInfo& r) {
    if (a.stride < 24 || a.stride % 8 != 0)
        o.fail("/stride",
               "stride must be a multiple of 8 and at least 24 (the size of VkAabbPositionsKHR), found " +
                   std::to_string(a.stride));
    if (r.primitive_offset % 8 != 0)
        o.fail("/range/primitive_offset",
               "primitive_offset of AABB geometry must be a multiple of 8, found " +
                   std::to_string(r.primitive_offset));
    if (const auto* boxes = std::get_if<std::vector<Aabb>>(&a.source)) check_boxes(o, a, *boxes, r);
    check_reports(o, a);
}

// Stride, offsets and transform; false when the layout is too wrong to check the data's extent.
bool check_triangle_layout(const Origin& o, const TriangleGeometry& t, const RangeInfo& r) {
    const VertexFormatInfo& format = vertex_format_info(t.vertex_format);
    const bool indexed = t.index_type != IndexType::none;
    const uint32_t index_size = t.index_type == IndexType::uint16 ? 2 : 4;
    bool layout_ok = true;
    if (t.vertex_stride != 0) {
        if (t.vertex_stride < format.size) {
            o.fail("/vertex_stride", "vertex_stride " + std::to_string(t.vertex_stride) +
                                         " is smaller than the " + std::to_string(format.size) +
                                         " bytes of " + std::string(format.name));
            layout_ok = false;
        } else if (t.vertex_stride % format.component_size != 0) {
            o.fail("/vertex_stride", "vertex_stride " + std::to_string(t.vertex_stride) +
                                         " must be a multiple of the " +
                                         std::to_string(format.component_size) + "-byte component size of " +
                                         std::string(format.name));
            layout_ok = false;
        }
    }
    const uint32_t alignment = indexed ? index_size : format.component_size;
    if (r.primitive_offset % alignment != 0) {
        o.fail("/range/primitive_offset",
               "primitive_offset " + std::to_string(r.primitive_offset) + " must be a multiple of " +
                   std::to_string(alignment) +
                   (indexed ? " (the index size)"
                            : " (the vertex component size; the geometry is not indexed)"));
        layout_ok = false;
    }
    if (r.transform_offset % 16 != 0) {
        o.fail("/range/transform_offset",
               "transform_offset must be a multiple of 16, found " + std::to_string(r.transform_offset));
        layout_ok = false;
    }
    if (r.transform_offset != 0 && !t.transform) {
        o.fail("/range/transform_offset", "transform_offset is set but the geometry has no \"transform\"");
        layout_ok = false;
    }
    if (t.transform) {
        if (auto problem = transform_problem(*t.transform); !problem.empty())
            o.fail("/transform", "the geometry transform " + problem);
    }
    return layout_ok;
}

void check_indices(const Origin& o, const TriangleGeometry& t, const InlineTriangles& data,
                   const RangeInfo& r, bool layout_ok) {
    const uint64_t vertex_count = data.positions.size();
    const uint32_t index_size = t.index_type == IndexType::uint16 ? 2 : 4;
    const uint64_t limit = t.index_type == IndexType::uint16 ? std::numeric_limits<uint16_t>::max()
                                                             : std::numeric_limits<uint32_t>::max();
    for (std::size_t i = 0; i < data.indices.size(); ++i) {
        const uint64_t index = data.indices[i];
        const std::string index_ptr = "/indices/" + std::to_string(i);
        if (index > limit) {
            o.fail(index_ptr, "index " + std::to_string(index) + " does not fit index_type uint16");
        } else if (index + r.first_vertex >= vertex_count) {
            o.fail(index_ptr,
                   "index " + std::to_string(index) +
                       (r.first_vertex ? " + first_vertex " + std::to_string(r.first_vertex) : "") +
                       " is past the " + std::to_string(vertex_count) + " vertices");
        }
    }
    if (!layout_ok) return;
    const uint64_t first_index = r.primitive_offset / index_size;
    const uint64_t available = data.indices.size() > first_index ? data.indices.size() - first_index : 0;
    if (!r.primitive_count && available % 3 != 0) {
        o.fail("/indices",
               std::to_string(available) + " indices" +
                   (first_index ? " after primitive_offset" : std::string()) +
                   " are not a whole number of triangles (give range.primitive_count to use fewer)");
        return;
    }
    const uint64_t count = r.primitive_count.value_or(available / 3);
    if (first_index > data.indices.size() || 3 * count > available)
        o.fail("/range", "the range reads " + std::to_string(3 * count) + " indices from index " +
                             std::to_string(first_index) + " but there are " +
                             std::to_string(data.indices.size()));
}

void check_vertex_range(const Origin& o, const TriangleGeometry& t, const InlineTriangles& data,
                        const RangeInfo& r) {
    const VertexFormatInfo& format = vertex_format_info(t.vertex_format);
    const uint64_t vertex_count = data.positions.size();
    const uint64_t stride = t.vertex_stride ? t.vertex_stride : format.size;
    const uint64_t available = stride * vertex_count;
    const uint64_t start = uint64_t{r.primitive_offset} + stride * r.first_vertex;
    const uint64_t remaining_vertices = start <= available ? (available - start) / stride : 0;
    if (!r.primitive_count && remaining_vertices % 3 != 0) {
        o.fail("/positions", std::to_string(remaining_vertices) +
                                 " vertices (not indexed) are not a whole number of triangles (give "
                                 "range.primitive_count to use fewer)");
        return;
    }
    const uint64_t count = r.primitive_count.value_or(remaining_vertices / 3);
    if (start > available || start + stride * 3 * count > available)
        o.fail("/range", "the range reads " + std::to_string(3 * count) + " vertices from byte " +
                             std::to_string(start) + " but the " + std::to_string(vertex_count) +
                             " positions end at byte " + std::to_string(available));
}

void check_triangle_geometry(const Origin& o, const TriangleGeometry& t, const RangeInfo& r) {
    const bool layout_ok = check_triangle_layout(o, t, r);
    const auto* data = std::get_if<InlineTriangles>(&t.source);
    if (data == nullptr) return;
    for (std::size_t i = 0; i < data->positions.size(); ++i) {
        const auto& p = data->positions[i];
        if (!std::isnan(p[0]) && (std::isnan(p[1]) || std::isnan(p[2])))
            o.fail("/positions/" + std::to_string(i) + (std::isnan(p[1]) ? "/1" : "/2"),
                   "NaN in y or z of a vertex whose x is not NaN is undefined (only x = NaN makes a "
                   "primitive inactive)");
    }
    if (t.index_type != IndexType::none)
        check_indices(o, t, *data, r, layout_ok);
    else if (layout_ok)
        check_vertex_range(o, t, *data, r);
}

}  // namespace

void read_geometry(CaseBuilder& b, const Source& s, const Value& v) {
    if (!v.object("a geometry")) return;
    Origin origin{&s, v.pointer(), true};
    Geometry g;
    if (!v.has("name")) {
        v.fail("a geometry needs \"name\"");
        origin.valid = false;
    } else if (auto name = read_name(v["name"], "the geometry name")) {
        g.name = *name;
    } else {
        origin.valid = false;
    }
    bool is_aabbs = v.has("boxes");
    if (v.has("type")) {
        if (auto type = v["type"].enumerator("geometry type", geometry_type_names))
            is_aabbs = *type == 1;
        else
            origin.valid = false;
    }
    const char* kind = is_aabbs ? "aabb_geometry" : "triangle_geometry";
    check_object(v, kind, is_aabbs ? "an AABB geometry" : "a triangle geometry");
    if (v.has("flags")) {
        if (auto bits = v["flags"].flag_bits("geometry flag", geometry_flag_names))
            g.flags = *bits;
        else
            origin.valid = false;
    }
    const bool ok = is_aabbs ? read_aabb_geometry(v, g) : read_triangle_geometry(b, s, v, g);
    if (!ok) origin.valid = false;
    if (origin.valid) {
        if (const auto* a = std::get_if<AabbGeometry>(&g.data))
            check_aabb_geometry(origin, *a, g.range);
        else
            check_triangle_geometry(origin, std::get<TriangleGeometry>(g.data), g.range);
    }
    if (g.name.empty()) return;  // no name: nothing can refer to it
    b.result.geometries.push_back(std::move(g));
    b.geometry_origins.push_back(origin);
}

}  // namespace asb::model::load
