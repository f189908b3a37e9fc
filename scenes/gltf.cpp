#include "scenes/gltf.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <string_view>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "scenes/gltf_accessor.h"
#include "scenes/gltf_image.h"
#include "scenes/gltf_io.h"
#include "scenes/gltf_validate.h"

namespace raster {

namespace {

namespace fs = std::filesystem;

using gltf::fail;
using gltf::Problem;

constexpr size_t kMaxTriangles = size_t(1) << 23;

// ---------------------------------------------------------------------------
// Parsing: our own checks of the container and the raw JSON (gltf_validate),
// the external files read through the sandbox (gltf_io), then tinygltf.

// Keeps an external or data-URI image's encoded bytes for decoding later;
// images in buffer views are decoded later too, after their view is checked
// against its buffer (tinygltf does not check the view's length).
bool keep_encoded_image(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                        const unsigned char* bytes, int size, void*) {
    if (image->bufferView < 0 && bytes && size > 0) image->image.assign(bytes, bytes + size);
    image->width = image->height = 0;  // marks "still encoded"
    return true;
}

// tinygltf's messages, on one line (the caller escapes what else they hold).
std::string one_line(std::string text) {
    for (char& c : text)
        if (c == '\n' || c == '\r') c = ' ';
    while (!text.empty() && text.back() == ' ') text.pop_back();
    size_t start = text.find_first_not_of(' ');
    return start == std::string::npos ? std::string() : text.substr(start);
}

// The JSON text of a .gltf, or of a GLB's JSON chunk (after checking the container).
std::string_view json_text(const uint8_t* bytes, size_t size, bool binary, size_t& glb_length,
                           std::vector<std::string>& warnings) {
    const char* text = reinterpret_cast<const char*>(bytes);
    if (!binary) return {text, size};
    glb_length = gltf::check_glb(bytes, size, warnings);
    return {text + 20, gltf::le32(bytes + 12)};
}

tinygltf::Model parse_model(const uint8_t* bytes, size_t size, bool binary, gltf::FileSandbox& sandbox,
                            std::vector<std::string>& warnings) {
    size_t glb_length = 0;
    std::string_view text = json_text(bytes, size, binary, glb_length, warnings);
    gltf::check_json_depth(text.data(), text.size());
    {
        const nlohmann::json root = gltf::parse_json(text.data(), text.size());
        gltf::validate_json(root, warnings);
        for (const gltf::ExternalUri& u : gltf::external_uris(root))
            sandbox.admit(u.what, u.uri, u.buffer ? gltf::UriUse::Buffer : gltf::UriUse::Image);
    }  // the JSON tree is freed before tinygltf builds its own
    tinygltf::TinyGLTF parser;
    parser.SetFsCallbacks(sandbox.callbacks());
    parser.SetImageLoader(&keep_encoded_image, nullptr);
    const std::string base = sandbox.base_dir();
    tinygltf::Model model;
    std::string err, warn;
    bool ok = binary ? parser.LoadBinaryFromMemory(&model, &err, &warn, bytes, static_cast<unsigned>(glb_length), base)
                     : parser.LoadASCIIFromString(&model, &err, &warn, text.data(), static_cast<unsigned>(size), base);
    if (!ok) fail("tinygltf could not read the file: " + (err.empty() ? std::string("no reason given") : one_line(err)));
    return model;
}

// ---------------------------------------------------------------------------
// Transforms.

// SPEC: glTF (x, y, z) -> renderer (x, -y, -z).
glm::dvec3 axis_map(glm::dvec3 v) { return {v.x, -v.y, -v.z}; }
glm::vec3 axis_map(glm::vec3 v) { return {v.x, -v.y, -v.z}; }

bool all_finite(const std::vector<double>& values) {
    return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

glm::dmat4 local_matrix(const tinygltf::Node& node, int index) {
    const std::string who = "node " + std::to_string(index);
    if (!all_finite(node.matrix) || !all_finite(node.translation) || !all_finite(node.rotation) ||
        !all_finite(node.scale))
        fail(who + ": NaN or infinite transform");
    if (!node.matrix.empty()) {
        if (node.matrix.size() != 16) fail(who + ": matrix has " + std::to_string(node.matrix.size()) + " values (expected 16)");
        return glm::make_mat4(node.matrix.data());  // both column-major
    }
    glm::dmat4 m(1.0);
    if (!node.translation.empty()) {
        if (node.translation.size() != 3) fail(who + ": translation needs 3 values");
        m = glm::translate(m, glm::make_vec3(node.translation.data()));
    }
    if (!node.rotation.empty()) {
        if (node.rotation.size() != 4) fail(who + ": rotation needs 4 values");
        const auto& r = node.rotation;  // glTF: x, y, z, w
        glm::dquat q(r[3], r[0], r[1], r[2]);
        // Scaled by its largest component first: the length of (1e300, 0, 0, 1)
        // overflows to inf, and q / inf is the zero quaternion, i.e. the identity.
        double largest = std::max({std::abs(r[0]), std::abs(r[1]), std::abs(r[2]), std::abs(r[3])});
        if (!(largest > 0.0)) fail(who + ": rotation quaternion is zero");
        q = q / largest;
        m = m * glm::mat4_cast(q / glm::length(q));  // glTF asks for unit quaternions; forgive rounding
    }
    if (!node.scale.empty()) {
        if (node.scale.size() != 3) fail(who + ": scale needs 3 values");
        m = glm::scale(m, glm::make_vec3(node.scale.data()));
    }
    return m;
}

// ---------------------------------------------------------------------------
// Scene building.

struct CameraNode {
    int node = -1;
    int camera = -1;
    glm::dmat4 world{1.0};
};

// Where a primitive's vertices end up: positions in renderer world, normals
// (if the mesh has them) unit in renderer world.
struct Vertices {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;  // empty, or one per position; zero where unusable
    std::vector<glm::vec3> colors;   // empty, or one per position
    std::vector<float> color_alphas;  // COLOR_0.a: empty (VEC3 or no COLOR_0), or one per position
    std::vector<glm::vec2> uvs;      // empty, or one per position
    std::vector<glm::vec2> emissive_uvs;  // the emissive texture's set: empty, or one per position
};

// Triangles as vertex index triples, from any of the three triangle modes.
std::vector<std::array<uint32_t, 3>> assemble(int mode, const std::vector<uint32_t>& corners) {
    std::vector<std::array<uint32_t, 3>> out;
    const size_t n = corners.size();
    if (mode == TINYGLTF_MODE_TRIANGLES) {
        for (size_t i = 0; i + 2 < n; i += 3) out.push_back({corners[i], corners[i + 1], corners[i + 2]});
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        // glTF 2.0: p_i = {v_i, v_{i+(1+i%2)}, v_{i+(2-i%2)}}, keeping every triangle's winding.
        for (size_t i = 0; i + 2 < n; ++i)
            out.push_back({corners[i], corners[i + 1 + i % 2], corners[i + 2 - i % 2]});
    } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
        // glTF 2.0: p_i = {v_{i+1}, v_{i+2}, v_0}.
        for (size_t i = 0; i + 2 < n; ++i) out.push_back({corners[i + 1], corners[i + 2], corners[0]});
    }
    return out;
}

const char* mode_label(int mode) {
    switch (mode) {
        case TINYGLTF_MODE_POINTS: return "POINTS";
        case TINYGLTF_MODE_LINE: return "LINES";
        case TINYGLTF_MODE_LINE_LOOP: return "LINE_LOOP";
        case TINYGLTF_MODE_LINE_STRIP: return "LINE_STRIP";
    }
    return "unknown";
}

// Unit-length to float precision already: kept bit for bit (so exported
// scenes come back exactly); anything else is renormalised.
glm::vec3 renormalised(glm::dvec3 n) {
    double length2 = glm::dot(n, n);
    if (!(length2 > 0.0) || !std::isfinite(length2)) return glm::vec3(0.0f);
    glm::vec3 as_float(n);
    if (std::abs(length2 - 1.0) <= 1e-6) return as_float;
    return glm::vec3(n / std::sqrt(length2));
}

// KHR_texture_transform of a texture reference, and the TEXCOORD set it reads.
struct UvTransform {
    int tex_coord = 0;  // -1: the texture is unusable
    glm::dvec2 offset{0.0}, scale{1.0};
    double rotation = 0.0;
    glm::vec2 apply(glm::vec2 uv) const;
};

// Where a material's base colour comes from (SPEC.md "Textures, materials").
struct BaseColor {
    glm::vec3 factor{1.0f};
    float alpha = 1.0f;          // the factor's alpha
    float alpha_cutoff = -1.0f;  // MASK's cutoff; -1 when the material is not MASK
    int texture = -1;  // glTF texture index
    UvTransform uv;
};

// A material's emission (SPEC.md "Emissive"): emissiveFactor x
// KHR_materials_emissive_strength, and the emissive texture.
struct Emission {
    glm::vec3 factor{0.0f};  // already times the strength
    int texture = -1;        // glTF texture index
    UvTransform uv;
};

class SceneBuilder {
public:
    SceneBuilder(const tinygltf::Model& model, std::vector<std::string>& warnings)
        : model_(model), warnings_(warnings) {}

