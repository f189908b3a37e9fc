// Texture sampling against hand-computed texels: wrap per axis (including
// negative coordinates), NEAREST, bilinear weights on an asymmetric texture,
// and where uv (0, 0) lies. Expected values come from SPEC.md's formulas
// written out here, never from the sampler itself.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/reference.h"
#include "core/texture.h"
#include "core/texture_simd.h"
#include "test_util.h"

namespace raster {
namespace {

// SPEC.md's sRGB decoding, in double.
double decode(uint8_t byte) {
    double c = byte / 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// A texture whose texel (i, j) has red byte red[j * w + i] (green and blue
// 0, alpha 255); `bilinear` picks magFilter, which lambda = 0 samples.
Texture make_texture(int w, int h, const std::vector<uint8_t>& red, Wrap ws, Wrap wt, bool bilinear) {
    std::vector<uint32_t> image;
    for (uint8_t r : red) image.push_back(r | 0xff000000u);
    Texture t = Texture::from_rgba8(w, h, image);
    t.wrap_s = ws;
    t.wrap_t = wt;
    t.mag = bilinear ? Filter::Linear : Filter::Nearest;
    return t;
}

float red_at(const Texture& t, float u, float v) { return t.sample(u, v).r; }

// A 3x2 texture of distinct bytes: texel (i, j) is 10 + 40 i + 120 j.
std::vector<uint8_t> distinct_3x2() {
    std::vector<uint8_t> b;
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 3; ++i) b.push_back(static_cast<uint8_t>(10 + 40 * i + 120 * j));
    return b;
}
uint8_t byte_3x2(int i, int j) { return static_cast<uint8_t>(10 + 40 * i + 120 * j); }

// Texel columns i = -6 .. 8 on a side of 3, as SPEC.md's formulas give them
// (worked out by hand: REPEAT i mod 3; MIRRORED m = i mod 6, m < 3 ? m : 5 - m).
constexpr int kFirst = -6;
constexpr int kRepeat3[] = {0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2};
constexpr int kClamp3[] = {0, 0, 0, 0, 0, 0, 0, 1, 2, 2, 2, 2, 2, 2, 2};
constexpr int kMirror3[] = {0, 1, 2, 2, 1, 0, 0, 1, 2, 2, 1, 0, 0, 1, 2};
// On a side of 2 (rows), j = -6 .. 8: MIRRORED m = j mod 4, m < 2 ? m : 3 - m.
constexpr int kRepeat2[] = {0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0};
constexpr int kClamp2[] = {0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1};
constexpr int kMirror2[] = {1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0};

const int* expected_columns(Wrap w, int n) {
    if (w == Wrap::Repeat) return n == 3 ? kRepeat3 : kRepeat2;
    if (w == Wrap::ClampToEdge) return n == 3 ? kClamp3 : kClamp2;
    return n == 3 ? kMirror3 : kMirror2;
}

constexpr Wrap kWraps[] = {Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat};
const char* wrap_label(Wrap w) {
    return w == Wrap::Repeat ? "repeat" : w == Wrap::ClampToEdge ? "clamp" : "mirrored";
}

// NEAREST at texel centres, far outside [0, 1) on both sides: each axis
// wraps by its own mode.
TEST(TextureWrap, NearestFollowsEachAxisMode) {
    for (Wrap ws : kWraps)
        for (Wrap wt : kWraps) {
            Texture t = make_texture(3, 2, distinct_3x2(), ws, wt, false);
            const int* cols = expected_columns(ws, 3);
            const int* rows = expected_columns(wt, 2);
            for (int a = 0; a < 15; ++a)
                for (int b = 0; b < 15; ++b) {
                    int i = kFirst + a, j = kFirst + b;
                    float u = (i + 0.5f) / 3.0f, v = (j + 0.5f) / 2.0f;
                    EXPECT_FLOAT_EQ(red_at(t, u, v), static_cast<float>(decode(byte_3x2(cols[a], rows[b]))))
                        << wrap_label(ws) << "/" << wrap_label(wt) << " texel " << i << "," << j;
                }
        }
}

// Bilinear across the seam at u = 0 (texel column -1 and 0): the left
// neighbour is column 2 under REPEAT, 0 under CLAMP and MIRRORED.
TEST(TextureWrap, BilinearNeighbourAcrossTheSeam) {
    // x = u w - 0.5 = -0.25: columns -1 and 0 with weights 0.25 and 0.75.
    const float u = 0.25f / 3.0f, v = 0.25f;  // y = v h - 0.5 = 0: row 0 only
    for (Wrap ws : kWraps) {
        Texture t = make_texture(3, 2, distinct_3x2(), ws, Wrap::ClampToEdge, true);
        int left = ws == Wrap::Repeat ? 2 : 0;
        double want = 0.25 * decode(byte_3x2(left, 0)) + 0.75 * decode(byte_3x2(0, 0));
        EXPECT_NEAR(red_at(t, u, v), want, 1e-6) << wrap_label(ws);
    }
}

// Power-of-two sides take the sampler's mask path: a 4x8 texture of
// distinct bytes (texel (i, j) is 3 + 7 i + 29 j), NEAREST at texel centres
// and bilinear a quarter texel off them, far outside [0, 1), against SPEC.md's
// modulo written with %.
int spec_wrap(int i, int n, Wrap w) {
    if (w == Wrap::ClampToEdge) return std::clamp(i, 0, n - 1);
    if (w == Wrap::Repeat) return ((i % n) + n) % n;
    int m = ((i % (2 * n)) + 2 * n) % (2 * n);
    return m < n ? m : 2 * n - 1 - m;
}

TEST(TextureWrap, PowerOfTwoSidesWrapLikeTheModulo) {
    const int w = 4, h = 8;
    std::vector<uint8_t> red;
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) red.push_back(static_cast<uint8_t>(3 + 7 * i + 29 * j));
    auto byte = [&](int i, int j) { return red[static_cast<size_t>(j) * w + i]; };
    for (Wrap ws : kWraps)
        for (Wrap wt : kWraps) {
            Texture nearest = make_texture(w, h, red, ws, wt, false);
            Texture bilinear = make_texture(w, h, red, ws, wt, true);
            for (int i = -9; i <= 12; ++i)
                for (int j = -17; j <= 24; ++j) {
                    const float v = (j + 0.5f) / h;  // y - 0.5 = j: row j only
                    const int ci = spec_wrap(i, w, ws), cj = spec_wrap(j, h, wt);
                    EXPECT_FLOAT_EQ(red_at(nearest, (i + 0.5f) / w, v), static_cast<float>(decode(byte(ci, cj))))
                        << wrap_label(ws) << "/" << wrap_label(wt) << " texel " << i << "," << j;
                    // x - 0.5 = i + 0.25: columns i and i + 1, weights 0.75 and 0.25.
                    double want = 0.75 * decode(byte(ci, cj)) + 0.25 * decode(byte(spec_wrap(i + 1, w, ws), cj));
                    EXPECT_NEAR(red_at(bilinear, (i + 0.75f) / w, v), want, 1e-6)
                        << wrap_label(ws) << "/" << wrap_label(wt) << " bilinear " << i << "," << j;
                }
        }
}

// An asymmetric 4x4 texture (every texel distinct, no symmetry between the
// axes) sampled off-centre: fx = 0.25, fy = 0.75, so swapping the weights of
// u and v, or using 1 - f for f, gives a different value.
TEST(TextureFilter, BilinearWeightsOnAnAsymmetricTexture) {
    std::vector<uint8_t> bytes(16);
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i) bytes[j * 4 + i] = static_cast<uint8_t>(7 + 13 * i + 61 * j + 3 * i * j);
    Texture t = make_texture(4, 4, bytes, Wrap::ClampToEdge, Wrap::ClampToEdge, true);
    auto texel = [&](int i, int j) { return decode(bytes[j * 4 + i]); };
    struct Probe {
        int ix, iy;
        double fx, fy;
    };
    for (Probe p : {Probe{1, 1, 0.25, 0.75}, Probe{0, 2, 0.75, 0.125}, Probe{2, 0, 0.5, 0.875}}) {
        // (u w - 0.5, v h - 0.5) = (ix + fx, iy + fy)
        float u = static_cast<float>((p.ix + p.fx + 0.5) / 4.0), v = static_cast<float>((p.iy + p.fy + 0.5) / 4.0);
        double want = (1 - p.fx) * (1 - p.fy) * texel(p.ix, p.iy) + p.fx * (1 - p.fy) * texel(p.ix + 1, p.iy) +
                      (1 - p.fx) * p.fy * texel(p.ix, p.iy + 1) + p.fx * p.fy * texel(p.ix + 1, p.iy + 1);
        EXPECT_NEAR(red_at(t, u, v), want, 1e-6) << "at texel " << p.ix + p.fx << "," << p.iy + p.fy;
    }
}

