// Scene data both render paths consume: world-space triangles with per-vertex
// attributes, textures (core/texture.h), and the camera and light SPEC.md defines.
#pragma once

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

struct Scene {
    std::string name;
    std::vector<Triangle> triangles;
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
};

// The lab's face normal for the Cornell box: normalize(cross(v2 - v0, v1 - v0)).
glm::vec3 lab_face_normal(glm::vec3 v0, glm::vec3 v1, glm::vec3 v2);

}  // namespace raster
