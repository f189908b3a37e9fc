// Scene data both render paths consume: world-space indexed meshes (vertex
// arrays and index buffers), textures (core/texture.h), and the camera and
// light SPEC.md defines.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "core/framebuffer.h"
#include "core/texture.h"

namespace raster {

enum class Mode : uint8_t { Points, Wireframe, Flat, Vertex, Pixel };

std::optional<Mode> parse_mode(std::string_view name);
const char* mode_name(Mode mode);
inline constexpr Mode kAllModes[] = {Mode::Points, Mode::Wireframe, Mode::Flat, Mode::Vertex,
                                     Mode::Pixel};

// SPEC.md "Lighting": one point light plus a constant indirect term.
struct Light {
    glm::vec3 position{0.0f, -0.5f, -0.7f};
    glm::vec3 power{1.1f, 1.1f, 1.1f};
    glm::vec3 indirect{0.5f, 0.5f, 0.5f};
};

// SPEC.md "Camera": q = R (p - c); x right, y down, looking along +z.
struct Camera {
    glm::vec3 position{0.0f, 0.0f, -3.001f};
    glm::mat3 rotation{1.0f};  // world -> camera (glm is column-major: rotation[col][row])
    float focal = 500.0f;      // pixels

    glm::vec3 to_camera(glm::vec3 p) const { return rotation * (p - position); }
    // The view direction in world space: the third row of R.
    glm::vec3 forward() const { return {rotation[0][2], rotation[1][2], rotation[2][2]}; }
    glm::vec3 right() const { return {rotation[0][0], rotation[1][0], rotation[2][0]}; }
    glm::vec3 down() const { return {rotation[0][1], rotation[1][1], rotation[2][1]}; }
};

// R = Rz(roll) * Rx(pitch) * Ry(yaw), angles in radians (SPEC.md).
glm::mat3 rotation_from_angles(float yaw, float pitch, float roll);
// Builds a matrix from its rows (SPEC.md writes matrices row by row).
glm::mat3 mat3_from_rows(glm::vec3 r0, glm::vec3 r1, glm::vec3 r2);

struct Triangle {
    std::array<glm::vec3, 3> pos;
    std::array<glm::vec3, 3> normal;  // unit; the face normal repeated when the mesh has none
    std::array<glm::vec3, 3> rho;     // reflectance (linear RGB)
    std::array<glm::vec2, 3> uv{};
    int32_t texture = -1;  // index into Scene::textures, -1 for none
    // Alpha MASK (SPEC.md): a fragment is discarded, before its depth test,
    // where alpha x color_alpha x texture.a < alpha_cutoff, color_alpha
    // (COLOR_0.a) interpolated like a colour. Opaque: cutoff -1.
    float alpha = 1.0f;
    float alpha_cutoff = -1.0f;
    std::array<float, 3> color_alpha{1.0f, 1.0f, 1.0f};
    // Emission (SPEC.md "Emissive"): E = emissive x emissive_texture.rgb at
    // emissive_uv; emissive already holds emissiveFactor x strength.
    glm::vec3 emissive{0.0f};
    int32_t emissive_texture = -1;  // index into Scene::textures, -1 for none
    std::array<glm::vec2, 3> emissive_uv{};
};

// What a triangle carries beyond its vertex attributes: the same for every
// triangle of a Mesh (see Triangle for the meaning of each field).
struct Material {
    int32_t texture = -1;
    float alpha = 1.0f;
    float alpha_cutoff = -1.0f;
    glm::vec3 emissive{0.0f};
    int32_t emissive_texture = -1;

    static Material of(const Triangle& t);
    // Bit for bit (so -0 and 0, or two NaNs, are told apart as the shaders would).
    bool same_bits(const Material& other) const;
};

// An indexed triangle mesh, structure of arrays: entry v of every attribute
// array belongs to vertex v; `indices` holds 3 vertex numbers per triangle.
// uvs, emissive_uvs and color_alpha may be empty: every vertex then has
// Triangle's default (0, 0 and 1).
struct Mesh {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;
    std::vector<glm::vec3> colors;  // rho
    std::vector<glm::vec2> uvs;
    std::vector<glm::vec2> emissive_uvs;
    std::vector<float> color_alpha;
    std::vector<uint32_t> indices;
    Material material;