    void add_scene(const SceneOptions& options);
    Scene& scene() { return scene_; }
    std::vector<CameraNode>& cameras() { return cameras_; }

private:
    std::vector<int> root_nodes(const SceneOptions& options) const;
    void walk(const std::vector<int>& roots);
    void add_mesh(int mesh_index, const glm::dmat4& world);
    void add_primitive(const tinygltf::Primitive& primitive, const std::string& who,
                       const glm::dmat4& world);
    Vertices transform_vertices(const tinygltf::Primitive& primitive, const std::string& who,
                                const glm::dmat4& world, int uv_set, int emissive_uv_set);
    std::vector<glm::vec2> read_uvs(const tinygltf::Primitive& primitive, const std::string& who, int uv_set,
                                    size_t count, const char* purpose);
    bool finite_after(const UvTransform& transform, const std::vector<glm::vec2>& uvs, const std::string& who,
                      const char* purpose);
    void check_triangle_budget(const tinygltf::Primitive& primitive, int mode) const;
    int texture_slot(int texture_index);
    BaseColor base_color(const tinygltf::Material& material, const std::string& who);
    Emission emission(const tinygltf::Material& material, const std::string& who);
    void alpha_mode(const tinygltf::Material& material, const std::string& who, BaseColor& out);
    UvTransform uv_transform(int tex_coord, const tinygltf::ExtensionMap& extensions, const std::string& who);
    void warn(const std::string& message) { warnings_.push_back(message); }

