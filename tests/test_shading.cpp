// Lighting, depth and clipping against independent computations.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "core/framebuffer.h"
#include "core/lighting.h"
#include "core/reference.h"
#include "scenes/builtin.h"
#include "test_util.h"

namespace raster {
namespace {

constexpr int kW = 80, kH = 60;
constexpr float kF = 70.0f;

// SPEC.md's formula in double, then to a byte.
glm::dvec3 lab_light(glm::dvec3 p, glm::dvec3 n, glm::dvec3 rho, const Light& L) {
    glm::dvec3 d = glm::dvec3(L.position) - p;
    double r = glm::length(d);
    double D = std::max(glm::dot(n, d / r), 0.0) / (4.0 * std::numbers::pi * r * r);
    return rho * (glm::dvec3(L.power) * D + glm::dvec3(L.indirect));
}
int to_byte(double c) { return static_cast<int>(std::lround(std::clamp(c, 0.0, 1.0) * 255.0)); }

// A quad on the plane z = depth facing the camera, covering the whole image.
Scene wall(float depth, glm::vec3 rho, glm::vec3 normal) {
    Scene s;
    glm::vec3 a = test::unproject(-10, -10, depth, kF, kW, kH), b = test::unproject(kW + 10, -10, depth, kF, kW, kH);
    glm::vec3 c = test::unproject(kW + 10, kH + 10, depth, kF, kW, kH), d = test::unproject(-10, kH + 10, depth, kF, kW, kH);
    for (auto [p, q, r] : {std::array{a, b, c}, std::array{a, c, d}}) {
        Triangle t = test::flat_triangle(p, q, r, rho);
        t.normal = {normal, normal, normal};
        s.add(t);
    }
    return s;
}

// SPEC.md's D / P = max(n . (L - p) / r, 0) / (4 pi r^2) in double, n = m / |m|.
double lab_scale(glm::dvec3 p, glm::dvec3 m, glm::dvec3 L) {
    glm::dvec3 d = L - p;
    double r = glm::length(d);
    return std::max(glm::dot(glm::normalize(m), d / r), 0.0) / (4.0 * std::numbers::pi * r * r);
}

// The one formula both modes use, from a position weighted by s (the kernels'
// zinv) and a normal of any length, against SPEC in double. The bound is
// relative to the largest value at that distance, 1 / (4 pi r^2): near
// grazing light n . d cancels, and its rounding is relative to |n| |d|.
TEST(LightingFormula, MatchesSpecForAnyWeightAndNormalLength) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> coord(-3.0f, 3.0f), len(0.05f, 4.0f), log_s(-3.0f, 3.0f);
    double worst = 0.0;
    for (int i = 0; i < 20000; ++i) {
        glm::vec3 p(coord(rng), coord(rng), coord(rng)), L(coord(rng), coord(rng), coord(rng));
        glm::vec3 m = glm::normalize(glm::vec3(coord(rng), coord(rng), coord(rng))) * len(rng);
        float s = i % 4 == 0 ? 1.0f : std::pow(10.0f, log_s(rng));
        glm::vec3 ps = p * s;
        float got = light_scale(L, s, ps.x, ps.y, ps.z, m.x, m.y, m.z, glm::dot(m, m));
        double want = lab_scale(glm::dvec3(p), glm::dvec3(m), glm::dvec3(L));
        double r2 = glm::dot(glm::dvec3(L - p), glm::dvec3(L - p));
        worst = std::max(worst, std::abs(got - want) * (4.0 * std::numbers::pi * r2));
    }
    EXPECT_LE(worst, 2e-6);
}

// Per vertex (setup's illumination) at every scene scale framing accepts:
// positions times k and P times k^2 give SPEC's same D (scale-invariant),
// computed in double; in float r^3 alone would overflow beyond r ~ 7e12.
TEST(LightingFormula, PerVertexIlluminationAtEveryScale) {
    const glm::dvec3 p(0.3, -0.2, 1.7), L(-0.4, 0.5, -0.6), n = glm::normalize(glm::dvec3(-0.2, 0.3, -1.0));
    for (double k : {1e-9, 1e-3, 1.0, 1e6, 1e12, 1e17}) {
        Light light;
        light.position = glm::vec3(L * k);
        light.power = glm::vec3(static_cast<float>(2.0 * k * k));
        light.indirect = glm::vec3(0.0f);
        const double want = 2.0 * lab_scale(p, n, L);
        const glm::vec3 got = illumination(glm::vec3(p * k), glm::vec3(n), light);
        EXPECT_NEAR(got.r, want, 1e-5 * want) << "scale " << k;
    }
}

// Degenerate inputs the guards exist for: a light on the surface (r = 0 or
// a hair off it, where r^3 underflows), a zero or underflowing normal, tiny
// zinv: the result is a finite D / P in [0, kMaxLightScale], and exactly 0
// when n . d is 0.
TEST(LightingFormula, DegenerateInputsStayFiniteAndBounded) {
    const float kDenormal = 1e-40f;
    // At the origin, a point can sit 1e-30 off the light (no rounding of L + offset).
    for (glm::vec3 L : {glm::vec3(0.25f, -0.5f, 1.5f), glm::vec3(0.0f)})
    for (float s : {1.0f, 0.37f, 1e3f, 1e-6f, 1e-30f}) {
        auto at = [&](glm::vec3 p, glm::vec3 m, float len2) {
            glm::vec3 ps = p * s;
            float v = light_scale(L, s, ps.x, ps.y, ps.z, m.x, m.y, m.z, len2);
            EXPECT_TRUE(std::isfinite(v)) << s;
            EXPECT_GE(v, 0.0f) << s;
            EXPECT_LE(v, kMaxLightScale) << s;
            return v;
        };
        const glm::vec3 n(0.0f, 0.0f, -1.0f);
        EXPECT_EQ(at(L, n, 1.0f), 0.0f) << "light on the surface, s = " << s;
        EXPECT_EQ(at(L, glm::vec3(0.0f), 0.0f), 0.0f) << "and a zero normal, s = " << s;
        EXPECT_EQ(at(L + glm::vec3(1.0f, 0, 0), glm::vec3(0.0f), 0.0f), 0.0f) << "zero normal, s = " << s;
        for (float hair : {1e-6f, 1e-10f, 1e-12f, 1e-20f, 1e-30f}) {  // a hair in front of the light (lit side)
            at(L + glm::vec3(0, 0, hair), n, 1.0f);
            at(L + glm::vec3(0, 0, hair), n * kDenormal, kDenormal * kDenormal);  // and an underflowing normal
        }
        at(L + glm::vec3(0, 0, 1.0f), n * kDenormal, 0.0f);
    }
}

// A wall with the light on its own plane: n . d = 0 at every point, so every
// pixel is rho N (SPEC), also at the vertex (vertex mode) and the pixel
// centre (pixel mode) where r = 0.
TEST(Lighting, LightOnTheSurfaceLeavesItLitByNOnly) {
    const float depth = 2.0f;
    const glm::vec3 rho(0.75f, 0.4f, 0.15f);
    Scene s = wall(depth, rho, glm::vec3(0, 0, -1));
    for (glm::vec3 light : {test::triangle_at(s, 0).pos[0], test::unproject(40.5f, 30.5f, depth, kF, kW, kH)})
        for (Mode mode : {Mode::Vertex, Mode::Pixel}) {
            RenderSettings set = test::settings_for(test::identity_camera(kF), mode);
            set.light.position = light;
            Framebuffer fb(kW, kH);
            ReferenceRenderer().render(s, set, fb);
            for (int y = 0; y < kH; ++y)
                for (int x = 0; x < kW; ++x)
                    for (int k = 0; k < 3; ++k)
                        ASSERT_NEAR(fb.rgb(x, y)[k], to_byte(rho[k] * set.light.indirect[k]), 1)
                            << mode_name(mode) << " " << x << "," << y;
        }
}

// A normal with no direction (all zero, or shorter than the guard's
// sqrt(kMinNormalLength2) = 1e-15 even when the vertices differ) gives no
// direct light: rho N, never NaN (which would be black).
TEST(Lighting, ZeroNormalIsLitByNOnly) {
    const glm::vec3 rho(0.6f, 0.3f, 0.9f);
    Scene zero = wall(1.5f, rho, glm::vec3(0.0f));
    Scene tiny = wall(1.5f, rho, glm::vec3(0, 0, -1e-30f));
    std::vector<Triangle> tiny_triangles = test::triangles_of(tiny);
    tiny_triangles[0].normal[1].z = -2e-30f;  // differs: interpolated and renormalised
    tiny_triangles[1].normal[2].z = -3e-30f;
    test::set_triangles(tiny, tiny_triangles);
    for (const Scene* s : {&zero, &tiny})
        for (Mode mode : {Mode::Vertex, Mode::Pixel}) {
            RenderSettings set = test::settings_for(test::identity_camera(kF), mode);
            set.light.position = glm::vec3(0.1f, 0.0f, 0.5f);  // in front of the wall: a unit normal would light it
            Framebuffer fb(kW, kH);
            ReferenceRenderer().render(*s, set, fb);
            for (int y = 0; y < kH; ++y)
                for (int x = 0; x < kW; ++x)
                    for (int k = 0; k < 3; ++k)
                        ASSERT_NEAR(fb.rgb(x, y)[k], to_byte(rho[k] * set.light.indirect[k]), 1)
                            << mode_name(mode) << " " << x << "," << y;
        }
}

TEST(Lighting, PerPixelMatchesFormulaAtEveryPixel) {
    const float depth = 2.0f;
    const glm::vec3 rho(0.75f, 0.4f, 0.15f), n(0, 0, -1);
    Scene s = wall(depth, rho, n);
    RenderSettings set = test::settings_for(test::identity_camera(kF), Mode::Pixel);
    set.light.position = glm::vec3(0.3f, -0.2f, 1.2f);
    set.light.power = glm::vec3(3.0f, 2.0f, 6.0f);
    Framebuffer fb(kW, kH);
    ReferenceRenderer().render(s, set, fb);
    int max_err = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            glm::dvec3 p((x + 0.5 - kW / 2.0) * depth / kF, (y + 0.5 - kH / 2.0) * depth / kF, depth);
            glm::dvec3 c = lab_light(p, glm::dvec3(n), glm::dvec3(rho), set.light);
            glm::u8vec3 got = fb.rgb(x, y);
            for (int k = 0; k < 3; ++k) max_err = std::max(max_err, std::abs(got[k] - to_byte(c[k])));
        }
    EXPECT_LE(max_err, 1);
}