// uv (0, 0) is the top-left texel's corner: texel i covers u in [i/w, (i+1)/w),
// row 0 (the image's first row) covers v in [0, 1/h).
TEST(TextureFilter, NearestTexelEdgesAndTopLeftOrigin) {
    Texture t = make_texture(3, 2, distinct_3x2(), Wrap::ClampToEdge, Wrap::ClampToEdge, false);
    const float eps = 1e-4f;
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 3; ++i) {
            float want = static_cast<float>(decode(byte_3x2(i, j)));
            EXPECT_FLOAT_EQ(red_at(t, i / 3.0f + eps, j / 2.0f + eps), want) << i << "," << j;
            EXPECT_FLOAT_EQ(red_at(t, (i + 1) / 3.0f - eps, (j + 1) / 2.0f - eps), want) << i << "," << j;
        }
}

// Bilinear at a texel's centre is exactly that texel; at the corner shared by
// four texels, their mean.
TEST(TextureFilter, BilinearAtCentresAndCorners) {
    Texture t = make_texture(3, 2, distinct_3x2(), Wrap::Repeat, Wrap::Repeat, true);
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 3; ++i)
            EXPECT_NEAR(red_at(t, (i + 0.5f) / 3.0f, (j + 0.5f) / 2.0f), decode(byte_3x2(i, j)), 1e-6);
    double corner = 0.25 * (decode(byte_3x2(0, 0)) + decode(byte_3x2(1, 0)) + decode(byte_3x2(0, 1)) +
                            decode(byte_3x2(1, 1)));
    EXPECT_NEAR(red_at(t, 1.0f / 3.0f, 0.5f), corner, 1e-6);
}


// ---- Mip chain: hand-computed averages (SPEC.md: linear mean of the 2x2
// texels, coordinates clamped, re-encoded to sRGB8 rounded; alpha as is).

double encode(double linear) {
    return linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
}
// The mip texel of four RGBA texels (bytes).
uint32_t average4(const uint32_t (&q)[4]) {
    uint32_t out = 0;
    for (int c = 0; c < 4; ++c) {
        double sum = 0.0;
        for (uint32_t t : q) sum += c < 3 ? decode(static_cast<uint8_t>(t >> (8 * c))) : (t >> (8 * c) & 0xff);
        double byte = c < 3 ? encode(sum / 4.0) * 255.0 : sum / 4.0;
        out |= static_cast<uint32_t>(std::lround(byte)) << (8 * c);
    }
    return out;
}
uint32_t stored(const Texture& t, int level, int i, int j) {
    const MipLevel& l = t.levels.at(level);
    return t.texels.at(texel_index(l, i, j));  // checked against row-major by TextureLayout
}
uint32_t rgba(int r, int g, int b, int a) { return uint32_t(r) | uint32_t(g) << 8 | uint32_t(b) << 16 | uint32_t(a) << 24; }

// 5x3 -> 2x1 -> 1x1: the odd last column and row are dropped by floor(w/2),
// and level 2 reads level 1's row 1, which clamps to row 0.
TEST(TextureMips, ChainSizesAndAveragesOnAnOddTexture) {
    std::vector<uint32_t> image;
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 5; ++i) image.push_back(rgba(20 + 45 * i, 250 - 70 * j, (37 * i * j) % 256, 255 - 50 * i));
    Texture t = Texture::from_rgba8(5, 3, image);
    ASSERT_EQ(t.levels.size(), 3u);
    EXPECT_EQ(t.levels[1].width, 2);
    EXPECT_EQ(t.levels[1].height, 1);
    EXPECT_EQ(t.levels[2].width, 1);
    EXPECT_EQ(t.levels[2].height, 1);
    auto img = [&](int i, int j) { return image[j * 5 + i]; };
    uint32_t l1_0 = average4({img(0, 0), img(1, 0), img(0, 1), img(1, 1)});
    uint32_t l1_1 = average4({img(2, 0), img(3, 0), img(2, 1), img(3, 1)});
    EXPECT_EQ(stored(t, 1, 0, 0), l1_0);
    EXPECT_EQ(stored(t, 1, 1, 0), l1_1);
    EXPECT_EQ(stored(t, 2, 0, 0), average4({l1_0, l1_1, l1_0, l1_1}));
    EXPECT_LE(t.texels.size() * 4, 5 * 3 * 4 * 4 / 3 + 4);  // at most ~4/3 x 4 bytes per texel
}

// ---- Texel storage (MipLevel::tile_shift, texel_index): levels whose sides
// are multiples of 4 in 4x4 tiles of one cache line each, others row-major.

// Hand-computed places: an 8x8 level has 2 tiles per row; (5, 2) is in tile
// (1, 0) = rank 1, at row 2 column 1 inside it: 16 + 2 * 4 + 1. (2, 6) is in
// tile (0, 1) = rank 2, row 2 column 2: 32 + 8 + 2. 5x3 is row-major.
TEST(TextureLayout, TilesAreFourByFourRowMajorElsewhere) {
    const MipLevel tiled = MipLevel::of(8, 8, 0), plain = MipLevel::of(5, 3, 100);
    EXPECT_EQ(tiled.tile_shift, 2);
    EXPECT_EQ(plain.tile_shift, 0);
    EXPECT_EQ(texel_index(tiled, 5, 2), 25u);
    EXPECT_EQ(texel_index(tiled, 2, 6), 42u);
    EXPECT_EQ(texel_index(tiled, 7, 7), 63u);
    EXPECT_EQ(texel_index(plain, 4, 2), 114u);
    EXPECT_EQ(texel_index(plain, 1, 1), 106u);
    // A 12x8 level: 3 tiles per row, so (0, 4) opens tile rank 3.
    EXPECT_EQ(texel_index(MipLevel::of(12, 8, 0), 0, 4), 48u);
    EXPECT_EQ(texel_index(MipLevel::of(12, 8, 0), 9, 1), 2u * 16 + 4 + 1);
}

