#include "scene/gltf_reader.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

// tinygltf is compiled here, without its image codecs (meshes only).
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

namespace asb::scene {
namespace {

constexpr int component_unsigned_byte = 5121;
constexpr int component_unsigned_short = 5123;
constexpr int component_unsigned_int = 5125;
constexpr int component_float = 5126;
constexpr int mode_triangles = 4;
constexpr int mode_triangle_strip = 5;
constexpr int mode_triangle_fan = 6;

using Matrix4 = std::array<double, 16>;  // column-major, as glTF writes it
constexpr Matrix4 identity4 = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

Matrix4 multiply(const Matrix4& a, const Matrix4& b) {
    Matrix4 r{};
    for (int column = 0; column < 4; ++column)
        for (int row = 0; row < 4; ++row) {
            double sum = 0;
            for (int k = 0; k < 4; ++k) sum += a[k * 4 + row] * b[column * 4 + k];
            r[column * 4 + row] = sum;
        }
    return r;
}

// T * R * S from translation, rotation quaternion (x, y, z, w) and scale.
Matrix4 trs_matrix(const std::vector<double>& t, const std::vector<double>& q, const std::vector<double>& s) {
    const double x = q.size() == 4 ? q[0] : 0, y = q.size() == 4 ? q[1] : 0, z = q.size() == 4 ? q[2] : 0,
                 w = q.size() == 4 ? q[3] : 1;
    const double sx = s.size() == 3 ? s[0] : 1, sy = s.size() == 3 ? s[1] : 1, sz = s.size() == 3 ? s[2] : 1;
    Matrix4 m = identity4;
    m[0] = (1 - 2 * (y * y + z * z)) * sx;
    m[1] = (2 * (x * y + z * w)) * sx;
    m[2] = (2 * (x * z - y * w)) * sx;
    m[4] = (2 * (x * y - z * w)) * sy;
    m[5] = (1 - 2 * (x * x + z * z)) * sy;
    m[6] = (2 * (y * z + x * w)) * sy;
    m[8] = (2 * (x * z + y * w)) * sz;
    m[9] = (2 * (y * z - x * w)) * sz;
    m[10] = (1 - 2 * (x * x + y * y)) * sz;
    if (t.size() == 3) {
        m[12] = t[0];
        m[13] = t[1];
        m[14] = t[2];
    }
    return m;
}

// A typed view of accessor data, after every bounds check.
struct AccessorView {
    const unsigned char* data = nullptr;
    size_t count = 0;
    size_t stride = 0;
    int component_type = 0;
    int components = 0;
};

struct Primitive {
    int mode = mode_triangles;
    AccessorView positions;
    std::optional<AccessorView> indices;
};
struct GltfMesh {
    std::string name;
    std::vector<Primitive> primitives;
};
struct GltfNode {
    Matrix4 local = identity4;
    std::vector<size_t> children;
    std::vector<size_t> meshes;
};
// Version-neutral content of a glTF file.
struct GltfContent {
    std::vector<GltfMesh> meshes;
    std::vector<GltfNode> nodes;
    std::vector<size_t> roots;
    bool has_nodes = false;
};

class Failure {
  public:
    Failure(std::string pointer, std::filesystem::path path)
        : pointer_(std::move(pointer)), path_(std::move(path)) {}
    [[noreturn]] void operator()(const std::string& message) const {
        throw SceneError{pointer_ + "/path", "glTF file '" + path_.string() + "': " + message};
    }
    const std::string& pointer() const { return pointer_; }