TEST(Lighting, SmoothNormalsAreInterpolatedAndRenormalised) {
    // A wall whose vertex normals all equal m (not unit length after
    // interpolation only if unnormalised): the renderer must use m / |m|.
    const float depth = 1.5f;
    glm::vec3 m = glm::normalize(glm::vec3(0.3f, -0.4f, -1.0f));
    Scene s = wall(depth, glm::vec3(0.8f), m);
    s.mesh(0).normals[1] = glm::normalize(glm::vec3(0.3f, -0.4f, -1.0f) + glm::vec3(1e-3f, 0, 0));  // makes triangle 0 "smooth"
    RenderSettings set = test::settings_for(test::identity_camera(kF), Mode::Pixel);
    set.light.position = glm::vec3(0.0f, 0.0f, 0.2f);
    Framebuffer fb(kW, kH);
    ReferenceRenderer().render(s, set, fb);
    glm::dvec3 p((0.5 - kW / 2.0) * depth / kF + (kW / 2) * depth / kF, (kH / 2 + 0.5 - kH / 2.0) * depth / kF, depth);
    glm::dvec3 c = lab_light(p, glm::dvec3(m), glm::dvec3(0.8), set.light);
    glm::u8vec3 got = fb.rgb(kW / 2, kH / 2);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], to_byte(c[k]), 2);
}

