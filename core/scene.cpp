#include "core/scene.h"

#include <cmath>
#include <cstring>
#include <stdexcept>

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

Material Material::of(const Triangle& t) {
    return {t.texture, t.alpha, t.alpha_cutoff, t.emissive, t.emissive_texture};
}

namespace {
template <class T>
bool same_bits(const T& a, const T& b) {
    return std::memcmp(&a, &b, sizeof(T)) == 0;
}

// Sets entry v of an optional attribute array, filling it with the default
// first if it was still empty; a default value leaves an empty array empty.
template <class T>
void set_optional(std::vector<T>& values, size_t vertices, uint32_t v, const T& value, const T& fallback) {
    if (values.empty()) {
        if (same_bits(value, fallback)) return;
        values.assign(vertices, fallback);
    }
    values[v] = value;
}
}  // namespace

bool Material::same_bits(const Material& o) const {
    using raster::same_bits;
    return same_bits(texture, o.texture) && same_bits(alpha, o.alpha) && same_bits(alpha_cutoff, o.alpha_cutoff) &&
           same_bits(emissive, o.emissive) && same_bits(emissive_texture, o.emissive_texture);
}

uint32_t Mesh::add_vertex(glm::vec3 position, glm::vec3 normal, glm::vec3 rho) {
    positions.push_back(position);
    normals.push_back(normal);
    colors.push_back(rho);
    if (!uvs.empty()) uvs.emplace_back(0.0f);
    if (!emissive_uvs.empty()) emissive_uvs.emplace_back(0.0f);
    if (!color_alpha.empty()) color_alpha.push_back(1.0f);
    return static_cast<uint32_t>(positions.size() - 1);
}

void Mesh::set_uv(uint32_t v, glm::vec2 uv) { set_optional(uvs, vertex_count(), v, uv, glm::vec2(0.0f)); }
void Mesh::set_emissive_uv(uint32_t v, glm::vec2 uv) {
    set_optional(emissive_uvs, vertex_count(), v, uv, glm::vec2(0.0f));
}
void Mesh::set_color_alpha(uint32_t v, float a) { set_optional(color_alpha, vertex_count(), v, a, 1.0f); }

uint32_t Mesh::add_corner(const Triangle& t, int c) {
    uint32_t v = add_vertex(t.pos[c], t.normal[c], t.rho[c]);
    set_uv(v, t.uv[c]);
    set_emissive_uv(v, t.emissive_uv[c]);
    set_color_alpha(v, t.color_alpha[c]);
    return v;
}

Triangle Mesh::triangle(size_t k) const {
    Triangle t;
    for (int c = 0; c < 3; ++c) {
        const uint32_t v = indices[3 * k + c];
        t.pos[c] = positions[v];
        t.normal[c] = normals[v];
        t.rho[c] = colors[v];
        t.uv[c] = uv_at(v);
        t.emissive_uv[c] = emissive_uv_at(v);
        t.color_alpha[c] = color_alpha_at(v);
    }
    t.texture = material.texture;
    t.alpha = material.alpha;
    t.alpha_cutoff = material.alpha_cutoff;
    t.emissive = material.emissive;
    t.emissive_texture = material.emissive_texture;
    return t;
}

std::string Mesh::problem() const {
    const size_t n = vertex_count();
    auto sized = [n](size_t size, bool optional) { return size == n || (optional && size == 0); };
    if (!sized(normals.size(), false) || !sized(colors.size(), false) || !sized(uvs.size(), true) ||
        !sized(emissive_uvs.size(), true) || !sized(color_alpha.size(), true))
        return "a vertex attribute array has not one entry per vertex (" + std::to_string(n) + " vertices)";
    if (indices.size() % 3 != 0) return std::to_string(indices.size()) + " indices are not whole triangles";
    for (uint32_t index : indices)
        if (index >= n) return "index " + std::to_string(index) + " names no vertex (" + std::to_string(n) + ")";
    return {};
}

void Scene::add_mesh(Mesh mesh) {
    if (std::string why = mesh.problem(); !why.empty()) throw std::invalid_argument("mesh: " + why);
    if (mesh.indices.empty()) return;
    mesh_starts_.push_back(triangle_count() + mesh.triangle_count());
    meshes_.push_back(std::move(mesh));
}

void Scene::add(const Triangle& t) {
    const Material material = Material::of(t);
    if (meshes_.empty() || !meshes_.back().material.same_bits(material)) {
        meshes_.emplace_back().material = material;
        mesh_starts_.push_back(triangle_count());
    }
    Mesh& mesh = meshes_.back();
    uint32_t a = mesh.add_corner(t, 0), b = mesh.add_corner(t, 1), c = mesh.add_corner(t, 2);
    mesh.add_triangle(a, b, c);
    ++mesh_starts_.back();
}

void Scene::clear_geometry() {
    meshes_.clear();
    mesh_starts_.assign(1, 0);
}

// The last mesh whose first triangle is at or before `triangle` (empty
// meshes are never stored, so it holds it).
size_t Scene::first_mesh_at(size_t triangle) const {
    auto it = std::upper_bound(mesh_starts_.begin(), mesh_starts_.end(), triangle);
    return static_cast<size_t>(it - mesh_starts_.begin()) - 1;
}

}  // namespace raster