// Every level of NPOT, 1xN, Nx1 and large textures: (i, j) -> index is a
// bijection onto [offset, offset + w h) (no padding inside a level), the
// levels follow each other without overlap, each image texel lands where its
// row-major position says, every 4x4 tile of a tiled level is one 64-byte
// line, and the store stays within ~4/3 x 4 bytes per texel plus < 16 texels
// of alignment per level.
TEST(TextureLayout, EveryLevelIsABijectionOntoItsOwnTexels) {
    struct Size { int w, h; };
    for (Size size : {Size{1, 1}, Size{1, 7}, Size{9, 1}, Size{5, 3}, Size{8, 8}, Size{12, 20}, Size{36, 36},
                      Size{24, 12}, Size{4, 1024}, Size{1000, 600}, Size{1024, 1024}}) {
        std::vector<uint32_t> image(static_cast<size_t>(size.w) * size.h);
        for (size_t n = 0; n < image.size(); ++n) image[n] = static_cast<uint32_t>(n * 2654435761u);
        const Texture t = Texture::from_rgba8(size.w, size.h, image);
        const std::string what = std::to_string(size.w) + "x" + std::to_string(size.h);
        ASSERT_EQ(reinterpret_cast<uintptr_t>(t.texels.data()) % 64, 0u) << what;
        size_t end = 0;
        for (size_t k = 0; k < t.levels.size(); ++k) {
            const MipLevel& l = t.levels[k];
            const size_t count = static_cast<size_t>(l.width) * l.height;
            ASSERT_GE(l.offset, end) << what << " level " << k;
            ASSERT_LT(l.offset - end, 16u) << what << " level " << k;
            std::vector<bool> seen(count, false);
            for (int j = 0; j < l.height; ++j)
                for (int i = 0; i < l.width; ++i) {
                    const size_t at = texel_index(l, i, j);
                    ASSERT_GE(at, l.offset) << what << " level " << k << " (" << i << ", " << j << ")";
                    ASSERT_LT(at - l.offset, count) << what << " level " << k << " (" << i << ", " << j << ")";
                    ASSERT_FALSE(seen[at - l.offset]) << what << " level " << k << " (" << i << ", " << j << ")";
                    seen[at - l.offset] = true;
                    if (k == 0) {
                        ASSERT_EQ(t.texels[at], image[static_cast<size_t>(j) * size.w + i]) << what;
                    }
                    if (l.tile_shift == 2) {
                        ASSERT_EQ(reinterpret_cast<uintptr_t>(&t.texels[at]) / 64,
                                  reinterpret_cast<uintptr_t>(&t.texels[texel_index(l, i & ~3, j & ~3)]) / 64)
                            << what << " level " << k << " (" << i << ", " << j << ")";
                    }
                }
            EXPECT_EQ(l.tile_shift, l.width % 4 == 0 && l.height % 4 == 0 ? 2 : 0) << what << " level " << k;
            end = l.offset + count;
        }
        EXPECT_EQ(t.texels.size(), end) << what;
        const size_t level0 = static_cast<size_t>(size.w) * size.h;
        EXPECT_LE(t.texels.size(), level0 * 4 / 3 + std::max(size.w, size.h) + 16 * t.levels.size()) << what;
        EXPECT_EQ(t.image(), image) << what;
    }
}

// 1x4 -> 1x2 -> 1x1: the column clamps, so each texel averages two rows twice.
TEST(TextureMips, OneTexelWideChain) {
    std::vector<uint32_t> image = {rgba(0, 0, 0, 0), rgba(255, 255, 255, 255), rgba(10, 100, 200, 30),
                                   rgba(90, 50, 20, 101)};
    Texture t = Texture::from_rgba8(1, 4, image);
    ASSERT_EQ(t.levels.size(), 3u);
    uint32_t a = average4({image[0], image[0], image[1], image[1]});
    uint32_t b = average4({image[2], image[2], image[3], image[3]});
    EXPECT_EQ(stored(t, 1, 0, 0), a);
    EXPECT_EQ(stored(t, 1, 0, 1), b);
    EXPECT_EQ(stored(t, 2, 0, 0), average4({a, a, b, b}));
    EXPECT_EQ(stored(t, 1, 0, 0) >> 24, 128u);  // alpha (0 + 0 + 255 + 255) / 4 = 127.5, rounded up
}

// A power-of-two chain down to 1x1, the black/white mean in linear light.
TEST(TextureMips, MeanIsTakenInLinearLight) {
    std::vector<uint32_t> image = {rgba(0, 0, 0, 255), rgba(255, 255, 255, 255), rgba(255, 255, 255, 255),
                                   rgba(0, 0, 0, 255)};
    Texture t = Texture::from_rgba8(2, 2, image);
    ASSERT_EQ(t.levels.size(), 2u);
    // encode(0.5) * 255 = 187.5 -> 188, not the 128 an average of the bytes gives.
    EXPECT_EQ(stored(t, 1, 0, 0) & 0xff, static_cast<uint32_t>(std::lround(encode(0.5) * 255.0)));
    EXPECT_EQ(stored(t, 1, 0, 0) & 0xff, 188u);
}

// ---- Filters: which level each minFilter reads at a given lambda.

// A 4x4 texture with every mip level painted one solid red byte, so that a
// sample says which level(s) it read.
constexpr uint8_t kLevelRed[] = {250, 150, 60};
Texture painted_levels(Filter mag, Filter min, MipMode mip) {
    Texture t = Texture::from_rgba8(4, 4, std::vector<uint32_t>(16, 0xff000000u));
    for (size_t k = 0; k < t.levels.size(); ++k) {
        const MipLevel& l = t.levels[k];
        for (size_t i = 0; i < static_cast<size_t>(l.width) * l.height; ++i) t.texels[l.offset + i] = kLevelRed[k] | 0xff000000u;
    }
    t.mag = mag, t.min = min, t.mip = mip;
    return t;
}
double level_red(int k) { return decode(kLevelRed[k]); }

TEST(TextureFilter, MipmapNearestPicksSpecLevels) {
    Texture t = painted_levels(Filter::Linear, Filter::Nearest, MipMode::Nearest);
    ASSERT_EQ(t.levels.size(), 3u);
    // d = lambda <= 0.5 ? 0 : ceil(lambda + 0.5) - 1, clamped to the last level (2).
    struct Case { float lambda; int level; };
    for (Case c : {Case{-3.0f, 0}, Case{0.25f, 0}, Case{0.5f, 0}, Case{0.51f, 1}, Case{1.5f, 1},
                   Case{1.51f, 2}, Case{2.49f, 2}, Case{7.0f, 2}, Case{INFINITY, 2}})
        EXPECT_FLOAT_EQ(t.sample(0.3f, 0.6f, c.lambda).r, static_cast<float>(level_red(c.level))) << c.lambda;
}

TEST(TextureFilter, MipmapLinearBlendsFloorAndNextLevel) {
    Texture t = painted_levels(Filter::Nearest, Filter::Linear, MipMode::Linear);
    struct Case { float lambda; double want; };
    for (Case c : {Case{0.25f, 0.75 * level_red(0) + 0.25 * level_red(1)},
                   Case{1.75f, 0.25 * level_red(1) + 0.75 * level_red(2)}, Case{1.0f, level_red(1)},
                   Case{2.5f, level_red(2)}, Case{30.0f, level_red(2)}})
        EXPECT_NEAR(t.sample(0.3f, 0.6f, c.lambda).r, c.want, 1e-6) << c.lambda;
}

// NEAREST / LINEAR minFilter without mipmaps: level 0 whatever lambda is,
// with the min filter (not the mag filter) once lambda > 0.
TEST(TextureFilter, MinAndMagFiltersWithoutMipmaps) {
    std::vector<uint8_t> bytes = {0, 255, 40, 90};  // 2x2
    Texture t = make_texture(2, 2, bytes, Wrap::ClampToEdge, Wrap::ClampToEdge, true);
    t.min = Filter::Nearest, t.mip = MipMode::None;
    const float u = 0.4f, v = 0.3f;  // texel (0, 0), x = 0.3, y = 0.1: bilinear weights 0.7 / 0.3, 0.9 / 0.1
    double bilinear = 0.9 * (0.7 * decode(0) + 0.3 * decode(255)) + 0.1 * (0.7 * decode(40) + 0.3 * decode(90));
    EXPECT_NEAR(t.sample(u, v, 0.0f).r, bilinear, 1e-6);                 // magnified: LINEAR
    EXPECT_FLOAT_EQ(t.sample(u, v, 3.0f).r, static_cast<float>(decode(0)));  // minified: NEAREST, level 0
    t.mag = Filter::Nearest, t.min = Filter::Linear;
    EXPECT_FLOAT_EQ(t.sample(u, v, -1.0f).r, static_cast<float>(decode(0)));
    EXPECT_NEAR(t.sample(u, v, 3.0f).r, bilinear, 1e-6);
}