TEST(Lighting, PerVertexIsPerspectiveInterpolationOfVertexColours) {
    // A triangle facing the camera at constant depth: perspective-correct
    // interpolation is then plain barycentric interpolation on screen.
    const float depth = 1.0f;
    glm::vec2 sv[3] = {{5.5f, 4.25f}, {75.0f, 20.0f}, {30.0f, 58.0f}};
    glm::vec3 wv[3];
    for (int i = 0; i < 3; ++i) wv[i] = test::unproject(sv[i].x, sv[i].y, depth, kF, kW, kH);
    Triangle t = test::flat_triangle(wv[0], wv[1], wv[2], glm::vec3(0.7f, 0.5f, 0.3f));
    t.normal = {glm::vec3(0, 0, -1), glm::normalize(glm::vec3(0.5f, 0, -1)), glm::normalize(glm::vec3(0, 0.5f, -1))};
    Scene s;
    s.add(t);
    RenderSettings set = test::settings_for(test::identity_camera(kF), Mode::Vertex);
    set.light.position = glm::vec3(0.2f, 0.1f, 0.3f);
    Framebuffer fb(kW, kH);
    ReferenceRenderer().render(s, set, fb);
    glm::dvec3 vc[3];
    for (int i = 0; i < 3; ++i) vc[i] = lab_light(glm::dvec3(wv[i]), glm::dvec3(t.normal[i]), glm::dvec3(t.rho[i]), set.light);
    int checked = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            if (fb.depth[y * kW + x] == 0.0f) continue;
            glm::dvec2 p(x + 0.5, y + 0.5), a(sv[0]), b(sv[1]), c(sv[2]);
            double area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
            double l1 = ((p.x - a.x) * (c.y - a.y) - (p.y - a.y) * (c.x - a.x)) / area;
            double l2 = ((b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x)) / area;
            glm::dvec3 expected = vc[0] * (1 - l1 - l2) + vc[1] * l1 + vc[2] * l2;
            glm::u8vec3 got = fb.rgb(x, y);
            for (int k = 0; k < 3; ++k) ASSERT_NEAR(got[k], to_byte(expected[k]), 1) << x << "," << y;
            ++checked;
        }
    EXPECT_GT(checked, 1000);
}

