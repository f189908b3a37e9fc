// Tiny triangles (sub-pixel to 4x4 pixels), whose short rows the span
// kernels pack into shared 8-lane blocks (core/raster.cpp, draw_rows):
// each pixel's coverage, depth and colour against an independent double
// precision computation, and the tiled path equal to the reference byte for
// byte over many of them together in every mode and recipe.
#include <algorithm>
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
// Its first corner inside [x_lo, x_hi) x [y_lo, y_hi).
TinyTriangle random_tiny(std::mt19937& rng, double size, double x_lo = 2.0, double x_hi = kW - 6.0, double y_lo = 2.0,
                         double y_hi = kH - 6.0) {
    std::uniform_real_distribution<double> pos(x_lo, x_hi), posy(y_lo, y_hi), d(0.0, size), depth(1.0, 4.0),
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
    int inside_count = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const test::CentreTest centre = test::centre_test(a, b, c, x, y);
            if (!centre.clear) continue;
            const bool inside = centre.inside;
            const size_t i = static_cast<size_t>(y) * kW + x;
            if (!inside) {
                EXPECT_EQ(fb.depth[i], 0.0f) << what << ": pixel " << x << "," << y << " outside drawn";
                continue;
            }
            ++inside_count;
            const double(&l)[3] = centre.l;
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

// The tiled path carries a tile's small-triangle packs from one triangle
// to the next when their recipe and per-triangle values agree (one colour
// here, so nearly all do), flushing first when a pixel is already pending.
// Thousands of tiny triangles of one colour piled into a small area overlap
// pixel on pixel; their depth order must still be submission order: the
// bytes equal the reference's, and so does the number of pixels written.
TEST(SmallTriangles, TiledCarriesPacksAcrossOverlappingTriangles) {
    std::mt19937 rng(29);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (Mode mode : {Mode::Flat, Mode::Vertex, Mode::Pixel}) {
        Scene scene;
        for (int i = 0; i < 4000; ++i) {
            // A 20 x 12 pixel window (on tile borders at tiles of 8 and 16).
            TinyTriangle t = random_tiny(rng, 0.5 + 3.5 * u(rng), 22.0, 42.0, 14.0, 26.0);
            for (glm::vec3& c : t.tri.rho) c = glm::vec3(0.25f, 0.5f, 0.75f);  // one colour: the same values
            if (i % 7 == 3) t.tri.rho[0] = glm::vec3(u(rng), u(rng), u(rng));  // now and then not
            scene.add(t.tri);
        }
        const RenderSettings set = test::settings_for(test::identity_camera(kF), mode);
        Framebuffer ref(kW, kH);
        const FrameStats ref_stats = ReferenceRenderer().render(scene, set, ref);
        EXPECT_GT(ref_stats.pixels_shaded, 3u * 24 * 16) << mode_name(mode) << ": the triangles overlap";
        for (int tile : {8, 16, 64})
            for (int threads : {1, 2}) {
                TiledRenderer tiled(TiledOptions{threads, tile});
                Framebuffer til(kW, kH);
                const TiledFrameStats& stats = tiled.render(scene, set, til);
                const std::string what = std::string(mode_name(mode)) + " tile " + std::to_string(tile) + " threads " +
                                         std::to_string(threads);
                EXPECT_EQ(std::memcmp(ref.color.data(), til.color.data(), ref.color.size() * 4), 0) << what;
                EXPECT_EQ(std::memcmp(ref.depth.data(), til.depth.data(), ref.depth.size() * 4), 0) << what;
                EXPECT_EQ(stats.pixels_written, ref_stats.pixels_written) << what;
                EXPECT_EQ(stats.pixels_shaded, ref_stats.pixels_shaded) << what;
            }
    }
}

// --- Packs whose lanes are far apart --------------------------------------
//
// A pack holds one triangle's pixels, each as an index from the triangle's
// first row (fill_pack gathers the stored zinv through them). Slivers 1 to 3
// pixels wide and thousands of rows tall in a 4000 x 3000 image fill their
// packs with lanes many rows (tens of thousands of pixels) apart.

constexpr int kBigW = 4000, kBigH = 3000;
constexpr float kBigF = 3000.0f;

// A sliver from (top, 3.25) to a bottom edge `w` pixels wide, `lean`
// pixels to the side, near the bottom of the big image, at depth z
// (constant: zinv is 1 / z everywhere).
Triangle sliver(double top, double lean, double w, double z, glm::vec3 rho, glm::dvec2 (&screen)[3]) {
    const double bottom = top + lean;
    screen[0] = {top, 3.25}, screen[1] = {bottom, kBigH - 3.5}, screen[2] = {bottom + w, kBigH - 3.5};
    glm::vec3 p[3];
    for (int i = 0; i < 3; ++i)
        p[i] = test::unproject(static_cast<float>(screen[i].x), static_cast<float>(screen[i].y), static_cast<float>(z),
                               kBigF, kBigW, kBigH);
    for (int i = 0; i < 3; ++i) screen[i] = {kBigF * p[i].x / p[i].z + 0.5 * kBigW, kBigF * p[i].y / p[i].z + 0.5 * kBigH};
    return test::flat_triangle(p[0], p[1], p[2], rho);
}

RenderSettings big_settings(Mode mode) {
    RenderSettings s = test::settings_for(test::identity_camera(kBigF), mode);
    s.light.power = glm::vec3(0.0f);  // colour = rho exactly (neutral_settings)
    s.light.indirect = glm::vec3(1.0f);
    return s;
}

uint32_t linear_bytes(glm::vec3 c) {
    auto byte = [](float v) { return static_cast<uint32_t>(to_byte(v)); };
    return byte(c.r) | byte(c.g) << 8 | byte(c.b) << 16 | 0xff000000u;
}

// Sliver A at depth 2, then B exactly over it (the same vertices: equal
// zinv, so strict > keeps A everywhere), then C at depth 1.5 leaning the other
// way (the two cross half way down), then D over A's pixels at depth
// 1.75: in front of A, behind C, so its packs have lanes that pass and lanes
// that fail. Per pixel against the centre test in double: inside C, C's
// colour and zinv; else inside A, D's; else nothing. Written: A's pixels, C's
// and A's outside C (each counted from renders alone). The tiled path gives
// the same bytes.
TEST(SmallTriangles, FarApartLanesTiesAndOrderInALargeImage) {
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> top(900.0, kBigW - 900.0), lean(100.0, 600.0), width(2.0, 4.0);
    auto bytes = [](int r, int g, int b) { return glm::vec3(r / 255.0f, g / 255.0f, b / 255.0f); };  // exact bytes
    const glm::vec3 ca = bytes(51, 102, 153), cb = bytes(230, 25, 25), cc = bytes(76, 204, 76), cd = bytes(178, 178, 25);
    for (int trial = 0; trial < 2; ++trial) {
        glm::dvec2 sa[3], sc[3], sd[3];
        const double x = top(rng), la = lean(rng), wa = width(rng), wc = width(rng);
        const Triangle a = sliver(x, la, wa, 2.0, ca, sa), b = sliver(x, la, wa, 2.0, cb, sa);
        const Triangle c = sliver(x + la, -la, wc, 1.5, cc, sc), d = sliver(x, la, wa, 1.75, cd, sd);
        Scene all;
        all.add(a), all.add(b), all.add(c), all.add(d);
        for (Mode mode : {Mode::Flat, Mode::Pixel}) {
            const std::string what = "trial " + std::to_string(trial) + " " + mode_name(mode);
            Framebuffer fb(kBigW, kBigH), alone_a(kBigW, kBigH), alone_c(kBigW, kBigH);
            const FrameStats stats = ReferenceRenderer().render(all, big_settings(mode), fb);
            for (auto [t, f] : {std::pair{&a, &alone_a}, std::pair{&c, &alone_c}}) {
                Scene one;
                one.add(*t);
                ReferenceRenderer().render(one, big_settings(mode), *f);
            }
            uint64_t a_pixels = 0, c_pixels = 0, a_not_c = 0;
            for (size_t i = 0; i < fb.depth.size(); ++i) {
                a_pixels += alone_a.depth[i] > 0.0f, c_pixels += alone_c.depth[i] > 0.0f;
                a_not_c += alone_a.depth[i] > 0.0f && alone_c.depth[i] == 0.0f;
            }
            EXPECT_GT(a_pixels, 3000u) << what;
            EXPECT_LT(a_not_c, a_pixels) << what << ": A and C do not cross";
            EXPECT_EQ(stats.pixels_written, a_pixels + c_pixels + a_not_c) << what;
            uint64_t checked = 0;
            double xmin = kBigW, xmax = 0;  // the columns the slivers cross
            for (int i = 0; i < 3; ++i) xmin = std::min({xmin, sa[i].x, sc[i].x}), xmax = std::max({xmax, sa[i].x, sc[i].x});
            for (int y = 0; y < kBigH; ++y)
                for (int x = static_cast<int>(xmin) - 2; x < static_cast<int>(xmax) + 3; ++x) {
                    const test::CentreTest in_a = test::centre_test(sa[0], sa[1], sa[2], x, y);
                    const test::CentreTest in_c = test::centre_test(sc[0], sc[1], sc[2], x, y);
                    if (!in_a.clear || !in_c.clear) continue;
                    const size_t i = static_cast<size_t>(y) * kBigW + x;
                    if (!in_a.inside && !in_c.inside) {
                        ASSERT_EQ(fb.depth[i], 0.0f) << what << " at " << x << "," << y;
                        continue;
                    }
                    ++checked;
                    const double z = in_c.inside ? 1.5 : 1.75;
                    ASSERT_NEAR(fb.depth[i], 1.0 / z, 1e-5) << what << " at " << x << "," << y;
                    ASSERT_EQ(fb.color[i], linear_bytes(in_c.inside ? cc : cd)) << what << " at " << x << "," << y;
                }
            EXPECT_GT(checked, 3000u) << what;
            TiledRenderer tiled(TiledOptions{1, 128});
            Framebuffer til(kBigW, kBigH);
            tiled.render(all, big_settings(mode), til);
            EXPECT_EQ(std::memcmp(fb.color.data(), til.color.data(), fb.color.size() * 4), 0) << what << " tiled";
            EXPECT_EQ(std::memcmp(fb.depth.data(), til.depth.data(), fb.depth.size() * 4), 0) << what << " tiled";
        }
    }
}

// --- Row setup (compute_polygon_rows), checked row by row -----------------
//
// Hand-built screen triangles whose arithmetic is exact in float: vertices on
// a quarter-pixel grid and every edge's dy a power of two (or 0, or 2^-17
// against a vertical long edge), so each edge's x at a row centre is exact,
// and the rows' pixels must be exactly SPEC.md's rule evaluated in double:
// rows whose centre yc lies in [v0.y, v2.y), pixels whose centre lies in
// [left, right), left and right the edges' x at yc. Many of them start or end
// exactly on a pixel centre. Attributes are a plane in screen space, so each
// row end must carry the plane's value there. Drawn through the whole image
// and through every tile of tiles 1 to 8 pixels wide at two grid offsets, so
// the pairs cut 1, 2, 3, 4 and 5+ rows (the lane path and the row loop) and
// vertices fall on tile edges.

constexpr int kRowW = 48, kRowH = 40;

struct ExactTriangle {
    ScreenTriangle tri{};
    glm::dvec2 p[3];               // the vertices, sorted by (y, x)
    double c[kMaxAttribs], gx[kMaxAttribs], gy[kMaxAttribs];  // attribute k = c + gx x + gy y
    double plane(int k, double x, double y) const { return c[k] + gx[k] * x + gy[k] * y; }
};

bool screen_before(glm::dvec2 a, glm::dvec2 b) { return a.y < b.y || (a.y == b.y && a.x < b.x); }

// The first pixel whose centre is at or after v (SPEC.md: centres in [min, max)).
int first_centre(double v, int limit) { return static_cast<int>(std::clamp(std::ceil(v - 0.5), 0.0, double(limit))); }

// False when the three points are not a triangle (zero area).
bool make_exact(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, unsigned flags, std::mt19937& rng, ExactTriangle& e) {
    glm::dvec2 p[3] = {a, b, c};
    std::sort(p, p + 3, screen_before);
    const double cross = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[1].y - p[0].y) * (p[2].x - p[0].x);
    if (cross == 0.0) return false;
    std::uniform_int_distribution<int> sixteenths(-16, 16), base(16, 64);
    ScreenTriangle& t = e.tri;
    t.flags = static_cast<uint8_t>(flags);
    t.emissive_uv_attr = kBaseAttribs;  // kEmissiveTextured's own uv, then MASK's alpha
    t.alpha_attr = kBaseAttribs + kUvSize;
    for (int k = 0; k < kMaxAttribs; ++k)
        e.c[k] = base(rng) / 16.0, e.gx[k] = sixteenths(rng) / 64.0, e.gy[k] = sixteenths(rng) / 64.0;
    for (int i = 0; i < 3; ++i) {
        e.p[i] = p[i];
        t.v[i].x = static_cast<float>(p[i].x), t.v[i].y = static_cast<float>(p[i].y);
        for (int k = 0; k < kMaxAttribs; ++k) t.v[i].a[k] = static_cast<float>(e.plane(k, p[i].x, p[i].y));
    }
    t.short_edges_left = cross < 0.0;
    const double xmin = std::min({p[0].x, p[1].x, p[2].x}), xmax = std::max({p[0].x, p[1].x, p[2].x});
    t.x0 = first_centre(xmin, kRowW), t.x1 = first_centre(xmax, kRowW);
    t.y0 = first_centre(p[0].y, kRowH), t.y1 = first_centre(p[2].y, kRowH);
    return t.x0 < t.x1 && t.y0 < t.y1;
}