// Sampling a smaller level scales uv by that level's size: texel
// (floor(u w_k), floor(v h_k)) of level k under NEAREST.
TEST(TextureFilter, NearestOnALevelUsesThatLevelsSize) {
    std::vector<uint32_t> image;
    for (int i = 0; i < 64; ++i) image.push_back(rgba((i * 37) % 256, (i * 11) % 256, 0, 255));
    Texture t = Texture::from_rgba8(8, 8, image);
    t.min = Filter::Nearest, t.mip = MipMode::Nearest;
    const float u = 0.8f, v = 0.3f;
    for (int level = 1; level < 4; ++level) {
        int side = 8 >> level;
        uint32_t want = stored(t, level, static_cast<int>(u * side), static_cast<int>(v * side));
        // lambda = level exactly: d = ceil(level + 0.5) - 1 = level
        EXPECT_FLOAT_EQ(t.sample(u, v, static_cast<float>(level)).r, static_cast<float>(decode(want & 0xff))) << level;
    }
}

// ---- Level of detail in a render: a floor plane seen at a grazing angle.
// Each pixel's lambda is computed here in double from the exact ray-plane
// intersection (central differences of the perspective-correct uv), and the
// rendered level (every level painted its own colour, NEAREST_MIPMAP_NEAREST)
// must be SPEC.md's d for it; with LINEAR blending, the blend by frac(lambda).
constexpr int kW = 96, kH = 72;
constexpr float kF = 80.0f, kFloorY = 1.0f, kUvPerUnit = 1.0f;
constexpr int kSide = 64;  // 7 levels
constexpr uint8_t kPaint[] = {255, 215, 180, 145, 110, 75, 40};

Scene floor_scene(MipMode mip) {
    std::vector<uint32_t> image(kSide * kSide, 0xff000000u);
    Texture tex = Texture::from_rgba8(kSide, kSide, image);
    for (size_t k = 0; k < tex.levels.size(); ++k) {
        const MipLevel& l = tex.levels[k];
        for (size_t i = 0; i < static_cast<size_t>(l.width) * l.height; ++i) tex.texels[l.offset + i] = kPaint[k] | 0xff000000u;
    }
    tex.min = Filter::Nearest, tex.mip = mip;
    Scene s;
    s.textures.push_back(tex);
    const float x0 = -30, x1 = 30, z0 = 0.5f, z1 = 40;
    glm::vec3 a(x0, kFloorY, z0), b(x1, kFloorY, z0), c(x1, kFloorY, z1), d(x0, kFloorY, z1);
    auto uv = [](glm::vec3 p) { return glm::vec2(p.x * kUvPerUnit, p.z * kUvPerUnit); };
    for (auto [p, q, r] : {std::array{a, b, c}, std::array{a, c, d}}) {
        Triangle t = test::flat_triangle(p, q, r, glm::vec3(1.0f));
        t.uv = {uv(p), uv(q), uv(r)};
        t.texture = 0;
        s.add(t);
    }
    return s;
}

// The camera at the origin turned by a yaw, so that zinv varies along rows
// and columns both.
Camera floor_camera() {
    Camera c = test::identity_camera(kF);
    c.rotation = rotation_from_angles(0.6f, 0.0f, 0.0f);
    return c;
}

// lambda at pixel centre (x, y) in double: uv where the ray meets the floor.
double exact_lambda(double x, double y) {
    const glm::dmat3 to_world = glm::transpose(glm::dmat3(floor_camera().rotation));
    auto uv = [&](double px, double py) {
        glm::dvec3 dir = to_world * glm::dvec3((px - 0.5 * kW) / kF, (py - 0.5 * kH) / kF, 1.0);
        glm::dvec3 p = dir * (kFloorY / dir.y);  // the ray meets y = kFloorY
        return glm::dvec2(p.x * kUvPerUnit * kSide, p.z * kUvPerUnit * kSide);
    };
    const double h = 1e-3;
    glm::dvec2 ddx = (uv(x + h, y) - uv(x - h, y)) / (2 * h), ddy = (uv(x, y + h) - uv(x, y - h)) / (2 * h);
    return std::log2(std::max(glm::length(ddx), glm::length(ddy)));
}

int rendered_red(const Framebuffer& fb, int x, int y) { return fb.rgb(x, y).r; }
int linear_byte(double c) { return static_cast<int>(std::lround(std::clamp(c, 0.0, 1.0) * 255.0)); }

TEST(TextureLod, MipmapNearestLevelMatchesDoublePrecisionLambda) {
    Scene scene = floor_scene(MipMode::Nearest);
    ReferenceRenderer renderer;
    Framebuffer fb(kW, kH);
    renderer.render(scene, test::settings_for(floor_camera(), Mode::Flat), fb);
    int checked = 0, levels_seen = 0;
    bool seen[7] = {};
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            if (fb.depth[static_cast<size_t>(y) * kW + x] == 0.0f) continue;
            double lambda = exact_lambda(x + 0.5, y + 0.5);
            // Skip pixels within float noise of a level boundary (0.5 + k).
            double frac = lambda - std::floor(lambda);
            if (std::abs(frac - 0.5) < 1e-3) continue;
            int d = lambda <= 0.5 ? 0 : static_cast<int>(std::ceil(lambda + 0.5)) - 1;
            d = std::min(d, 6);
            ASSERT_EQ(rendered_red(fb, x, y), linear_byte(decode(kPaint[d])))
                << "pixel " << x << "," << y << " lambda " << lambda;
            ++checked;
            levels_seen += !seen[d];
            seen[d] = true;
        }
    EXPECT_GT(checked, kW * kH / 3);
    EXPECT_GE(levels_seen, 4);  // the view spans several levels
}

TEST(TextureLod, MipmapLinearBlendMatchesDoublePrecisionLambda) {
    Scene scene = floor_scene(MipMode::Linear);
    ReferenceRenderer renderer;
    Framebuffer fb(kW, kH);
    renderer.render(scene, test::settings_for(floor_camera(), Mode::Flat), fb);
    int checked = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            if (fb.depth[static_cast<size_t>(y) * kW + x] == 0.0f) continue;
            double lambda = exact_lambda(x + 0.5, y + 0.5);
            double want = decode(kPaint[0]);
            if (lambda > 0) {
                int d0 = std::min(static_cast<int>(std::floor(lambda)), 6), d1 = std::min(d0 + 1, 6);
                double f = lambda >= 7 ? 0.0 : lambda - std::floor(lambda);
                want = (1 - f) * decode(kPaint[d0]) + f * decode(kPaint[d1]);
            }
            // within one byte: lambda in float differs from double in the 5th digit
            ASSERT_NEAR(rendered_red(fb, x, y), linear_byte(want), 1) << "pixel " << x << "," << y << " lambda " << lambda;
            ++checked;
        }
    EXPECT_GT(checked, kW * kH / 3);
}

// The floats lod_log2 is checked on: a stride through every positive
// finite float, a finer one through [1/4, 4) (where log2 is small and its
// relative error shows), subnormals, and every power of two.
std::vector<float> log2_inputs() {
    std::vector<float> x;
    for (uint32_t b = 1; b < 0x7f800000u; b += 4099) x.push_back(std::bit_cast<float>(b));
    for (uint32_t b = std::bit_cast<uint32_t>(0.25f); b < std::bit_cast<uint32_t>(4.0f); b += 13) x.push_back(std::bit_cast<float>(b));
    for (uint32_t b = 1; b < 0x00800000u; b += 997) x.push_back(std::bit_cast<float>(b));
    for (int k = -149; k <= 127; ++k) x.push_back(std::ldexp(1.0f, k));
    x.push_back(std::numeric_limits<float>::max());
    x.push_back(std::nextafter(1.0f, 0.0f));
    x.push_back(std::nextafter(1.0f, 2.0f));
    return x;
}