  private:
    std::string pointer_;
    std::filesystem::path path_;
};

AccessorView make_view(const Failure& fail, const std::vector<unsigned char>& buffer, size_t view_offset,
                       size_t view_length, size_t accessor_offset, size_t byte_stride, size_t count,
                       int component_type, int components) {
    size_t component_bytes = 0;
    switch (component_type) {
        case component_unsigned_byte:
            component_bytes = 1;
            break;
        case component_unsigned_short:
            component_bytes = 2;
            break;
        case component_unsigned_int:
        case component_float:
            component_bytes = 4;
            break;
        default:
            fail("unsupported accessor component type " + std::to_string(component_type));
    }
    const size_t element = component_bytes * static_cast<size_t>(components);
    const size_t stride = byte_stride == 0 ? element : byte_stride;
    if (view_offset > buffer.size() || view_length > buffer.size() - view_offset)
        fail("a buffer view lies outside its buffer");
    if (count > 0 &&
        (accessor_offset > view_length || stride * (count - 1) + element > view_length - accessor_offset))
        fail("an accessor lies outside its buffer view");
    return {buffer.data() + view_offset + accessor_offset, count, stride, component_type, components};
}

void bake(const Failure& fail, const GltfContent& content, const std::optional<std::string>& mesh_name,
          Mesh& out) {
    bool found = false;
    auto add_mesh = [&](size_t mesh_index, const Matrix4& world) {
        if (mesh_index >= content.meshes.size()) fail("a node refers to mesh " + std::to_string(mesh_index));
        const GltfMesh& mesh = content.meshes[mesh_index];
        if (mesh_name && mesh.name != *mesh_name) return;
        found = true;
        for (const Primitive& primitive : mesh.primitives) {
            if (primitive.mode != mode_triangles && primitive.mode != mode_triangle_strip &&
                primitive.mode != mode_triangle_fan)
                continue;
            const AccessorView& p = primitive.positions;
            if (p.component_type != component_float || p.components != 3)
                fail("POSITION accessors must be float VEC3 (mesh '" + mesh.name + "')");
            const auto base = static_cast<uint32_t>(out.positions.size());
            for (size_t v = 0; v < p.count; ++v) {
                float xyz[3];
                std::memcpy(xyz, p.data + v * p.stride, 12);
                Vec3 baked;
                for (int row = 0; row < 3; ++row)
                    baked[row] = static_cast<float>(world[row] * xyz[0] + world[4 + row] * xyz[1] +
                                                    world[8 + row] * xyz[2] + world[12 + row]);
                out.positions.push_back(baked);
            }
            std::vector<uint32_t> sequence;
            if (primitive.indices) {
                const AccessorView& ix = *primitive.indices;
                if (ix.components != 1 || ix.component_type == component_float)
                    fail("index accessors must be unsigned integer scalars (mesh '" + mesh.name + "')");
                sequence.reserve(ix.count);
                for (size_t k = 0; k < ix.count; ++k) {
                    const unsigned char* at = ix.data + k * ix.stride;
                    uint32_t value = 0;
                    if (ix.component_type == component_unsigned_byte) {
                        value = at[0];
                    } else if (ix.component_type == component_unsigned_short) {
                        uint16_t v16;
                        std::memcpy(&v16, at, 2);
                        value = v16;
                    } else {
                        std::memcpy(&value, at, 4);
                    }
                    if (value >= p.count) fail("an index addresses no vertex (mesh '" + mesh.name + "')");
                    sequence.push_back(value);
                }
            } else {
                sequence.resize(p.count);
                for (size_t k = 0; k < p.count; ++k) sequence[k] = static_cast<uint32_t>(k);
            }
            auto emit = [&](uint32_t a, uint32_t b, uint32_t c) {
                out.indices.insert(out.indices.end(), {base + a, base + b, base + c});
            };
            if (primitive.mode == mode_triangles) {
                for (size_t k = 0; k + 2 < sequence.size(); k += 3)
                    emit(sequence[k], sequence[k + 1], sequence[k + 2]);
            } else if (primitive.mode == mode_triangle_strip) {
                for (size_t k = 0; k + 2 < sequence.size(); ++k) {
                    if (k % 2 == 0)
                        emit(sequence[k], sequence[k + 1], sequence[k + 2]);
                    else
                        emit(sequence[k + 1], sequence[k], sequence[k + 2]);
                }
            } else {
                for (size_t k = 1; k + 1 < sequence.size(); ++k)
                    emit(sequence[0], sequence[k], sequence[k + 1]);
            }
        }
    };
    if (!content.has_nodes) {
        for (size_t m = 0; m < content.meshes.size(); ++m) add_mesh(m, identity4);
    } else {
        auto visit = [&](auto&& self, size_t node_index, const Matrix4& parent, int depth) -> void {
            if (node_index >= content.nodes.size())
                fail("a scene refers to node " + std::to_string(node_index));
            if (depth > 256) fail("the node hierarchy is deeper than 256 (a cycle?)");
            const GltfNode& node = content.nodes[node_index];
            const Matrix4 world = multiply(parent, node.local);
            for (const size_t m : node.meshes) add_mesh(m, world);
            for (const size_t child : node.children) self(self, child, world, depth + 1);
        };
        for (const size_t root : content.roots) visit(visit, root, identity4, 0);
    }
    if (mesh_name && !found) {
        std::string names;
        for (const auto& mesh : content.meshes) names += (names.empty() ? "'" : ", '") + mesh.name + "'";
        throw SceneError{fail.pointer() + "/mesh",
                         "glTF file has no mesh '" + *mesh_name + "' in its scene (meshes: " + names + ")"};
    }
}

// Parentless nodes, for files without a scene.
std::vector<size_t> parentless(const std::vector<GltfNode>& nodes) {
    std::vector<bool> is_child(nodes.size(), false);
    for (const auto& node : nodes)
        for (const size_t child : node.children)
            if (child < nodes.size()) is_child[child] = true;
    std::vector<size_t> roots;
    for (size_t n = 0; n < nodes.size(); ++n)
        if (!is_child[n]) roots.push_back(n);
    return roots;
}

// ---------------------------------------------------------------------------------------------
// glTF 2.0 through tinygltf

bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int,
                void*) {
    return true;
}

Mesh load_gltf2(const Failure& fail, const std::filesystem::path& path, const std::string& bytes, bool binary,
                const std::optional<std::string>& mesh_name) {
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(&skip_image, nullptr);
    tinygltf::Model model;
    std::string error, warning;
    const std::string base_dir = path.parent_path().string();
    const bool ok = binary ? loader.LoadBinaryFromMemory(&model, &error, &warning,
                                                         reinterpret_cast<const unsigned char*>(bytes.data()),
                                                         static_cast<unsigned>(bytes.size()), base_dir)
                           : loader.LoadASCIIFromString(&model, &error, &warning, bytes.data(),
                                                        static_cast<unsigned>(bytes.size()), base_dir);
    if (!ok) fail(error.empty() ? std::string("cannot be parsed") : error);

    auto view_of = [&](int accessor_index, int expected_components) {
        if (accessor_index < 0 || static_cast<size_t>(accessor_index) >= model.accessors.size())
            fail("accessor " + std::to_string(accessor_index) + " does not exist");
        const tinygltf::Accessor& accessor = model.accessors[static_cast<size_t>(accessor_index)];
        if (accessor.sparse.isSparse) fail("sparse accessors are not supported");
        if (accessor.bufferView < 0 || static_cast<size_t>(accessor.bufferView) >= model.bufferViews.size())
            fail("accessor " + std::to_string(accessor_index) + " has no buffer view");
        const tinygltf::BufferView& view = model.bufferViews[static_cast<size_t>(accessor.bufferView)];
        if (view.buffer < 0 || static_cast<size_t>(view.buffer) >= model.buffers.size())
            fail("a buffer view has no buffer");
        const int components = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(accessor.type));
        if (components != expected_components)
            fail("accessor " + std::to_string(accessor_index) + " has " + std::to_string(components) +
                 " components, expected " + std::to_string(expected_components));
        return make_view(fail, model.buffers[static_cast<size_t>(view.buffer)].data, view.byteOffset,
                         view.byteLength, accessor.byteOffset, view.byteStride, accessor.count,
                         accessor.componentType, components);
    };