// A triangle at three different depths, seen through identity_camera(kF),
// and what a pixel centre sees of it, in double: the ray through the centre
// meets the triangle's plane at p, whose barycentric weights are the
// perspective-correct interpolation weights of SPEC.md.
struct TiltedTriangle {
    glm::dvec3 v[3] = {{-0.4, -0.3, 1.0}, {1.2, -0.3, 3.0}, {-0.3, 0.6, 1.8}};  // on screen ~(12,9), (68,23), (28,53)
    // Very different unit normals: their interpolation is far from unit length.
    glm::dvec3 n[3] = {glm::normalize(glm::dvec3(1, 0, -1)), glm::normalize(glm::dvec3(-1, 0.3, -1)),
                       glm::normalize(glm::dvec3(0, -1, -0.8))};
    glm::dvec3 rho[3] = {{0.9, 0.2, 0.5}, {0.1, 0.8, 0.6}, {0.5, 0.5, 0.05}};

    Triangle triangle() const {
        Triangle t;
        for (int i = 0; i < 3; ++i) {
            t.pos[i] = glm::vec3(v[i]);
            t.normal[i] = glm::vec3(n[i]);
            t.rho[i] = glm::vec3(rho[i]);
        }
        return t;
    }
    // The point seen at pixel (x, y) and its barycentric weights.
    glm::dvec3 hit(int x, int y, glm::dvec3& w) const {
        glm::dvec3 dir((x + 0.5 - kW / 2.0) / kF, (y + 0.5 - kH / 2.0) / kF, 1.0);
        glm::dvec3 normal = glm::cross(v[1] - v[0], v[2] - v[0]);
        glm::dvec3 p = dir * (glm::dot(normal, v[0]) / glm::dot(normal, dir));
        double area = glm::dot(normal, normal);
        w[1] = glm::dot(glm::cross(v[0] - p, v[2] - p), normal) / -area;
        w[2] = glm::dot(glm::cross(v[1] - v[0], p - v[0]), normal) / area;
        w[0] = 1.0 - w[1] - w[2];
        return p;
    }
    template <typename T>
    static T mix(const T (&a)[3], glm::dvec3 w) { return a[0] * w[0] + a[1] * w[1] + a[2] * w[2]; }
};

