// Output encoding (SPEC.md): linear bytes round(clamp(c) * 255); sRGB bytes
// within 1/255 of the exact curve, the same in both paths.
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <vector>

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
    test::set_triangles(s, {a, b});
    return s;
}

// pack8 (the span kernels' 8-lane colour packing) against the scalar
// pack_rgb / pack_srgb lane by lane, on every special float, both sides of
// every byte's rounding boundary, and random values and bit patterns.
TEST(OutputEncoding, EightLanePackingEqualsScalar) {
#if defined(__AVX2__)
    std::vector<float> v = {NAN, -NAN, 0.0f, -0.0f, INFINITY, -INFINITY, FLT_MIN, -FLT_MIN, 1e-45f, -1e-45f,
                            1.0f, std::nextafter(1.0f, 2.0f), std::nextafter(1.0f, 0.0f), -1e-30f, 2.0f, 1e30f,
                            -1e30f, 0.5f};
    for (int k = 0; k <= 255; ++k) {
        for (float at : {k / 255.0f, (k + 0.5f) / 255.0f, (k + 0.5f) / static_cast<float>(kSrgbSteps)}) {
            v.push_back(at);
            v.push_back(std::nextafter(at, 2.0f));
            v.push_back(std::nextafter(at, -1.0f));
        }
    }
    uint32_t seed = 12345;
    auto next = [&] { return seed = seed * 1664525u + 1013904223u; };
    for (int i = 0; i < 20000; ++i) v.push_back(static_cast<float>(next() >> 8) / 16777216.0f * 2.0f - 0.5f);
    for (int i = 0; i < 20000; ++i) {
        uint32_t bits = next();
        float f;
        std::memcpy(&f, &bits, sizeof f);
        v.push_back(f);
    }
    while (v.size() % 8 != 0) v.push_back(0.25f);
    const size_t n = v.size();
    for (size_t i = 0; i < n; i += 8) {
        alignas(32) float r[8], g[8], b[8];
        for (int l = 0; l < 8; ++l) r[l] = v[i + l], g[l] = v[(i + l + 3 * n / 8) % n], b[l] = v[(i + l + 5 * n / 8) % n];
        alignas(32) uint32_t lin[8], srgb[8];
        const __m256 R = _mm256_load_ps(r), G = _mm256_load_ps(g), B = _mm256_load_ps(b);
        _mm256_store_si256(reinterpret_cast<__m256i*>(lin), pack8<Encoding::Linear>(R, G, B));
        _mm256_store_si256(reinterpret_cast<__m256i*>(srgb), pack8<Encoding::Srgb>(R, G, B));
        for (int l = 0; l < 8; ++l) {
            ASSERT_EQ(lin[l], pack_rgb(r[l], g[l], b[l])) << r[l] << " " << g[l] << " " << b[l];
            ASSERT_EQ(srgb[l], pack_srgb(r[l], g[l], b[l])) << r[l] << " " << g[l] << " " << b[l];
        }
    }
#else
    GTEST_SKIP() << "pack8 exists only in AVX2 builds";
#endif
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
    test::set_triangles(s, {test::flat_triangle({-0.5f, -0.3f, 2}, {0.5f, -0.3f, 2}, {0, 0.3f, 2}, rho)});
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

// Alpha MASK (SPEC.md): a textured quad whose texture is opaque on the left
// half and transparent on the right, in front of a green wall. Where
// alpha x texture.a < cutoff the wall shows through, in both paths; the
// discarded fragments write no depth.
TEST(AlphaMask, DiscardsBelowTheCutoffBeforeTheDepthTest) {
    Texture tex = Texture::from_rgba8(2, 1, {0xff0000ffu, 0x000000ffu});  // red alpha 255 | red alpha 0
    tex.mag = Filter::Nearest, tex.min = Filter::Nearest, tex.mip = MipMode::None;
    Scene s = wall(glm::vec3(0, 1, 0));
    test::edit_triangles(s, [](Triangle& t) { t.pos[0].z = t.pos[1].z = t.pos[2].z = 4.0f; });  // behind the quad
    const float z = 2.0f, e = 0.5f;  // the quad spans the middle of the image
    Triangle a = test::flat_triangle({-e, -e, z}, {e, -e, z}, {e, e, z}, glm::vec3(1));
    Triangle b = test::flat_triangle({-e, -e, z}, {e, e, z}, {-e, e, z}, glm::vec3(1));
    a.uv = {glm::vec2(0, 0), glm::vec2(1, 0), glm::vec2(1, 1)};
    b.uv = {glm::vec2(0, 0), glm::vec2(1, 1), glm::vec2(0, 1)};
    for (Triangle* t : {&a, &b}) t->texture = 0;
    for (float factor_alpha : {1.0f, 0.4f}) {
        Scene scene = s;
        scene.textures = {tex};
        for (Triangle t : {a, b}) {
            t.alpha = factor_alpha;
            t.alpha_cutoff = 0.5f;
            scene.add(t);
        }
        RenderSettings set = test::settings_for(test::identity_camera(40.0f), Mode::Flat);
        ReferenceRenderer reference;
        TiledRenderer tiled(TiledOptions{2, 8});
        Framebuffer fa(40, 30), fb(40, 30);
        reference.render(scene, set, fa);
        tiled.render(scene, set, fb);
        ASSERT_EQ(fa.color, fb.color);
        ASSERT_EQ(0, std::memcmp(fa.depth.data(), fb.depth.data(), fa.depth.size() * sizeof(float)));
        // Quad pixels: x in [10, 30) (f e / z = 10 around the centre 20), y in [5, 25).
        const bool left_kept = factor_alpha >= 0.5f;
        EXPECT_EQ(fa.rgb(14, 15), left_kept ? glm::u8vec3(255, 0, 0) : glm::u8vec3(0, 255, 0)) << factor_alpha;
        EXPECT_EQ(fa.rgb(25, 15), glm::u8vec3(0, 255, 0)) << factor_alpha;  // texture alpha 0: the wall
        EXPECT_FLOAT_EQ(fa.depth[15 * 40 + 25], 0.25f);                      // the wall's zinv, not the quad's
        EXPECT_FLOAT_EQ(fa.depth[15 * 40 + 14], left_kept ? 0.5f : 0.25f);
    }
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

// The pack path indexes pixels with int32 (core/raster.cpp): the bound on a
// side is what keeps a whole image's indices in range.
TEST(Framebuffer, SidesBeyondTheBoundAreRefused) {
    static_assert(int64_t{kMaxFramebufferSide} * kMaxFramebufferSide <= INT32_MAX);
    Framebuffer fb;
    EXPECT_THROW(fb.resize(kMaxFramebufferSide + 1, 1), std::invalid_argument);
    EXPECT_THROW(fb.resize(1, kMaxFramebufferSide + 1), std::invalid_argument);
    EXPECT_THROW(fb.resize(-1, 4), std::invalid_argument);
    fb.resize(kMaxFramebufferSide, 2);
    EXPECT_EQ(fb.color.size(), size_t{2} * kMaxFramebufferSide);
    fb.resize(0, 0);
    EXPECT_TRUE(fb.depth.empty());
}

}  // namespace
}  // namespace raster