    const tinygltf::Model& model_;
    std::vector<std::string>& warnings_;
    Scene scene_;
    std::vector<CameraNode> cameras_;
    std::map<int, int> texture_slots_;  // glTF texture -> Scene::textures index, -1 unusable
    // (image, sampler) -> Scene::textures index: glTF textures that name the
    // same image and sampler share one decoded chain (CesiumMilkTruck's two).
    std::map<std::pair<int, int>, int> image_slots_;
    bool warned_blend_ = false;
    uint64_t scene_texels_ = 0;  // level-0 texels decoded so far, <= gltf::kMaxSceneTexels
    // SceneOptions::textures: false leaves every texture out unread (its
    // image never decoded), as if the file named none.
    bool textures_ = true;
};

std::vector<int> SceneBuilder::root_nodes(const SceneOptions& options) const {
    const int scenes = static_cast<int>(model_.scenes.size());
    int chosen = options.gltf_scene;
    if (chosen >= 0) {
        if (chosen >= scenes)
            fail("--gltf-scene " + std::to_string(chosen) + ": the file has " + std::to_string(scenes) + " scenes");
    } else if (model_.defaultScene >= 0) {
        if (model_.defaultScene >= scenes)
            fail("default scene " + std::to_string(model_.defaultScene) + " does not exist");
        chosen = model_.defaultScene;
    } else if (scenes > 0) {
        chosen = 0;
    }
    if (chosen >= 0) return model_.scenes[static_cast<size_t>(chosen)].nodes;
    // No scenes at all: every node that is nobody's child is a root.
    std::vector<bool> is_child(model_.nodes.size(), false);
    for (const tinygltf::Node& node : model_.nodes)
        for (int child : node.children)
            if (child >= 0 && static_cast<size_t>(child) < is_child.size()) is_child[static_cast<size_t>(child)] = true;
    std::vector<int> roots;
    for (size_t i = 0; i < is_child.size(); ++i)
        if (!is_child[i]) roots.push_back(static_cast<int>(i));
    return roots;
}

void SceneBuilder::add_scene(const SceneOptions& options) {
    textures_ = options.textures;
    walk(root_nodes(options));
    std::sort(cameras_.begin(), cameras_.end(),
              [](const CameraNode& a, const CameraNode& b) { return a.node < b.node; });
}

// Depth first with an explicit stack (hierarchies can be deep); glTF nodes
// form disjoint trees, so a node met twice is a cycle or a second parent.
void SceneBuilder::walk(const std::vector<int>& roots) {
    enum : uint8_t { kUnseen, kOnPath, kDone };
    std::vector<uint8_t> state(model_.nodes.size(), kUnseen);
    struct Frame {
        int node;
        glm::dmat4 world;
        size_t next_child = 0;
    };
    std::vector<Frame> stack;
    auto enter = [&](int index, const glm::dmat4& parent) {
        if (index < 0 || static_cast<size_t>(index) >= model_.nodes.size())
            fail("node " + std::to_string(index) + " does not exist");
        uint8_t& s = state[static_cast<size_t>(index)];
        if (s == kOnPath) fail("node cycle: node " + std::to_string(index) + " is its own ancestor");
        if (s == kDone) fail("node " + std::to_string(index) + " appears twice in the scene (more than one parent)");
        s = kOnPath;
        const tinygltf::Node& node = model_.nodes[static_cast<size_t>(index)];
        glm::dmat4 world = parent * local_matrix(node, index);
        if (node.mesh >= 0) add_mesh(node.mesh, world);
        else if (node.mesh < -1) fail("node " + std::to_string(index) + ": bad mesh index");
        if (node.camera >= 0) {
            if (static_cast<size_t>(node.camera) >= model_.cameras.size())
                fail("node " + std::to_string(index) + ": camera " + std::to_string(node.camera) + " does not exist");
            cameras_.push_back({index, node.camera, world});
        }
        stack.push_back({index, world});
    };
    for (int root : roots) {
        enter(root, glm::dmat4(1.0));
        while (!stack.empty()) {
            Frame& top = stack.back();
            const auto& children = model_.nodes[static_cast<size_t>(top.node)].children;
            if (top.next_child < children.size()) {
                int child = children[top.next_child++];
                glm::dmat4 parent = top.world;  // `top` may move when the stack grows
                enter(child, parent);
            } else {
                state[static_cast<size_t>(top.node)] = kDone;
                stack.pop_back();
            }
        }
    }
}

void SceneBuilder::add_mesh(int mesh_index, const glm::dmat4& world) {
    if (static_cast<size_t>(mesh_index) >= model_.meshes.size())
        fail("mesh " + std::to_string(mesh_index) + " does not exist");
    const tinygltf::Mesh& mesh = model_.meshes[static_cast<size_t>(mesh_index)];
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
        std::string who = "mesh " + std::to_string(mesh_index) + " primitive " + std::to_string(p);
        try {
            add_primitive(mesh.primitives[p], who, world);
        } catch (const gltf::AccessorError& e) {
            fail(who + ": " + e.message);
        }
    }
}

// glTF 2.0 core: integer colours and texture coordinates are normalized
// (unnormalized ones need KHR_mesh_quantization, which is not implemented).
// Read raw, an 8-bit colour would be 255 times too bright, with exit 0.
void require_normalized(const tinygltf::Model& model, int index, const std::string& who, const std::string& name) {
    if (index < 0 || static_cast<size_t>(index) >= model.accessors.size()) return;  // read_floats reports it
    const tinygltf::Accessor& a = model.accessors[static_cast<size_t>(index)];
    if (a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT && !a.normalized)
        fail(who + ": " + name + " (accessor " + std::to_string(index) +
             ") holds integers without \"normalized\": true, which glTF requires");
}

Vertices SceneBuilder::transform_vertices(const tinygltf::Primitive& primitive, const std::string& who,
                                          const glm::dmat4& world, int uv_set, int emissive_uv_set) {
    auto attribute = [&](const std::string& name) {
        auto it = primitive.attributes.find(name);
        return it == primitive.attributes.end() ? -1 : it->second;
    };
    gltf::FloatData positions = gltf::read_floats(model_, attribute("POSITION"), 1u << 3, "POSITION");
    const size_t count = positions.count;
    auto same_count = [&](const gltf::FloatData& data, const char* name) {
        if (data.count != count)
            fail(who + ": " + name + " has " + std::to_string(data.count) + " elements, POSITION has " +
                 std::to_string(count));
    };
    const bool identity = world == glm::dmat4(1.0);
    const glm::dmat3 normal_matrix = glm::transpose(glm::inverse(glm::dmat3(world)));
    Vertices v;
    v.positions.resize(count);
    for (size_t i = 0; i < count; ++i) {
        glm::vec3 p(positions.at(i, 0), positions.at(i, 1), positions.at(i, 2));
        // Without a transform the floats are kept exactly (exports round-trip bit for bit).
        glm::vec3 placed = identity ? p : glm::vec3(glm::dvec3(world * glm::dvec4(glm::dvec3(p), 1.0)));
        if (!std::isfinite(placed.x) || !std::isfinite(placed.y) || !std::isfinite(placed.z))
            fail(who + ": vertex " + std::to_string(i) + " has a NaN or infinite position after its node's transform");
        v.positions[i] = axis_map(placed);
    }
    if (int index = attribute("NORMAL"); index >= 0) {
        gltf::FloatData normals = gltf::read_floats(model_, index, 1u << 3, "NORMAL");
        same_count(normals, "NORMAL");
        v.normals.resize(count);
        for (size_t i = 0; i < count; ++i) {
            glm::dvec3 n(normals.at(i, 0), normals.at(i, 1), normals.at(i, 2));
            v.normals[i] = axis_map(renormalised(identity ? n : normal_matrix * n));
        }
    }
    if (int index = attribute("COLOR_0"); index >= 0) {
        require_normalized(model_, index, who, "COLOR_0");
        gltf::FloatData colors = gltf::read_floats(model_, index, 1u << 3 | 1u << 4, "COLOR_0");
        same_count(colors, "COLOR_0");
        v.colors.resize(count);
        for (size_t i = 0; i < count; ++i) v.colors[i] = {colors.at(i, 0), colors.at(i, 1), colors.at(i, 2)};
        if (colors.components == 4) {
            v.color_alphas.resize(count);
            for (size_t i = 0; i < count; ++i) v.color_alphas[i] = colors.at(i, 3);
        }
    }
    if (uv_set >= 0) v.uvs = read_uvs(primitive, who, uv_set, count, "base colour");
    if (emissive_uv_set == uv_set) v.emissive_uvs = v.uvs;
    else if (emissive_uv_set >= 0) v.emissive_uvs = read_uvs(primitive, who, emissive_uv_set, count, "emissive");
    return v;
}

// TEXCOORD_<uv_set>, one per vertex; empty (with a warning: the `purpose`
// texture is then ignored) when the primitive lacks it.
std::vector<glm::vec2> SceneBuilder::read_uvs(const tinygltf::Primitive& primitive, const std::string& who,
                                              int uv_set, size_t count, const char* purpose) {
    std::string name = "TEXCOORD_" + std::to_string(uv_set);
    auto it = primitive.attributes.find(name);
    if (it == primitive.attributes.end()) {
        warn(who + ": the " + purpose + " texture needs " + name + ", which is missing; texture ignored");
        return {};
    }
    require_normalized(model_, it->second, who, name);
    gltf::FloatData uvs = gltf::read_floats(model_, it->second, 1u << 2, name.c_str());
    if (uvs.count != count)
        fail(who + ": " + name + " has " + std::to_string(uvs.count) + " elements, POSITION has " +
             std::to_string(count));
    std::vector<glm::vec2> out(count);
    for (size_t i = 0; i < count; ++i) out[i] = {uvs.at(i, 0), uvs.at(i, 1)};
    return out;
}

// Whether every texture coordinate stays finite in float after the
// KHR_texture_transform (an offset of 1e39 is a finite double but an infinite
// float); if not, a warning and the `purpose` texture is ignored.
bool SceneBuilder::finite_after(const UvTransform& transform, const std::vector<glm::vec2>& uvs,
                                const std::string& who, const char* purpose) {
    for (glm::vec2 uv : uvs) {
        const glm::vec2 moved = transform.apply(uv);
        if (!std::isfinite(moved.x) || !std::isfinite(moved.y)) {
            warn(who + ": KHR_texture_transform takes the " + purpose +
                 " texture's coordinates past float's range; texture ignored");
            return false;
        }
    }
    return true;
}

// SPEC: normalize(cross(v1 - v0, v2 - v0)), negated under a mirroring
// transform. A degenerate triangle (no area, so it covers no pixel) gets a
// normal facing the default camera, only so that no NaN reaches the shader.
glm::vec3 face_normal(const std::array<glm::vec3, 3>& p, bool mirrored) {
    glm::vec3 n = glm::normalize(glm::cross(p[1] - p[0], p[2] - p[0]));
    if (!std::isfinite(n.x) || !std::isfinite(n.y) || !std::isfinite(n.z)) return {0.0f, 0.0f, -1.0f};
    return mirrored ? -n : n;
}

// Refuses a primitive that would take the scene past kMaxTriangles before
// any of its data is read (a large mesh instanced by many nodes would
// otherwise be read again and again first).
void SceneBuilder::check_triangle_budget(const tinygltf::Primitive& primitive, int mode) const {
    int counted = primitive.indices >= 0 ? primitive.indices : primitive.attributes.at("POSITION");
    if (counted < 0 || static_cast<size_t>(counted) >= model_.accessors.size()) return;  // reported when read
    size_t corners = model_.accessors[static_cast<size_t>(counted)].count;
    size_t planned = mode == TINYGLTF_MODE_TRIANGLES ? corners / 3 : (corners >= 3 ? corners - 2 : 0);
    if (planned > kMaxTriangles - scene_.triangle_count())
        fail("more than " + std::to_string(kMaxTriangles) + " triangles");
}

void SceneBuilder::add_primitive(const tinygltf::Primitive& primitive, const std::string& who,
                                 const glm::dmat4& world) {
    const int mode = primitive.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        mode != TINYGLTF_MODE_TRIANGLE_FAN) {
        warn(who + ": " + mode_label(mode) + " primitive skipped (only triangles are drawn)");
        return;
    }
    if (primitive.attributes.find("POSITION") == primitive.attributes.end()) {
        warn(who + ": no POSITION attribute; skipped");
        return;
    }
    // Material: reflectance factor and base colour texture.
    BaseColor base;
    Emission emissive;
    if (primitive.material >= 0) {
        if (static_cast<size_t>(primitive.material) >= model_.materials.size())
            fail(who + ": material " + std::to_string(primitive.material) + " does not exist");
        base = base_color(model_.materials[static_cast<size_t>(primitive.material)], who);
        emissive = emission(model_.materials[static_cast<size_t>(primitive.material)], who);
    }
    const glm::vec3 factor = base.factor;
    int texture = base.texture >= 0 && textures_ ? texture_slot(base.texture) : -1;
    int uv_set = texture >= 0 ? base.uv.tex_coord : -1;
    if (uv_set < 0) texture = -1;
    // MASK without a texture or COLOR_0 (whose alpha is in the product): the
    // alpha is the factor's, the same everywhere.
    const bool has_color = primitive.attributes.count("COLOR_0") > 0;
    if (texture < 0 && !has_color && base.alpha < base.alpha_cutoff) return;
    check_triangle_budget(primitive, mode);
    // An emissive texture under a zero factor adds nothing: not even loaded.
    const bool emits = emissive.factor != glm::vec3(0.0f);
    int emissive_texture = emits && emissive.texture >= 0 && textures_ ? texture_slot(emissive.texture) : -1;
    int emissive_uv_set = emissive_texture >= 0 ? emissive.uv.tex_coord : -1;
    if (emissive_uv_set < 0) emissive_texture = -1;
    Vertices v = transform_vertices(primitive, who, world, uv_set, emissive_uv_set);
    if (v.uvs.empty() || !finite_after(base.uv, v.uvs, who, "base colour")) texture = -1;
    if (v.emissive_uvs.empty() || !finite_after(emissive.uv, v.emissive_uvs, who, "emissive")) emissive_texture = -1;
    const size_t count = v.positions.size();