// Renders the tilted triangle in `mode` and compares every drawn pixel with
// `expected(p, w)`; returns the largest error in levels. Also checks that
// every pixel whose centre is well inside the triangle was drawn.
template <typename Expected>
int max_error_over_tilted(Mode mode, const Light& light, Expected expected) {
    TiltedTriangle tt;
    Scene s;
    s.add(tt.triangle());
    RenderSettings set = test::settings_for(test::identity_camera(kF), mode);
    set.light = light;
    Framebuffer fb(kW, kH);
    ReferenceRenderer().render(s, set, fb);
    int max_err = 0, drawn = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            glm::dvec3 w;
            glm::dvec3 p = tt.hit(x, y, w);
            const bool inside = std::min({w[0], w[1], w[2]}) > 0.02;
            const float z = fb.depth[y * kW + x];
            if (inside) {
                EXPECT_GT(z, 0.0f) << x << "," << y;
            }
            if (z == 0.0f) continue;
            ++drawn;
            EXPECT_NEAR(z, 1.0 / p.z, 1e-4) << x << "," << y;  // zinv of the point seen
            glm::dvec3 c = expected(p, w);
            glm::u8vec3 got = fb.rgb(x, y);
            for (int k = 0; k < 3; ++k) max_err = std::max(max_err, std::abs(got[k] - to_byte(c[k])));
        }
    EXPECT_GT(drawn, 800);
    return max_err;
}

Light close_light() {
    Light light;
    light.position = glm::vec3(0.1f, 0.05f, 0.4f);
    light.power = glm::vec3(9.0f, 7.0f, 12.0f);
    light.indirect = glm::vec3(0.05f, 0.1f, 0.02f);
    return light;
}

TEST(Lighting, PerPixelUsesThePerspectiveCorrectPositionAndRenormalisedNormal) {
    const TiltedTriangle tt;
    const Light light = close_light();
    int err = max_error_over_tilted(Mode::Pixel, light, [&](glm::dvec3 p, glm::dvec3 w) {
        glm::dvec3 n = glm::normalize(TiltedTriangle::mix(tt.n, w));
        return lab_light(p, n, TiltedTriangle::mix(tt.rho, w), light);
    });
    EXPECT_LE(err, 1);
}

TEST(Lighting, PerVertexIsPerspectiveCorrectAcrossDepth) {
    const TiltedTriangle tt;
    const Light light = close_light();
    glm::dvec3 at_vertex[3];
    for (int i = 0; i < 3; ++i) at_vertex[i] = lab_light(tt.v[i], tt.n[i], tt.rho[i], light);
    int err = max_error_over_tilted(Mode::Vertex, light, [&](glm::dvec3, glm::dvec3 w) {
        return TiltedTriangle::mix(at_vertex, w);
    });
    EXPECT_LE(err, 1);
}

TEST(Shading, FlatInterpolatesVertexColoursPerspectiveCorrectly) {
    const TiltedTriangle tt;
    int err = max_error_over_tilted(Mode::Flat, close_light(), [&](glm::dvec3, glm::dvec3 w) {
        return TiltedTriangle::mix(tt.rho, w);
    });
    EXPECT_LE(err, 1);
}

// Points mode: each vertex lights the pixel holding its projection, in its
// own colour rho (not lit), and nothing else is drawn.
TEST(Shading, PointsDrawEachVertexInItsOwnColour) {
    const TiltedTriangle tt;
    Scene s;
    s.add(tt.triangle());
    Framebuffer fb(kW, kH);
    ReferenceRenderer().render(s, test::settings_for(test::identity_camera(kF), Mode::Points), fb);
    for (int i = 0; i < 3; ++i) {
        int x = static_cast<int>(std::floor(kF * tt.v[i].x / tt.v[i].z + kW / 2.0));
        int y = static_cast<int>(std::floor(kF * tt.v[i].y / tt.v[i].z + kH / 2.0));
        glm::u8vec3 want(to_byte(tt.rho[i].r), to_byte(tt.rho[i].g), to_byte(tt.rho[i].b));
        EXPECT_EQ(fb.rgb(x, y), want) << "vertex " << i;
        EXPECT_NEAR(fb.depth[y * kW + x], 1.0 / tt.v[i].z, 1e-6) << "vertex " << i;
    }
    EXPECT_EQ(std::count_if(fb.depth.begin(), fb.depth.end(), [](float z) { return z > 0.0f; }), 3);
}

