// Coverage by the fill rule, against independent computations: which pixel
// centres a shape contains, and how many triangles draw each pixel.
#include <cmath>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "core/framebuffer.h"
#include "core/reference.h"
#include "test_util.h"

namespace raster {
namespace {

constexpr int kW = 64, kH = 48;
constexpr float kF = 64.0f;  // with z = 1, screen = 64 X + 32: exact for short binary fractions

std::vector<bool> covered(const Scene& s, Mode mode = Mode::Flat) {
    Framebuffer fb(kW, kH);
    ReferenceRenderer().render(s, test::settings_for(test::identity_camera(kF), mode), fb);
    std::vector<bool> c(fb.depth.size());
    for (size_t i = 0; i < c.size(); ++i) c[i] = fb.depth[i] > 0.0f;
    return c;
}

glm::vec3 at(float x, float y) { return test::unproject(x, y, 1.0f, kF, kW, kH); }

// An axis-aligned rectangle of two triangles covers exactly the pixels whose
// centres lie in [x0, x1) x [y0, y1), including centres exactly on its top
// and left edges and excluding those on its bottom and right edges.
TEST(Coverage, RectangleOfTwoTrianglesFillsExactlyItsPixelCentres) {
    const float rects[][4] = {{10.25f, 5.5f, 40.75f, 30.5f}, {0.5f, 0.5f, 1.5f, 1.5f},
                              {3.0f, 2.0f, 3.75f, 9.0f},     {-5.0f, -3.0f, 70.0f, 50.0f},
                              {20.5f, 10.0f, 20.5f, 20.0f},  {7.125f, 7.375f, 33.5f, 7.5f}};
    for (const auto& r : rects) {
        for (Mode mode : {Mode::Flat, Mode::Vertex, Mode::Pixel}) {
            Scene s;
            glm::vec3 a = at(r[0], r[1]), b = at(r[2], r[1]), c = at(r[2], r[3]), d = at(r[0], r[3]);
            s.add(test::flat_triangle(a, b, c, glm::vec3(1)));
            s.add(test::flat_triangle(a, c, d, glm::vec3(1)));
            std::vector<bool> got = covered(s, mode);
            int expected_count = 0;
            for (int y = 0; y < kH; ++y)
                for (int x = 0; x < kW; ++x) {
                    float xc = x + 0.5f, yc = y + 0.5f;
                    bool inside = xc >= r[0] && xc < r[2] && yc >= r[1] && yc < r[3];
                    expected_count += inside;
                    ASSERT_EQ(got[y * kW + x], inside)
                        << "rect " << r[0] << "," << r[1] << "-" << r[2] << "," << r[3] << " pixel " << x << "," << y;
                }
            if (r[0] == 10.25f) {
                EXPECT_EQ(expected_count, 31 * 25);  // centres 10.5 .. 40.5, 5.5 .. 29.5
            }
        }
    }
}

// Signed area test in double: positive when p is to the right of a->b in a
// y-down raster for a clockwise-on-screen triangle.
double edge(glm::dvec2 a, glm::dvec2 b, glm::dvec2 p) {
    return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
}

// A single triangle covers exactly the pixel centres strictly inside it
// (an independent point-in-triangle test); centres exactly on an edge are
// left to the fill rule and checked by the other tests.
TEST(Coverage, SingleTriangleMatchesPointInTriangle) {
    std::mt19937 rng(7);
    auto coord = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo * 4, hi * 4)(rng) / 4.0f; };
    int pixels = 0;
    for (int trial = 0; trial < 300; ++trial) {
        glm::vec2 v[3];
        for (auto& p : v) p = {coord(-8, kW + 8), coord(-8, kH + 8)};
        Scene s;
        s.add(test::flat_triangle(at(v[0].x, v[0].y), at(v[1].x, v[1].y), at(v[2].x, v[2].y), glm::vec3(1)));
        std::vector<bool> got = covered(s);
        glm::dvec2 a(v[0]), b(v[1]), c(v[2]);
        double area = edge(a, b, c);
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x) {
                glm::dvec2 p(x + 0.5, y + 0.5);
                double e0 = edge(a, b, p), e1 = edge(b, c, p), e2 = edge(c, a, p);
                if (area < 0) e0 = -e0, e1 = -e1, e2 = -e2;
                if (e0 == 0 || e1 == 0 || e2 == 0) continue;  // on an edge: the fill rule decides
                bool inside = area != 0 && e0 > 0 && e1 > 0 && e2 > 0;
                pixels += inside;
                ASSERT_EQ(got[y * kW + x], inside) << "trial " << trial << " pixel " << x << "," << y;
            }
    }
    EXPECT_GT(pixels, 10000);  // the trials did cover something
}

