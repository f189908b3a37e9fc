// Tiny triangles (sub-pixel to 4x4 pixels), whose short rows the span
// kernels pack into shared 8-lane blocks (core/raster.cpp, draw_rows):
// each pixel's coverage, depth and colour against an independent double
// precision computation, and the tiled path equal to the reference byte for
// byte over many of them together in every mode and recipe.
#include <cmath>
#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "core/framebuffer.h"
#include "core/reference.h"
#include "test_util.h"
#include "tiler/tiled_renderer.h"

namespace raster {
namespace {

constexpr int kW = 64, kH = 48;
constexpr float kF = 64.0f;

// Light that leaves the colour alone: rho x (0 x scale + 1) = rho exactly,
// so the expected colour is the interpolated reflectance in every mode.
RenderSettings neutral_settings(Mode mode) {
    RenderSettings s = test::settings_for(test::identity_camera(kF), mode);
    s.light.power = glm::vec3(0.0f);
    s.light.indirect = glm::vec3(1.0f);
    return s;
}

struct TinyTriangle {
    glm::dvec2 screen[3];
    double z[3];
    Triangle tri;
};

// A triangle whose screen bounding box is at most `size` pixels wide and
// high, at random depths, with a different colour at each vertex.
TinyTriangle random_tiny(std::mt19937& rng, double size) {
    std::uniform_real_distribution<double> pos(2.0, kW - 6.0), posy(2.0, kH - 6.0), d(0.0, size), depth(1.0, 4.0),
        colour(0.05, 0.95);
    TinyTriangle t;
    const double x0 = pos(rng), y0 = posy(rng);
    for (int i = 0; i < 3; ++i) {
        t.screen[i] = {x0 + d(rng), y0 + d(rng)};
        t.z[i] = depth(rng);
    }
    glm::vec3 p[3];
    for (int i = 0; i < 3; ++i)
        p[i] = test::unproject(static_cast<float>(t.screen[i].x), static_cast<float>(t.screen[i].y),
                               static_cast<float>(t.z[i]), kF, kW, kH);
    t.tri = test::flat_triangle(p[0], p[1], p[2], glm::vec3(1.0f));
    for (int i = 0; i < 3; ++i) {
        t.tri.rho[i] = glm::vec3(colour(rng), colour(rng), colour(rng));
        // Projected from the float positions the renderer sees.
        t.screen[i] = {kF * p[i].x / p[i].z + 0.5 * kW, kF * p[i].y / p[i].z + 0.5 * kH};
        t.z[i] = p[i].z;
    }
    return t;
}

double edge(glm::dvec2 a, glm::dvec2 b, glm::dvec2 p) { return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x); }

int to_byte(double c) { return static_cast<int>(std::lround(std::clamp(c, 0.0, 1.0) * 255.0)); }

// Every pixel of one tiny triangle drawn alone: drawn exactly where its
// centre is inside (centres within 1e-4 pixel of an edge are left to the
// fill rule), with zinv = the plane through the vertices' 1 / z and the
// colour perspective-correctly interpolated, both in double. Returns the number of pixels checked inside.
int check_alone(const TinyTriangle& t, Mode mode, const std::string& what) {
    Scene scene;
    scene.add(t.tri);
    Framebuffer fb(kW, kH);
    ReferenceRenderer().render(scene, neutral_settings(mode), fb);
    const glm::dvec2 a = t.screen[0], b = t.screen[1], c = t.screen[2];
    const double area = edge(a, b, c);
    int inside_count = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const glm::dvec2 p(x + 0.5, y + 0.5);
            double w0 = edge(b, c, p), w1 = edge(c, a, p), w2 = edge(a, b, p);
            if (area < 0) w0 = -w0, w1 = -w1, w2 = -w2;
            const double margin = 1e-4 * std::max(1.0, std::sqrt(glm::dot(b - a, b - a)));
            if (std::abs(w0) < margin || std::abs(w1) < margin || std::abs(w2) < margin) continue;
            const bool inside = area != 0 && w0 > 0 && w1 > 0 && w2 > 0;
            const size_t i = static_cast<size_t>(y) * kW + x;
            if (!inside) {
                EXPECT_EQ(fb.depth[i], 0.0f) << what << ": pixel " << x << "," << y << " outside drawn";
                continue;
            }
            ++inside_count;
            const double l[3] = {w0 / std::abs(area), w1 / std::abs(area), w2 / std::abs(area)};
            double zinv = 0.0, rgb[3] = {0, 0, 0};
            for (int v = 0; v < 3; ++v) {
                zinv += l[v] / t.z[v];
                for (int ch = 0; ch < 3; ++ch) rgb[ch] += l[v] / t.z[v] * t.tri.rho[v][ch];
            }
            EXPECT_NEAR(fb.depth[i], zinv, 1e-4 * zinv) << what << ": zinv at " << x << "," << y;
            for (int ch = 0; ch < 3; ++ch) {
                const double expected = rgb[ch] / zinv;
                const int got = static_cast<int>((fb.color[i] >> (8 * ch)) & 0xffu);
                EXPECT_NEAR(got, to_byte(expected), 1) << what << ": channel " << ch << " at " << x << "," << y;
            }
        }
    return inside_count;
}