// Colours beyond [0, 1] clamp (SPEC.md): a light strong enough to saturate
// the wall near its foot, and a negative indirect term that drives the rest to 0.
TEST(Lighting, ChannelsClampToZeroAndOne) {
    Scene s = wall(1.0f, glm::vec3(1.0f), glm::vec3(0, 0, -1));
    RenderSettings set = test::settings_for(test::identity_camera(kF), Mode::Pixel);
    set.light.position = glm::vec3(0.0f, 0.0f, 0.9f);
    set.light.power = glm::vec3(1e3f, 1.0f, 0.5f);
    set.light.indirect = glm::vec3(0.0f, -1e3f, 0.2f);
    Framebuffer fb(kW, kH);
    ReferenceRenderer().render(s, set, fb);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            glm::dvec3 p((x + 0.5 - kW / 2.0) / kF, (y + 0.5 - kH / 2.0) / kF, 1.0);
            glm::dvec3 c = lab_light(p, glm::dvec3(0, 0, -1), glm::dvec3(1), set.light);
            ASSERT_GT(c.r, 1.0);  // every pixel saturates red ...
            ASSERT_LT(c.g, 0.0);  // ... and under-runs green
            glm::u8vec3 got = fb.rgb(x, y);
            ASSERT_EQ(got.r, 255) << x << "," << y;
            ASSERT_EQ(got.g, 0) << x << "," << y;
            ASSERT_NEAR(got.b, to_byte(c.b), 1) << x << "," << y;
        }
}

// Points and wireframe obey the same strict depth rule as filled modes:
// among equal depths the first primitive in submission order keeps the pixel.
TEST(Depth, EqualDepthKeepsTheFirstInPointsAndWireframe) {
    const TiltedTriangle tt;
    Triangle red = tt.triangle(), blue = red;
    red.rho = {glm::vec3(1, 0, 0), glm::vec3(1, 0, 0), glm::vec3(1, 0, 0)};
    blue.rho = {glm::vec3(0, 0, 1), glm::vec3(0, 0, 1), glm::vec3(0, 0, 1)};
    for (Mode mode : {Mode::Points, Mode::Wireframe, Mode::Flat}) {
        Scene s;
        test::set_triangles(s, {red, blue});
        Framebuffer fb(kW, kH);
        ReferenceRenderer().render(s, test::settings_for(test::identity_camera(kF), mode), fb);
        int drawn = 0;
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x) {
                if (fb.depth[y * kW + x] == 0.0f) continue;
                ++drawn;
                ASSERT_EQ(fb.rgb(x, y), glm::u8vec3(255, 0, 0)) << mode_name(mode) << " " << x << "," << y;
            }
        EXPECT_GE(drawn, 3) << mode_name(mode);
    }
}

TEST(Lighting, VertexAndPixelAgreeWhereLightingIsConstant) {
    // The light is behind the wall: D = 0 everywhere, both modes give rho * N.
    const glm::vec3 rho(0.6f, 0.3f, 0.9f);
    Scene s = wall(2.0f, rho, glm::vec3(0, 0, -1));
    for (Mode mode : {Mode::Vertex, Mode::Pixel}) {
        RenderSettings set = test::settings_for(test::identity_camera(kF), mode);
        set.light.position = glm::vec3(0, 0, 5);
        Framebuffer fb(kW, kH);
        ReferenceRenderer().render(s, set, fb);
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x)
                for (int k = 0; k < 3; ++k)
                    ASSERT_NEAR(fb.rgb(x, y)[k], to_byte(rho[k] * 0.5), 1) << mode_name(mode);
    }
}