    GltfContent content;
    for (const auto& mesh : model.meshes) {
        GltfMesh out{mesh.name, {}};
        for (const auto& primitive : mesh.primitives) {
            const int mode = primitive.mode < 0 ? mode_triangles : primitive.mode;
            if (mode != mode_triangles && mode != mode_triangle_strip && mode != mode_triangle_fan) continue;
            const auto position = primitive.attributes.find("POSITION");
            if (position == primitive.attributes.end()) continue;
            Primitive p;
            p.mode = mode;
            p.positions = view_of(position->second, 3);
            if (primitive.indices >= 0) p.indices = view_of(primitive.indices, 1);
            out.primitives.push_back(p);
        }
        content.meshes.push_back(std::move(out));
    }
    for (const auto& node : model.nodes) {
        GltfNode out;
        if (node.matrix.size() == 16)
            std::copy(node.matrix.begin(), node.matrix.end(), out.local.begin());
        else
            out.local = trs_matrix(node.translation, node.rotation, node.scale);
        for (const int child : node.children) out.children.push_back(static_cast<size_t>(child));
        if (node.mesh >= 0) out.meshes.push_back(static_cast<size_t>(node.mesh));
        content.nodes.push_back(std::move(out));
    }
    content.has_nodes = !content.nodes.empty();
    if (!model.scenes.empty()) {
        const size_t scene =
            model.defaultScene >= 0 && static_cast<size_t>(model.defaultScene) < model.scenes.size()
                ? static_cast<size_t>(model.defaultScene)
                : 0;
        for (const int node : model.scenes[scene].nodes) content.roots.push_back(static_cast<size_t>(node));
    } else {
        content.roots = parentless(content.nodes);
    }
    Mesh mesh;
    bake(fail, content, mesh_name, mesh);
    return mesh;
}