    std::vector<uint32_t> corners;
    if (primitive.indices >= 0) {
        corners = gltf::read_indices(model_, primitive.indices);
        for (uint32_t index : corners)
            if (index >= count)
                fail(who + ": index " + std::to_string(index) + " out of range (" + std::to_string(count) +
                     " vertices)");
    } else {
        corners.resize(count);
        for (size_t i = 0; i < count; ++i) corners[i] = static_cast<uint32_t>(i);
    }
    const bool mirrored = glm::determinant(glm::dmat3(world)) < 0.0;
    // One mesh per primitive instance. A vertex is copied in when a smooth
    // triangle first uses it (unused vertices are left out) and shared from
    // then on; a triangle that needs a face normal gets 3 vertices of its own.
    Mesh mesh;
    mesh.material = {texture, base.alpha, base.alpha_cutoff, emissive.factor, emissive_texture};
    // core draws an untextured, constant-alpha MASK whole or not at all
    constexpr uint32_t kNone = UINT32_MAX;
    std::vector<uint32_t> shared(count, kNone);
    auto add_vertex = [&](uint32_t i, glm::vec3 normal) {
        uint32_t m = mesh.add_vertex(v.positions[i], normal, v.colors.empty() ? factor : factor * v.colors[i]);
        if (texture >= 0) mesh.set_uv(m, base.uv.apply(v.uvs[i]));
        if (!v.color_alphas.empty()) mesh.set_color_alpha(m, v.color_alphas[i]);
        if (emissive_texture >= 0) mesh.set_emissive_uv(m, emissive.uv.apply(v.emissive_uvs[i]));
        return m;
    };
    auto smooth_vertex = [&](uint32_t i) {
        if (shared[i] == kNone) shared[i] = add_vertex(i, v.normals[i]);
        return shared[i];
    };
    for (const auto& corner : assemble(mode, corners)) {
        if (scene_.triangle_count() + mesh.triangle_count() >= kMaxTriangles)
            fail("more than " + std::to_string(kMaxTriangles) + " triangles");
        bool smooth = !v.normals.empty();
        for (int k = 0; k < 3 && smooth; ++k) smooth = v.normals[corner[k]] != glm::vec3(0.0f);
        if (smooth) {
            mesh.add_triangle(smooth_vertex(corner[0]), smooth_vertex(corner[1]), smooth_vertex(corner[2]));
            continue;
        }
        const std::array<glm::vec3, 3> pos{v.positions[corner[0]], v.positions[corner[1]], v.positions[corner[2]]};
        const glm::vec3 n = face_normal(pos, mirrored);
        mesh.add_triangle(add_vertex(corner[0], n), add_vertex(corner[1], n), add_vertex(corner[2], n));
    }
    scene_.add_mesh(std::move(mesh));
}

