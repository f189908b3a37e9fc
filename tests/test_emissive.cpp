// Emission (SPEC.md "Emissive"): colour = rho (D + N) + E in pixel mode,
// rho + E in flat mode, E = emissive x the emissive texture at its own uv;
// and MASK's alpha with COLOR_0.a in the product.
// Expected bytes are worked out in double precision from SPEC's formulas.
#include <cmath>
#include <cstring>
#include <numbers>

#include <gtest/gtest.h>

#include "core/framebuffer.h"
#include "core/reference.h"
#include "test_util.h"
#include "tiler/tiled_renderer.h"

namespace raster {
namespace {

constexpr int kW = 40, kH = 30;
constexpr float kFocal = 40.0f, kZ = 2.0f, kHalf = 0.5f;  // the quad covers x, y in [10, 30) x [5, 25)

// A quad facing the camera at depth kZ, with one constant normal, base uv
// running left to right and the emissive uv right to left.
std::vector<Triangle> quad(glm::vec3 rho, glm::vec3 emissive) {
    const float z = kZ, e = kHalf;
    Triangle a = test::flat_triangle({-e, -e, z}, {e, -e, z}, {e, e, z}, rho);
    Triangle b = test::flat_triangle({-e, -e, z}, {e, e, z}, {-e, e, z}, rho);
    a.uv = {glm::vec2(0, 0), glm::vec2(1, 0), glm::vec2(1, 1)};
    b.uv = {glm::vec2(0, 0), glm::vec2(1, 1), glm::vec2(0, 1)};
    for (Triangle* t : {&a, &b}) {
        for (int k = 0; k < 3; ++k) t->emissive_uv[k] = {1.0f - t->uv[k].x, t->uv[k].y};
        t->emissive = emissive;
    }
    return {a, b};
}

Texture nearest(int w, int h, std::vector<uint32_t> texels) {
    Texture t = Texture::from_rgba8(w, h, std::move(texels));
    t.mag = Filter::Nearest, t.min = Filter::Nearest, t.mip = MipMode::None;
    return t;
}

// Renders in both paths, checks they agree byte for byte, returns the reference's.
Framebuffer render_both(const Scene& scene, Mode mode) {
    RenderSettings set = test::settings_for(test::identity_camera(kFocal), mode);
    Framebuffer a(kW, kH), b(kW, kH);
    ReferenceRenderer().render(scene, set, a);
    TiledRenderer(TiledOptions{2, 8}).render(scene, set, b);
    EXPECT_EQ(a.color, b.color) << mode_name(mode);
    EXPECT_EQ(0, std::memcmp(a.depth.data(), b.depth.data(), a.depth.size() * sizeof(float)));
    return a;
}

// SPEC.md "Lighting" in double: D + N at world point p with normal n.
glm::dvec3 illumination_double(glm::dvec3 p, glm::dvec3 n, const Light& light) {
    glm::dvec3 to_light = glm::dvec3(light.position) - p;
    double r2 = glm::dot(to_light, to_light);
    double cosine = std::max(0.0, glm::dot(n, to_light) / std::sqrt(r2));
    return glm::dvec3(light.power) * (cosine / (4.0 * std::numbers::pi * r2)) + glm::dvec3(light.indirect);
}

int byte_of(double c) { return static_cast<int>(std::lround(std::clamp(c, 0.0, 1.0) * 255.0)); }

void expect_pixel(const Framebuffer& fb, int x, int y, glm::dvec3 want, const char* what) {
    glm::u8vec3 got = fb.rgb(x, y);
    for (int k = 0; k < 3; ++k)
        EXPECT_LE(std::abs(int(got[k]) - byte_of(want[k])), 1) << what << " at " << x << "," << y << " channel " << k;
}

TEST(Emissive, FactorAloneOnAFlatShadedQuadInPixelMode) {
    const glm::dvec3 rho(0.3, 0.2, 0.1), e(0.05, 0.25, 0.5);
    Scene scene;
    test::set_triangles(scene, quad(rho, e));
    Framebuffer fb = render_both(scene, Mode::Pixel);
    const Light light;
    const glm::dvec3 n = glm::dvec3(test::triangle_at(scene, 0).normal[0]);
    int checked = 0;
    for (int y = 6; y < 24; y += 3)
        for (int x = 11; x < 29; x += 3) {
            glm::dvec3 p = glm::dvec3(test::unproject(x + 0.5f, y + 0.5f, kZ, kFocal, kW, kH));
            expect_pixel(fb, x, y, rho * illumination_double(p, n, light) + e, "rho (D + N) + E");
            ++checked;
        }
    EXPECT_EQ(checked, 36);
    EXPECT_EQ(fb.rgb(2, 2), glm::u8vec3(0, 0, 0));  // no emission outside the quad
}

TEST(Emissive, FlatModeIsRhoPlusE) {
    const glm::dvec3 rho(0.3, 0.2, 0.1), e(0.05, 0.25, 0.5);
    Scene scene;
    test::set_triangles(scene, quad(rho, e));
    Framebuffer fb = render_both(scene, Mode::Flat);
    expect_pixel(fb, 12, 8, rho + e, "rho + E");
    expect_pixel(fb, 27, 22, rho + e, "rho + E");
}

// Base texture: white | black; emissive texture: red | blue, read through
// the mirrored emissive uv. Left half: base texel 0 (white), emissive texel 1
// (blue); right half: base black, emissive red.
Scene two_textures(glm::vec3 rho, glm::vec3 e) {
    Scene scene;
    scene.textures = {nearest(2, 1, {0xffffffffu, 0xff000000u}), nearest(2, 1, {0xff0000ffu, 0xffff0000u})};
    test::set_triangles(scene, quad(rho, e));
    test::edit_triangles(scene, [](Triangle& t) { t.texture = 0, t.emissive_texture = 1; });
    return scene;
}

TEST(Emissive, TextureAtItsOwnUvInFlatMode) {
    const glm::dvec3 rho(0.25, 0.25, 0.25), e(0.5, 0.5, 0.5);
    Framebuffer fb = render_both(two_textures(rho, e), Mode::Flat);
    for (int y : {7, 15, 23}) {
        expect_pixel(fb, 13, y, rho + e * glm::dvec3(0, 0, 1), "left: white base, blue emission");
        expect_pixel(fb, 26, y, e * glm::dvec3(1, 0, 0), "right: black base, red emission");
    }
}

TEST(Emissive, TextureAtItsOwnUvInPixelMode) {
    const glm::dvec3 rho(0.25, 0.25, 0.25), e(0.5, 0.5, 0.5);
    Scene scene = two_textures(rho, e);
    Framebuffer fb = render_both(scene, Mode::Pixel);
    const glm::dvec3 n = glm::dvec3(test::triangle_at(scene, 0).normal[0]);
    for (int y : {7, 15, 23}) {
        glm::dvec3 pl = glm::dvec3(test::unproject(13.5f, y + 0.5f, kZ, kFocal, kW, kH));
        expect_pixel(fb, 13, y, rho * illumination_double(pl, n, Light{}) + e * glm::dvec3(0, 0, 1), "left");
        expect_pixel(fb, 26, y, e * glm::dvec3(1, 0, 0), "right");
    }
}

// The emissive texture alone (no base texture): its uv is carried on its own.
TEST(Emissive, TextureWithoutABaseTexture) {
    Scene scene = two_textures(glm::vec3(0.25f), glm::vec3(0.5f));
    test::edit_triangles(scene, [](Triangle& t) { t.texture = -1; });
    Framebuffer fb = render_both(scene, Mode::Flat);
    expect_pixel(fb, 13, 15, glm::dvec3(0.25, 0.25, 0.75), "left: blue emission");
    expect_pixel(fb, 26, 15, glm::dvec3(0.75, 0.25, 0.25), "right: red emission");
}

// Every mode and encoding, emissive texture on a minified, tilted quad
// (trilinear): both paths byte for byte.
TEST(Emissive, TiledEqualsReferenceEveryMode) {
    Scene scene = two_textures(glm::vec3(0.5f), glm::vec3(0.3f, 0.6f, 0.9f));
    std::vector<uint32_t> texels(64 * 64);
    for (size_t i = 0; i < texels.size(); ++i) texels[i] = 0xff000000u | static_cast<uint32_t>(i * 2654435761u) >> 8;
    scene.textures[1] = Texture::from_rgba8(64, 64, texels);
    test::edit_triangles(scene, [](Triangle& t) {
        for (int k = 0; k < 3; ++k) t.pos[k].z += 3.0f * t.pos[k].y, t.emissive_uv[k] *= 7.0f;
    });
    for (Mode mode : kAllModes) render_both(scene, mode);
}

// Alpha MASK with COLOR_0.a in the product (SPEC.md "Alpha"): a quad whose
// corner alpha runs from 0 at its left edge to 1 at its right, before a
// green wall. At depth kZ the interpolated alpha at pixel x is
// a(x) = wx + 0.5 with wx = (x + 0.5 - 20) kZ / kFocal.
Scene graded_alpha_quad(int texture) {
    Scene scene;
    const float e = 50.0f, far = 4.0f;
    test::set_triangles(scene, {test::flat_triangle({-e, -e, far}, {e, -e, far}, {e, e, far}, glm::vec3(0, 1, 0)),
                                test::flat_triangle({-e, -e, far}, {e, e, far}, {-e, e, far}, glm::vec3(0, 1, 0))});
    for (Triangle t : quad(glm::vec3(1, 0, 0), glm::vec3(0))) {
        for (int k = 0; k < 3; ++k) t.color_alpha[k] = t.pos[k].x + kHalf;
        t.alpha_cutoff = 0.5f;
        t.texture = texture;
        scene.add(t);
    }
    return scene;
}

TEST(AlphaMaskColor0, InterpolatedAlphaDiscardsBelowTheCutoff) {
    Framebuffer fb = render_both(graded_alpha_quad(-1), Mode::Flat);
    for (int y : {7, 15, 23}) {
        // a(x) = (x + 0.5 - 20) / 20 + 0.5: below 0.5 for x <= 19, above from 20.
        EXPECT_EQ(fb.rgb(12, y), glm::u8vec3(0, 255, 0)) << "a = 0.125: the wall";
        EXPECT_EQ(fb.rgb(19, y), glm::u8vec3(0, 255, 0)) << "a = 0.475: the wall";
        EXPECT_EQ(fb.rgb(20, y), glm::u8vec3(255, 0, 0)) << "a = 0.525: the quad";
        EXPECT_EQ(fb.rgb(27, y), glm::u8vec3(255, 0, 0)) << "a = 0.875: the quad";
    }
    EXPECT_FLOAT_EQ(fb.depth[15 * kW + 12], 0.25f);  // discarded: the wall's zinv
}

TEST(AlphaMaskColor0, TimesTextureAlpha) {
    Scene scene = graded_alpha_quad(0);
    scene.textures = {nearest(1, 1, {0xccffffffu})};  // white, alpha 204 / 255 = 0.8
    for (Mode mode : {Mode::Flat, Mode::Pixel}) {
        Framebuffer fb = render_both(scene, mode);
        // 0.8 a(x) < 0.5 where a(x) < 0.625: x = 21 (a = 0.575) discarded, x = 23 (0.675) kept.
        EXPECT_EQ(fb.rgb(21, 15).r, 0) << mode_name(mode) << ": the green wall";
        EXPECT_GT(fb.rgb(21, 15).g, 0) << mode_name(mode);
        EXPECT_EQ(fb.rgb(23, 15).g, 0) << mode_name(mode) << ": the red quad";
        EXPECT_GT(fb.rgb(23, 15).r, 0) << mode_name(mode);
    }
}

// A constant alpha below the cutoff on an untextured triangle: none of it is drawn.
TEST(AlphaMaskColor0, ConstantAlphaBelowTheCutoffDrawsNothing) {
    Scene scene = graded_alpha_quad(-1);
    std::vector<Triangle> triangles = test::triangles_of(scene);
    for (size_t i = 2; i < triangles.size(); ++i) triangles[i].color_alpha = {0.4f, 0.4f, 0.4f};
    test::set_triangles(scene, triangles);
    Framebuffer fb = render_both(scene, Mode::Flat);
    EXPECT_EQ(fb.rgb(27, 15), glm::u8vec3(0, 255, 0));
}

}  // namespace
}  // namespace raster