// Edge a -> b's x at y (a above b), in double.
double edge_x(glm::dvec2 a, glm::dvec2 b, double y) { return a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y); }

// compute_polygon_rows of `e` through `clip` against the rule, row by row;
// returns the number of rows it cut.
int check_rows(const ExactTriangle& e, const Rect& clip, const std::string& what) {
    constexpr int kGuard = 4;
    RowSpan sentinel{};
    sentinel.xl = sentinel.xr = -1.0f, sentinel.first = -7, sentinel.end = 1 << 20;
    std::vector<RowSpan> rows(static_cast<size_t>(clip.y1 - clip.y0 + kGuard), sentinel);
    int first_row = -1;
    const int count = compute_polygon_rows(e.tri, clip, rows.data(), &first_row);
    for (size_t g = rows.size() - kGuard; g < rows.size(); ++g) EXPECT_EQ(rows[g].first, -7) << what << ": wrote past the clip";
    const int j0 = std::max(e.tri.y0, clip.y0), j1 = std::min(e.tri.y1, clip.y1);
    const int lo = std::max(e.tri.x0, clip.x0), hi = std::min(e.tri.x1, clip.x1);
    const int n = used_attribs(e.tri);
    int covering = 0;  // rows that cover a pixel
    for (int j = j0; j < j1; ++j) {
        const double yc = j + 0.5;
        const glm::dvec2 &a = e.p[0], &b = e.p[1], &c = e.p[2];
        const double xg = edge_x(a, c, yc), xs = yc < b.y ? edge_x(a, b, yc) : edge_x(b, c, yc);
        const double left = std::min(xg, xs), right = std::max(xg, xs);
        int first = 0, end = 0;  // the centres in [left, right) inside [lo, hi)
        for (int i = lo; i < hi; ++i)
            if (left <= i + 0.5 && i + 0.5 < right) {
                if (first == end) first = i;
                end = i + 1;
            }
        const std::string at = what + " row " + std::to_string(j);
        if (count == 0) {  // then no row may cover a pixel
            EXPECT_EQ(first, end) << at << ": covers pixels, yet no rows returned";
            continue;
        }
        const RowSpan& row = rows[static_cast<size_t>(j - j0)];
        if (first == end) {
            EXPECT_GE(row.first, row.end) << at << ": covers no centre";
            continue;
        }
        ++covering;
        EXPECT_EQ(row.first, first) << at;
        EXPECT_EQ(row.end, end) << at;
        EXPECT_EQ(row.xl, static_cast<float>(left)) << at;
        EXPECT_EQ(row.xr, static_cast<float>(right)) << at;
        for (int k = 0; k < n; ++k) {
            EXPECT_NEAR(row.left[k], e.plane(k, left, yc), 1e-5 * std::abs(e.plane(k, left, yc))) << at << " left " << k;
            EXPECT_NEAR(row.right[k], e.plane(k, right, yc), 1e-5 * std::abs(e.plane(k, right, yc))) << at << " right " << k;
        }
    }
    if (count > 0) {  // all the clip's rows, at least one covering a pixel
        EXPECT_EQ(count, j1 - j0) << what;
        EXPECT_EQ(first_row, j0) << what;
        EXPECT_GT(covering, 0) << what;
    }
    return count;
}