// ---------------------------------------------------------------------------------------------
// glTF 1.0 (objects keyed by id), read with nlohmann::json

std::vector<unsigned char> decode_base64(const Failure& fail, std::string_view text) {
    auto value_of = [](char c) -> int {
        if (c >= 'A' && c <= 'Z') return c - 'A';
        if (c >= 'a' && c <= 'z') return c - 'a' + 26;
        if (c >= '0' && c <= '9') return c - '0' + 52;
        if (c == '+' || c == '-') return 62;
        if (c == '/' || c == '_') return 63;
        return -1;
    };
    std::vector<unsigned char> out;
    out.reserve(text.size() * 3 / 4);
    uint32_t accumulator = 0;
    int bits = 0;
    for (const char c : text) {
        if (c == '=') break;
        const int value = value_of(c);
        if (value < 0) fail("invalid base64 in a data URI");
        accumulator = (accumulator << 6) | static_cast<uint32_t>(value);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out.push_back(static_cast<unsigned char>((accumulator >> bits) & 0xFFu));
        }
    }
    return out;
}

Mesh load_gltf1(const Failure& fail, const std::filesystem::path& path, const nlohmann::json& document,
                const std::optional<std::string>& mesh_name) {
    using nlohmann::json;
    const json empty_object = json::object();
    auto object = [&](const char* key) -> const json& {
        const auto found = document.find(key);
        if (found == document.end()) return empty_object;
        if (!found->is_object()) fail(std::string("'") + key + "' must be an object in glTF 1.0");
        return *found;
    };
    const json& buffers_json = object("buffers");
    const json& views_json = object("bufferViews");
    const json& accessors_json = object("accessors");
    const json& meshes_json = object("meshes");
    const json& nodes_json = object("nodes");
    const json& scenes_json = object("scenes");

    std::map<std::string, std::vector<unsigned char>> buffers;
    for (const auto& [id, buffer] : buffers_json.items()) {
        const std::string uri = buffer.value("uri", "");
        if (uri.rfind("data:", 0) == 0) {
            const size_t comma = uri.find(";base64,");
            if (comma == std::string::npos) fail("buffer '" + id + "' has a data URI that is not base64");
            buffers[id] = decode_base64(fail, std::string_view(uri).substr(comma + 8));
        } else {
            const std::filesystem::path file = path.parent_path() / uri;
            std::ifstream in(file, std::ios::binary);
            if (!in) fail("buffer '" + id + "' file '" + file.string() + "' cannot be read");
            buffers[id].assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        }
    }
    auto view_of = [&](const std::string& accessor_id, int expected_components) {
        if (!accessors_json.contains(accessor_id)) fail("accessor '" + accessor_id + "' does not exist");
        const json& accessor = accessors_json.at(accessor_id);
        const std::string view_id = accessor.value("bufferView", "");
        if (!views_json.contains(view_id)) fail("accessor '" + accessor_id + "' has no buffer view");
        const json& view = views_json.at(view_id);
        const std::string buffer_id = view.value("buffer", "");
        if (!buffers.contains(buffer_id)) fail("buffer view '" + view_id + "' has no buffer");
        const std::vector<unsigned char>& buffer = buffers.at(buffer_id);
        const std::string type = accessor.value("type", "");
        const int components = type == "SCALAR" ? 1
                               : type == "VEC2" ? 2
                               : type == "VEC3" ? 3
                               : type == "VEC4" ? 4
                                                : 0;
        if (components != expected_components)
            fail("accessor '" + accessor_id + "' has type '" + type + "', expected " +
                 (expected_components == 1 ? "SCALAR" : "VEC3"));
        const size_t view_offset = view.value("byteOffset", size_t{0});
        const size_t view_length =
            view.value("byteLength", buffer.size() - std::min(view_offset, buffer.size()));
        return make_view(fail, buffer, view_offset, view_length, accessor.value("byteOffset", size_t{0}),
                         accessor.value("byteStride", size_t{0}), accessor.value("count", size_t{0}),
                         accessor.value("componentType", 0), components);
    };

    GltfContent content;
    std::map<std::string, size_t> mesh_index, node_index;
    for (const auto& [id, mesh] : meshes_json.items()) {
        mesh_index[id] = content.meshes.size();
        GltfMesh out{mesh.value("name", id), {}};
        for (const json& primitive : mesh.value("primitives", json::array())) {
            const int mode = primitive.value("mode", mode_triangles);
            if (mode != mode_triangles && mode != mode_triangle_strip && mode != mode_triangle_fan) continue;
            const json attributes = primitive.value("attributes", json::object());
            if (!attributes.contains("POSITION")) continue;
            Primitive p;
            p.mode = mode;
            p.positions = view_of(attributes.at("POSITION").get<std::string>(), 3);
            if (primitive.contains("indices"))
                p.indices = view_of(primitive.at("indices").get<std::string>(), 1);
            out.primitives.push_back(p);
        }
        content.meshes.push_back(std::move(out));
    }
    for (const auto& [id, node] : nodes_json.items()) node_index[id] = node_index.size();
    content.nodes.resize(node_index.size());
    for (const auto& [id, node] : nodes_json.items()) {
        GltfNode& out = content.nodes[node_index.at(id)];
        if (node.contains("matrix")) {
            const auto values = node.at("matrix").get<std::vector<double>>();
            if (values.size() != 16) fail("node '" + id + "' has a matrix without 16 values");
            std::copy(values.begin(), values.end(), out.local.begin());
        } else {
            out.local = trs_matrix(node.value("translation", std::vector<double>{}),
                                   node.value("rotation", std::vector<double>{}),
                                   node.value("scale", std::vector<double>{}));
        }
        for (const auto& child : node.value("children", std::vector<std::string>{})) {
            if (!node_index.contains(child)) fail("node '" + id + "' has a missing child '" + child + "'");
            out.children.push_back(node_index.at(child));
        }
        for (const auto& mesh : node.value("meshes", std::vector<std::string>{})) {
            if (!mesh_index.contains(mesh)) fail("node '" + id + "' refers to a missing mesh '" + mesh + "'");
            out.meshes.push_back(mesh_index.at(mesh));
        }
    }
    content.has_nodes = !content.nodes.empty();
    std::string scene_id = document.value("scene", "");
    if (scene_id.empty() && !scenes_json.empty()) scene_id = scenes_json.begin().key();
    if (!scene_id.empty()) {
        if (!scenes_json.contains(scene_id)) fail("scene '" + scene_id + "' does not exist");
        for (const auto& node : scenes_json.at(scene_id).value("nodes", std::vector<std::string>{})) {
            if (!node_index.contains(node))
                fail("scene '" + scene_id + "' refers to a missing node '" + node + "'");
            content.roots.push_back(node_index.at(node));
        }
    } else {
        content.roots = parentless(content.nodes);
    }
    Mesh mesh;
    bake(fail, content, mesh_name, mesh);
    return mesh;
}