    size_t vertex_count() const { return positions.size(); }
    size_t triangle_count() const { return indices.size() / 3; }
    // Appends a vertex (uv, emissive_uv, color_alpha at their defaults unless given).
    uint32_t add_vertex(glm::vec3 position, glm::vec3 normal, glm::vec3 rho);
    void set_uv(uint32_t v, glm::vec2 uv);
    void set_emissive_uv(uint32_t v, glm::vec2 uv);
    void set_color_alpha(uint32_t v, float a);
    void add_triangle(uint32_t a, uint32_t b, uint32_t c) { indices.insert(indices.end(), {a, b, c}); }
    // Appends corner c of t as a new vertex, returns its number.
    uint32_t add_corner(const Triangle& t, int c);
    // Vertex v's optional attributes: Triangle's defaults when the array is empty.
    glm::vec2 uv_at(uint32_t v) const { return uvs.empty() ? glm::vec2(0.0f) : uvs[v]; }
    glm::vec2 emissive_uv_at(uint32_t v) const { return emissive_uvs.empty() ? glm::vec2(0.0f) : emissive_uvs[v]; }
    float color_alpha_at(uint32_t v) const { return color_alpha.empty() ? 1.0f : color_alpha[v]; }
    // Triangle k as the reference path's setup reads it (the tiled path's
    // setup reads the arrays in place: core/setup.h).
    Triangle triangle(size_t k) const;
    // Empty when every array has one entry per vertex (or is an optional one
    // left empty), there are whole triangles and every index names a vertex;
    // else what is wrong.
    std::string problem() const;
};

struct Scene {
    std::string name;
    std::vector<Texture> textures;
    // A view the scene itself proposes (a glTF camera, automatic framing); its
    // focal length is `focal_over_height * H` for an image H pixels high.
    struct View {
        glm::vec3 position{0.0f};
        glm::mat3 rotation{1.0f};
        float focal_over_height = 1.0f;
        float near = 1e-3f;  // the near plane, scaled to the scene (scenes/framing.h)
        Encoding encoding = Encoding::Linear;  // glTF colours are meant to be seen through sRGB
    };
    std::optional<View> view;
    std::optional<Light> light;

    // Geometry. Triangles are numbered globally in submission order: mesh 0's
    // first, then mesh 1's, ...; depth ties go to the earlier one.
    const std::vector<Mesh>& meshes() const { return meshes_; }
    // For editing vertex attributes or the material in place; the vertex and
    // index counts must not change (mesh_starts_ counts them).
    Mesh& mesh(size_t m) { return meshes_[m]; }
    size_t triangle_count() const { return mesh_starts_.back(); }
    // Prefix sums: mesh m's triangles are [mesh_starts()[m], mesh_starts()[m + 1]).
    const std::vector<size_t>& mesh_starts() const { return mesh_starts_; }
    // Appends a mesh (an empty one is dropped); throws std::invalid_argument
    // when Mesh::problem() says it is malformed.
    void add_mesh(Mesh mesh);
    // Appends one triangle: to the last mesh when its material is the same
    // bits as t's, else to a new mesh; with 3 vertices of its own either way.
    void add(const Triangle& t);
    void clear_geometry();
    // Calls f(const Triangle&) for triangles [begin, end) in submission
    // order: one search for the first mesh, then a walk.
    template <class F>
    void for_each_triangle(size_t begin, size_t end, F&& f) const;

private:
    std::vector<Mesh> meshes_;
    std::vector<size_t> mesh_starts_{0};  // meshes_.size() + 1 entries
    size_t first_mesh_at(size_t triangle) const;
};

template <class F>
void Scene::for_each_triangle(size_t begin, size_t end, F&& f) const {
    end = std::min(end, triangle_count());
    if (begin >= end) return;
    for (size_t m = first_mesh_at(begin), i = begin; i < end; ++m) {
        const Mesh& mesh = meshes_[m];
        const size_t stop = std::min(end, mesh_starts_[m + 1]);
        for (size_t k = i - mesh_starts_[m]; i < stop; ++i, ++k) f(mesh.triangle(k));
    }
}

// The lab's face normal for the Cornell box: normalize(cross(v2 - v0, v1 - v0)).
glm::vec3 lab_face_normal(glm::vec3 v0, glm::vec3 v1, glm::vec3 v2);

}  // namespace raster