namespace {
// A glTF JSON number (int or real); `fallback` when absent, NaN when present
// but not a number (so that the caller's finiteness check reports it).
double number(const tinygltf::Value& object, const char* key, double fallback) {
    if (!object.IsObject() || !object.Has(key)) return fallback;
    const tinygltf::Value& v = object.Get(key);
    return v.IsNumber() ? v.GetNumberAsDouble() : std::nan("");
}
// n numbers; NaN for any that is not a number or a wrong length. False when absent.
bool number_array(const tinygltf::Value& object, const char* key, size_t n, double* out) {
    if (!object.IsObject() || !object.Has(key)) return false;
    const tinygltf::Value& v = object.Get(key);
    bool shaped = v.IsArray() && v.ArrayLen() == n;
    for (size_t i = 0; i < n; ++i) {
        const tinygltf::Value* e = shaped ? &v.Get(static_cast<int>(i)) : nullptr;
        out[i] = e && e->IsNumber() ? e->GetNumberAsDouble() : std::nan("");
    }
    return true;
}
}  // namespace

glm::vec2 UvTransform::apply(glm::vec2 uv) const {
    // uv' = T R S (u, v, 1), R = [[cos r, sin r], [-sin r, cos r]] row by row (SPEC.md).
    double x = scale.x * uv.x, y = scale.y * uv.y;
    double c = std::cos(rotation), s = std::sin(rotation);
    return glm::vec2(c * x + s * y + offset.x, -s * x + c * y + offset.y);
}