// The document of a .gltf file, or the JSON chunk of a .glb file (checked: magic, version 2).
nlohmann::json gltf_document(const Failure& fail, const std::string& bytes, bool binary) {
    std::string_view text = bytes;
    if (binary) {
        if (bytes.size() < 12 || bytes.compare(0, 4, "glTF") != 0)
            fail("not a binary glTF file (no 'glTF' magic)");
        uint32_t version = 0, chunk_length = 0, chunk_type = 0;
        std::memcpy(&version, bytes.data() + 4, 4);
        if (version != 2) fail("binary glTF version " + std::to_string(version) + " is not supported (2 is)");
        if (bytes.size() < 20) fail("the file ends before its JSON chunk");
        std::memcpy(&chunk_length, bytes.data() + 12, 4);
        std::memcpy(&chunk_type, bytes.data() + 16, 4);
        if (chunk_type != 0x4E4F534Au || chunk_length > bytes.size() - 20)
            fail("the first chunk is not a JSON chunk within the file");
        text = std::string_view(bytes).substr(20, chunk_length);
    }
    nlohmann::json document;
    try {
        document = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& error) {
        fail(std::string("invalid JSON: ") + error.what());
    }
    if (!document.is_object()) fail("the document is not a JSON object");
    return document;
}

// Compressed geometry (Draco, meshopt) is not decoded: such a file is refused by the extension's
// name before tinygltf reads its (compressed, so to tinygltf invalid) buffer views.
void refuse_compressed_geometry(const Failure& fail, const nlohmann::json& document) {
    for (const char* list : {"extensionsRequired", "extensionsUsed"}) {
        const auto found = document.find(list);
        if (found == document.end() || !found->is_array()) continue;
        for (const auto& extension : *found)
            if (extension == "KHR_draco_mesh_compression" || extension == "EXT_meshopt_compression" ||
                extension == "KHR_meshopt_compression")
                fail("uses the unsupported extension " + extension.get<std::string>() + " (in " + list +
                     "): compressed geometry is not decoded; store the file uncompressed");
    }
}

}  // namespace

