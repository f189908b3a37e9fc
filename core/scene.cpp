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

namespace {
// Maps an integer texel coordinate into [0, n) by the sampler's wrap mode.
int wrap_index(int i, int n, Wrap mode) {
    switch (mode) {
        case Wrap::ClampToEdge: return i < 0 ? 0 : (i >= n ? n - 1 : i);
        case Wrap::MirroredRepeat: {
            int period = 2 * n;
            int m = ((i % period) + period) % period;
            return m < n ? m : period - 1 - m;
        }
        case Wrap::Repeat: break;
    }
    return ((i % n) + n) % n;
}

// Brings a texture coordinate into a small range with the same sample, so
// that float -> int cannot overflow: clamping saturates, and repeat and
// mirrored repeat both have a period dividing 2.
float tame(float t, Wrap mode) {
    if (!(t == t)) return 0.0f;  // NaN
    if (mode == Wrap::ClampToEdge) return t < -1.0f ? -1.0f : (t > 2.0f ? 2.0f : t);
    if (!std::isfinite(t)) return 0.0f;
    return t - std::floor(t * 0.5f) * 2.0f;
}
}  // namespace

glm::vec3 Texture::sample(float u, float v) const {
    if (width <= 0 || height <= 0) return glm::vec3(1.0f);
    float x = tame(u, wrap_s) * width;
    float y = tame(v, wrap_t) * height;
    auto at = [&](int ix, int iy) {
        return texels[static_cast<size_t>(wrap_index(iy, height, wrap_t)) * width +
                      wrap_index(ix, width, wrap_s)];
    };
    if (!bilinear) return at(static_cast<int>(std::floor(x)), static_cast<int>(std::floor(y)));
    x -= 0.5f;
    y -= 0.5f;
    float fx = std::floor(x), fy = std::floor(y);
    int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
    float tx = x - fx, ty = y - fy;
    glm::vec3 top = at(ix, iy) * (1.0f - tx) + at(ix + 1, iy) * tx;
    glm::vec3 bottom = at(ix, iy + 1) * (1.0f - tx) + at(ix + 1, iy + 1) * tx;
    return top * (1.0f - ty) + bottom * ty;
}

}  // namespace raster