// The whole image, then every tile of each size at two grid offsets;
// counts the pairs by the rows they cut (5: five or more).
void check_rows_every_clip(const ExactTriangle& e, const std::string& what, int (&by_rows)[6]) {
    ++by_rows[std::min(check_rows(e, {0, 0, kRowW, kRowH}, what + " image"), 5)];
    for (int tile = 1; tile <= 8; ++tile)
        for (int offset : {0, tile / 2}) {
            for (int y = -offset; y < kRowH; y += tile)
                for (int x = -offset; x < kRowW; x += tile) {
                    const Rect clip{std::max(x, 0), std::max(y, 0), std::min(x + tile, kRowW), std::min(y + tile, kRowH)};
                    ++by_rows[std::min(check_rows(e, clip, what + " tile " + std::to_string(tile) + " at " + std::to_string(clip.x0) + "," +
                                                                 std::to_string(clip.y0)),
                                       5)];
                    if (::testing::Test::HasFailure()) return;
                }
        }
}

// Recipes whose attribute trips are 4, 8, 12 and 15.
constexpr unsigned kRowRecipes[] = {0u, kLit | kSmoothNormal, kLit | kSmoothNormal | kVaryColor,
                                    kAllFixed | kEmissiveTextured | kVaryAlpha};

TEST(SmallTriangles, RowsFollowTheFillRuleExactly) {
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> quarter_x(8, 4 * (kRowW - 8)), quarter_y(8, 4 * (kRowH - 12)), dx(-24, 24),
        height_log(-2, 3), recipe(0, 3), shape(0, 3);
    int checked = 0, by_rows[6] = {};
    for (int trial = 0; trial < 800; ++trial) {
        const glm::dvec2 v0(quarter_x(rng) / 4.0, quarter_y(rng) / 4.0);
        const double h = std::ldexp(1.0, height_log(rng));  // the long edge's dy
        glm::dvec2 v1, v2(v0.x + dx(rng) / 4.0, v0.y + h);
        switch (shape(rng)) {
            case 0: v1 = {v0.x + dx(rng) / 4.0, v0.y + h / 2}; break;  // both short edges h / 2
            case 1: v1 = {v0.x + 0.25 + std::abs(dx(rng)) / 4.0, v0.y}; break;  // flat top: upper dy 0
            case 2: v1 = {v2.x + 0.25 + std::abs(dx(rng)) / 4.0, v2.y}; break;  // flat bottom: lower dy 0
            default:  // an upper edge 2^-17 tall (a float ulp at y < 64) against a vertical long edge
                // The lower edge's dx / dy is +-1/2 or +-1, so its x stays exact.
                v1 = {v0.x + h * (shape(rng) % 2 ? 0.5 : -1.0) * (dx(rng) < 0 ? -1 : 1), v0.y + std::ldexp(1.0, -17)};
                v2 = {v0.x, v1.y + h};
                break;
        }
        ExactTriangle e;
        if (!make_exact(v0, v1, v2, kRowRecipes[recipe(rng)], rng, e)) continue;
        ++checked;
        std::string what = "trial " + std::to_string(trial) + " (";
        for (const glm::dvec2& p : e.p) what += std::to_string(p.x) + "," + std::to_string(p.y) + " ";
        check_rows_every_clip(e, what + ")", by_rows);
        if (::testing::Test::HasFailure()) return;
    }
    EXPECT_GT(checked, 500);
    for (int r = 1; r <= 5; ++r) EXPECT_GT(by_rows[r], 1000) << "pairs of " << r << (r == 5 ? "+" : "") << " rows";
}