// lod_log2 against double-precision std::log2: before its rounding within
// 1e-10 relative (the series' bound: a missing term shows as 2e-9), after
// it within 0.501 ulp; powers of two exact; the IEEE special cases.
TEST(TextureLod, Log2MatchesDoublePrecision) {
    double worst_relative = 0.0, worst_ulps = 0.0;
    for (float x : log2_inputs()) {
        const double want = std::log2(static_cast<double>(x));
        const double wide = texture_detail::log2_wide(x);
        const double relative = want == 0.0 ? std::abs(wide) : std::abs(wide - want) / std::abs(want);
        const float got = lod_log2(x);
        const double ulp = std::nextafter(std::abs(static_cast<float>(want)), INFINITY) - std::abs(static_cast<float>(want));
        const double ulps = std::abs(static_cast<double>(got) - want) / ulp;
        ASSERT_LE(relative, 1e-10) << std::hexfloat << x << ": " << wide << " vs " << want;
        ASSERT_LE(ulps, 0.501) << std::hexfloat << x << ": " << got << " vs " << want;
        if (want == std::round(want)) {
            ASSERT_EQ(got, want) << std::hexfloat << x;
        }
        worst_relative = std::max(worst_relative, relative), worst_ulps = std::max(worst_ulps, ulps);
    }
    EXPECT_GT(worst_ulps, 0.4);  // the inputs did reach hard cases
    EXPECT_EQ(lod_log2(0.0f), -INFINITY);
    EXPECT_EQ(lod_log2(-0.0f), -INFINITY);
    EXPECT_EQ(lod_log2(INFINITY), INFINITY);
    EXPECT_TRUE(std::isnan(lod_log2(NAN)));
    EXPECT_TRUE(std::isnan(lod_log2(-1.0f)));
    EXPECT_TRUE(std::isnan(lod_log2(-1e-45f)));
    EXPECT_TRUE(std::isnan(lod_log2(-INFINITY)));
}


// ---- The 8-lane sampler (core/texture_simd.h) against the scalar one, the
// readable definition whose values the tests above check by hand: on every
// live lane the same bits, on every filter x wrap x mip combination, sides
// that are and are not powers of two, 1xN and Nx1, coordinates on texel
// edges, huge, infinite and NaN, lambda on level boundaries.
#if defined(__AVX2__)
struct Lanes {
    alignas(32) float u[8], v[8], lambda[8];
    bool live[8];
};

// A value from a mix that favours the edge cases.
float pick(std::mt19937& rng, const std::vector<float>& specials, float lo, float hi) {
    std::uniform_int_distribution<int> kind(0, 3);
    if (kind(rng) == 0) return specials[std::uniform_int_distribution<size_t>(0, specials.size() - 1)(rng)];
    return std::uniform_real_distribution<float>(lo, hi)(rng);
}

Lanes random_lanes(std::mt19937& rng, const Texture& t) {
    const float last = static_cast<float>(t.levels.size() - 1);
    std::vector<float> uv_specials = {0.0f, -0.0f, 1.0f, -1.0f, 2.0f, 0.5f, -1e-30f, 1e-30f, 1e30f, -1e30f,
                                      INFINITY, -INFINITY, NAN, 1.0f - 1e-7f, -2.0f, 3.0f, 1e7f};
    for (int k = 1; k <= 8; ++k) uv_specials.push_back(static_cast<float>(k) / static_cast<float>(t.width));
    for (int k = 1; k <= 8; ++k) uv_specials.push_back((static_cast<float>(k) + 0.5f) / static_cast<float>(t.height));
    std::vector<float> lambda_specials = {0.0f, -0.0f, 0.5f, std::nextafter(0.5f, 1.0f), 1e-30f, -1.0f,
                                          INFINITY, -INFINITY, NAN, last, last + 1.0f, last + 0.5f, 1e30f};
    for (int k = 0; k <= static_cast<int>(last) + 1; ++k) {
        lambda_specials.push_back(static_cast<float>(k));
        lambda_specials.push_back(static_cast<float>(k) + 0.5f);
        lambda_specials.push_back(std::nextafter(static_cast<float>(k), -1.0f));
    }
    Lanes x{};
    std::bernoulli_distribution live(0.8);
    // Half the blocks keep every lane's lambda within one level interval
    // [k, k + 1) (trilinear: both levels shared, sample8's one-level path),
    // a quarter of those with one lane elsewhere (the mixed path again);
    // one block in eight has every lane magnified (lambda <= 0: magFilter
    // on level 0 for all, sample8N's one-filter path when mag != min).
    const int shared_mode = std::uniform_int_distribution<int>(0, 7)(rng);
    const float k = static_cast<float>(std::uniform_int_distribution<int>(0, static_cast<int>(last) + 1)(rng));
    for (int l = 0; l < 8; ++l) {
        x.u[l] = pick(rng, uv_specials, -3.0f, 3.0f);
        x.v[l] = pick(rng, uv_specials, -3.0f, 3.0f);
        x.lambda[l] = pick(rng, lambda_specials, -2.0f, last + 3.0f);
        if (shared_mode < 4 && !(shared_mode == 0 && l == 5))
            x.lambda[l] = k + std::uniform_real_distribution<float>(0.0f, 0.999f)(rng);
        if (shared_mode == 7) x.lambda[l] = l == 3 ? 0.0f : -std::uniform_real_distribution<float>(0.0f, 2.0f)(rng);
        x.live[l] = live(rng);
    }
    return x;
}

uint32_t bits(float f) {
    uint32_t b;
    std::memcpy(&b, &f, 4);
    return b;
}

// Compares sample8 with Texture::sample on one block; the first mismatch
// is reported with its inputs.
void expect_block_same_as_scalar(const Texture& t, const Lanes& x, const char* what) {
    {
        alignas(32) int mask[8];
        for (int l = 0; l < 8; ++l) mask[l] = x.live[l] ? -1 : 0;
        const Texel8 c = sample8(t, _mm256_load_ps(x.u), _mm256_load_ps(x.v), _mm256_load_ps(x.lambda),
                                 _mm256_load_si256(reinterpret_cast<const __m256i*>(mask)));
        alignas(32) float got[4][8];
        _mm256_store_ps(got[0], c.r), _mm256_store_ps(got[1], c.g), _mm256_store_ps(got[2], c.b), _mm256_store_ps(got[3], c.a);
        for (int l = 0; l < 8; ++l) {
            const glm::vec4 want = x.live[l] ? t.sample(x.u[l], x.v[l], x.lambda[l]) : glm::vec4(1.0f);
            for (int ch = 0; ch < 4; ++ch)
                ASSERT_EQ(bits(got[ch][l]), bits(want[ch]))
                    << what << " lane " << l << " channel " << ch << ": u " << x.u[l] << " v " << x.v[l] << " lambda "
                    << x.lambda[l] << " live " << x.live[l] << ": " << got[ch][l] << " vs " << want[ch];
        }
    }
}

// expect_block_same_as_scalar on `blocks` random blocks.
void expect_same_as_scalar(const Texture& t, std::mt19937& rng, int blocks, const char* what) {
    for (int n = 0; n < blocks && !::testing::Test::HasFatalFailure(); ++n) expect_block_same_as_scalar(t, random_lanes(rng, t), what);
}

