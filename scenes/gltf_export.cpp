// Scene -> glTF: what the loader reads back bit for bit (docs/gltf.md).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include <tiny_gltf.h>

#include "scenes/gltf.h"
#include "scenes/gltf_image.h"

namespace raster {

namespace {

// Renderer world -> glTF world; the axis map is its own inverse.
glm::vec3 to_gltf(glm::vec3 v) { return {v.x, -v.y, -v.z}; }

class ModelWriter {
public:
    ModelWriter() {
        model_.asset.version = "2.0";
        model_.asset.generator = "raster export";
        model_.buffers.emplace_back();
    }

    // One accessor of `count` elements over a new, tightly packed buffer view
    // holding `bytes` bytes of `data`.
    tinygltf::Accessor& add_accessor(const void* data, size_t bytes, int target, int component_type, int type,
                                     size_t count) {
        tinygltf::BufferView view;
        view.buffer = 0;
        view.byteOffset = append(data, bytes);
        view.byteLength = bytes;
        view.target = target;
        model_.bufferViews.push_back(view);
        tinygltf::Accessor accessor;
        accessor.bufferView = static_cast<int>(model_.bufferViews.size()) - 1;
        accessor.byteOffset = 0;
        accessor.componentType = component_type;
        accessor.type = type;
        accessor.count = count;
        model_.accessors.push_back(accessor);
        return model_.accessors.back();
    }

    int add_floats(const std::vector<float>& values, int type, int components, bool with_bounds) {
        tinygltf::Accessor& accessor =
            add_accessor(values.data(), values.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER,
                         TINYGLTF_COMPONENT_TYPE_FLOAT, type, values.size() / components);
        if (with_bounds) {  // POSITION must carry min and max
            accessor.minValues.assign(components, INFINITY);
            accessor.maxValues.assign(components, -INFINITY);
            for (size_t i = 0; i < values.size(); ++i) {
                double& lo = accessor.minValues[i % components];
                double& hi = accessor.maxValues[i % components];
                lo = std::min(lo, static_cast<double>(values[i]));
                hi = std::max(hi, static_cast<double>(values[i]));
            }
        }
        return static_cast<int>(model_.accessors.size()) - 1;
    }

    // A SCALAR accessor of unsigned ints: triangle indices.
    int add_indices(const std::vector<uint32_t>& values) {
        add_accessor(values.data(), values.size() * sizeof(uint32_t), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER,
                     TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, values.size());
        return static_cast<int>(model_.accessors.size()) - 1;
    }

    int add_image_png(const std::vector<uint8_t>& png) {
        tinygltf::BufferView view;
        view.buffer = 0;
        view.byteOffset = append(png.data(), png.size());
        view.byteLength = png.size();
        model_.bufferViews.push_back(view);
        tinygltf::Image image;
        image.bufferView = static_cast<int>(model_.bufferViews.size()) - 1;
        image.mimeType = "image/png";
        model_.images.push_back(image);
        return static_cast<int>(model_.images.size()) - 1;
    }

    tinygltf::Model& model() { return model_; }

private:
    // Appends bytes 4-aligned (accessor data must be aligned to its component size).
    size_t append(const void* data, size_t size) {
        auto& bytes = model_.buffers[0].data;
        while (bytes.size() % 4) bytes.push_back(0);
        size_t offset = bytes.size();
        const auto* p = static_cast<const uint8_t*>(data);
        bytes.insert(bytes.end(), p, p + size);
        return offset;
    }