// A textureInfo's texCoord and KHR_texture_transform (offset, rotation,
// scale, texCoord override). An unusable transform (NaN, infinite) is
// reported and the texture dropped (tex_coord -1).
UvTransform SceneBuilder::uv_transform(int tex_coord, const tinygltf::ExtensionMap& extensions,
                                       const std::string& who) {
    UvTransform t;
    t.tex_coord = tex_coord;
    auto it = extensions.find("KHR_texture_transform");
    if (it == extensions.end()) return t;
    const tinygltf::Value& ext = it->second;
    double offset[2] = {0, 0}, scale[2] = {1, 1};
    number_array(ext, "offset", 2, offset);
    number_array(ext, "scale", 2, scale);
    t.rotation = number(ext, "rotation", 0.0);
    t.offset = {offset[0], offset[1]};
    t.scale = {scale[0], scale[1]};
    double tex_coord_override = number(ext, "texCoord", tex_coord);
    bool finite = std::isfinite(t.rotation) && std::isfinite(offset[0]) && std::isfinite(offset[1]) &&
                  std::isfinite(scale[0]) && std::isfinite(scale[1]);
    if (!finite) {
        warn(who + ": KHR_texture_transform has a NaN or infinite value; texture ignored");
        t.tex_coord = -1;
    } else if (!(tex_coord_override >= 0 && tex_coord_override < 64 && tex_coord_override == std::floor(tex_coord_override))) {
        warn(who + ": KHR_texture_transform texCoord is not a small non-negative integer; texture ignored");
        t.tex_coord = -1;
    } else {
        t.tex_coord = static_cast<int>(tex_coord_override);
    }
    return t;
}

// alphaMode (SPEC.md): MASK keeps alphaCutoff (default 0.5); BLEND is drawn
// opaque (docs/gltf.md), with one warning per file.
void SceneBuilder::alpha_mode(const tinygltf::Material& material, const std::string& who, BaseColor& out) {
    if (material.alphaMode == "MASK") {
        if (!std::isfinite(material.alphaCutoff) || material.alphaCutoff < 0.0)
            fail(who + ": alphaCutoff is not a finite non-negative number");
        out.alpha_cutoff = static_cast<float>(material.alphaCutoff);
    } else if (material.alphaMode == "BLEND" && !warned_blend_) {
        warned_blend_ = true;
        warn(who + ": alphaMode BLEND is drawn opaque (not blended)");
    }
}

// SPEC.md: baseColorFactor and baseColorTexture; a specular-glossiness
// material without a metallic-roughness base colour uses diffuseFactor and
// diffuseTexture instead.
// SPEC.md "Emissive": emissiveFactor (default black) times
// KHR_materials_emissive_strength's emissiveStrength (default 1), and
// emissiveTexture with its own texCoord and KHR_texture_transform.
Emission SceneBuilder::emission(const tinygltf::Material& material, const std::string& who) {
    Emission out;
    if (material.emissiveFactor.size() != 3 || !all_finite(material.emissiveFactor))
        fail(who + ": emissiveFactor is not 3 finite numbers");
    double strength = 1.0;
    if (auto it = material.extensions.find("KHR_materials_emissive_strength"); it != material.extensions.end()) {
        strength = number(it->second, "emissiveStrength", 1.0);
        if (!(std::isfinite(strength) && strength >= 0.0))
            fail(who + ": KHR_materials_emissive_strength emissiveStrength is not a finite non-negative number");
    }
    const std::vector<double>& f = material.emissiveFactor;
    // Capped at the largest float: an infinite factor times a black texel
    // would be NaN (a black pixel) where the texture says "no emission".
    const glm::dvec3 scaled = glm::min(glm::dvec3(f[0], f[1], f[2]) * strength, glm::dvec3(FLT_MAX));
    out.factor = glm::vec3(scaled);
    if (material.emissiveTexture.index >= 0) {
        out.texture = material.emissiveTexture.index;
        out.uv = uv_transform(material.emissiveTexture.texCoord, material.emissiveTexture.extensions, who);
    }
    return out;
}

BaseColor SceneBuilder::base_color(const tinygltf::Material& material, const std::string& who) {
    BaseColor out;
    const auto& pbr = material.pbrMetallicRoughness;
    if (pbr.baseColorFactor.size() != 4 || !all_finite(pbr.baseColorFactor))
        fail(who + ": baseColorFactor is not 4 finite numbers");
    out.factor = {pbr.baseColorFactor[0], pbr.baseColorFactor[1], pbr.baseColorFactor[2]};
    out.alpha = static_cast<float>(pbr.baseColorFactor[3]);
    alpha_mode(material, who, out);
    const bool default_pbr = pbr.baseColorTexture.index < 0 && pbr.baseColorFactor == std::vector<double>{1, 1, 1, 1};
    auto sg = material.extensions.find("KHR_materials_pbrSpecularGlossiness");
    if (sg != material.extensions.end() && default_pbr) {
        const tinygltf::Value& ext = sg->second;
        double diffuse[4] = {1, 1, 1, 1};
        if (number_array(ext, "diffuseFactor", 4, diffuse)) {
            if (!std::isfinite(diffuse[0]) || !std::isfinite(diffuse[1]) || !std::isfinite(diffuse[2]) ||
                !std::isfinite(diffuse[3]))
                fail(who + ": diffuseFactor is not 4 finite numbers");
            out.factor = {diffuse[0], diffuse[1], diffuse[2]};
            out.alpha = static_cast<float>(diffuse[3]);
        }
        if (ext.Has("diffuseTexture")) {
            const tinygltf::Value& info = ext.Get("diffuseTexture");
            double index = number(info, "index", -1), tex_coord = number(info, "texCoord", 0);
            if (!(index >= 0 && index == std::floor(index) && index < 1e9 && tex_coord >= 0 && tex_coord < 64))
                warn(who + ": diffuseTexture has no usable index / texCoord; texture ignored");
            tinygltf::ExtensionMap info_extensions;
            if (info.Has("extensions") && info.Get("extensions").IsObject()) {
                const tinygltf::Value& e = info.Get("extensions");
                for (const std::string& key : e.Keys()) info_extensions[key] = e.Get(key);
            }
            if (index >= 0 && index == std::floor(index) && index < 1e9 && tex_coord >= 0 && tex_coord < 64) {
                out.texture = static_cast<int>(index);
                out.uv = uv_transform(static_cast<int>(tex_coord), info_extensions, who);
            }
        }
        return out;
    }
    if (pbr.baseColorTexture.index >= 0) {
        out.texture = pbr.baseColorTexture.index;
        out.uv = uv_transform(pbr.baseColorTexture.texCoord, pbr.baseColorTexture.extensions, who);
    }
    return out;
}

