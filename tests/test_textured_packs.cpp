// Small textured triangles, whose sparse blocks the span kernels pack
// across rows (core/raster.cpp, route_blocks): each pixel of a triangle
// drawn alone against Texture::sample at its own double-precision
// attributes and level of detail, and, over many overlapping triangles,
// every packing limit (none, the default, all) and the tiled path giving
// the reference's bytes.
#include <cmath>
#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "core/framebuffer.h"
#include "core/raster.h"
#include "core/reference.h"
#include "test_util.h"
#include "tiler/tiled_renderer.h"

namespace raster {
namespace {

constexpr int kW = 64, kH = 48;
constexpr float kF = 64.0f;
constexpr int kAllLanes = 8;  // a block's lanes: set_textured_pack_limit(8) packs every block

// Light that leaves the colour alone: rho x (0 x scale + 1) = rho exactly.
RenderSettings neutral_settings(Mode mode, Encoding e = Encoding::Linear) {
    RenderSettings s = test::settings_for(test::identity_camera(kF), mode);
    s.light.power = glm::vec3(0.0f);
    s.light.indirect = glm::vec3(1.0f);
    s.encoding = e;
    return s;
}

// Ramps, so that a small error in a coordinate is a small error in colour
// and a lane reading another pixel's coordinate a large one; alpha ramps
// too, for MASK.
// `flip`: the ramps run the other way along i.
Texture ramp(int w, int h, Wrap s, Wrap t, Filter mag, Filter min, MipMode mip, bool flip = false) {
    std::vector<uint32_t> texels(static_cast<size_t>(w) * h);
    for (int j = 0; j < h; ++j)
        for (int x = 0; x < w; ++x) {
            const int i = flip ? w - 1 - x : x;
            const uint32_t r = 255u * i / (w - 1), g = 255u * j / (h - 1), b = 255u * (i + j) / (w + h - 2);
            const uint32_t a = 255u - 200u * i / (w - 1);
            texels[static_cast<size_t>(j) * w + x] = r | g << 8 | b << 16 | a << 24;
        }
    Texture tex = Texture::from_rgba8(w, h, std::move(texels));
    tex.wrap_s = s, tex.wrap_t = t, tex.mag = mag, tex.min = min, tex.mip = mip;
    return tex;
}

std::vector<Texture> textures() {
    return {ramp(32, 32, Wrap::Repeat, Wrap::Repeat, Filter::Linear, Filter::Linear, MipMode::Linear),
            ramp(16, 16, Wrap::MirroredRepeat, Wrap::Repeat, Filter::Nearest, Filter::Linear, MipMode::Nearest),
            ramp(16, 8, Wrap::ClampToEdge, Wrap::MirroredRepeat, Filter::Linear, Filter::Nearest, MipMode::None),
            // texture 0's sides with another sampler: an emissive texture sampled at the base colour's coordinates
            ramp(32, 32, Wrap::ClampToEdge, Wrap::MirroredRepeat, Filter::Nearest, Filter::Linear, MipMode::Nearest, true)};
}

struct TexturedTriangle {
    glm::dvec2 screen[3];
    double z[3];
    Triangle tri;
};

// A triangle at most `size` pixels across at random depths, with random
// texture coordinates (magnified to strongly minified) and one of five
// materials: trilinear base colour with MASK on its alpha; base colour and
// an emissive texture at its own coordinates; one texture for both; MASK
// on an interpolated COLOR_0.a; base colour and an emissive texture of the
// same sides (another sampler and image) at the same coordinates.
TexturedTriangle random_textured(std::mt19937& rng, double size, int material) {
    std::uniform_real_distribution<double> pos(1.0, kW - 2.0 - size), posy(1.0, kH - 2.0 - size), d(0.0, size),
        depth(1.0, 4.0), unit(0.0, 1.0);
    std::uniform_real_distribution<float> uv(-1.5f, 2.5f), c(0.2f, 1.0f);
    TexturedTriangle t;
    const double x0 = pos(rng), y0 = posy(rng);
    glm::vec3 p[3];
    for (int i = 0; i < 3; ++i)
        p[i] = test::unproject(static_cast<float>(x0 + d(rng)), static_cast<float>(y0 + d(rng)),
                               static_cast<float>(depth(rng)), kF, kW, kH);
    t.tri = test::flat_triangle(p[0], p[1], p[2], glm::vec3(c(rng), c(rng), c(rng)));
    const float spread = unit(rng) < 0.5 ? 0.3f : 3.0f;  // magnified or minified
    for (int i = 0; i < 3; ++i) {
        t.tri.uv[i] = glm::vec2(uv(rng), uv(rng)) * spread;
        t.tri.emissive_uv[i] = glm::vec2(uv(rng), uv(rng)) * spread;
        t.screen[i] = {kF * p[i].x / p[i].z + 0.5 * kW, kF * p[i].y / p[i].z + 0.5 * kH};
        t.z[i] = p[i].z;
    }
    switch (material) {
        case 0:
            t.tri.texture = 0;
            t.tri.alpha_cutoff = 0.5f;
            break;
        case 1:
            t.tri.texture = 2;
            t.tri.emissive_texture = 1;
            t.tri.emissive = glm::vec3(c(rng), c(rng), c(rng)) * 0.5f;
            break;
        case 2:
            t.tri.texture = 1;
            t.tri.emissive_texture = 1;
            t.tri.emissive_uv = t.tri.uv;
            t.tri.emissive = glm::vec3(0.3f, 0.2f, 0.1f);
            break;
        case 4:
            t.tri.texture = 0;
            t.tri.emissive_texture = 3;
            t.tri.emissive_uv = t.tri.uv;
            t.tri.emissive = glm::vec3(0.2f, 0.4f, 0.3f);
            break;
        default:
            t.tri.texture = 0;
            t.tri.alpha_cutoff = 0.4f;
            t.tri.color_alpha = {c(rng), c(rng), c(rng)};
            t.tri.emissive = glm::vec3(0.1f, 0.0f, 0.2f);
            break;
    }
    return t;
}

int to_byte(double c) { return static_cast<int>(std::lround(std::clamp(c, 0.0, 1.0) * 255.0)); }

// The screen-plane gradient (d/dx, d/dy) of the values f at the vertices.
glm::dvec2 gradient(const glm::dvec2 (&s)[3], const double (&f)[3]) {
    const glm::dvec2 e1 = s[1] - s[0], e2 = s[2] - s[0];
    const double f1 = f[1] - f[0], f2 = f[2] - f[0], det = e1.x * e2.y - e2.x * e1.y;
    return {(f1 * e2.y - f2 * e1.y) / det, (e1.x * f2 - e2.x * f1) / det};
}

// A texture coordinate at a pixel in double: (u, v) perspective-correct and
// SPEC.md's level of detail from its analytic derivatives.
struct Coordinate {
    double u, v, lambda;
};

Coordinate coordinate_at(const TexturedTriangle& t, const std::array<glm::vec2, 3>& uv, const double (&l)[3],
                         const Texture& tex) {
    double zinv[3], U[3], V[3], Z = 0, Us = 0, Vs = 0;
    for (int k = 0; k < 3; ++k) {
        zinv[k] = 1.0 / t.z[k], U[k] = uv[k].x * zinv[k], V[k] = uv[k].y * zinv[k];
        Z += l[k] * zinv[k], Us += l[k] * U[k], Vs += l[k] * V[k];
    }
    const double u = Us / Z, v = Vs / Z;
    const glm::dvec2 gz = gradient(t.screen, zinv), gu = gradient(t.screen, U), gv = gradient(t.screen, V);
    const double ux = (gu.x - u * gz.x) / Z * tex.width, uy = (gu.y - u * gz.y) / Z * tex.width;
    const double vx = (gv.x - v * gz.x) / Z * tex.height, vy = (gv.y - v * gz.y) / Z * tex.height;
    return {u, v, 0.5 * std::log2(std::max(ux * ux + vx * vx, uy * uy + vy * vy))};
}

// The samples a coordinate may give under float rounding: the double
// coordinate nudged by a little in u, v and lambda (nearest filtering and
// mip selection jump where a nudge crosses a texel or level boundary).
std::vector<glm::vec4> plausible_samples(const Texture& tex, Coordinate c) {
    std::vector<glm::vec4> out;
    for (double du : {-1e-4, 0.0, 1e-4})
        for (double dv : {-1e-4, 0.0, 1e-4})
            for (double dl : {-1e-3, 0.0, 1e-3})
                out.push_back(tex.sample(static_cast<float>(c.u + du), static_cast<float>(c.v + dv),
                                         static_cast<float>(c.lambda + dl)));
    return out;
}

// Every pixel of one triangle drawn alone in `mode` (flat: unlit; pixel:
// neutral light): drawn where its centre is inside and MASK keeps it, with
// colour rho x base + emissive x emissive texture, each at the pixel's own
// coordinate. Pixels whose MASK or edge is too close to call are skipped.
// Returns the number checked.
int check_alone(const TexturedTriangle& t, const std::vector<Texture>& tex, Mode mode, const std::string& what) {
    Scene scene;
    scene.textures = tex;
    scene.add(t.tri);
    Framebuffer fb(kW, kH);
    ReferenceRenderer().render(scene, neutral_settings(mode), fb);
    const glm::dvec2 a = t.screen[0], b = t.screen[1], c = t.screen[2];
    const Triangle& tri = t.tri;
    int checked = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const test::CentreTest centre = test::centre_test(a, b, c, x, y);
            if (!centre.clear) continue;
            const size_t i = static_cast<size_t>(y) * kW + x;
            const bool inside = centre.inside;
            if (!inside) {
                EXPECT_EQ(fb.depth[i], 0.0f) << what << ": pixel " << x << "," << y << " outside drawn";
                continue;
            }
            const double(&l)[3] = centre.l;
            double zinv = 0.0, ca = 0.0;
            for (int v = 0; v < 3; ++v) zinv += l[v] / t.z[v], ca += l[v] / t.z[v] * tri.color_alpha[v];
            ca /= zinv;
            const std::vector<glm::vec4> base = plausible_samples(tex[tri.texture], coordinate_at(t, tri.uv, l, tex[tri.texture]));
            std::vector<glm::vec4> em{glm::vec4(1.0f)};  // no emissive texture: E = emissive
            if (tri.emissive_texture >= 0) {
                const Texture& e = tex[tri.emissive_texture];
                em = plausible_samples(e, coordinate_at(t, tri.emissive_uv, l, e));
            }
            bool kept = false, discarded = false;
            for (const glm::vec4& s : base) {
                const double alpha = tri.alpha * ca * s.a;
                if (std::abs(alpha - tri.alpha_cutoff) < 1e-4) kept = discarded = true;
                (alpha < tri.alpha_cutoff ? discarded : kept) = true;
            }
            if (kept && discarded) continue;  // too close to the cutoff to call
            ++checked;
            if (discarded) {
                EXPECT_EQ(fb.depth[i], 0.0f) << what << ": pixel " << x << "," << y << " kept by MASK";
                continue;
            }
            EXPECT_NEAR(fb.depth[i], zinv, 1e-4 * zinv) << what << ": zinv at " << x << "," << y;
            bool matched = false;
            for (size_t s = 0; s < base.size() && !matched; ++s)
                for (size_t e = 0; e < em.size() && !matched; ++e) {
                    bool all = true;
                    for (int ch = 0; ch < 3; ++ch) {
                        const double want = tri.rho[0][ch] * base[s][ch] + tri.emissive[ch] * em[e][ch];
                        const int got = static_cast<int>((fb.color[i] >> (8 * ch)) & 0xffu);
                        all = all && std::abs(got - to_byte(want)) <= 1;
                    }
                    matched = all;
                }
            EXPECT_TRUE(matched) << what << ": colour at " << x << "," << y << " is " << std::hex << fb.color[i];
        }
    return checked;
}

struct PackLimitRestorer {
    ~PackLimitRestorer() { set_textured_pack_limit(-1); }
};

TEST(TexturedPacks, EachPixelMatchesItsOwnCoordinateAlone) {
    const PackLimitRestorer restore;
    const std::vector<Texture> tex = textures();
    std::mt19937 rng(23);
    int pixels = 0;
    for (int trial = 0; trial < 400; ++trial) {
        const TexturedTriangle t = random_textured(rng, 1.0 + trial % 12, trial % 5);
        for (int limit : {0, kAllLanes}) {
            set_textured_pack_limit(limit);
            for (Mode mode : {Mode::Flat, Mode::Pixel}) {
                pixels += check_alone(t, tex, mode, "trial " + std::to_string(trial) + " " + mode_name(mode) +
                                                        " pack limit " + std::to_string(limit));
                if (::testing::Test::HasFailure()) return;
            }
        }
    }
    EXPECT_GT(pixels, 4 * 400 * 3);  // 2 limits x 2 modes x 400 triangles of 4 pixels or so
}

// Many small textured triangles overlapping (every material above, every
// mode, both encodings): the reference with no block packed, every sparse
// block packed by the default limit and every block packed, and the tiled
// path, all give the same bytes.
TEST(TexturedPacks, EveryPackLimitAndTheTiledPathGiveTheSameBytes) {
    const PackLimitRestorer restore;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> size(0.5, 14.0);
    Scene scene;
    scene.textures = textures();
    for (int i = 0; i < 1500; ++i) {
        TexturedTriangle t = random_textured(rng, size(rng), i % 5);
        if (i % 7 == 3)
            t.tri.normal = {glm::normalize(glm::vec3(0.3f, 0.1f, -1.0f)), glm::vec3(0, 0, -1),
                            glm::normalize(glm::vec3(-0.2f, 0.4f, -1.0f))};
        scene.add(t.tri);
    }
    for (Mode mode : {Mode::Flat, Mode::Vertex, Mode::Pixel}) {
        for (Encoding e : {Encoding::Linear, Encoding::Srgb}) {
            const RenderSettings set = neutral_settings(mode, e);
            set_textured_pack_limit(0);
            Framebuffer unpacked(kW, kH);
            ReferenceRenderer().render(scene, set, unpacked);
            uint64_t drawn = 0;
            for (float d : unpacked.depth) drawn += d > 0.0f;
            EXPECT_GT(drawn, kW * kH / 2u);
            for (int limit : {-1, 3, kAllLanes}) {
                set_textured_pack_limit(limit);
                const std::string what = std::string(mode_name(mode)) + " limit " + std::to_string(limit);
                Framebuffer ref(kW, kH), til(kW, kH);
                ReferenceRenderer().render(scene, set, ref);
                EXPECT_EQ(std::memcmp(unpacked.color.data(), ref.color.data(), ref.color.size() * 4), 0) << what;
                EXPECT_EQ(std::memcmp(unpacked.depth.data(), ref.depth.data(), ref.depth.size() * 4), 0) << what;
                TiledRenderer(TiledOptions{2, 16}).render(scene, set, til);
                EXPECT_EQ(std::memcmp(unpacked.color.data(), til.color.data(), til.color.size() * 4), 0) << what << " tiled";
                EXPECT_EQ(std::memcmp(unpacked.depth.data(), til.depth.data(), til.depth.size() * 4), 0) << what << " tiled";
            }
        }
    }
}

}  // namespace
}  // namespace raster