Mesh load_gltf(const std::filesystem::path& path, const std::string& bytes, bool binary,
               const std::optional<std::string>& mesh_name, const std::string& pointer) {
    const Failure fail(pointer, path);
    const nlohmann::json document = gltf_document(fail, bytes, binary);
    refuse_compressed_geometry(fail, document);
    if (binary) return load_gltf2(fail, path, bytes, true, mesh_name);
    try {
        // glTF 1.0 files write the version as a string or a number, and key objects by id.
        std::string version = "2.0";
        if (const auto asset = document.find("asset"); asset != document.end() && asset->is_object()) {
            if (const auto v = asset->find("version"); v != asset->end())
                version = v->is_string() ? v->get<std::string>() : v->dump();
        }
        const auto meshes = document.find("meshes");
        const bool version1 = version.rfind("1", 0) == 0 || (meshes != document.end() && meshes->is_object());
        return version1 ? load_gltf1(fail, path, document, mesh_name)
                        : load_gltf2(fail, path, bytes, false, mesh_name);
    } catch (const nlohmann::json::exception& error) {
        fail(std::string("unexpected content: ") + error.what());
    }
}

std::vector<std::string> gltf_mesh_names(const std::filesystem::path& path, const std::string& bytes, bool binary,
                                         const std::string& pointer) {
    const Failure fail(pointer, path);
    const nlohmann::json document = gltf_document(fail, bytes, binary);
    std::vector<std::string> names;
    const auto meshes = document.find("meshes");
    if (meshes == document.end()) return names;
    // glTF 1.0 keys meshes by id (a mesh without a name is picked by its id), 2.0 lists them.
    for (const auto& [id, mesh] : meshes->items()) {
        if (!mesh.is_object()) continue;
        std::string name = mesh.value("name", meshes->is_object() ? id : std::string());
        if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(std::move(name));
    }
    return names;
}

}  // namespace asb::scene