Wrap wrap_mode(int gl_wrap) {
    if (gl_wrap == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE) return Wrap::ClampToEdge;
    if (gl_wrap == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT) return Wrap::MirroredRepeat;
    return Wrap::Repeat;
}

// glTF's minFilter (absent: -1, LINEAR_MIPMAP_LINEAR, SPEC.md).
void set_min_filter(Texture& t, int gl_min) {
    switch (gl_min) {
        case TINYGLTF_TEXTURE_FILTER_NEAREST: t.min = Filter::Nearest, t.mip = MipMode::None; return;
        case TINYGLTF_TEXTURE_FILTER_LINEAR: t.min = Filter::Linear, t.mip = MipMode::None; return;
        case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST: t.min = Filter::Nearest, t.mip = MipMode::Nearest; return;
        case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_NEAREST: t.min = Filter::Linear, t.mip = MipMode::Nearest; return;
        case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR: t.min = Filter::Nearest, t.mip = MipMode::Linear; return;
        default: t.min = Filter::Linear, t.mip = MipMode::Linear; return;
    }
}

// The Scene::textures slot of a glTF texture, decoding its image on first
// use; -1 (with a warning) when the image is missing or undecodable: the
// documented fallback is the material without its texture.
int SceneBuilder::texture_slot(int texture_index) {
    if (auto it = texture_slots_.find(texture_index); it != texture_slots_.end()) return it->second;
    int& slot = texture_slots_[texture_index];
    slot = -1;
    if (static_cast<size_t>(texture_index) >= model_.textures.size())
        fail("texture " + std::to_string(texture_index) + " does not exist");
    const tinygltf::Texture& texture = model_.textures[static_cast<size_t>(texture_index)];
    const std::string who = "texture " + std::to_string(texture_index);
    if (texture.source < 0) {
        warn(who + " has no image glTF can name (an extension's format?); texture ignored");
        return slot;
    }
    if (static_cast<size_t>(texture.source) >= model_.images.size())
        fail(who + ": image " + std::to_string(texture.source) + " does not exist");
    // A sampler index that exists (or none): the pair names the same texels
    // and sampling, so an earlier texture's chain serves (no second decode).
    const bool known_sampler = texture.sampler < 0 || static_cast<size_t>(texture.sampler) < model_.samplers.size();
    const std::pair<int, int> image_key{texture.source, texture.sampler};
    if (known_sampler)
        if (auto it = image_slots_.find(image_key); it != image_slots_.end()) return slot = it->second;
    const tinygltf::Image& image = model_.images[static_cast<size_t>(texture.source)];
    const std::string image_name = "image " + std::to_string(texture.source) +
                                   (image.uri.empty() || image.uri.rfind("data:", 0) == 0 ? "" : " ('" + image.uri + "')");
    gltf::Bytes encoded{image.image.data(), image.image.size()};
    if (image.bufferView >= 0) {
        try {
            encoded = gltf::view_bytes(model_, image.bufferView, image_name);
        } catch (const gltf::AccessorError& e) {
            fail(e.message);
        }
    }
    if (encoded.size == 0) {
        warn(image_name + " could not be read; its texture is ignored");
        return slot;
    }
    std::string problem;
    std::optional<Texture> decoded =
        gltf::decode_image(encoded.data, encoded.size, problem, gltf::kMaxSceneTexels - scene_texels_);
    if (!decoded) {
        warn(image_name + ": " + problem + "; its texture is ignored");
        return slot;
    }
    if (texture.sampler >= 0) {
        if (static_cast<size_t>(texture.sampler) >= model_.samplers.size())
            fail(who + ": sampler " + std::to_string(texture.sampler) + " does not exist");
        const tinygltf::Sampler& sampler = model_.samplers[static_cast<size_t>(texture.sampler)];
        decoded->wrap_s = wrap_mode(sampler.wrapS);
        decoded->wrap_t = wrap_mode(sampler.wrapT);
        decoded->mag = sampler.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST ? Filter::Nearest : Filter::Linear;
        set_min_filter(*decoded, sampler.minFilter);
    }
    slot = static_cast<int>(scene_.textures.size());
    scene_texels_ += static_cast<uint64_t>(decoded->width) * decoded->height;
    scene_.textures.push_back(std::move(*decoded));
    if (known_sampler) image_slots_[image_key] = slot;
    return slot;
}

// `v` at unit length, scaled by its largest component first: with a node
// scale of 1e300 (or 1e-300) the plain length overflows (underflows), and
// glm::normalize would give a zero (NaN) axis. NaN for a zero vector.
glm::dvec3 unit(glm::dvec3 v) {
    const double largest = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
    if (!(largest > 0.0)) return glm::dvec3(NAN);
    v /= largest;
    return v / glm::length(v);
}