TEST(TextureSimd, EightLanesGiveTheScalarSamplersBits) {
    std::mt19937 rng(1234);
    struct Size { int w, h; };
    const Wrap wraps[] = {Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat};
    const Filter filters[] = {Filter::Nearest, Filter::Linear};
    const MipMode mips[] = {MipMode::None, MipMode::Nearest, MipMode::Linear};
    int combinations = 0;
    // The last two images are mostly one colour (blocks whose live lanes all
    // read one texel value take sample8's uniform path), with texels that
    // differ from it only in alpha, or only in one colour byte.
    // Sides: powers of two or not per axis, levels tiled (both sides
    // multiples of 4) or row-major, and each side's row length a power of
    // two or not (64x16: five tiled levels; 16x12, 12x16: one axis pow2).
    for (Size size : {Size{1, 1}, Size{1, 7}, Size{9, 1}, Size{3, 2}, Size{5, 3}, Size{8, 8}, Size{16, 4}, Size{12, 20},
                      Size{24, 12}, Size{36, 36}, Size{32, 32}, Size{20, 6}, Size{64, 16}, Size{16, 12}, Size{12, 16},
                      Size{2, 8}}) {
        std::vector<uint32_t> image;
        std::uniform_int_distribution<uint32_t> byte(0, 255);
        const bool mostly_uniform = size.w == 32 || size.w == 20;
        const uint32_t palette[] = {rgba(16, 32, 64, 255), rgba(16, 32, 64, 0), rgba(16, 32, 65, 255), rgba(0, 0, 0, 255)};
        std::discrete_distribution<int> colour({85, 5, 5, 5});
        for (int i = 0; i < size.w * size.h; ++i)
            image.push_back(mostly_uniform ? palette[colour(rng)] : rgba(byte(rng), byte(rng), byte(rng), byte(rng)));
        Texture t = Texture::from_rgba8(size.w, size.h, image);
        for (Wrap ws : wraps)
            for (Wrap wt : wraps)
                for (Filter mag : filters)
                    for (Filter min : filters)
                        for (MipMode mip : mips) {
                            t.wrap_s = ws, t.wrap_t = wt, t.mag = mag, t.min = min, t.mip = mip;
                            const std::string what = std::to_string(size.w) + "x" + std::to_string(size.h) + " wrap " +
                                                     std::to_string(int(ws)) + std::to_string(int(wt)) + " mag " +
                                                     std::to_string(int(mag)) + " min " + std::to_string(int(min)) +
                                                     " mip " + std::to_string(int(mip));
                            expect_same_as_scalar(t, rng, 60, what.c_str());
                            if (HasFatalFailure()) return;
                            ++combinations;
                        }
    }
    EXPECT_EQ(combinations, 16 * 9 * 4 * 3);
}

// sample8N<2> (two textures that sample alike, at one set of addresses and
// weights: DamagedHelmet's base colour and emissive maps) gives each
// texture's own Texture::sample bits on every live lane, over every filter
// x wrap x mip combination; the second image is random or mostly one
// colour (its footprints take the uniform path while the first's do not).
TEST(TextureSimd, TwoTexturesSampledAsOneGiveEachOnesBits) {
    std::mt19937 rng(4321);
    struct Size { int w, h; };
    const Wrap wraps[] = {Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat};
    const Filter filters[] = {Filter::Nearest, Filter::Linear};
    const MipMode mips[] = {MipMode::None, MipMode::Nearest, MipMode::Linear};
    std::uniform_int_distribution<uint32_t> byte(0, 255);
    int blocks = 0;
    for (Size size : {Size{1, 1}, Size{5, 3}, Size{8, 8}, Size{12, 20}, Size{64, 16}, Size{2, 8}})
        for (bool second_uniform : {false, true}) {
            std::vector<uint32_t> first, second;
            for (int i = 0; i < size.w * size.h; ++i) {
                first.push_back(rgba(byte(rng), byte(rng), byte(rng), byte(rng)));
                second.push_back(second_uniform && byte(rng) < 230 ? rgba(0, 0, 0, 255)
                                                                   : rgba(byte(rng), byte(rng), byte(rng), 255));
            }
            Texture a = Texture::from_rgba8(size.w, size.h, first), b = Texture::from_rgba8(size.w, size.h, second);
            for (Wrap ws : wraps)
                for (Wrap wt : wraps)
                    for (Filter mag : filters)
                        for (Filter min : filters)
                            for (MipMode mip : mips) {
                                a.wrap_s = b.wrap_s = ws, a.wrap_t = b.wrap_t = wt, a.mag = b.mag = mag;
                                a.min = b.min = min, a.mip = b.mip = mip;
                                ASSERT_TRUE(same_sampling(a, b));
                                const Texture* const both[2] = {&a, &b};
                                for (int n = 0; n < 20; ++n, ++blocks) {
                                    const Lanes x = random_lanes(rng, a);
                                    alignas(32) int mask[8];
                                    for (int l = 0; l < 8; ++l) mask[l] = x.live[l] ? -1 : 0;
                                    const Texels8<2> c = sample8N<2>(both, _mm256_load_ps(x.u), _mm256_load_ps(x.v),
                                                                     _mm256_load_ps(x.lambda),
                                                                     _mm256_load_si256(reinterpret_cast<const __m256i*>(mask)));
                                    for (int k = 0; k < 2; ++k) {
                                        alignas(32) float got[4][8];
                                        _mm256_store_ps(got[0], c[k].r), _mm256_store_ps(got[1], c[k].g);
                                        _mm256_store_ps(got[2], c[k].b), _mm256_store_ps(got[3], c[k].a);
                                        for (int l = 0; l < 8; ++l) {
                                            const glm::vec4 want =
                                                x.live[l] ? both[k]->sample(x.u[l], x.v[l], x.lambda[l]) : glm::vec4(1.0f);
                                            for (int ch = 0; ch < 4; ++ch)
                                                ASSERT_EQ(bits(got[ch][l]), bits(want[ch]))
                                                    << size.w << "x" << size.h << " texture " << k << " lane " << l
                                                    << " channel " << ch << " u " << x.u[l] << " v " << x.v[l]
                                                    << " lambda " << x.lambda[l] << " wrap " << int(ws) << int(wt)
                                                    << " mag " << int(mag) << " min " << int(min) << " mip " << int(mip);
                                        }
                                    }
                                }
                            }
        }
    EXPECT_EQ(blocks, 6 * 2 * 9 * 4 * 3 * 20);
}

// same_sampling: true only for equal sides, wraps, filters and mip mode
// (then both textures' levels are laid out alike), never for an empty texture.
TEST(TextureSimd, SameSamplingNeedsEverySamplerFieldEqual) {
    const std::vector<uint32_t> image(8 * 4, rgba(1, 2, 3, 255));
    const Texture a = Texture::from_rgba8(8, 4, image);
    EXPECT_TRUE(same_sampling(a, Texture::from_rgba8(8, 4, std::vector<uint32_t>(8 * 4, 0))));
    EXPECT_FALSE(same_sampling(a, Texture::from_rgba8(4, 8, image)));
    EXPECT_FALSE(same_sampling(a, Texture::from_rgba8(8, 8, std::vector<uint32_t>(64, 0))));
    EXPECT_FALSE(same_sampling(Texture{}, Texture{}));
    auto changed = [&](auto change) {
        Texture b = a;
        change(b);
        return same_sampling(a, b);
    };
    EXPECT_FALSE(changed([](Texture& b) { b.wrap_s = Wrap::ClampToEdge; }));
    EXPECT_FALSE(changed([](Texture& b) { b.wrap_t = Wrap::MirroredRepeat; }));
    EXPECT_FALSE(changed([](Texture& b) { b.mag = Filter::Nearest; }));
    EXPECT_FALSE(changed([](Texture& b) { b.min = Filter::Nearest; }));
    EXPECT_FALSE(changed([](Texture& b) { b.mip = MipMode::Nearest; }));
    EXPECT_TRUE(changed([](Texture&) {}));
}