TEST(Depth, ShortBlockHidesTheWallWhateverTheOrder) {
    Scene box = cornell_box();
    RenderSettings set;
    set.camera.focal = 200;
    set.mode = Mode::Flat;
    Framebuffer reference(200, 200);
    ReferenceRenderer().render(box, set, reference);
    // Pixels inside the short block's front face in the default view
    // (projected by hand from its corners) are red, not the floor or wall.
    const glm::u8vec3 red(191, 38, 38);
    EXPECT_EQ(reference.rgb(120, 150), red);
    EXPECT_EQ(reference.rgb(135, 165), red);
    std::mt19937 rng(3);
    for (int trial = 0; trial < 20; ++trial) {
        Scene shuffled = box;
        std::vector<Triangle> triangles = test::triangles_of(box);
        std::shuffle(triangles.begin(), triangles.end(), rng);
        test::set_triangles(shuffled, triangles);
        Framebuffer fb(200, 200);
        ReferenceRenderer().render(shuffled, set, fb);
        EXPECT_EQ(fb.rgb(120, 150), red);
        EXPECT_EQ(fb.rgb(135, 165), red);
        // Elsewhere only ties along contact lines may differ.
        size_t differ = 0;
        for (size_t i = 0; i < fb.color.size(); ++i) differ += fb.color[i] != reference.color[i];
        EXPECT_LE(differ, fb.color.size() / 200) << "trial " << trial;
    }
}

TEST(Depth, NearerTriangleWinsAndEqualDepthKeepsTheFirst) {
    Scene s = wall(2.0f, glm::vec3(1, 0, 0), glm::vec3(0, 0, -1));
    Scene nearer = wall(1.0f, glm::vec3(0, 1, 0), glm::vec3(0, 0, -1));
    Scene same = wall(2.0f, glm::vec3(0, 0, 1), glm::vec3(0, 0, -1));
    for (bool near_first : {true, false}) {
        Scene t;
        const Scene& first = near_first ? nearer : s;
        const Scene& second = near_first ? s : nearer;
        test::append_meshes(t, first);
        test::append_meshes(t, second);
        test::append_meshes(t, same);  // ties with s
        Framebuffer fb(kW, kH);
        ReferenceRenderer().render(t, test::settings_for(test::identity_camera(kF), Mode::Flat), fb);
        EXPECT_EQ(fb.rgb(40, 30), glm::u8vec3(0, 255, 0));
        EXPECT_FLOAT_EQ(fb.depth[30 * kW + 40], 1.0f);
    }
    Scene tie = s;
    test::append_meshes(tie, same);
    Framebuffer fb(kW, kH);
    ReferenceRenderer().render(tie, test::settings_for(test::identity_camera(kF), Mode::Flat), fb);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) ASSERT_EQ(fb.rgb(x, y), glm::u8vec3(255, 0, 0));
}

// Cameras inside the box, turned around, with triangles crossing z = 0 and
// the near plane: nothing crashes, every depth is finite and no nearer than
// the near plane, and nothing at or behind the camera is drawn.
TEST(NearClipping, CamerasInsideAndBehindStayFinite) {
    Scene box = cornell_box();
    Scene extra = random_scene(11, {200, true});
    test::append_meshes(box, extra);
    box.textures = extra.textures;
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-1.2f, 1.2f), angle(-3.2f, 3.2f);
    for (int trial = 0; trial < 60; ++trial) {
        RenderSettings set;
        set.camera.position = glm::vec3(u(rng), u(rng), u(rng));
        set.camera.rotation = rotation_from_angles(angle(rng), angle(rng), angle(rng));
        set.camera.focal = 50.0f + trial;
        set.near = trial % 3 == 0 ? 1e-3f : 0.05f;
        for (Mode mode : kAllModes) {
            set.mode = mode;
            Framebuffer fb(61, 47);
            ReferenceRenderer().render(box, set, fb);
            for (float z : fb.depth) {
                ASSERT_TRUE(std::isfinite(z));
                ASSERT_GE(z, 0.0f);
                ASSERT_LE(z, (1.0f / set.near) * 1.0001f) << mode_name(mode);
            }
        }
    }
}

