// Deferred shading of textured tiles (tiler/tiled_renderer.cpp, raster_tile:
// a depth-only pass, every raised pixel one ulp lower, then the ordinary
// draw): the tiled path still gives the reference path's bytes on scenes
// built to stress the argument (exact ties of coplanar duplicates, near
// ties of one plane cut two ways, MASK triangles that pass 1 must leave
// out, many batches, any choice of pass 1's triangles, huge and tiny zinv),
// and with every triangle in pass 1 the second pass writes each visible
// pixel exactly once.
#include <cfloat>
#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "core/framebuffer.h"
#include "core/reference.h"
#include "test_util.h"
#include "tiler/tiled_renderer.h"

namespace raster {
namespace {

constexpr int kW = 96, kH = 72;
constexpr float kF = 80.0f;

Texture checker(int side) {
    std::vector<uint32_t> texels(static_cast<size_t>(side) * side);
    for (int j = 0; j < side; ++j)
        for (int i = 0; i < side; ++i)
            texels[static_cast<size_t>(j) * side + i] =
                (((i + j) & 1) ? 0xff2080e0u : 0x40e0a020u) + static_cast<uint32_t>(i * 3 + j * 5);
    Texture tex = Texture::from_rgba8(side, side, std::move(texels));
    tex.min = Filter::Linear, tex.mag = Filter::Linear, tex.mip = MipMode::Linear;
    return tex;
}

RenderSettings settings(Mode mode) { return test::settings_for(test::identity_camera(kF), mode); }

// A triangle over screen points (x, y) at camera depths z, the positions
// scaled by `scale` (the same screen points; zinv divided by it).
Triangle screen_triangle(const glm::vec2 (&p)[3], const float (&z)[3], glm::vec3 rho, float scale = 1.0f) {
    glm::vec3 q[3];
    for (int i = 0; i < 3; ++i) q[i] = test::unproject(p[i].x, p[i].y, z[i], kF, kW, kH) * scale;
    return test::flat_triangle(q[0], q[1], q[2], rho);
}

// Materials: 0 untextured, 1 textured, 2 textured + emissive texture,
// 3 textured MASK (cutoff 0.5: the checker's dark texels, alpha 0.25, are
// discarded), 4 MASK on an interpolated COLOR_0.a (kVaryAlpha).
void set_material(Triangle& t, int material, std::mt19937& rng) {
    std::uniform_real_distribution<float> uv(-1.0f, 2.0f), c(0.1f, 1.0f);
    for (auto& u : t.uv) u = {uv(rng), uv(rng)};
    for (auto& u : t.emissive_uv) u = {uv(rng), uv(rng)};
    if (material >= 1) t.texture = 0;
    if (material == 2) t.emissive_texture = 1, t.emissive = glm::vec3(0.2f, 0.1f, 0.3f);
    if (material == 3) t.alpha_cutoff = 0.5f;
    if (material == 4) t.alpha_cutoff = 0.5f, t.color_alpha = {c(rng), 0.2f, c(rng)};
}

Triangle random_triangle(std::mt19937& rng, int material) {
    std::uniform_real_distribution<float> x(-10.0f, kW + 10.0f), y(-10.0f, kH + 10.0f), z(1.0f, 5.0f), c(0.1f, 1.0f);
    const glm::vec2 p[3] = {{x(rng), y(rng)}, {x(rng), y(rng)}, {x(rng), y(rng)}};
    const float d[3] = {z(rng), z(rng), z(rng)};
    Triangle t = screen_triangle(p, d, {c(rng), c(rng), c(rng)});
    set_material(t, material, rng);
    return t;
}

Scene scene_of(const std::vector<Triangle>& tris) {
    Scene s = test::scene_of(tris);
    s.textures = {checker(16), checker(8)};
    return s;
}

::testing::AssertionResult same_bytes(const Framebuffer& a, const Framebuffer& b) {
    for (size_t i = 0; i < a.color.size(); ++i)
        if (a.color[i] != b.color[i] || std::memcmp(&a.depth[i], &b.depth[i], sizeof(float)) != 0)
            return ::testing::AssertionFailure() << "first difference at pixel " << i % a.width << "," << i / a.width
                                                 << ": colour " << std::hex << a.color[i] << " vs " << b.color[i]
                                                 << std::dec << ", zinv " << a.depth[i] << " vs " << b.depth[i];
    return ::testing::AssertionSuccess();
}

Framebuffer reference_of(const Scene& scene, const RenderSettings& set) {
    Framebuffer fb(kW, kH);
    ReferenceRenderer().render(scene, set, fb);
    return fb;
}

// The tiled path's frame and statistics, after checking its bytes and
// pixel counts against the reference's.
TiledFrameStats expect_reference(const Scene& scene, const RenderSettings& set, TiledOptions options,
                                 const std::string& what) {
    ReferenceRenderer reference;
    Framebuffer ref(kW, kH), til(kW, kH);
    const FrameStats ref_stats = reference.render(scene, set, ref);
    std::fill(til.depth.begin(), til.depth.end(), 7.0f);  // the tiled path must clear it
    TiledRenderer tiled(options);
    const TiledFrameStats st = tiled.render(scene, set, til);
    EXPECT_TRUE(same_bytes(ref, til)) << what << " " << mode_name(set.mode) << " tile " << options.tile
                                      << " threads " << options.threads << " batch " << options.batch_triangles;
    // Deferred tiles store fewer pixels: their pass 2 skips overdraw.
    if (st.deferred_tiles == 0) {
        EXPECT_EQ(st.pixels_written, ref_stats.pixels_written) << what;
    } else {
        EXPECT_LE(st.pixels_written, ref_stats.pixels_written) << what;
    }
    EXPECT_EQ(st.pixels_shaded, ref_stats.pixels_shaded) << what;
    return st;
}

size_t drawn_pixels(const Framebuffer& fb) {
    size_t n = 0;
    for (float d : fb.depth) n += d > 0.0f;
    return n;
}

TEST(DeferredShading, RandomTexturedScenesEqualReference) {
    for (unsigned seed = 0; seed < 24; ++seed) {
        std::mt19937 rng(seed);
        const bool masked = seed % 3 == 2;  // MASK mixed in: kept out of pass 1
        std::vector<Triangle> tris;
        for (int i = 0; i < 40; ++i) tris.push_back(random_triangle(rng, masked ? static_cast<int>(rng() % 5) : static_cast<int>(rng() % 3)));
        const Scene scene = scene_of(tris);
        for (Mode mode : {Mode::Flat, Mode::Vertex, Mode::Pixel}) {
            TiledOptions one{1, 8 << (seed % 4)};
            one.prepass_area = seed % 2 ? 0 : 16;  // some triangles, or all
            const TiledFrameStats st = expect_reference(scene, settings(mode), one, "seed " + std::to_string(seed));
            EXPECT_GT(st.deferred_tiles, 0u) << "seed " << seed;
            TiledOptions batches{2, 16};
            batches.batch_triangles = 3;  // many overlapped batches: each one's tiles deferred in turn
            batches.max_binned_pairs = 7;  // and flushes
            expect_reference(scene, settings(mode), batches, "batches, seed " + std::to_string(seed));
        }
    }
}

// Every triangle submitted twice at the same place (the same zinv at every
// pixel, bit for bit) with another colour: the first copy must win, so the
// frame equals that of the first copies alone; and the second pass writes
// each drawn pixel once.
TEST(DeferredShading, CoplanarDuplicatesFirstWins) {
    for (unsigned seed = 0; seed < 8; ++seed) {
        std::mt19937 rng(100 + seed);
        std::vector<Triangle> firsts, both;
        for (int i = 0; i < 20; ++i) {
            Triangle t = random_triangle(rng, 1 + static_cast<int>(rng() % 2));
            Triangle again = t;
            for (int k = 0; k < 3; ++k) again.rho[k] = glm::vec3(1.0f) - t.rho[k];
            again.texture = 1 - (t.emissive_texture >= 0 ? 1 : 0);
            firsts.push_back(t);
            both.push_back(t), both.push_back(again);
        }
        for (Mode mode : {Mode::Flat, Mode::Pixel}) {
            const Framebuffer alone = reference_of(scene_of(firsts), settings(mode));
            TiledOptions all{1, 32};
            all.prepass_area = 0;  // every triangle in pass 1: each visible pixel shaded once
            TiledRenderer tiled(all);
            Framebuffer til(kW, kH);
            const TiledFrameStats st = tiled.render(scene_of(both), settings(mode), til);
            EXPECT_TRUE(same_bytes(alone, til)) << "seed " << seed;
            EXPECT_EQ(st.deferred_writes, drawn_pixels(alone)) << "seed " << seed;
            expect_reference(scene_of(both), settings(mode), TiledOptions{2, 16}, "duplicates");
        }
    }
}

// One textured plane cut into triangles two ways, drawn one cut after the
// other: at most pixels the two give zinv equal or a few ulps apart, the
// case a lowering by more than one ulp gets wrong (an earlier triangle one
// ulp below the winner would pass too). Each drawn pixel is written once.
TEST(DeferredShading, OnePlaneCutTwoWaysWritesEachPixelOnce) {
    std::mt19937 rng(7);
    std::vector<Triangle> tris;
    const float z[4] = {1.5f, 2.0f, 3.0f, 2.5f};  // a plane: z(x, y) through the corners' 1/z
    auto corner = [&](float u, float v) {  // a point of the plane at screen (u, v) in [0, 1]^2
        return glm::vec3(-5.0f + u * (kW + 10.0f), -5.0f + v * (kH + 10.0f), 0.0f);
    };
    // zinv is affine on screen over a plane: corners' zinv bilinear would
    // not be a plane, so take zinv affine in (u, v): z = 1 / (a + b u + c v).
    auto depth = [&](float u, float v) { return 1.0f / (1.0f / z[0] + u * 0.2f + v * 0.15f); };
    for (int cut = 0; cut < 2; ++cut) {
        const int n = cut == 0 ? 4 : 5;
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const float u0 = static_cast<float>(i) / n, u1 = static_cast<float>(i + 1) / n;
                const float v0 = static_cast<float>(j) / n, v1 = static_cast<float>(j + 1) / n;
                const float us[2][3] = {{u0, u1, u1}, {u0, u1, u0}}, vs[2][3] = {{v0, v0, v1}, {v0, v1, v1}};
                for (int h = 0; h < 2; ++h) {
                    glm::vec2 p[3];
                    float d[3];
                    for (int k = 0; k < 3; ++k) {
                        const glm::vec3 c = corner(us[h][k], vs[h][k]);
                        p[k] = {c.x, c.y}, d[k] = depth(us[h][k], vs[h][k]);
                    }
                    Triangle t = screen_triangle(p, d, glm::vec3(cut ? 0.9f : 0.2f, 0.5f, cut ? 0.1f : 0.8f));
                    set_material(t, 1, rng);
                    tris.push_back(t);
                }
            }
    }
    const Scene scene = scene_of(tris);
    for (Mode mode : {Mode::Flat, Mode::Pixel}) {
        TiledOptions all{1, 16};
        all.prepass_area = 0;
        const TiledFrameStats st = expect_reference(scene, settings(mode), all, "two cuts");
        Framebuffer ref(kW, kH);
        const FrameStats single = ReferenceRenderer().render(scene, settings(mode), ref);
        EXPECT_EQ(st.deferred_writes, drawn_pixels(ref));
        EXPECT_GT(single.pixels_written, st.deferred_writes);  // the second cut won some pixels: overdraw
    }
}

// MASK triangles stay out of pass 1 (their discards are known only when
// shaded): a large one in front of the others, half its texels discarded,
// and tiles are still deferred with the reference's bytes.
TEST(DeferredShading, MaskTrianglesStayOutOfPassOne) {
    std::mt19937 rng(3);
    std::vector<Triangle> tris;
    for (int i = 0; i < 30; ++i) tris.push_back(random_triangle(rng, 1));
    for (int material : {3, 4}) {
        const glm::vec2 p[3] = {{-20.0f, -20.0f}, {kW + 60.0f, 0.0f}, {0.0f, kH + 60.0f}};
        const float d[3] = {0.5f, 0.6f, 0.55f};
        std::vector<Triangle> with = tris;
        with.insert(with.begin() + 10, screen_triangle(p, d, glm::vec3(0.3f, 0.9f, 0.4f)));
        set_material(with[10], material, rng);
        for (auto& u : with[10].uv) u *= 8.0f;  // many checker squares
        for (Mode mode : {Mode::Flat, Mode::Pixel}) {
            TiledOptions all{1, 16};
            all.prepass_area = 0;
            const TiledFrameStats st = expect_reference(scene_of(with), settings(mode), all, "mask");
            EXPECT_GT(st.deferred_tiles, 0u);
        }
    }
}

// Which triangles pass 1 draws changes no byte.
TEST(DeferredShading, AnyPrepassAreaGivesTheSameBytes) {
    std::mt19937 rng(9);
    std::vector<Triangle> tris;
    for (int i = 0; i < 60; ++i) tris.push_back(random_triangle(rng, static_cast<int>(rng() % 5)));
    for (int64_t area : {int64_t{0}, int64_t{1}, int64_t{50}, int64_t{400}, int64_t{1} << 40}) {
        TiledOptions o{2, 16};
        o.prepass_area = area;
        expect_reference(scene_of(tris), settings(Mode::Pixel), o, "area " + std::to_string(area));
    }
}

// zinv near the float range's ends: the same screen triangles with
// positions scaled by 1e-30 (zinv ~1e30) and by 1e36 (zinv ~1e-37, a few
// binades above the subnormals; from 1e37 on setup drops these triangles,
// so a scene cannot reach subnormal zinv).
TEST(DeferredShading, HugeAndSubnormalZinv) {
    for (float scale : {1e-30f, 1e36f}) {
        std::mt19937 rng(11);
        std::vector<Triangle> tris;
        std::uniform_real_distribution<float> x(-10.0f, kW + 10.0f), y(-10.0f, kH + 10.0f), z(1.0f, 3.0f);
        for (int i = 0; i < 30; ++i) {
            const glm::vec2 p[3] = {{x(rng), y(rng)}, {x(rng), y(rng)}, {x(rng), y(rng)}};
            const float d[3] = {z(rng), z(rng), z(rng)};
            tris.push_back(screen_triangle(p, d, glm::vec3(0.2f + 0.02f * i, 0.5f, 0.7f), scale));
            set_material(tris.back(), 1 + i % 2, rng);
            if (i % 5 == 0) {  // a tie
                tris.push_back(tris.back());
                tris.back().rho.fill(glm::vec3(1.0f, 0.0f, 0.0f));
            }
        }
        RenderSettings set = settings(Mode::Flat);
        set.near = 1e-35f;
        const Framebuffer ref = reference_of(scene_of(tris), set);
        float lo = FLT_MAX, hi = 0.0f;
        for (float d : ref.depth)
            if (d > 0.0f) lo = std::min(lo, d), hi = std::max(hi, d);
        if (scale > 1.0f) EXPECT_LT(lo, 1e-36f) << "the far scene must reach tiny zinv";
        else EXPECT_GT(hi, 1e29f);
        TiledOptions all{1, 16};
        all.prepass_area = 0;
        const TiledFrameStats st = expect_reference(scene_of(tris), set, all, "scale");
        EXPECT_GT(st.deferred_tiles, 0u);
        EXPECT_EQ(st.deferred_writes, drawn_pixels(ref));
    }
}

// The per-tile choice learnt from the previous frame: a scene without
// overdraw (one textured quad) stops deferring after its first frame, one
// of many layers keeps deferring, every kRetryFrames-th frame tries all
// again, and every frame has the reference's bytes.
TEST(DeferredShading, TilesLearnWhetherTwoPassesPay) {
    std::mt19937 rng(21);
    auto quad = [&](float z) {
        const glm::vec2 a[3] = {{-5.0f, -5.0f}, {kW + 5.0f, -5.0f}, {-5.0f, kH + 5.0f}};
        const glm::vec2 b[3] = {{kW + 5.0f, -5.0f}, {kW + 5.0f, kH + 5.0f}, {-5.0f, kH + 5.0f}};
        const float d[3] = {z, z, z};
        std::vector<Triangle> two = {screen_triangle(a, d, glm::vec3(0.5f)), screen_triangle(b, d, glm::vec3(0.7f))};
        for (Triangle& t : two) set_material(t, 1, rng);
        return two;
    };
    const Scene flat = scene_of(quad(2.0f));
    std::vector<Triangle> layers;
    for (float z : {4.0f, 3.5f, 3.0f, 2.5f, 2.0f})  // back to front: every layer overdraws the last
        for (const Triangle& t : quad(z)) layers.push_back(t);
    const Scene layered = scene_of(layers);
    for (const Scene* scene : {&flat, &layered}) {
        TiledRenderer tiled(TiledOptions{1, 32});
        const Framebuffer ref = reference_of(*scene, settings(Mode::Pixel));
        const int tiles = ((kW + 31) / 32) * ((kH + 31) / 32);
        for (uint64_t frame = 0; frame <= kRetryFrames; ++frame) {
            Framebuffer til(kW, kH);
            const TiledFrameStats st = tiled.render(*scene, settings(Mode::Pixel), til);
            ASSERT_TRUE(same_bytes(ref, til)) << "frame " << frame;
            const bool all = frame % kRetryFrames == 0 || scene == &layered;
            EXPECT_EQ(st.deferred_tiles, all ? static_cast<uint64_t>(tiles) : 0u) << "frame " << frame;
        }
    }
}

// With deferral off the tiled path is the single pass: the same bytes, and
// no tile counted as deferred.
TEST(DeferredShading, OffIsTheSinglePass) {
    std::mt19937 rng(5);
    std::vector<Triangle> tris;
    for (int i = 0; i < 30; ++i) tris.push_back(random_triangle(rng, 1));
    TiledOptions off{1, 16};
    off.defer_textured = false;
    EXPECT_EQ(expect_reference(scene_of(tris), settings(Mode::Pixel), off, "off").deferred_tiles, 0u);
}

}  // namespace
}  // namespace raster