// Rows whose ends fall exactly on pixel centres: a span [left, right) takes
// the centre at left and leaves the one at right, and a row whose centre is
// v0.y exactly belongs to the triangle (v2.y's does not).
TEST(SmallTriangles, RowsOnPixelCentres) {
    std::mt19937 rng(3);
    for (unsigned flags : kRowRecipes) {
        ExactTriangle e;
        // A vertical edge at x = 10.5 from row centre 5.5 down to 9.5, the top
        // edge to x = 13.5: four rows (5 to 8), each starting on pixel 10's centre.
        ASSERT_TRUE(make_exact({10.5, 5.5}, {13.5, 5.5}, {10.5, 9.5}, flags, rng, e));
        std::vector<RowSpan> rows(kRowH);
        int first_row = 0;
        const int count = compute_polygon_rows(e.tri, {0, 0, kRowW, kRowH}, rows.data(), &first_row);
        ASSERT_EQ(first_row, 5);
        ASSERT_EQ(count, 4);  // rows 5 to 8: centre 9.5 is v2.y, excluded
        // The hypotenuse from (13.5, 5.5) to (10.5, 9.5): x = 13.5 - 0.75 (yc - 5.5).
        const int expected_end[4] = {13, 13, 12, 11};  // centres < 13.5, 12.75, 12.0, 11.25
        for (int r = 0; r < 4; ++r) {
            EXPECT_EQ(rows[r].first, 10) << "row " << 5 + r;
            EXPECT_EQ(rows[r].end, expected_end[r]) << "row " << 5 + r;
        }
        int by_rows[6] = {};
        check_rows_every_clip(e, "on centres", by_rows);
    }
}

}  // namespace
}  // namespace raster
