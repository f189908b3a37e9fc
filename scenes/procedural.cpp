#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <utility>

#include "scenes/builtin.h"

namespace raster {

namespace {
constexpr int kRings = 16;
constexpr int kSegments = 32;

// One mesh per sphere; vertex (ring, segment) is shared by the triangles
// around it. The seam (segment kSegments, phi = 2 pi) has vertices of its
// own, and each pole one per segment, as their positions differ in the last
// bits (or the sign of a zero): each triangle keeps exactly the corners
// dir(ring, segment) gives it.
void add_sphere(Scene& s, glm::vec3 centre, float radius, glm::vec3 color) {
    auto dir = [](int ring, int seg) {
        float theta = std::numbers::pi_v<float> * ring / kRings;  // from the top (-y)
        float phi = 2.0f * std::numbers::pi_v<float> * seg / kSegments;
        return glm::vec3(std::sin(theta) * std::cos(phi), -std::cos(theta), std::sin(theta) * std::sin(phi));
    };
    Mesh mesh;
    constexpr size_t kMostVertices = (kRings + 1) * (kSegments + 1);
    mesh.positions.reserve(kMostVertices), mesh.normals.reserve(kMostVertices), mesh.colors.reserve(kMostVertices);
    mesh.indices.reserve(3 * 2 * kSegments * (kRings - 1));
    // Vertices are made when a triangle first uses them (the poles' last
    // column is never used), numbered in that order.
    constexpr uint32_t kNone = UINT32_MAX;
    std::array<uint32_t, (kRings + 1) * (kSegments + 1)> vertex;
    vertex.fill(kNone);
    auto at = [&](int r, int g) {
        uint32_t& v = vertex[static_cast<size_t>(r) * (kSegments + 1) + g];
        if (v == kNone) {
            glm::vec3 d = dir(r, g);
            v = mesh.add_vertex(centre + radius * d, d, color);
        }
        return v;
    };
    for (int r = 0; r < kRings; ++r)
        for (int g = 0; g < kSegments; ++g) {
            if (r != 0) mesh.add_triangle(at(r, g), at(r, g + 1), at(r + 1, g + 1));  // the caps have one triangle per segment
            if (r != kRings - 1) mesh.add_triangle(at(r, g), at(r + 1, g + 1), at(r + 1, g));
        }
    s.add_mesh(std::move(mesh));
}
}  // namespace

Scene sphere_grid(int n) {
    Scene s;
    s.name = "sphere-grid:" + std::to_string(n);
    // The default camera (z = -3.001, f = H) sees y in [-1.5, 1.5] at z = 0.
    const float extent = 3.0f, spacing = extent / n, radius = 0.45f * spacing;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            glm::vec3 centre(-0.5f * extent + (j + 0.5f) * spacing, -0.5f * extent + (i + 0.5f) * spacing, 0.0f);
            glm::vec3 color(0.25f + 0.5f * j / std::max(1, n - 1), 0.25f + 0.5f * i / std::max(1, n - 1),
                            0.75f - 0.25f * ((i + j) % 3));
            add_sphere(s, centre, radius, color);
        }
    return s;
}

Scene textured_plane() {
    // A 512x512 checker (8-texel cells, tinted by position so that mip levels
    // differ in colour as well as contrast), repeated every 2 units.
    constexpr int kSide = 512, kCell = 8;
    std::vector<uint32_t> image(kSide * kSide);
    for (int j = 0; j < kSide; ++j)
        for (int i = 0; i < kSide; ++i) {
            bool dark = ((i / kCell) + (j / kCell)) % 2 != 0;
            uint32_t r = dark ? 30 : 230, g = dark ? 40 : static_cast<uint32_t>(120 + i * 100 / kSide),
                     b = dark ? static_cast<uint32_t>(60 + j * 150 / kSide) : 200;
            image[static_cast<size_t>(j) * kSide + i] = r | g << 8 | b << 16 | 0xff000000u;
        }
    Scene s;
    s.name = "textured-plane";
    s.textures.push_back(Texture::from_rgba8(kSide, kSide, std::move(image)));
    // The floor y = 1 (below the default camera, y down) from just in front of
    // it to the far distance: the view grazes it, so most pixels minify.
    const float y = 1.0f, x0 = -200.0f, x1 = 200.0f, z0 = -2.5f, z1 = 400.0f, uv_per_unit = 0.5f;
    const glm::vec3 up(0.0f, -1.0f, 0.0f), white(1.0f);
    glm::vec3 a(x0, y, z0), b(x1, y, z0), c(x1, y, z1), d(x0, y, z1);
    auto uv = [&](glm::vec3 p) { return glm::vec2(p.x * uv_per_unit, p.z * uv_per_unit); };
    Mesh plane;
    plane.material.texture = 0;
    for (glm::vec3 corner : {a, b, c, d}) plane.set_uv(plane.add_vertex(corner, up, white), uv(corner));
    plane.add_triangle(0, 1, 2);
    plane.add_triangle(0, 2, 3);
    s.add_mesh(std::move(plane));
    return s;
}

