#include "core/scene.h"

#include <cmath>

namespace raster {

std::optional<Mode> parse_mode(std::string_view name) {
    for (Mode m : kAllModes)
        if (name == mode_name(m)) return m;
    return std::nullopt;
}

const char* mode_name(Mode mode) {
    switch (mode) {
        case Mode::Points: return "points";
        case Mode::Wireframe: return "wireframe";
        case Mode::Flat: return "flat";
        case Mode::Vertex: return "vertex";
        case Mode::Pixel: return "pixel";
    }
    return "?";
}

glm::mat3 mat3_from_rows(glm::vec3 r0, glm::vec3 r1, glm::vec3 r2) {
    return glm::transpose(glm::mat3(r0, r1, r2));
}

glm::mat3 rotation_from_angles(float yaw, float pitch, float roll) {
    float cy = std::cos(yaw), sy = std::sin(yaw);
    float cp = std::cos(pitch), sp = std::sin(pitch);
    float cr = std::cos(roll), sr = std::sin(roll);
    glm::mat3 ry = mat3_from_rows({cy, 0, sy}, {0, 1, 0}, {-sy, 0, cy});
    glm::mat3 rx = mat3_from_rows({1, 0, 0}, {0, cp, -sp}, {0, sp, cp});
    glm::mat3 rz = mat3_from_rows({cr, -sr, 0}, {sr, cr, 0}, {0, 0, 1});
    return rz * rx * ry;
}

glm::vec3 lab_face_normal(glm::vec3 v0, glm::vec3 v1, glm::vec3 v2) {
    return glm::normalize(glm::cross(v2 - v0, v1 - v0));
}

}  // namespace raster
