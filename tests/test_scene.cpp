// The indexed Scene: meshes, the global triangle numbering both paths walk,
// Scene::add's soup, and the procedural sphere grid's shared vertices.
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "scenes/builtin.h"
#include "test_util.h"

namespace raster {
namespace {

template <class T>
bool same_bits(const T& a, const T& b) {
    return std::memcmp(&a, &b, sizeof(T)) == 0;
}

// Every field of two triangles, bit for bit.
::testing::AssertionResult same_triangle(const Triangle& a, const Triangle& b) {
    const bool same = same_bits(a.pos, b.pos) && same_bits(a.normal, b.normal) && same_bits(a.rho, b.rho) &&
                      same_bits(a.uv, b.uv) && a.texture == b.texture && same_bits(a.alpha, b.alpha) &&
                      same_bits(a.alpha_cutoff, b.alpha_cutoff) && same_bits(a.color_alpha, b.color_alpha) &&
                      same_bits(a.emissive, b.emissive) && a.emissive_texture == b.emissive_texture &&
                      same_bits(a.emissive_uv, b.emissive_uv);
    if (same) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "triangles differ (first corner " << a.pos[0].x << "," << a.pos[0].y
                                         << "," << a.pos[0].z << " vs " << b.pos[0].x << "," << b.pos[0].y << ","
                                         << b.pos[0].z << ")";
}

// A mesh of `count` triangles in a strip over count + 2 shared vertices;
// triangle k's first corner has x = first + k, so a triangle names its
// global number.
Mesh strip(size_t first, size_t count) {
    Mesh mesh;
    for (size_t v = 0; v < count + 2; ++v)
        mesh.add_vertex(glm::vec3(static_cast<float>(first + v), static_cast<float>(v % 2), 1.0f),
                        glm::vec3(0, 0, -1), glm::vec3(0.5f));
    for (uint32_t k = 0; k < count; ++k) mesh.add_triangle(k, k + 1, k + 2);
    return mesh;
}

TEST(Scene, ForEachTriangleWalksEveryRangeInSubmissionOrder) {
    Scene scene;
    size_t total = 0;
    for (size_t count : {1, 5, 0, 3, 7, 1, 2}) {  // the empty mesh is dropped
        scene.add_mesh(strip(total, count));
        total += count;
    }
    ASSERT_EQ(scene.triangle_count(), total);
    EXPECT_EQ(scene.meshes().size(), 6u);
    for (size_t begin = 0; begin <= total; ++begin)
        for (size_t end = begin; end <= total + 2; ++end) {
            std::vector<float> seen;
            scene.for_each_triangle(begin, end, [&](const Triangle& t) { seen.push_back(t.pos[0].x); });
            std::vector<float> want;
            for (size_t i = begin; i < std::min(end, total); ++i) want.push_back(static_cast<float>(i));
            ASSERT_EQ(seen, want) << "[" << begin << ", " << end << ")";
        }
}

// Scene::add keeps every bit of every triangle, in order, and starts a new
// mesh exactly where the material's bits change (-0 is not 0).
TEST(Scene, AddKeepsEveryBitAndSplitsMeshesByMaterial) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-2.0f, 2.0f);
    auto vec3 = [&] { return glm::vec3(u(rng), u(rng), u(rng)); };
    std::vector<Triangle> soup;
    size_t material_changes = 0;
    for (int i = 0; i < 200; ++i) {
        Triangle t;
        for (int c = 0; c < 3; ++c) {
            t.pos[c] = vec3(), t.normal[c] = vec3(), t.rho[c] = vec3();
            if (rng() % 2) t.uv[c] = glm::vec2(u(rng), rng() % 2 ? -0.0f : 0.0f);
            if (rng() % 3 == 0) t.emissive_uv[c] = glm::vec2(-0.0f, u(rng));
            if (rng() % 3 == 0) t.color_alpha[c] = rng() % 2 ? 1.0f : u(rng);
        }
        const int kind = static_cast<int>(rng() % 6);  // mostly the previous material
        if (kind == 1) t.texture = 0;
        if (kind == 2) t.emissive = glm::vec3(-0.0f, 0.0f, 0.0f);
        if (kind == 3) t.alpha = 0.5f, t.alpha_cutoff = 0.25f;
        if (kind == 4) t.emissive_texture = 1, t.emissive = glm::vec3(1.0f);
        if (!soup.empty()) {
            const Material before = Material::of(soup.back()), now = Material::of(t);
            material_changes += std::memcmp(&before, &now, sizeof(Material)) != 0;  // 7 4-byte fields, no padding
        }
        soup.push_back(t);
    }
    Scene scene = test::scene_of(soup);
    ASSERT_EQ(scene.triangle_count(), soup.size());
    EXPECT_EQ(scene.meshes().size(), material_changes + 1);
    for (const Mesh& mesh : scene.meshes()) {
        EXPECT_EQ(mesh.vertex_count(), 3 * mesh.triangle_count());  // a soup: 3 vertices each
        EXPECT_EQ(mesh.problem(), "");
    }
    const std::vector<Triangle> back = test::triangles_of(scene);
    for (size_t i = 0; i < soup.size(); ++i) ASSERT_TRUE(same_triangle(back[i], soup[i])) << "triangle " << i;
}