TEST(NearClipping, GeometryBehindTheCameraIsNotDrawn) {
    // A wall behind the camera (z = -2) and one crossing it.
    Scene behind = wall(2.0f, glm::vec3(1), glm::vec3(0, 0, -1));
    test::edit_triangles(behind, [](Triangle& t) {
        for (glm::vec3& p : t.pos) p.z = -p.z;
    });
    for (Mode mode : kAllModes) {
        Framebuffer fb(kW, kH);
        ReferenceRenderer().render(behind, test::settings_for(test::identity_camera(kF), mode), fb);
        for (float z : fb.depth) ASSERT_EQ(z, 0.0f) << mode_name(mode);
    }
    Scene crossing;
    crossing.add(test::flat_triangle({-1, 0.2f, -1}, {1, 0.2f, -1}, {0, 0.2f, 3}, glm::vec3(1)));
    Framebuffer fb(kW, kH);
    FrameStats st = ReferenceRenderer().render(crossing, test::settings_for(test::identity_camera(kF), Mode::Pixel), fb);
    EXPECT_EQ(st.setup.clipped, 1u);
    size_t drawn = std::count_if(fb.depth.begin(), fb.depth.end(), [](float z) { return z > 0; });
    EXPECT_GT(drawn, 0u);
}

// A floor crossing the near plane: a pixel is drawn exactly where the point
// it sees (ray meets plane y = 0.5, in double) lies beyond `near`, with that
// point's zinv; rows nearer than `near` stay empty.
TEST(NearClipping, FloorIsCutExactlyAtTheNearPlane) {
    const double floor_y = 0.5, z_far = 6.0;
    Scene s;
    glm::vec3 a(-3, 0.5f, 0.1f), b(3, 0.5f, 0.1f), c(3, 0.5f, 6), d(-3, 0.5f, 6);
    test::set_triangles(s, {test::flat_triangle(a, b, c, glm::vec3(1)), test::flat_triangle(a, c, d, glm::vec3(1))});
    for (float near : {1.25f, 2.0f}) {
        RenderSettings set = test::settings_for(test::identity_camera(kF), Mode::Flat);
        set.near = near;
        Framebuffer fb(kW, kH);
        ReferenceRenderer().render(s, set, fb);
        int cut = 0, kept = 0;
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x) {
                double dy = (y + 0.5 - kH / 2.0) / kF, dx = (x + 0.5 - kW / 2.0) / kF;
                if (dy <= 0.0) continue;  // at or above the horizon: no floor
                double z = floor_y / dy;
                if (std::abs(dx * z) > 2.9 || z > z_far * 0.99) continue;  // near the floor's sides or far edge
                float got = fb.depth[y * kW + x];
                if (z < near * 0.99) {
                    EXPECT_EQ(got, 0.0f) << "nearer than the near plane: " << x << "," << y;
                    ++cut;
                } else if (z > near * 1.01) {
                    EXPECT_NEAR(got, 1.0 / z, 1e-5) << x << "," << y;
                    ++kept;
                }
            }
        EXPECT_GE(cut, 2 * kW) << near;
        EXPECT_GE(kept, 5 * kW) << near;
    }
}

TEST(BadGeometry, NonFiniteTrianglesAreDroppedAndCounted) {
    Scene s = wall(2.0f, glm::vec3(1), glm::vec3(0, 0, -1));
    Triangle bad = test::triangle_at(s, 0);
    bad.pos[1].x = std::numeric_limits<float>::quiet_NaN();
    Triangle inf = test::triangle_at(s, 0);
    inf.pos[2].y = std::numeric_limits<float>::infinity();
    Scene only_bad;
    test::set_triangles(only_bad, {bad, inf});
    for (Mode mode : kAllModes) {
        Framebuffer fb(kW, kH);
        FrameStats st = ReferenceRenderer().render(only_bad, test::settings_for(test::identity_camera(kF), mode), fb);
        EXPECT_EQ(st.setup.nonfinite, 2u) << mode_name(mode);
        for (float z : fb.depth) ASSERT_EQ(z, 0.0f);
    }
}

}  // namespace
}  // namespace raster
