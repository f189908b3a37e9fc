// Lighting, depth and clipping against independent computations.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "core/framebuffer.h"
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
        s.triangles.push_back(t);
    }
    return s;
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
    s.triangles[0].normal[1] = glm::normalize(glm::vec3(0.3f, -0.4f, -1.0f) + glm::vec3(1e-3f, 0, 0));  // makes it "smooth"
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
    s.triangles.push_back(t);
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
        std::shuffle(shuffled.triangles.begin(), shuffled.triangles.end(), rng);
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
        t.triangles = first.triangles;
        t.triangles.insert(t.triangles.end(), second.triangles.begin(), second.triangles.end());
        t.triangles.insert(t.triangles.end(), same.triangles.begin(), same.triangles.end());  // ties with s
        Framebuffer fb(kW, kH);
        ReferenceRenderer().render(t, test::settings_for(test::identity_camera(kF), Mode::Flat), fb);
        EXPECT_EQ(fb.rgb(40, 30), glm::u8vec3(0, 255, 0));
        EXPECT_FLOAT_EQ(fb.depth[30 * kW + 40], 1.0f);
    }
    Scene tie = s;
    tie.triangles.insert(tie.triangles.end(), same.triangles.begin(), same.triangles.end());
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
    box.triangles.insert(box.triangles.end(), extra.triangles.begin(), extra.triangles.end());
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
    for (Triangle& t : behind.triangles)
        for (glm::vec3& p : t.pos) p.z = -p.z;
    for (Mode mode : kAllModes) {
        Framebuffer fb(kW, kH);
        ReferenceRenderer().render(behind, test::settings_for(test::identity_camera(kF), mode), fb);
        for (float z : fb.depth) ASSERT_EQ(z, 0.0f) << mode_name(mode);
    }
    Scene crossing;
    crossing.triangles.push_back(test::flat_triangle({-1, 0.2f, -1}, {1, 0.2f, -1}, {0, 0.2f, 3}, glm::vec3(1)));
    Framebuffer fb(kW, kH);
    FrameStats st = ReferenceRenderer().render(crossing, test::settings_for(test::identity_camera(kF), Mode::Pixel), fb);
    EXPECT_EQ(st.setup.clipped, 1u);
    size_t drawn = std::count_if(fb.depth.begin(), fb.depth.end(), [](float z) { return z > 0; });
    EXPECT_GT(drawn, 0u);
}

TEST(BadGeometry, NonFiniteTrianglesAreDroppedAndCounted) {
    Scene s = wall(2.0f, glm::vec3(1), glm::vec3(0, 0, -1));
    Triangle bad = s.triangles[0];
    bad.pos[1].x = std::numeric_limits<float>::quiet_NaN();
    Triangle inf = s.triangles[0];
    inf.pos[2].y = std::numeric_limits<float>::infinity();
    Scene only_bad;
    only_bad.triangles = {bad, inf};
    for (Mode mode : kAllModes) {
        Framebuffer fb(kW, kH);
        FrameStats st = ReferenceRenderer().render(only_bad, test::settings_for(test::identity_camera(kF), mode), fb);
        EXPECT_EQ(st.setup.nonfinite, 2u) << mode_name(mode);
        for (float z : fb.depth) ASSERT_EQ(z, 0.0f);
    }
}

}  // namespace
}  // namespace raster