TEST(SmallTriangles, EachPixelMatchesDoublePrecisionAlone) {
    std::mt19937 rng(11);
    int pixels = 0;
    for (int trial = 0; trial < 2000; ++trial) {
        const double size = trial % 4 == 0 ? 0.8 : 1.0 + (trial % 4);  // sub-pixel to 4x4
        const TinyTriangle t = random_tiny(rng, size);
        for (Mode mode : {Mode::Flat, Mode::Vertex, Mode::Pixel}) {
            pixels += check_alone(t, mode, "trial " + std::to_string(trial) + " " + mode_name(mode));
            if (::testing::Test::HasFailure()) return;
        }
    }
    EXPECT_GT(pixels, 3 * 1000);  // the triangles did cover pixels (about 0.6 each)
}

// Many tiny triangles overlapping in one scene, with the recipes the packed
// kernels serve (plain, smooth normals, constant emission, MASK with a
// varying alpha), in both encodings: the tiled path's bytes equal the reference's.
TEST(SmallTriangles, TiledEqualsReferenceWithManyTinyTriangles) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    Scene scene;
    for (int i = 0; i < 3000; ++i) {
        TinyTriangle t = random_tiny(rng, 0.5 + 4.0 * u(rng));
        switch (i % 5) {
            case 1: t.tri.emissive = glm::vec3(u(rng), u(rng), u(rng)); break;
            case 2:
                t.tri.alpha_cutoff = 0.5f;
                t.tri.color_alpha = {u(rng), u(rng), u(rng)};
                break;
            case 3:
                t.tri.normal = {glm::normalize(glm::vec3(u(rng), u(rng), -1.0f)), glm::vec3(0, 0, -1),
                                glm::normalize(glm::vec3(-u(rng), u(rng), -1.0f))};
                break;
            default: break;
        }
        scene.add(t.tri);
    }
    for (Mode mode : {Mode::Flat, Mode::Vertex, Mode::Pixel}) {
        for (Encoding e : {Encoding::Linear, Encoding::Srgb}) {
            RenderSettings set = test::settings_for(test::identity_camera(kF), mode);
            set.encoding = e;
            Framebuffer ref(kW, kH);
            ReferenceRenderer().render(scene, set, ref);
            uint64_t drawn = 0;
            for (float d : ref.depth) drawn += d > 0.0f;
            EXPECT_GT(drawn, kW * kH / 4u);
            for (int tile : {8, 16, 64})
                for (int threads : {1, 2}) {
                    TiledRenderer tiled(TiledOptions{threads, tile});
                    Framebuffer til(kW, kH);
                    tiled.render(scene, set, til);
                    EXPECT_EQ(std::memcmp(ref.color.data(), til.color.data(), ref.color.size() * 4), 0)
                        << mode_name(mode) << " tile " << tile << " threads " << threads;
                    EXPECT_EQ(std::memcmp(ref.depth.data(), til.depth.data(), ref.depth.size() * 4), 0)
                        << mode_name(mode) << " tile " << tile << " threads " << threads;
                }
        }
    }
}

}  // namespace
}  // namespace raster