// sample8's uniform shortcut (one value over a filter footprint's live
// lanes: one scalar decode) against its general path, both through
// Texture::sample bit for bit: blocks whose live lanes all read one texel,
// or one value from several texels (with the first lanes dead, so the
// value must come from the first live lane), and blocks where a single
// corner of a single lane's footprint differs, in blue or only in alpha.
TEST(TextureSimd, UniformFootprintsDecodeLikeMixedOnes) {
    const int side = 16;
    const uint32_t flat = rgba(200, 100, 50, 255);
    std::vector<uint32_t> image(side * side, flat);
    image[9 * side + 9] = rgba(200, 100, 51, 255);  // texel (9, 9): blue differs
    image[3 * side + 12] = rgba(200, 100, 50, 0);   // texel (12, 3): alpha differs
    Texture t = Texture::from_rgba8(side, side, image);
    // Texel coordinate x -> u (level 0).
    auto at = [&](float x) { return x / static_cast<float>(side); };
    struct Case {
        const char* what;
        float x0, y0, dx, dy;  // lane l at texel (x0 + l dx, y0 + l dy)
        int odd_lane;          // -1, or the lane moved to (odd_x, odd_y)
        float odd_x, odd_y;
        unsigned live;         // bit l: lane l live
    };
    const Case cases[] = {
        {"one texel, all lanes", 2.5f, 2.5f, 0.0f, 0.0f, -1, 0, 0, 0xffu},
        {"one value, lanes 0 and 1 dead", 2.2f, 2.7f, 0.3f, 0.1f, -1, 0, 0, 0xfcu},
        {"lane 6's bottom-right corner blue", 2.2f, 2.7f, 0.3f, 0.1f, 6, 9.0f, 9.0f, 0xffu},
        {"lane 3's top-right corner alpha", 2.2f, 2.7f, 0.3f, 0.1f, 3, 12.0f, 4.0f, 0xffu},
        {"lane 3's corner alpha, lane 0 dead", 2.2f, 2.7f, 0.3f, 0.1f, 3, 12.0f, 4.0f, 0xfeu},
        {"lanes 0 and 7 at the blue texel's centre", 9.5f, 9.5f, 0.0f, 0.0f, -1, 0, 0, 0x81u},
        {"all lanes on the blue texel but lane 2", 9.5f, 9.5f, 0.0f, 0.0f, 2, 3.5f, 3.5f, 0xffu},
    };
    for (Filter filter : {Filter::Linear, Filter::Nearest})
        for (float lambda : {-1.0f, 0.0f, 1.5f, 2.0f}) {
            t.mag = t.min = filter;
            for (const Case& c : cases) {
                Lanes x{};
                for (int l = 0; l < 8; ++l) {
                    const bool odd = l == c.odd_lane;
                    x.u[l] = at(odd ? c.odd_x : c.x0 + static_cast<float>(l) * c.dx);
                    x.v[l] = at(odd ? c.odd_y : c.y0 + static_cast<float>(l) * c.dy);
                    x.lambda[l] = lambda;
                    x.live[l] = (c.live >> l) & 1u;
                }
                const std::string what = std::string(c.what) + (filter == Filter::Linear ? " linear" : " nearest") +
                                         " lambda " + std::to_string(lambda);
                expect_block_same_as_scalar(t, x, what.c_str());
                if (HasFatalFailure()) return;
            }
        }
    // The mixed blocks do differ: lane 6 sees the blue texel, the others not.
    t.mag = Filter::Linear;
    EXPECT_NE(t.sample(at(9.0f), at(9.0f), -1.0f).b, t.sample(at(2.5f), at(2.5f), -1.0f).b);
    EXPECT_NE(t.sample(at(12.0f), at(4.0f), -1.0f).a, 1.0f);
}

// Lanes that are not live come back white, and a block with no live lane
// or an empty texture is all white.
TEST(TextureSimd, DeadLanesAndEmptyTexturesAreWhite) {
    const Texture empty;
    const __m256 half = _mm256_set1_ps(0.5f);
    const Texel8 c = sample8(empty, half, half, half, _mm256_set1_epi32(-1));
    alignas(32) float r[8];
    _mm256_store_ps(r, c.r);
    for (float x : r) EXPECT_EQ(x, 1.0f);
    Texture black = Texture::from_rgba8(2, 2, std::vector<uint32_t>(4, 0xff000000u));
    const Texel8 d = sample8(black, half, half, half, _mm256_setr_epi32(-1, 0, -1, 0, 0, 0, 0, -1));
    _mm256_store_ps(r, d.r);
    const float want[8] = {0, 1, 0, 1, 1, 1, 1, 0};
    for (int l = 0; l < 8; ++l) EXPECT_EQ(r[l], want[l]) << l;
}

// lod_log2_8 against lod_log2, bit for bit (NaN included: both give the
// one quiet NaN), lanes mixing normal, subnormal and special inputs.
TEST(TextureSimd, EightLaneLog2IsTheScalarOne) {
    std::vector<float> x = log2_inputs();
    for (float special : {0.0f, -0.0f, INFINITY, -INFINITY, NAN, -NAN, -1.0f, -1e-45f, 1e-45f})
        for (int k = 0; k < 3; ++k) x.insert(x.begin() + static_cast<long>((x.size() * (k + 1)) / 4), special);
    std::shuffle(x.begin(), x.end(), std::mt19937(7));
    x.resize(x.size() / 8 * 8);
    for (size_t n = 0; n < x.size(); n += 8) {
        alignas(32) float got[8];
        _mm256_store_ps(got, lod_log2_8(_mm256_loadu_ps(&x[n])));
        for (int l = 0; l < 8; ++l) ASSERT_EQ(bits(got[l]), bits(lod_log2(x[n + l]))) << std::hexfloat << x[n + l];
    }
}

// level_of_detail8 against level_of_detail, bit for bit, derivatives of
// every magnitude, zero, infinite and NaN included.
TEST(TextureSimd, EightLaneLevelOfDetailIsTheScalarOne) {
    std::mt19937 rng(99);
    const std::vector<float> specials = {0.0f, -0.0f, 1.0f, -1.0f, 1e-30f, 1e-45f, 1e30f, INFINITY, -INFINITY, NAN, 0.5f};
    for (int n = 0; n < 20000; ++n) {
        alignas(32) float d[4][8];
        for (auto& row : d)
            for (float& x : row) {
                const float magnitude = std::ldexp(1.0f, std::uniform_int_distribution<int>(-40, 40)(rng));
                x = pick(rng, specials, -1.0f, 1.0f) * magnitude;
            }
        alignas(32) float got[8];
        _mm256_store_ps(got, level_of_detail8(_mm256_load_ps(d[0]), _mm256_load_ps(d[1]), _mm256_load_ps(d[2]),
                                              _mm256_load_ps(d[3]), _mm256_set1_epi32(-1)));
        for (int l = 0; l < 8; ++l) {
            const float want = level_of_detail(d[0][l], d[1][l], d[2][l], d[3][l]);
            ASSERT_EQ(bits(got[l]), bits(want)) << d[0][l] << " " << d[1][l] << " " << d[2][l] << " " << d[3][l];
        }
    }
}