Scene random_scene(uint64_t seed, const RandomSceneOptions& options) {
    std::mt19937_64 rng(seed);
    auto uni = [&](float a, float b) { return std::uniform_real_distribution<float>(a, b)(rng); };
    auto vec = [&](float a, float b) { return glm::vec3(uni(a, b), uni(a, b), uni(a, b)); };
    auto unit = [&] {
        glm::vec3 v = vec(-1, 1);
        return glm::length(v) > 1e-3f ? glm::normalize(v) : glm::vec3(0, 0, -1);
    };
    Scene s;
    s.name = "random:" + std::to_string(seed);
    if (options.textured) {
        // Odd sizes exercise wrapping and the mip chain's clamped coordinates.
        std::vector<uint32_t> image(5 * 3);
        for (uint32_t& texel : image) texel = static_cast<uint32_t>(rng()) | 0xff000000u;
        Texture tex = Texture::from_rgba8(5, 3, std::move(image));
        tex.wrap_s = Wrap::Repeat, tex.wrap_t = Wrap::MirroredRepeat;
        tex.mag = (seed & 1) != 0 ? Filter::Linear : Filter::Nearest;
        tex.min = (seed & 2) != 0 ? Filter::Linear : Filter::Nearest;
        tex.mip = static_cast<MipMode>(seed / 4 % 3);
        s.textures.push_back(tex);
    }
    std::vector<Triangle> triangles;
    for (int i = 0; i < options.triangles; ++i) {
        Triangle t;
        glm::vec3 centre = vec(-1.5f, 1.5f);
        centre.z = uni(-1.0f, 3.0f);
        int kind = static_cast<int>(rng() % 8);
        float size = 0.5f;
        if (kind == 0) size = 0.01f;   // tiny
        if (kind == 1) size = 20.0f;   // huge, crossing the near plane and the guard band
        for (auto& p : t.pos) p = centre + size * vec(-1, 1);
        if (kind == 2) t.pos[2] = t.pos[0] + 0.37f * (t.pos[1] - t.pos[0]);  // degenerate
        if (kind == 3) t.pos[1] = t.pos[0];                                   // two equal vertices
        if (kind == 4) for (auto& p : t.pos) p.x += 40.0f;                    // off-screen
        if (kind == 5 && !triangles.empty()) {                                 // same plane as the last one
            t = triangles.back();
            std::swap(t.pos[0], t.pos[1]);
            t.rho[0] = vec(0, 1);
        }
        if (kind == 6) { t.pos[0].z = -2.0f, t.pos[1].z = -2.9f; }  // behind a camera at z = -3.001 + near
        if (kind != 5) {
            if (rng() % 2) {
                glm::vec3 n = unit();
                t.normal = {n, n, n};
            } else {
                t.normal = {unit(), unit(), unit()};
            }
            glm::vec3 c = vec(0, 1);
            t.rho = {c, c, c};
            if (rng() % 2) t.rho = {vec(0, 1), vec(0, 1), vec(0, 1)};
            for (auto& uv : t.uv) uv = glm::vec2(uni(-2, 3), uni(-2, 3));
            t.texture = options.textured && rng() % 3 == 0 ? 0 : -1;
        }
        triangles.push_back(t);
    }
    for (const Triangle& t : triangles) s.add(t);
    return s;
}

}  // namespace raster
