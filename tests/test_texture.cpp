// Texture sampling against hand-computed texels: wrap per axis (including
// negative coordinates), NEAREST, bilinear weights on an asymmetric texture,
// and where uv (0, 0) lies. Expected values come from SPEC.md's formulas
// written out here, never from the sampler itself.
#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "core/scene.h"

namespace raster {
namespace {

// SPEC.md's sRGB decoding, in double.
double decode(uint8_t byte) {
    double c = byte / 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// A texture whose texel (i, j) has red byte red[j * w + i] (green and blue 0).
Texture make_texture(int w, int h, const std::vector<uint8_t>& red, Wrap ws, Wrap wt, bool bilinear) {
    Texture t;
    t.width = w;
    t.height = h;
    for (uint8_t r : red) t.texels.push_back(glm::vec3(static_cast<float>(decode(r)), 0.0f, 0.0f));
    t.wrap_s = ws;
    t.wrap_t = wt;
    t.bilinear = bilinear;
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

}  // namespace
}  // namespace raster