    tinygltf::Model model_;
};


int gl_wrap(Wrap wrap) {
    switch (wrap) {
        case Wrap::ClampToEdge: return TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
        case Wrap::MirroredRepeat: return TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT;
        case Wrap::Repeat: break;
    }
    return TINYGLTF_TEXTURE_WRAP_REPEAT;
}

int gl_min_filter(Filter filter, MipMode mip) {
    const bool linear = filter == Filter::Linear;
    switch (mip) {
        case MipMode::None: return linear ? TINYGLTF_TEXTURE_FILTER_LINEAR : TINYGLTF_TEXTURE_FILTER_NEAREST;
        case MipMode::Nearest:
            return linear ? TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_NEAREST : TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST;
        case MipMode::Linear: break;
    }
    return linear ? TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR : TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR;
}

// One glTF texture per scene texture, at the same index, each with its own
// sampler and its level 0 as a PNG.
void add_textures(ModelWriter& writer, const Scene& scene) {
    tinygltf::Model& model = writer.model();
    for (const Texture& texture : scene.textures) {
        tinygltf::Sampler sampler;
        sampler.wrapS = gl_wrap(texture.wrap_s);
        sampler.wrapT = gl_wrap(texture.wrap_t);
        sampler.magFilter = texture.mag == Filter::Linear ? TINYGLTF_TEXTURE_FILTER_LINEAR : TINYGLTF_TEXTURE_FILTER_NEAREST;
        sampler.minFilter = gl_min_filter(texture.min, texture.mip);
        model.samplers.push_back(sampler);
        tinygltf::Texture gl_texture;
        gl_texture.sampler = static_cast<int>(model.samplers.size()) - 1;
        gl_texture.source = writer.add_image_png(gltf::encode_png(texture));
        model.textures.push_back(gl_texture);
    }
}

// A scene material as glTF: a white base colour factor (the loader's rho is
// then exactly COLOR_0) with the material's alpha, its texture, MASK and
// cutoff, and the emission E. glTF bounds emissiveFactor to [0, 1]: a larger
// E is written as E / max(E) times emissiveStrength max(E), which the loader
// multiplies back to the same float (the quotient is within a double ulp).
tinygltf::Material gltf_material(const Material& m, bool textured, bool emissive_textured) {
    tinygltf::Material material;
    material.pbrMetallicRoughness.baseColorFactor = {1.0, 1.0, 1.0, m.alpha};
    if (textured) material.pbrMetallicRoughness.baseColorTexture.index = m.texture;
    if (m.alpha_cutoff >= 0.0f) material.alphaMode = "MASK", material.alphaCutoff = m.alpha_cutoff;
    const double strength = std::max({m.emissive.x, m.emissive.y, m.emissive.z});
    const glm::dvec3 e(m.emissive);
    material.emissiveFactor = {e.x, e.y, e.z};
    if (strength > 1.0) {
        material.emissiveFactor = {e.x / strength, e.y / strength, e.z / strength};
        tinygltf::Value::Object ext{{"emissiveStrength", tinygltf::Value(strength)}};
        material.extensions["KHR_materials_emissive_strength"] = tinygltf::Value(ext);
    }
    if (emissive_textured) material.emissiveTexture.index = m.emissive_texture, material.emissiveTexture.texCoord = 1;
    return material;
}

// Every distinct scene material is written once; meshes with the default
// material (untextured, opaque, no emission) get none, as before.
class MaterialTable {
public:
    int index_of(tinygltf::Model& model, const Material& m, bool textured, bool emissive_textured) {
        if (m.same_bits(Material{})) return -1;
        for (size_t i = 0; i < written_.size(); ++i)
            if (written_[i].same_bits(m)) return static_cast<int>(i);
        written_.push_back(m);
        model.materials.push_back(gltf_material(m, textured, emissive_textured));
        const char* strength = "KHR_materials_emissive_strength";
        if (model.materials.back().extensions.count(strength) &&
            std::find(model.extensionsUsed.begin(), model.extensionsUsed.end(), strength) == model.extensionsUsed.end())
            model.extensionsUsed.push_back(strength);
        return static_cast<int>(written_.size()) - 1;
    }

private:
    std::vector<Material> written_;
};

// One indexed TRIANGLES primitive per mesh, in the scene's order:
// submission order is kept, since depth ties go to the earlier triangle.
tinygltf::Primitive add_mesh(ModelWriter& writer, const Mesh& mesh, size_t texture_count, MaterialTable& materials) {
    const Material& m = mesh.material;
    const bool textured = m.texture >= 0 && static_cast<size_t>(m.texture) < texture_count;
    const bool emissive_textured = m.emissive_texture >= 0 && static_cast<size_t>(m.emissive_texture) < texture_count;
    const bool alphas = !mesh.color_alpha.empty();
    std::vector<float> positions, normals, colors, uvs, emissive_uvs;
    for (uint32_t v = 0; v < mesh.vertex_count(); ++v) {
        glm::vec3 p = to_gltf(mesh.positions[v]), n = to_gltf(mesh.normals[v]), c = mesh.colors[v];
        glm::vec2 uv = mesh.uvs.empty() ? glm::vec2(0.0f) : mesh.uvs[v], e = mesh.emissive_uv_at(v);
        positions.insert(positions.end(), {p.x, p.y, p.z});
        normals.insert(normals.end(), {n.x, n.y, n.z});
        colors.insert(colors.end(), {c.r, c.g, c.b});
        if (alphas) colors.push_back(mesh.color_alpha[v]);
        uvs.insert(uvs.end(), {uv.x, uv.y});
        emissive_uvs.insert(emissive_uvs.end(), {e.x, e.y});
    }
    tinygltf::Primitive primitive;
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    primitive.indices = writer.add_indices(mesh.indices);
    primitive.attributes["POSITION"] = writer.add_floats(positions, TINYGLTF_TYPE_VEC3, 3, true);
    // Explicit normals always: the Cornell box's follow the lab's winding,
    // not glTF's, and smooth ones must survive anyway.
    primitive.attributes["NORMAL"] = writer.add_floats(normals, TINYGLTF_TYPE_VEC3, 3, false);
    primitive.attributes["COLOR_0"] =
        writer.add_floats(colors, alphas ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3, alphas ? 4 : 3, false);
    if (textured) primitive.attributes["TEXCOORD_0"] = writer.add_floats(uvs, TINYGLTF_TYPE_VEC2, 2, false);
    if (emissive_textured) primitive.attributes["TEXCOORD_1"] = writer.add_floats(emissive_uvs, TINYGLTF_TYPE_VEC2, 2, false);
    primitive.material = materials.index_of(writer.model(), m, textured, emissive_textured);
    return primitive;
}

// The scene's own view, else SPEC's default camera, as a camera node: the
// renderer's camera axes (right, down, forward) are glTF's (right, -up, -back).
tinygltf::Node camera_node(const Scene& scene, int camera_index) {
    Scene::View view;
    view.position = {0.0f, 0.0f, -3.001f};
    if (scene.view) view = *scene.view;
    glm::mat3 r = view.rotation;  // rows: right, down, forward (world -> camera)
    glm::vec3 right(r[0][0], r[1][0], r[2][0]), down(r[0][1], r[1][1], r[2][1]),
        forward(r[0][2], r[1][2], r[2][2]);
    glm::vec3 x = to_gltf(right), y = to_gltf(-down), z = to_gltf(-forward), c = to_gltf(view.position);
    tinygltf::Node node;
    node.name = "view";
    node.camera = camera_index;
    node.matrix = {x.x, x.y, x.z, 0.0, y.x, y.y, y.z, 0.0, z.x, z.y, z.z, 0.0, c.x, c.y, c.z, 1.0};
    return node;
}

tinygltf::Camera perspective_for(const Scene& scene) {
    double focal_over_height = scene.view ? scene.view->focal_over_height : 1.0;
    tinygltf::Camera camera;
    camera.type = "perspective";
    camera.perspective.yfov = 2.0 * std::atan(0.5 / focal_over_height);
    camera.perspective.znear = 1e-3;
    camera.perspective.aspectRatio = 1.0;
    return camera;
}

bool ends_with_glb(const std::string& path) {
    if (path.size() < 4) return false;
    std::string tail = path.substr(path.size() - 4);
    for (char& c : tail) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return tail == ".glb";
}

}  // namespace

std::vector<std::string> write_gltf(const Scene& scene, const std::string& path) {
    std::vector<std::string> warnings;
    ModelWriter writer;
    tinygltf::Model& model = writer.model();
    add_textures(writer, scene);
    MaterialTable materials;
    tinygltf::Mesh mesh;
    mesh.name = scene.name;
    for (const Mesh& m : scene.meshes())
        mesh.primitives.push_back(add_mesh(writer, m, scene.textures.size(), materials));
    tinygltf::Scene gl_scene;
    if (!mesh.primitives.empty()) {
        model.meshes.push_back(mesh);
        tinygltf::Node node;
        node.name = scene.name;
        node.mesh = 0;
        model.nodes.push_back(node);
        gl_scene.nodes.push_back(0);
    }
    model.cameras.push_back(perspective_for(scene));
    model.nodes.push_back(camera_node(scene, 0));
    gl_scene.nodes.push_back(static_cast<int>(model.nodes.size()) - 1);
    model.scenes.push_back(gl_scene);
    model.defaultScene = 0;
    if (model.buffers[0].data.empty()) model.buffers.clear(), model.bufferViews.clear();

    const bool binary = ends_with_glb(path);
    std::ostringstream text;
    tinygltf::TinyGLTF writer_api;
    if (!writer_api.WriteGltfSceneToStream(&model, text, /*prettyPrint=*/!binary, binary))
        throw SceneError(path + ": tinygltf could not serialise the scene");
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    const std::string bytes = text.str();
    if (!out || !out.write(bytes.data(), static_cast<std::streamsize>(bytes.size())) || !out.flush())
        throw SceneError(path + ": cannot write the file");
    return warnings;
}

}  // namespace raster
