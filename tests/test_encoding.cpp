// Output encoding (SPEC.md): linear bytes round(clamp(c) * 255); sRGB bytes
// within 1/255 of the exact curve, the same in both paths.
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "core/framebuffer.h"
#include "core/reference.h"
#include "scenes/builtin.h"
#include "test_util.h"
#include "tiler/tiled_renderer.h"

namespace raster {
namespace {

double srgb_curve(double c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055; }

TEST(OutputEncoding, SrgbBytesWithinOneOfTheCurve) {
    int exact = 0, total = 0;
    for (int i = -100; i <= 200100; ++i) {  // [-0.0005, 1.0005] in steps of 5e-6, beyond both clamps
        float c = static_cast<float>(i) * 5e-6f;
        double want = std::clamp(srgb_curve(std::clamp(static_cast<double>(c), 0.0, 1.0)), 0.0, 1.0) * 255.0;
        int got = static_cast<int>(to_srgb_byte(c));
        ASSERT_LE(std::abs(got - want), 1.0) << "c = " << c;
        exact += got == static_cast<int>(std::lround(want));
        ++total;
    }
    EXPECT_GT(exact, total * 95 / 100);  // nearly always the rounded curve itself
    EXPECT_EQ(to_srgb_byte(NAN), 0u);
    EXPECT_EQ(to_srgb_byte(0.5f), 188u);  // 1.055 * 0.5^(1/2.4) - 0.055 = 0.7354 -> 187.5..188
    EXPECT_EQ(to_srgb_byte(1.0f), 255u);
}

// A flat wall of colour c in flat mode: every pixel's byte is the encoding of c.
Scene wall(glm::vec3 rho) {
    Scene s;
    const float z = 2.0f, e = 50.0f;
    Triangle a = test::flat_triangle({-e, -e, z}, {e, -e, z}, {e, e, z}, rho);
    Triangle b = test::flat_triangle({-e, -e, z}, {e, e, z}, {-e, e, z}, rho);
    s.triangles = {a, b};
    return s;
}

TEST(OutputEncoding, FlatColourEncodedPerSetting) {
    const glm::vec3 rho(0.02f, 0.2f, 0.7f);
    RenderSettings set = test::settings_for(test::identity_camera(40.0f), Mode::Flat);
    ReferenceRenderer reference;
    TiledRenderer tiled(TiledOptions{2, 16});
    for (Encoding e : {Encoding::Linear, Encoding::Srgb}) {
        set.encoding = e;
        Framebuffer a(37, 23), b(37, 23);
        reference.render(wall(rho), set, a);
        tiled.render(wall(rho), set, b);
        ASSERT_EQ(a.color, b.color) << encoding_name(e);
        for (int k = 0; k < 3; ++k) {
            double c = rho[k];
            double want = (e == Encoding::Srgb ? srgb_curve(c) : c) * 255.0;
            EXPECT_LE(std::abs(a.rgb(18, 11)[k] - want), 1.0) << encoding_name(e) << " channel " << k;
        }
    }
}

// Points and wireframe colours are encoded too.
TEST(OutputEncoding, PointsAndLinesFollowTheEncoding) {
    const glm::vec3 rho(0.1f, 0.1f, 0.1f);
    RenderSettings set = test::settings_for(test::identity_camera(40.0f), Mode::Wireframe);
    set.encoding = Encoding::Srgb;
    ReferenceRenderer reference;
    Framebuffer fb(37, 23);
    Scene s;
    s.triangles = {test::flat_triangle({-0.5f, -0.3f, 2}, {0.5f, -0.3f, 2}, {0, 0.3f, 2}, rho)};
    reference.render(s, set, fb);
    int want = static_cast<int>(std::lround(srgb_curve(0.1) * 255.0));  // 89, linear would be 26
    int drawn = 0;
    for (size_t i = 0; i < fb.color.size(); ++i)
        if (fb.depth[i] > 0.0f) {
            ++drawn;
            EXPECT_NEAR(static_cast<int>(fb.color[i] & 0xff), want, 1);
        }
    EXPECT_GT(drawn, 10);
}

// The minified-texture benchmark scene: both paths, every mode and encoding,
// byte for byte (colour and depth), at a size that is no tile multiple.
TEST(TexturedPlane, TiledEqualsReferenceEveryModeAndEncoding) {
    Scene scene = textured_plane();
    ReferenceRenderer reference;
    TiledRenderer tiled(TiledOptions{3, 32});
    for (Mode mode : kAllModes)
        for (Encoding e : {Encoding::Linear, Encoding::Srgb}) {
            RenderSettings set;
            set.mode = mode;
            set.encoding = e;
            set.camera.focal = 90.0f;
            Framebuffer a(161, 90), b(161, 90);
            reference.render(scene, set, a);
            tiled.render(scene, set, b);
            ASSERT_EQ(a.color, b.color) << mode_name(mode) << " " << encoding_name(e);
            ASSERT_EQ(0, std::memcmp(a.depth.data(), b.depth.data(), a.depth.size() * sizeof(float)));
        }
}

}  // namespace
}  // namespace raster
