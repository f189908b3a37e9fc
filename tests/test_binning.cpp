// Binning (tiler/binning.h) against brute force: every (primitive, tile)
// pair of random triangles, lines and points; the bound on pairs per bin and
// the flushes it causes in the tiled renderer (still byte-equal to the
// reference); and the pixel counts of the frame statistics.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "core/framebuffer.h"
#include "core/reference.h"
#include "scenes/builtin.h"
#include "test_util.h"
#include "tiler/binning.h"
#include "tiler/tiled_renderer.h"

namespace raster {
namespace {

// A primitive's pixel bounds, half-open, as the setup wrote them.
struct PixelBox {
    int x0, y0, x1, y1;
};
PixelBox box_of(const ScreenTriangle& s) { return {s.x0, s.y0, s.x1, s.y1}; }
PixelBox box_of(const ScreenLine& l) { return {l.x_lo, l.y_lo, l.x_hi + 1, l.y_hi + 1}; }
PixelBox box_of(const ScreenPoint& p) { return {p.x, p.y, p.x + 1, p.y + 1}; }

// Brute force: does tile (tx, ty)'s pixel rectangle meet the box?
bool overlaps(const PixelBox& b, int tx, int ty, int tile) {
    int x0 = tx * tile, y0 = ty * tile;
    return b.x0 < b.x1 && b.y0 < b.y1 && b.x0 < x0 + tile && x0 < b.x1 && b.y0 < y0 + tile && y0 < b.y1;
}

template <class Prim>
uint64_t brute_pairs(const Prim& p, const TileGrid& grid) {
    uint64_t n = 0;
    for (int ty = 0; ty < grid.tiles_y; ++ty)
        for (int tx = 0; tx < grid.tiles_x; ++tx) n += overlaps(box_of(p), tx, ty, grid.tile);
    return n;
}

// The screen primitives of a scene in one mode, grouped by submitted triangle.
template <class Prim>
struct Primitives {
    std::vector<Prim> prims;
    std::vector<uint32_t> group_end;
};

void setup_one(const Triangle& t, const FrameSetup& fs, SetupStats& st, std::vector<ScreenTriangle>& out) {
    ScreenTriangle s[kMaxClippedTriangles];
    out.insert(out.end(), s, s + setup_triangle(t, fs, st, s));
}
void setup_one(const Triangle& t, const FrameSetup& fs, SetupStats& st, std::vector<ScreenLine>& out) {
    ScreenLine s[kMaxClippedLines];
    out.insert(out.end(), s, s + setup_lines(t, fs, st, s));
}
void setup_one(const Triangle& t, const FrameSetup& fs, SetupStats& st, std::vector<ScreenPoint>& out) {
    ScreenPoint s[3];
    out.insert(out.end(), s, s + setup_points(t, fs, st, s));
}

template <class Prim>
Primitives<Prim> setup_scene(const Scene& scene, const RenderSettings& set, Mode mode, int w, int h) {
    RenderSettings s = set;
    s.mode = mode;
    const FrameSetup fs = make_frame_setup(s, w, h);
    Primitives<Prim> out;
    SetupStats st;
    for (const Triangle& t : test::triangles_of(scene)) {
        setup_one(t, fs, st, out.prims);
        out.group_end.push_back(static_cast<uint32_t>(out.prims.size()));
    }
    return out;
}

TileGrid grid_for(int w, int h, int tile) { return {tile, (w + tile - 1) / tile, (h + tile - 1) / tile}; }

// The pixels a primitive writes, drawn alone into a cleared image.
Framebuffer draw_alone(const ScreenTriangle& s, int w, int h) {
    Framebuffer fb(w, h);
    std::vector<RowSpan> rows(h);
    PixelCounts pc;
    draw_triangle(s, {0, 0, w, h}, ShadeContext{}, rows.data(), fb, pc);
    return fb;
}
Framebuffer draw_alone(const ScreenLine& l, int w, int h) {
    Framebuffer fb(w, h);
    PixelCounts pc;
    draw_line(l, {0, 0, w, h}, fb, pc);
    return fb;
}
Framebuffer draw_alone(const ScreenPoint& p, int w, int h) {
    Framebuffer fb(w, h);
    PixelCounts pc;
    draw_point(p, fb, pc);
    return fb;
}

bool listed(const TileBins& bins, int tile, uint32_t prim) {
    return std::find(bins.begin(tile), bins.end(tile), prim) != bins.end(tile);
}

// Every tile's list is exactly the primitives whose pixel bounds meet it, in
// submission order; every pixel a primitive draws lies in a tile listing it;
// the offsets are a consistent prefix sum.
template <class Prim>
void expect_bins_match_brute_force(const Primitives<Prim>& p, int w, int h, int tile, bool check_pixels) {
    const TileGrid grid = grid_for(w, h, tile);
    TileBins bins;
    const uint64_t unbounded = std::numeric_limits<uint64_t>::max();
    ASSERT_EQ(bins.bin(p.prims.data(), p.group_end.data(), p.group_end.size(), grid, unbounded, false),
              p.group_end.size());
    ASSERT_EQ(bins.primitives(), p.prims.size());
    uint64_t total = 0;
    for (int ty = 0; ty < grid.tiles_y; ++ty) {
        for (int tx = 0; tx < grid.tiles_x; ++tx) {
            const int t = ty * grid.tiles_x + tx;
            std::vector<uint32_t> expected;
            for (uint32_t i = 0; i < p.prims.size(); ++i)
                if (overlaps(box_of(p.prims[i]), tx, ty, tile)) expected.push_back(i);
            std::vector<uint32_t> got(bins.begin(t), bins.end(t));
            ASSERT_EQ(got, expected) << "tile " << tx << "," << ty << " of " << tile << " in " << w << "x" << h;
            total += expected.size();
        }
    }
    const std::vector<uint32_t>& off = bins.offsets();
    ASSERT_EQ(off.size(), static_cast<size_t>(grid.count()) + 1);
    EXPECT_EQ(off.front(), 0u);
    EXPECT_TRUE(std::is_sorted(off.begin(), off.end()));
    EXPECT_EQ(bins.pairs(), total);
    if (!check_pixels) return;
    for (uint32_t i = 0; i < p.prims.size(); ++i) {
        Framebuffer fb = draw_alone(p.prims[i], w, h);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (fb.depth[static_cast<size_t>(y) * w + x] != 0.0f) {
                    ASSERT_TRUE(listed(bins, (y / tile) * grid.tiles_x + x / tile, i))
                        << "primitive " << i << " draws pixel " << x << "," << y << " but its tile does not list it";
                }
    }
}

constexpr int kSizes[][2] = {{333, 257}, {100, 37}, {64, 64}, {17, 9}};
constexpr int kTiles[] = {8, 16, 32, 64};

TEST(BinningBruteForce, EveryPairOfRandomTrianglesLinesAndPoints) {
    for (int seed = 0; seed < 24; ++seed) {
        std::mt19937_64 rng(seed);
        const auto& size = kSizes[seed % std::size(kSizes)];
        const int w = size[0], h = size[1], tile = kTiles[(seed / 4) % std::size(kTiles)];
        Scene scene = random_scene(1000 + seed, {30, false});
        RenderSettings set = test::random_view(rng, h);
        const bool pixels = w * h < 40000;  // drawing each primitive alone is costly at large sizes
        SCOPED_TRACE("seed " + std::to_string(seed));
        expect_bins_match_brute_force(setup_scene<ScreenTriangle>(scene, set, Mode::Flat, w, h), w, h, tile, pixels);
        expect_bins_match_brute_force(setup_scene<ScreenLine>(scene, set, Mode::Wireframe, w, h), w, h, tile, pixels);
        expect_bins_match_brute_force(setup_scene<ScreenPoint>(scene, set, Mode::Points, w, h), w, h, tile, pixels);
        if (HasFatalFailure()) return;
    }
}

// Packed triangles: the tiles recorded at push are those whose pixels the
// bounds meet (brute force over the grid), and the bins list each triangle's
// arena offset in exactly those tiles, in order. The sphere grid's small
// triangles take binning's one-tile path, some of them across a tile edge.
// Counts the triangles in one tile and in more into `one_tile`, `more`.
void expect_packed_bins_match_brute_force(const Primitives<ScreenTriangle>& p, int w, int h, int tile,
                                          size_t& one_tile, size_t& more) {
    const TileGrid grid = grid_for(w, h, tile);
    PackedTriangles packed;
    packed.clear(tile);
    for (const ScreenTriangle& s : p.prims) packed.push(s);
    for (uint32_t i = 0; i < p.prims.size(); ++i) {
        int tx0 = grid.tiles_x, ty0 = grid.tiles_y, tx1 = -1, ty1 = -1;
        for (int ty = 0; ty < grid.tiles_y; ++ty)
            for (int tx = 0; tx < grid.tiles_x; ++tx)
                if (overlaps(box_of(p.prims[i]), tx, ty, tile))
                    tx0 = std::min(tx0, tx), ty0 = std::min(ty0, ty), tx1 = std::max(tx1, tx), ty1 = std::max(ty1, ty);
        const TileRange& r = packed.tiles(i);
        ASSERT_EQ(r.tiles(), brute_pairs(p.prims[i], grid)) << "triangle " << i;
        if (tx1 >= 0) {
            ASSERT_EQ(std::vector<int>({r.tx0, r.ty0, r.tx1, r.ty1}), std::vector<int>({tx0, ty0, tx1, ty1}))
                << "triangle " << i;
        }
        (r.tiles() == 1 ? one_tile : more) += 1;
    }
    TileBins bins;
    ASSERT_EQ(bins.bin(packed, p.group_end.data(), p.group_end.size(), grid, std::numeric_limits<uint64_t>::max(),
                       false),
              p.group_end.size());
    for (int ty = 0; ty < grid.tiles_y; ++ty)
        for (int tx = 0; tx < grid.tiles_x; ++tx) {
            const int t = ty * grid.tiles_x + tx;
            std::vector<uint32_t> expected;
            for (uint32_t i = 0; i < p.prims.size(); ++i)
                if (overlaps(box_of(p.prims[i]), tx, ty, tile)) expected.push_back(packed.offset(i));
            ASSERT_EQ(std::vector<uint32_t>(bins.begin(t), bins.end(t)), expected) << "tile " << tx << "," << ty;
        }
}

TEST(BinningBruteForce, PackedTrianglesTilesAndBins) {
    size_t one_tile = 0, more = 0;
    for (int seed = 0; seed < 8; ++seed) {
        std::mt19937_64 rng(seed);
        const auto& size = kSizes[seed % std::size(kSizes)];
        // Powers of two (push shifts) and not (push divides).
        const int tiles[] = {8, 24, 16, 40, 32, 12, 64, 100};
        const int w = size[0], h = size[1], tile = tiles[seed % std::size(tiles)];
        RenderSettings set = test::random_view(rng, h);
        SCOPED_TRACE("seed " + std::to_string(seed));
        expect_packed_bins_match_brute_force(
            setup_scene<ScreenTriangle>(random_scene(4000 + seed, {30, false}), set, Mode::Pixel, w, h), w, h, tile,
            one_tile, more);
        if (HasFatalFailure()) return;
    }
    // Small triangles: most inside one tile, some across a tile edge.
    const Primitives<ScreenTriangle> small =
        setup_scene<ScreenTriangle>(sphere_grid(8), RenderSettings{}, Mode::Pixel, 333, 257);
    for (int tile : {16, 24}) {
        one_tile = more = 0;
        expect_packed_bins_match_brute_force(small, 333, 257, tile, one_tile, more);
        EXPECT_GT(one_tile, more);
        EXPECT_GT(more, 0u);
    }
}

// The recorded tiles are in the tile size the triangles were pushed for.
TEST(BinningBruteForce, PackedTrianglesOfAnotherTileSizeAreRefused) {
    PackedTriangles packed;
    packed.clear(16);
    TileBins bins;
    const uint32_t none = 0;
    EXPECT_THROW(bins.bin(packed, &none, 0, grid_for(64, 64, 8), 100, false), std::invalid_argument);
}

// tiles_of against brute force on the edges of the image and of tiles.
TEST(BinningBruteForce, TileRangeAtEdges) {
    const TileGrid grid = grid_for(100, 37, 8);  // last column and row are partial
    for (int x0 = 0; x0 < 100; x0 += 7)
        for (int x1 = x0; x1 <= 100; x1 += 5) {
            ScreenTriangle s{};
            s.x0 = x0, s.x1 = x1, s.y0 = 30, s.y1 = 37;
            TileRange r = tiles_of(s, 8);
            EXPECT_EQ(r.tiles(), brute_pairs(s, grid)) << x0 << ".." << x1;
            if (x1 > x0) {
                EXPECT_EQ(r.tx1, (x1 - 1) / 8);
                EXPECT_EQ(r.ty1, 4);
            }
        }
}

// The bound: bin() takes the longest prefix of whole groups whose pairs fit
// in the budget (group 0 always, when asked), and nothing beyond it.
TEST(BinningBound, TakesTheLongestPrefixThatFits) {
    for (int seed = 0; seed < 40; ++seed) {
        std::mt19937_64 rng(seed);
        const int w = 160, h = 90, tile = seed % 2 ? 8 : 16;
        const TileGrid grid = grid_for(w, h, tile);
        Scene scene = random_scene(2000 + seed, {40, false});
        auto p = setup_scene<ScreenTriangle>(scene, test::random_view(rng, h), Mode::Flat, w, h);
        std::vector<uint64_t> group_pairs;  // brute force, per group
        for (size_t g = 0, first = 0; g < p.group_end.size(); first = p.group_end[g++]) {
            uint64_t n = 0;
            for (size_t i = first; i < p.group_end[g]; ++i) n += brute_pairs(p.prims[i], grid);
            group_pairs.push_back(n);
        }
        // A random budget, or one exactly at (or one below) a prefix's pairs.
        uint64_t budget = 1 + rng() % 400, prefix = 0;
        const size_t k = 1 + rng() % group_pairs.size();
        for (size_t g = 0; g < k; ++g) prefix += group_pairs[g];
        if (seed % 3 == 1) budget = std::max<uint64_t>(1, prefix);
        if (seed % 3 == 2) budget = std::max<uint64_t>(1, prefix - 1);
        const bool take_first = seed % 4 != 0;
        size_t expect_taken = 0;
        uint64_t expect_pairs = 0;
        while (expect_taken < group_pairs.size() &&
               (expect_pairs + group_pairs[expect_taken] <= budget || (take_first && expect_taken == 0)))
            expect_pairs += group_pairs[expect_taken++];
        TileBins bins;
        size_t taken = bins.bin(p.prims.data(), p.group_end.data(), p.group_end.size(), grid, budget, take_first);
        SCOPED_TRACE("seed " + std::to_string(seed) + " budget " + std::to_string(budget));
        EXPECT_EQ(taken, expect_taken);
        EXPECT_EQ(bins.pairs(), expect_pairs);
        EXPECT_TRUE(bins.pairs() <= budget || (take_first && taken == 1));
        EXPECT_EQ(bins.primitives(), taken ? p.group_end[taken - 1] : 0u);
        // What was taken is binned exactly as without a bound.
        for (int t = 0; t < grid.count(); ++t)
            for (const uint32_t* it = bins.begin(t); it != bins.end(t); ++it) {
                ASSERT_LT(*it, bins.primitives());
                ASSERT_TRUE(overlaps(box_of(p.prims[*it]), t % grid.tiles_x, t / grid.tiles_x, tile));
            }
    }
}

// The crash of issue 10: full-screen triangles at 16384x16384 in tiles of 8
// (2048^2 = 4M tiles each) made more than 2^32 pairs in one chunk, and the
// 32-bit counts wrapped. Counted in 64 bits, the bin stops before 2^32.
// Only the counting half runs here: the items would take 16 GB.
TEST(BinningBound, PairCountsNeverWrap) {
    EXPECT_EQ((TileRange{0, 0, 65535, 65535}.tiles()), uint64_t{1} << 32);  // not 0
    const TileGrid grid = grid_for(16384, 16384, 8);
    const uint64_t per_triangle = uint64_t{2048} * 2048;
    ScreenTriangle full{};
    full.x0 = 0, full.y0 = 0, full.x1 = 16384, full.y1 = 16384;
    std::vector<ScreenTriangle> prims(1100, full);
    std::vector<uint32_t> one_each(prims.size());
    for (uint32_t i = 0; i < one_each.size(); ++i) one_each[i] = i + 1;
    TileBins bins;
    const uint64_t unbounded = std::numeric_limits<uint64_t>::max();
    // 1024 of them would make exactly 2^32 pairs.
    EXPECT_EQ(bins.count(prims.data(), one_each.data(), one_each.size(), grid, unbounded, true), 1023u);
    EXPECT_EQ(bins.pairs(), 1023 * per_triangle);
    EXPECT_EQ(bins.offsets()[1], 1023u);  // tile 0 starts at 0, tile 1 after its 1023 entries
    // The renderer's default bound: 4 of them.
    EXPECT_EQ(bins.count(prims.data(), one_each.data(), one_each.size(), grid, kMaxBinnedPairs, true),
              kMaxBinnedPairs / per_triangle);
    // A single group beyond 2^32 pairs cannot be indexed at all: refused, not wrapped.
    std::vector<uint32_t> one_group{static_cast<uint32_t>(prims.size())};
    EXPECT_THROW(bins.count(prims.data(), one_group.data(), 1, grid, unbounded, true), std::length_error);
}

// ------------------------------------------------------------------ flushes

::testing::AssertionResult same_bytes(const Framebuffer& a, const Framebuffer& b) {
    for (size_t i = 0; i < a.color.size(); ++i)
        if (a.color[i] != b.color[i] || std::memcmp(&a.depth[i], &b.depth[i], sizeof(float)) != 0)
            return ::testing::AssertionFailure() << "first difference at pixel " << i % a.width << "," << i / a.width;
    return ::testing::AssertionSuccess();
}

// The most pairs one submitted triangle makes (brute force).
uint64_t largest_group(const Scene& scene, const RenderSettings& set, int w, int h, int tile) {
    const TileGrid grid = grid_for(w, h, tile);
    auto sum_groups = [&](const auto& p) {
        uint64_t most = 0;
        for (size_t g = 0, first = 0; g < p.group_end.size(); first = p.group_end[g++]) {
            uint64_t n = 0;
            for (size_t i = first; i < p.group_end[g]; ++i) n += brute_pairs(p.prims[i], grid);
            most = std::max(most, n);
        }
        return most;
    };
    switch (set.mode) {
        case Mode::Points: return sum_groups(setup_scene<ScreenPoint>(scene, set, set.mode, w, h));
        case Mode::Wireframe: return sum_groups(setup_scene<ScreenLine>(scene, set, set.mode, w, h));
        default: return sum_groups(setup_scene<ScreenTriangle>(scene, set, set.mode, w, h));
    }
}

// With bins far too small, the renderer flushes again and again and still
// draws the reference's bytes; it bins every pair exactly once, never more
// than the cap in one batch (unless one triangle alone is larger), and counts
// every submitted triangle's setup once.
TEST(BinningFlushes, TinyCapsEqualReference) {
    ReferenceRenderer reference;
    const uint64_t caps[] = {1, 5, 64, 700};
    for (int seed = 0; seed < 16; ++seed) {
        std::mt19937_64 rng(seed);
        const int w = seed % 2 ? 333 : 100, h = seed % 2 ? 257 : 37, tile = seed % 4 < 2 ? 8 : 16;
        const int threads = 1 + seed % 3;
        // Enough triangles for several chunks and batches.
        Scene scene = random_scene(3000 + seed, {seed % 4 == 0 ? 2600 : 60, true});
        RenderSettings set = test::random_view(rng, h);
        TiledRenderer unbounded({threads, tile});
        for (Mode mode : kAllModes) {
            set.mode = mode;
            Framebuffer ref(w, h), fb(w, h), fb_unbounded(w, h);
            const FrameStats ref_stats = reference.render(scene, set, ref);
            const uint64_t all_pairs = unbounded.render(scene, set, fb_unbounded).binned;
            const uint64_t largest = largest_group(scene, set, w, h, tile);
            for (uint64_t cap : caps) {
                TiledRenderer r({threads, tile, cap});
                TiledFrameStats st = r.render(scene, set, fb);
                SCOPED_TRACE("seed " + std::to_string(seed) + " " + mode_name(mode) + " cap " + std::to_string(cap));
                ASSERT_TRUE(same_bytes(ref, fb));
                EXPECT_EQ(st.binned, all_pairs);
                EXPECT_LE(st.most_binned, std::max(cap, largest));
                // (Every scene here fits in one batch of the unbounded renderer.)
                if (all_pairs > std::max(cap, largest)) {
                    EXPECT_GT(st.flushes, 0u);
                }
                if (all_pairs <= cap) {
                    EXPECT_EQ(st.flushes, 0u);
                }
                EXPECT_EQ(st.setup.culled, ref_stats.setup.culled);
                EXPECT_EQ(st.setup.clipped, ref_stats.setup.clipped);
                EXPECT_EQ(st.setup.nonfinite, ref_stats.setup.nonfinite);
                EXPECT_EQ(st.pixels_shaded, ref_stats.pixels_shaded);
                // Deferred (textured) tiles store fewer: their second pass skips overdraw.
                if (st.deferred_tiles == 0) {
                    EXPECT_EQ(st.pixels_written, ref_stats.pixels_written);
                } else {
                    EXPECT_LE(st.pixels_written, ref_stats.pixels_written);
                }
            }
        }
    }
}

// ------------------------------------------------------------------ pixel counts

constexpr float kF = 100.0f;

// Pixel centres inside a screen-space triangle, in double; `near_edge`
// counts centres too close to an edge to call.
int brute_covered(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, int w, int h, int* near_edge) {
    auto edge = [](glm::dvec2 p, glm::dvec2 q, glm::dvec2 x) {
        return ((q.x - p.x) * (x.y - p.y) - (q.y - p.y) * (x.x - p.x)) / glm::length(q - p);
    };
    int inside = 0;
    *near_edge = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            glm::dvec2 p(x + 0.5, y + 0.5);
            double e0 = edge(a, b, p), e1 = edge(b, c, p), e2 = edge(c, a, p);
            double lo = std::min({e0, e1, e2}), hi = std::max({e0, e1, e2});
            if (std::min(std::abs(e0), std::min(std::abs(e1), std::abs(e2))) < 1e-3) ++*near_edge;
            else if (lo > 0 || hi < 0) ++inside;
        }
    return inside;
}

Triangle screen_triangle(glm::vec2 a, glm::vec2 b, glm::vec2 c, int w, int h) {
    return test::flat_triangle(test::unproject(a.x, a.y, 2.0f, kF, w, h), test::unproject(b.x, b.y, 2.0f, kF, w, h),
                               test::unproject(c.x, c.y, 2.0f, kF, w, h), glm::vec3(0.5f));
}

TEST(PixelCounts, OneTriangleShadesTheCentresItCovers) {
    const int w = 97, h = 61;
    const glm::vec2 a(3.341f, 4.1f), b(90.7f, 17.941f), c(31.059f, 57.3f);
    int near_edge = 0;
    const int covered = brute_covered(a, b, c, w, h, &near_edge);
    ASSERT_EQ(near_edge, 0) << "pick vertices with no pixel centre on an edge";
    Scene scene;
    test::set_triangles(scene, {screen_triangle(a, b, c, w, h)});
    RenderSettings set = test::settings_for(test::identity_camera(kF), Mode::Flat);
    Framebuffer fb(w, h);
    FrameStats ref = ReferenceRenderer().render(scene, set, fb);
    EXPECT_EQ(ref.pixels_shaded, static_cast<uint64_t>(covered));
    EXPECT_EQ(ref.pixels_written, static_cast<uint64_t>(covered));
    for (int tile : {8, 16, 128}) {
        TiledFrameStats st = TiledRenderer({2, tile}).render(scene, set, fb);
        EXPECT_EQ(st.pixels_shaded, static_cast<uint64_t>(covered)) << "tile " << tile;
        EXPECT_EQ(st.pixels_written, static_cast<uint64_t>(covered)) << "tile " << tile;
    }
}

// A quad over the whole image, drawn twice at the same depth: the second
// fails the strictly-greater test everywhere.
TEST(PixelCounts, FullScreenQuadTwice) {
    const int w = 75, h = 41;
    const glm::vec2 tl(-20, -20), tr(w + 20, -20), bl(-20, h + 20), br(w + 20, h + 20);
    Scene scene;
    for (int i = 0; i < 2; ++i) {
        scene.add(screen_triangle(tl, tr, br, w, h));
        scene.add(screen_triangle(tl, br, bl, w, h));
    }
    const uint64_t pixels = static_cast<uint64_t>(w) * h;
    for (Mode mode : {Mode::Flat, Mode::Pixel}) {
        RenderSettings set = test::settings_for(test::identity_camera(kF), mode);
        Framebuffer fb(w, h);
        FrameStats ref = ReferenceRenderer().render(scene, set, fb);
        EXPECT_EQ(ref.pixels_written, pixels);
        EXPECT_EQ(ref.pixels_shaded, 2 * pixels);
        for (int tile : {8, 32}) {
            TiledFrameStats st = TiledRenderer({2, tile}).render(scene, set, fb);
            EXPECT_EQ(st.pixels_written, pixels) << "tile " << tile;
            EXPECT_EQ(st.pixels_shaded, 2 * pixels) << "tile " << tile;
        }
    }
}

// Points: one fragment per visible vertex, written unless an earlier one was
// as near at that pixel.
TEST(PixelCounts, PointsAreOneFragmentPerVertex) {
    const int w = 64, h = 48;
    Scene scene;
    test::set_triangles(scene, {screen_triangle({10.5f, 10.5f}, {50.5f, 12.5f}, {20.5f, 40.5f}, w, h),
                       screen_triangle({10.5f, 10.5f}, {30.5f, 5.5f}, {60.5f, 30.5f}, w, h)});  // shares a pixel
    RenderSettings set = test::settings_for(test::identity_camera(kF), Mode::Points);
    Framebuffer fb(w, h);
    FrameStats ref = ReferenceRenderer().render(scene, set, fb);
    EXPECT_EQ(ref.pixels_shaded, 6u);
    EXPECT_EQ(ref.pixels_written, 5u);
    TiledFrameStats st = TiledRenderer({2, 8}).render(scene, set, fb);
    EXPECT_EQ(st.pixels_shaded, 6u);
    EXPECT_EQ(st.pixels_written, 5u);
}

// Wireframe: each edge makes steps + 1 samples, steps = ceil of its longer
// extent (SPEC: one pixel per step along the longer axis); all at one depth,
// so a pixel is written by its first sample only. Brute force in double.
TEST(PixelCounts, WireframeSamplesPerEdge) {
    const int w = 64, h = 48;
    const glm::dvec2 v[3] = {{10.5, 10.5}, {50.2, 10.5}, {10.5, 30.2}};
    uint64_t samples = 0;
    std::set<std::pair<int, int>> pixels;
    for (int e = 0; e < 3; ++e) {
        glm::dvec2 a = v[e], d = v[(e + 1) % 3] - v[e];
        int steps = static_cast<int>(std::ceil(std::max(std::abs(d.x), std::abs(d.y))));
        for (int k = 0; k <= steps; ++k, ++samples) {
            glm::dvec2 p = a + d * (static_cast<double>(k) / steps);
            pixels.insert({static_cast<int>(std::floor(p.x)), static_cast<int>(std::floor(p.y))});
        }
    }
    Scene scene;
    test::set_triangles(scene, {screen_triangle(glm::vec2(v[0]), glm::vec2(v[1]), glm::vec2(v[2]), w, h)});
    RenderSettings set = test::settings_for(test::identity_camera(kF), Mode::Wireframe);
    Framebuffer fb(w, h);
    FrameStats ref = ReferenceRenderer().render(scene, set, fb);
    EXPECT_EQ(ref.pixels_shaded, samples);
    EXPECT_EQ(ref.pixels_written, pixels.size());
    for (int tile : {8, 16}) {
        TiledFrameStats st = TiledRenderer({2, tile}).render(scene, set, fb);
        EXPECT_EQ(st.pixels_shaded, samples) << "tile " << tile;
        EXPECT_EQ(st.pixels_written, pixels.size()) << "tile " << tile;
    }
}

// ------------------------------------------------------------------ stage statistics

TEST(TiledStats, ShapeOfTheStageCounters) {
    Scene grid = sphere_grid(4);
    RenderSettings set;
    set.camera.focal = 200;
    TiledRenderer r({2, 32, kMaxBinnedPairs, grid.triangle_count()});  // one batch
    Framebuffer fb(200, 150);
    for (int frame = 0; frame < 2; ++frame) {  // the second reuses the first's storage
        const TiledFrameStats& st = r.render(grid, set, fb);
        EXPECT_EQ(st.tiles_x, 7);
        EXPECT_EQ(st.tiles_y, 5);
        EXPECT_EQ(st.tiles, 35);
        ASSERT_EQ(st.tile_ns.size(), 35u);
        uint64_t sum = 0;
        for (uint64_t ns : st.tile_ns) sum += ns;
        EXPECT_EQ(st.raster_ns, sum);
        EXPECT_GT(st.wall_ns, 0u);
        EXPECT_GE(st.wait_fraction, 0.0);
        EXPECT_LE(st.wait_fraction, 1.0);
        EXPECT_EQ(st.flushes, 0u);
        EXPECT_EQ(st.most_binned, st.binned);  // one batch
        EXPECT_GT(st.pixels_written, 0u);
        EXPECT_LE(st.pixels_written, st.pixels_shaded);
    }
}

}  // namespace
}  // namespace raster