// A camera node's view: its world matrix through the axis map, with the
// rotation orthonormalised (a scaled node must not scale the view).
Scene::View camera_view(const tinygltf::Model& model, const CameraNode& node) {
    const tinygltf::Camera& camera = model.cameras[static_cast<size_t>(node.camera)];
    const std::string who = "camera node " + std::to_string(node.node);
    if (camera.type == "orthographic") fail(who + ": orthographic cameras are not supported");
    if (camera.type != "perspective") fail(who + ": unknown camera type '" + camera.type + "'");
    const double yfov = camera.perspective.yfov;
    if (!(yfov > 0.0 && yfov < 3.14159))
        fail(who + ": yfov " + std::to_string(yfov) + " is not in (0, pi)");
    const glm::dmat4& m = node.world;
    glm::dvec3 back = unit(glm::dvec3(m[2]));
    glm::dvec3 right = glm::dvec3(m[0]);
    right = unit(right - glm::dot(right, back) * back);
    glm::dvec3 up = glm::cross(back, right);
    if (!std::isfinite(right.x + right.y + right.z + back.x + back.y + back.z))
        fail(who + ": degenerate camera transform");
    Scene::View view;
    view.position = glm::vec3(axis_map(glm::dvec3(m[3])));
    // Camera space is x right, y down, z forward: glTF's right, -up, -back.
    view.rotation = mat3_from_rows(glm::vec3(axis_map(right)), glm::vec3(axis_map(-up)),
                                   glm::vec3(axis_map(-back)));
    view.focal_over_height = static_cast<float>(1.0 / (2.0 * std::tan(yfov / 2.0)));
    if (!std::isfinite(view.position.x + view.position.y + view.position.z))
        fail(who + ": camera position is not finite");
    return view;
}

GltfLoad build(const tinygltf::Model& model, const SceneOptions& options, std::vector<std::string> warnings) {
    SceneBuilder builder(model, warnings);
    builder.add_scene(options);
    GltfLoad out;
    out.scene = std::move(builder.scene());
    out.camera_nodes = static_cast<int>(builder.cameras().size());
    SceneBounds bounds = scene_bounds(out.scene);
    if (!std::isfinite(bounds.radius)) fail("the scene's extent overflows a float");
    if (std::string size = scene_size_problem(bounds); !size.empty()) fail(size);
    if (options.camera >= 0) {
        if (options.camera >= out.camera_nodes)
            fail("--camera " + std::to_string(options.camera) + ": the scene has " +
                 std::to_string(out.camera_nodes) + " camera nodes");
        out.scene.view = camera_view(model, builder.cameras()[static_cast<size_t>(options.camera)]);
        out.scene.view->near = near_for(bounds);
    } else {
        out.scene.view = automatic_view(bounds);
    }
    out.scene.light = light_at(out.scene.view->position, bounds);
    if (!std::isfinite(out.scene.light->power.x)) fail("the camera is too far from the scene for its light power to fit a float");
    out.scene.view->encoding = Encoding::Srgb;  // SPEC.md: glTF's linear colours, seen through sRGB
    out.warnings = std::move(warnings);
    return out;
}

GltfLoad read_bytes(const uint8_t* bytes, size_t size, const std::string& name, gltf::FileSandbox& sandbox,
                    const SceneOptions& options) {
    if (gltf::is_lfs_pointer(bytes, size)) fail("the file is a Git LFS pointer, not the file itself (git lfs pull fetches it)");
    std::vector<std::string> warnings;
    std::string lower = name;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
    const bool glb_name = lower.size() >= 4 && lower.compare(lower.size() - 4, 4, ".glb") == 0;
    const bool binary = gltf::has_glb_magic(bytes, size) || glb_name;
    tinygltf::Model model = parse_model(bytes, size, binary, sandbox, warnings);
    GltfLoad out = build(model, options, std::move(warnings));
    out.scene.name = fs::path(name).filename().string();
    for (std::string& w : out.warnings) w = gltf::printable(name + ": " + w);
    return out;
}

// Every message is escaped (gltf::printable): it may quote URIs, JSON keys
// or parser output holding any bytes of the file.
template <typename Read>
GltfLoad with_file_name(const std::string& name, Read read) {
    try {
        return read();
    } catch (const Problem& p) {
        throw SceneError(gltf::printable(name + ": " + p.message));
    } catch (const gltf::AccessorError& e) {
        throw SceneError(gltf::printable(name + ": " + e.message));
    } catch (const std::bad_alloc&) {
        throw SceneError(name + ": out of memory");
    } catch (const std::length_error&) {
        throw SceneError(name + ": out of memory");
    }
}

}  // namespace

GltfLoad read_gltf_file(const std::string& path, const SceneOptions& options) {
    return with_file_name(path, [&] {
        gltf::SceneFile file = gltf::read_scene_file(path);
        gltf::FileSandbox sandbox(file.folder);
        return read_bytes(file.bytes.data(), file.bytes.size(), path, sandbox, options);
    });
}

GltfLoad read_gltf_memory(const uint8_t* bytes, size_t size, const std::string& name,
                          const SceneOptions& options) {
    return with_file_name(name, [&] {
        if (size == 0) fail("the file is empty");
        gltf::FileSandbox sandbox({});  // no folder: no external files
        return read_bytes(bytes, size, name, sandbox, options);
    });
}

Scene load_gltf(const std::string& path, const SceneOptions& options) {
    GltfLoad loaded = read_gltf_file(path, options);
    for (const std::string& w : loaded.warnings) std::fprintf(stderr, "raster: warning: %s\n", w.c_str());
    return std::move(loaded.scene);
}

}  // namespace raster