TEST(Scene, DefaultAttributesLeaveOptionalArraysEmpty) {
    Scene scene;
    scene.add(test::flat_triangle({0, 0, 1}, {1, 0, 1}, {0, 1, 1}, glm::vec3(1)));
    const Mesh& mesh = scene.meshes().at(0);
    EXPECT_TRUE(mesh.uvs.empty());
    EXPECT_TRUE(mesh.emissive_uvs.empty());
    EXPECT_TRUE(mesh.color_alpha.empty());
}

TEST(Scene, MalformedMeshesAreRefused) {
    Mesh bad_index = strip(0, 2);
    bad_index.indices[4] = 4;  // 4 vertices: 0..3
    EXPECT_THROW(Scene().add_mesh(bad_index), std::invalid_argument);
    Mesh partial = strip(0, 2);
    partial.indices.pop_back();
    EXPECT_THROW(Scene().add_mesh(partial), std::invalid_argument);
    Mesh short_normals = strip(0, 2);
    short_normals.normals.pop_back();
    EXPECT_THROW(Scene().add_mesh(short_normals), std::invalid_argument);
    Mesh short_uvs = strip(0, 2);
    short_uvs.uvs.assign(1, glm::vec2(0.0f));
    EXPECT_THROW(Scene().add_mesh(short_uvs), std::invalid_argument);
    Scene ok;
    EXPECT_NO_THROW(ok.add_mesh(strip(0, 2)));
    EXPECT_EQ(ok.triangle_count(), 2u);
}

// The sphere grid as a triangle soup, written out again from SPEC's UV
// sphere (16 rings x 32 segments, corners at dir(ring, segment)): the
// indexed grid must give exactly these triangles, in this order.
std::vector<Triangle> sphere_grid_soup(int n) {
    constexpr int kRings = 16, kSegments = 32;
    std::vector<Triangle> soup;
    const float extent = 3.0f, spacing = extent / n, radius = 0.45f * spacing;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            glm::vec3 centre(-0.5f * extent + (j + 0.5f) * spacing, -0.5f * extent + (i + 0.5f) * spacing, 0.0f);
            glm::vec3 color(0.25f + 0.5f * j / std::max(1, n - 1), 0.25f + 0.5f * i / std::max(1, n - 1),
                            0.75f - 0.25f * ((i + j) % 3));
            auto dir = [](int ring, int seg) {
                float theta = std::numbers::pi_v<float> * ring / kRings;
                float phi = 2.0f * std::numbers::pi_v<float> * seg / kSegments;
                return glm::vec3(std::sin(theta) * std::cos(phi), -std::cos(theta), std::sin(theta) * std::sin(phi));
            };
            auto tri = [&](glm::vec3 a, glm::vec3 b, glm::vec3 c) {
                Triangle t;
                t.pos = {centre + radius * a, centre + radius * b, centre + radius * c};
                t.normal = {a, b, c};
                t.rho = {color, color, color};
                soup.push_back(t);
            };
            for (int r = 0; r < kRings; ++r)
                for (int g = 0; g < kSegments; ++g) {
                    glm::vec3 a = dir(r, g), b = dir(r, g + 1), c = dir(r + 1, g), d = dir(r + 1, g + 1);
                    if (r != 0) tri(a, b, d);
                    if (r != kRings - 1) tri(a, d, c);
                }
        }
    return soup;
}

TEST(SphereGrid, SharedVerticesGiveTheSoupsTriangles) {
    for (int n : {1, 3}) {
        const Scene grid = sphere_grid(n);
        const std::vector<Triangle> soup = sphere_grid_soup(n);
        ASSERT_EQ(grid.triangle_count(), soup.size());
        const std::vector<Triangle> got = test::triangles_of(grid);
        for (size_t i = 0; i < soup.size(); ++i) ASSERT_TRUE(same_triangle(got[i], soup[i])) << "triangle " << i;
        // One mesh per sphere; vertices: 32 at each pole (one per segment
        // that meets it), 33 on each of the 15 rings between (the seam twice).
        ASSERT_EQ(grid.meshes().size(), static_cast<size_t>(n * n));
        for (const Mesh& mesh : grid.meshes()) EXPECT_EQ(mesh.vertex_count(), 2u * 32 + 15 * 33);
    }
}

}  // namespace
}  // namespace raster