// sampling_lod8 (no log2 when no live lane is minified) samples what the
// scalar sampler does at level_of_detail, bit for bit, on blocks whose
// rho2 straddles 1 (the minification boundary: exactly 1, its float
// neighbours, 1 +- 2^-20, and a spread around), all lanes magnified or not,
// with dead lanes that are minified (they must not make the block minified,
// and do not matter when it is). Trilinear and mip-nearest textures whose
// level 1 differs from level 0, min and mag filters different.
TEST(TextureSimd, SamplingLodSkipsTheLog2OnlyWhereNoLaneIsMinified) {
    std::mt19937 rng(5);
    std::uniform_int_distribution<uint32_t> byte(0, 255);
    std::vector<uint32_t> image;
    for (int i = 0; i < 16 * 16; ++i) image.push_back(rgba(byte(rng), byte(rng), byte(rng), byte(rng)));
    Texture t = Texture::from_rgba8(16, 16, image);
    t.mag = Filter::Nearest, t.min = Filter::Linear;
    const float near_one[] = {1.0f, std::nextafter(1.0f, 2.0f), std::nextafter(1.0f, 0.0f), 1.0f + 0x1p-20f, 1.0f - 0x1p-20f};
    int magnified_blocks = 0, minified_blocks = 0;
    for (MipMode mip : {MipMode::Linear, MipMode::Nearest, MipMode::None})
        for (int n = 0; n < 3000; ++n) {
            t.mip = mip;
            const int mode = n % 3;  // 0: all lanes magnified, 1: only dead lanes minified, 2: mixed
            alignas(32) float u[8], v[8], d[4][8];
            alignas(32) int mask[8];
            for (int l = 0; l < 8; ++l) {
                u[l] = std::uniform_real_distribution<float>(-1.0f, 2.0f)(rng);
                v[l] = std::uniform_real_distribution<float>(-1.0f, 2.0f)(rng);
                const bool dead = (mode == 1 && l % 3 == 1) || !std::bernoulli_distribution(0.8)(rng);
                mask[l] = l == 0 || !dead ? -1 : 0;  // lane 0 live: never an empty block
                // du_dx near 1 (rho2 = du_dx^2 then 1, 1 + 2^-22, 1 - 2^-23, ...) or spread.
                float x = std::uniform_int_distribution<int>(0, 1)(rng)
                              ? near_one[std::uniform_int_distribution<int>(0, 4)(rng)]
                              : std::ldexp(1.0f, std::uniform_int_distribution<int>(-6, 6)(rng)) *
                                    std::uniform_real_distribution<float>(0.5f, 1.0f)(rng);
                const bool may_minify = mode == 2 || (mode == 1 && mask[l] == 0);
                if (!may_minify && x > 1.0f) x = 1.0f / x;     // x <= 1: rho2 <= 1, magnified
                if (mode == 1 && mask[l] == 0) x = 2.0f;        // dead and minified
                d[0][l] = x, d[1][l] = 0.0f, d[2][l] = 0.0f, d[3][l] = 0.25f * x;
            }
            const __m256i live = _mm256_load_si256(reinterpret_cast<const __m256i*>(mask));
            const __m256 lambda = sampling_lod8(_mm256_load_ps(d[0]), _mm256_load_ps(d[1]), _mm256_load_ps(d[2]),
                                                _mm256_load_ps(d[3]), live);
            const Texel8 c = sample8(t, _mm256_load_ps(u), _mm256_load_ps(v), lambda, live);
            alignas(32) float got[4][8];
            _mm256_store_ps(got[0], c.r), _mm256_store_ps(got[1], c.g), _mm256_store_ps(got[2], c.b), _mm256_store_ps(got[3], c.a);
            bool any_minified = false;
            for (int l = 0; l < 8; ++l) {
                const float lod = level_of_detail(d[0][l], d[1][l], d[2][l], d[3][l]);
                any_minified = any_minified || (mask[l] && lod > 0.0f);
                const glm::vec4 want = mask[l] ? t.sample(u[l], v[l], lod) : glm::vec4(1.0f);
                for (int ch = 0; ch < 4; ++ch)
                    ASSERT_EQ(bits(got[ch][l]), bits(want[ch]))
                        << "mode " << mode << " lane " << l << " du_dx " << d[0][l] << " lod " << lod;
            }
            ++(any_minified ? minified_blocks : magnified_blocks);
        }
    EXPECT_GT(magnified_blocks, 5000);  // modes 0 and 1, and some of mode 2
    EXPECT_GT(minified_blocks, 2500);
}

// sample8N with a Lod8 (the span kernels' call: trilinear levels from
// rho2's bits where it is not near a power of two, levels_from_rho2) gives
// Texture::sample's bits at level_of_detail = 0.5 lod_log2(rho2), for
// rho2 with every exponent from below 1 to past the last level, mantissas
// at the margin's edges, all ones (log2 rounds up to the next integer:
// the level above E >> 1), zero (powers of two; 4^k: lambda an integer,
// frac 0), random; +inf; blocks within one exponent pair (the fast path)
// or spread; for one texture (sample8) and two (sample8N<2>).
TEST(TextureSimd, LevelsFromRho2AreTheLevelsOfLambda) {
    std::mt19937 rng(99);
    std::uniform_int_distribution<uint32_t> byte(0, 255);
    std::vector<uint32_t> first, second;
    for (int i = 0; i < 64 * 32; ++i) {
        first.push_back(rgba(byte(rng), byte(rng), byte(rng), byte(rng)));
        second.push_back(rgba(byte(rng), byte(rng), byte(rng), 255));
    }
    Texture a = Texture::from_rgba8(64, 32, first), b = Texture::from_rgba8(64, 32, second);  // 7 levels
    const int mantissas[] = {0, 1, (1 << 13) - 1, 1 << 13, (1 << 13) + 1, (1 << 23) - (1 << 13) - 1,
                             (1 << 23) - (1 << 13), (1 << 23) - (1 << 13) + 1, (1 << 23) - 1};
    int blocks = 0;
    for (Filter min : {Filter::Linear, Filter::Nearest})
        for (int n = 0; n < 4000; ++n, ++blocks) {
            a.min = b.min = min;
            const bool one_pair = n % 2 == 0;  // every lane's exponent in {2k, 2k + 1}: one level pair
            const int k = std::uniform_int_distribution<int>(0, 8)(rng);
            alignas(32) float u[8], v[8], rho2[8], lambda[8];
            alignas(32) int mask[8];
            bool any_minified = false;
            for (int l = 0; l < 8; ++l) {
                u[l] = std::uniform_real_distribution<float>(-1.0f, 2.0f)(rng);
                v[l] = std::uniform_real_distribution<float>(-1.0f, 2.0f)(rng);
                mask[l] = l == 0 || std::bernoulli_distribution(0.8)(rng) ? -1 : 0;
                const int e = one_pair ? 2 * k + std::uniform_int_distribution<int>(0, 1)(rng)
                                       : std::uniform_int_distribution<int>(-3, 20)(rng);
                const int kind = std::uniform_int_distribution<int>(0, 11)(rng);
                const uint32_t mantissa = kind < 9 ? static_cast<uint32_t>(mantissas[kind])
                                                   : std::uniform_int_distribution<uint32_t>(0, (1u << 23) - 1)(rng);
                const uint32_t pattern = kind == 11 && n % 7 == 0 ? 0x7f800000u  // +inf
                                                                  : (static_cast<uint32_t>(e + 127) << 23) | mantissa;
                std::memcpy(&rho2[l], &pattern, 4);
                any_minified = any_minified || (mask[l] && rho2[l] > 1.0f);
            }
            // sampling_lod8's lambda: 0 on dead lanes, and on every lane when none live is minified.
            for (int l = 0; l < 8; ++l) lambda[l] = mask[l] && any_minified ? 0.5f * lod_log2(rho2[l]) : 0.0f;
            const __m256i live = _mm256_load_si256(reinterpret_cast<const __m256i*>(mask));
            const Lod8 lod{_mm256_load_ps(lambda), _mm256_load_ps(rho2)};
            const Texture* const both[2] = {&a, &b};
            const Texels8<2> c = sample8N<2>(both, _mm256_load_ps(u), _mm256_load_ps(v), lod, live);
            Texels8<2> c1;
            c1[0] = sample8(a, _mm256_load_ps(u), _mm256_load_ps(v), lod, live);
            c1[1] = c[1];
            for (const Texels8<2>& got8 : {c, c1})
                for (int tex = 0; tex < 2; ++tex) {
                    alignas(32) float got[4][8];
                    _mm256_store_ps(got[0], got8[tex].r), _mm256_store_ps(got[1], got8[tex].g);
                    _mm256_store_ps(got[2], got8[tex].b), _mm256_store_ps(got[3], got8[tex].a);
                    for (int l = 0; l < 8; ++l) {
                        const float want_lod = 0.5f * lod_log2(rho2[l]);
                        const glm::vec4 want = mask[l] ? both[tex]->sample(u[l], v[l], want_lod) : glm::vec4(1.0f);
                        for (int ch = 0; ch < 4; ++ch)
                            ASSERT_EQ(bits(got[ch][l]), bits(want[ch]))
                                << "texture " << tex << " lane " << l << " channel " << ch << " rho2 " << rho2[l]
                                << " (bits " << std::hex << bits(rho2[l]) << std::dec << ") lambda " << want_lod
                                << " min " << int(min);
                    }
                }
        }
    EXPECT_EQ(blocks, 8000);
}
#endif

}  // namespace
}  // namespace raster