// A subdivided, jittered grid of triangles covering the whole screen: every
// pixel is drawn by exactly one triangle (no cracks, no double writes).
// Each triangle is rendered alone and the coverage counted here.
TEST(Coverage, JitteredMeshCoversEveryPixelExactlyOnce) {
    for (unsigned seed : {1u, 2u, 3u}) {
        std::mt19937 rng(seed);
        std::uniform_real_distribution<float> jitter(-0.3f, 0.3f);  // cells stay convex
        const int g = 7;  // cells per side
        const float x0 = -3.0f, y0 = -2.0f, cw = (kW + 6.0f) / g, ch = (kH + 4.0f) / g;
        std::vector<glm::vec3> grid((g + 1) * (g + 1));
        for (int j = 0; j <= g; ++j)
            for (int i = 0; i <= g; ++i) {
                bool border = i == 0 || j == 0 || i == g || j == g;
                float x = x0 + cw * (i + (border ? 0 : jitter(rng)));
                float y = y0 + ch * (j + (border ? 0 : jitter(rng)));
                // Depth varies too, so the vertices are not all on one plane.
                grid[j * (g + 1) + i] = test::unproject(x, y, 1.0f + 0.05f * ((i * 7 + j * 3) % 5), kF, kW, kH);
            }
        std::vector<int> count(kW * kH, 0);
        for (int j = 0; j < g; ++j)
            for (int i = 0; i < g; ++i) {
                glm::vec3 a = grid[j * (g + 1) + i], b = grid[j * (g + 1) + i + 1];
                glm::vec3 c = grid[(j + 1) * (g + 1) + i + 1], d = grid[(j + 1) * (g + 1) + i];
                Triangle tris[2];
                if (rng() % 2) tris[0] = test::flat_triangle(a, b, c, glm::vec3(1)), tris[1] = test::flat_triangle(a, c, d, glm::vec3(1));
                else tris[0] = test::flat_triangle(a, b, d, glm::vec3(1)), tris[1] = test::flat_triangle(b, c, d, glm::vec3(1));
                for (const Triangle& t : tris) {
                    Scene s;
                    s.add(t);
                    std::vector<bool> c1 = covered(s);
                    for (size_t k = 0; k < c1.size(); ++k) count[k] += c1[k];
                }
            }
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x)
                ASSERT_EQ(count[y * kW + x], 1) << "seed " << seed << " pixel " << x << "," << y;
    }
}

// Wireframe lines (docs/architecture.md "Modes"): an edge from a to b takes
// steps = ceil(max(|dx|, |dy|)) steps, one pixel per step along the longer
// axis; sample k at t = k / steps lights pixel (floor x, floor y). The
// expected pixel set is computed here in double; a sample within 1e-3 of a
// pixel boundary may land on either side and is left out of the comparison.
TEST(Coverage, WireframeLightsOnePixelPerStepOfEachEdge) {
    const glm::dvec2 v[3] = {{5.3, 7.6}, {58.2, 19.4}, {21.7, 44.1}};
    Triangle t = test::flat_triangle(at(5.3f, 7.6f), at(58.2f, 19.4f), at(21.7f, 44.1f), glm::vec3(0.2f, 0.6f, 1.0f));
    Scene s;
    s.add(t);
    std::set<std::pair<int, int>> must, maybe;
    for (int e = 0; e < 3; ++e) {
        glm::dvec2 a = v[e], d = v[(e + 1) % 3] - a;
        double len = std::max(std::abs(d.x), std::abs(d.y));
        ASSERT_GT(std::abs(len - std::round(len)), 1e-3) << "the step count must be unambiguous";
        int steps = static_cast<int>(std::ceil(len));
        for (int k = 0; k <= steps; ++k) {
            glm::dvec2 p = a + d * (static_cast<double>(k) / steps);
            auto near_boundary = [](double c) { return std::abs(c - std::round(c)) < 1e-3; };
            std::pair<int, int> pixel(static_cast<int>(std::floor(p.x)), static_cast<int>(std::floor(p.y)));
            (near_boundary(p.x) || near_boundary(p.y) ? maybe : must).insert(pixel);
        }
    }
    std::vector<bool> c = covered(s, Mode::Wireframe);
    for (const auto& [x, y] : must) EXPECT_TRUE(c[y * kW + x]) << "missing " << x << "," << y;
    int drawn = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            if (!c[y * kW + x]) continue;
            ++drawn;
            EXPECT_TRUE(must.count({x, y}) || maybe.count({x, y})) << "extra " << x << "," << y;
        }
    EXPECT_GT(must.size(), 100u);
    EXPECT_LE(drawn, static_cast<int>(must.size() + maybe.size()));
}

// Nothing is drawn outside the image, whatever the coordinates: a triangle
// far larger than the screen fills it exactly.
TEST(Coverage, HugeTriangleFillsTheImage) {
    Scene s;
    s.add(test::flat_triangle(at(-1e6f, -1e6f), at(1e6f, -1e6f), at(0, 1e6f), glm::vec3(1)));
    std::vector<bool> got = covered(s);
    for (bool c : got) ASSERT_TRUE(c);
}

}  // namespace
}  // namespace raster
