// Textures as SPEC.md "Textures, materials and output encoding" defines them:
// 8-bit sRGB RGBA texels with a full mip chain built at load time, wrapped
// per axis, filtered by the glTF sampler's magFilter / minFilter at a level
// of detail the caller computes from analytic derivatives.
//
// Memory: every level packs RGBA8 in one uint32_t (R in the low byte), and
// the chain adds at most 1/3 of level 0 (halving both sides; a 1xN image adds
// at most N texels), so at most ~4/3 x 4 = 5.33 bytes per level-0 texel, plus
// fewer than 16 texels of alignment per level (see MipLevel::tile_shift).
//
// Layout: a level whose sides are multiples of 4 is stored in 4x4 tiles, 16
// texels = one 64-byte cache line, tiles row-major; other levels (NPOT sides
// such as 5x3, 1xN, the last 2x2 and 1x1) row-major, so no level is padded.
// A tile keeps a bilinear footprint and its neighbours' within one or two
// lines whatever the direction the screen walks the texture in; row-major
// spends a line per texel row. texel_row + texel_column is the one address.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <new>
#include <vector>

#include <glm/glm.hpp>

namespace raster {

enum class Wrap : uint8_t { Repeat, ClampToEdge, MirroredRepeat };
enum class Filter : uint8_t { Nearest, Linear };
// How minification uses the mip chain: not at all (level 0), the nearest
// level, or a blend of the two around lambda.
enum class MipMode : uint8_t { None, Nearest, Linear };

// The exact IEC 61966-2-1 decoding of every byte (computed in double).
extern const std::array<float, 256> kSrgbToLinear;

// The sRGB encoding of a linear value in [0, 1], in double (SPEC.md's output
// curve); used to build the mip chain and by the srgb output table.
double srgb_encode(double linear);

// Inline (forced: GCC left the sampler out of line, a third of a textured
// frame), so that the span kernels sample without a call per pixel.
#define RASTER_ALWAYS_INLINE [[gnu::always_inline]] inline

struct MipLevel {
    int width, height;
    size_t offset;  // of the level's first stored texel in Texture::texels
    // Cached for the sampler (MipLevel::of fills them): the sides as float,
    // and whether each side is a power of two, so that repeat and mirrored
    // repeat wrap with a mask (exactly SPEC.md's non-negative modulo).
    float width_f = 0.0f, height_f = 0.0f;
    bool pow2_w = false, pow2_h = false;
    // The storage: tiles of 2^tile_shift x 2^tile_shift texels (2: 4x4 tiles
    // when both sides are multiples of 4, else 0: 1x1 tiles, i.e. row-major),
    // tiles_per_row = width >> tile_shift. Ints: texture_simd gathers them.
    int tile_shift = 0, tiles_per_row = 0;

    static constexpr int kTileShift = 2;  // 4x4 texels x 4 bytes = one 64-byte line
    static MipLevel of(int w, int h, size_t offset) {
        auto pow2 = [](int n) { return n > 0 && (n & (n - 1)) == 0; };
        const int shift = w % (1 << kTileShift) == 0 && h % (1 << kTileShift) == 0 ? kTileShift : 0;
        return {w, h, offset, static_cast<float>(w), static_cast<float>(h), pow2(w), pow2(h), shift, w >> shift};
    }
};

// Where texel (i, j) of a level lies, from the level's first texel: the sum
// of a row part and a column part, so that a bilinear footprint computes two
// of each. Tile (i >> s, j >> s) starts at its row-major rank x 4^s, and the
// texel sits row-major inside it; s = 0 is plain row-major (j w + i). i, j
// in [0, side): the level holds < 2^31 texels (the loader's budget).
RASTER_ALWAYS_INLINE int texel_row(const MipLevel& l, int j) {
    const int s = l.tile_shift;
    return ((j >> s) * l.tiles_per_row << (2 * s)) + ((j & ((1 << s) - 1)) << s);
}
RASTER_ALWAYS_INLINE int texel_column(const MipLevel& l, int i) {
    const int s = l.tile_shift;
    return ((i >> s) << (2 * s)) + (i & ((1 << s) - 1));
}
RASTER_ALWAYS_INLINE size_t texel_index(const MipLevel& l, int i, int j) {
    return l.offset + static_cast<size_t>(texel_row(l, j) + texel_column(l, i));
}

// Texel storage aligned to a cache line, so that each 4x4 tile is one line.
template <class T>
struct LineAligned {
    using value_type = T;
    static constexpr std::align_val_t kAlign{64};
    LineAligned() = default;
    template <class U>
    LineAligned(const LineAligned<U>&) {}
    T* allocate(size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), kAlign)); }
    // Unsized: clang declares the sized aligned form only with -fsized-deallocation.
    void deallocate(T* p, size_t) { ::operator delete(p, kAlign); }
    friend bool operator==(const LineAligned&, const LineAligned&) { return true; }
};
using TexelStore = std::vector<uint32_t, LineAligned<uint32_t>>;

struct Texture {
    int width = 0;   // level 0
    int height = 0;
    TexelStore texels;             // every level, laid out by texel_index; row j = 0 at v = 0 (the top)
    std::vector<MipLevel> levels;  // levels[0] is the image
    Wrap wrap_s = Wrap::Repeat;
    Wrap wrap_t = Wrap::Repeat;
    Filter mag = Filter::Linear;          // glTF default when magFilter is absent
    Filter min = Filter::Linear;          // with mip = Linear: LINEAR_MIPMAP_LINEAR, the
    MipMode mip = MipMode::Linear;        // glTF default when minFilter is absent

    // A texture from its image (RGBA8 sRGB, R in the low byte): builds the mip chain.
    static Texture from_rgba8(int w, int h, std::vector<uint32_t> image);
    bool empty() const { return levels.empty(); }
    // Level 0 row-major, top row first (the image as loaded).
    std::vector<uint32_t> image() const;
    // Texel (i, j) of a level, decoded (alpha linear in [0, 1]); no wrapping.
    glm::vec4 texel(int level, int i, int j) const;
    // The sample at lambda (SPEC.md's level of detail): magFilter when
    // lambda <= 0 (or NaN), else minFilter. White when the texture is empty.
    glm::vec4 sample(float u, float v, float lambda) const;
    // The magnified sample (lambda <= 0).
    glm::vec4 sample(float u, float v) const { return sample(u, v, 0.0f); }
    // One level with one filter.
    glm::vec4 sample_level(int level, Filter filter, float u, float v) const;
    // sample_level on coordinates already tamed (texture_detail::tame), so
    // that trilinear filtering tames once for both levels.
    glm::vec4 sample_tamed(int level, Filter filter, float tu, float tv) const;
};

// The project's own log2 for the level of detail, so that the 8-lane
// sampler (texture_simd.h: lod_log2_8) computes the same bits with the same
// IEEE operations in the same order, without a libm call per lane (glibc's
// log2f cannot be vectorised bit for bit). x = 2^e m with m in
// [sqrt(1/2), sqrt(2)) (exact bit manipulation on the float; a subnormal x
// is first scaled by 2^23, exactly); then in double
// log2(m) = 2 / ln 2 atanh(s), s = (m - 1) / (m + 1), |s| <= 0.1716, whose
// series to s^11 leaves at most s^12 / 13 < 5.1e-11 relative: far below
// float's half ulp (6e-8), so the float result is within 0.501 ulp of the
// true log2 (tests/test_texture.cpp checks both bounds).
namespace texture_detail {
constexpr int32_t kSqrtHalfBits = 0x3f3504f3;  // the float just below sqrt(1/2)
constexpr float kMinNormal = 0x1p-126f;
// 2 / ((2k + 1) ln 2), k = 0..5: the atanh series of log2(m) in powers of s^2.
constexpr double kLog2Series[6] = {2.0 / (1 * 0.69314718055994530942), 2.0 / (3 * 0.69314718055994530942),
                                   2.0 / (5 * 0.69314718055994530942), 2.0 / (7 * 0.69314718055994530942),
                                   2.0 / (9 * 0.69314718055994530942), 2.0 / (11 * 0.69314718055994530942)};

// log2(m) for m in [sqrt(1/2), sqrt(2)), in double: m - 1 and m + 1 are
// exact, the rest is Horner's scheme on s^2.
RASTER_ALWAYS_INLINE double log2_reduced(double m) {
    const double s = (m - 1.0) / (m + 1.0), s2 = s * s;
    double p = kLog2Series[5];
    for (int k = 4; k >= 0; --k) p = p * s2 + kLog2Series[k];
    return s * p;
}

// log2(x) in double for a positive finite float x (before the rounding to float).
RASTER_ALWAYS_INLINE double log2_wide(float x) {
    const bool subnormal = x < kMinNormal;
    const float normal = subnormal ? x * 0x1p23f : x;
    const int32_t bits = std::bit_cast<int32_t>(normal);
    const int32_t e = (bits - kSqrtHalfBits) >> 23;  // arithmetic shift: e < 0 below sqrt(1/2)
    const float m = std::bit_cast<float>(bits - (e << 23));
    return static_cast<double>(e - (subnormal ? 23 : 0)) + log2_reduced(static_cast<double>(m));
}
}  // namespace texture_detail

// log2(x) rounded to float: -inf for 0, +inf for +inf, NaN for NaN and x < 0.
inline float lod_log2(float x) {
    if (!(x > 0.0f)) return x == 0.0f ? -INFINITY : NAN;
    if (x == INFINITY) return INFINITY;
    return static_cast<float>(texture_detail::log2_wide(x));
}

// SPEC.md's level of detail at a pixel: `du_dx` .. `dv_dy` are the
// perspective-correct coordinate's screen derivatives in level-0 texels.
inline float level_of_detail(float du_dx, float dv_dx, float du_dy, float dv_dy) {
    float lx = du_dx * du_dx + dv_dx * dv_dx, ly = du_dy * du_dy + dv_dy * dv_dy;
    float rho2 = lx > ly ? lx : ly;
    return 0.5f * lod_log2(rho2);  // log2(sqrt(rho2)); -inf for 0
}

namespace texture_detail {
// An integer texel coordinate into [0, n) by the wrap mode (SPEC.md). The
// coordinate has been tamed (see tame()) to [-n - 1, 2n], so a few
// comparisons replace the integer divisions; the final clamp only guards
// the bound (never reached for tamed input).
RASTER_ALWAYS_INLINE int wrap_index(int i, int n, Wrap mode) {
    if (mode == Wrap::ClampToEdge) return std::clamp(i, 0, n - 1);
    if (mode == Wrap::Repeat) {
        i = i < 0 ? i + n : i;
        i = i >= n ? i - n : i;
        i = i >= n ? i - n : i;
    } else {
        int period = 2 * n;
        i = i < 0 ? i + period : i;
        i = i >= period ? i - period : i;
        i = i < n ? i : period - 1 - i;
    }
    return std::clamp(i, 0, n - 1);
}

// wrap_index for a power-of-two side: the two's-complement mask is the
// non-negative modulo for every int, so the result is in [0, n) whatever i.
RASTER_ALWAYS_INLINE int wrap_index_pow2(int i, int n, Wrap mode) {
    if (mode == Wrap::ClampToEdge) return std::clamp(i, 0, n - 1);
    if (mode == Wrap::Repeat) return i & (n - 1);
    const int m = i & (2 * n - 1);  // mirrored repeat: period 2n
    return m < n ? m : 2 * n - 1 - m;
}

RASTER_ALWAYS_INLINE int wrap_side(int i, int n, bool pow2, Wrap mode) {
    return pow2 ? wrap_index_pow2(i, n, mode) : wrap_index(i, n, mode);
}

// Brings a texture coordinate into a small range with the same sample, so
// that float -> int cannot overflow and wrap_index needs no division:
// clamping saturates to [-1, 2]; repeat and mirrored repeat both have a
// period dividing 2, and t - 2 floor(t / 2) is exact, in [0, 2).
RASTER_ALWAYS_INLINE float tame(float t, Wrap mode) {
    if (!(t == t)) return 0.0f;  // NaN
    if (mode == Wrap::ClampToEdge) return t < -1.0f ? -1.0f : (t > 2.0f ? 2.0f : t);
    if (!std::isfinite(t)) return 0.0f;
    return t - std::floor(t * 0.5f) * 2.0f;
}

// A packed sRGB8 texel decoded (alpha linear in [0, 1]).
RASTER_ALWAYS_INLINE glm::vec4 decode(uint32_t c) {
    return {kSrgbToLinear[(c & 0xff)], kSrgbToLinear[(c >> 8 & 0xff)], kSrgbToLinear[(c >> 16 & 0xff)],
            static_cast<float>((c >> 24)) * (1.0f / 255.0f)};
}
}  // namespace texture_detail

inline glm::vec4 Texture::texel(int level, int i, int j) const {
    const MipLevel& l = levels[static_cast<size_t>(level)];
    return texture_detail::decode(texels[texel_index(l, i, j)]);
}

RASTER_ALWAYS_INLINE glm::vec4 Texture::sample_tamed(int level, Filter filter, float tu, float tv) const {
    using texture_detail::decode;
    using texture_detail::wrap_side;
    const MipLevel& l = levels[static_cast<size_t>(level)];
    const uint32_t* stored = texels.data() + l.offset;
    float x = tu * l.width_f, y = tv * l.height_f;
    if (filter == Filter::Nearest) {
        int i = wrap_side(static_cast<int>(std::floor(x)), l.width, l.pow2_w, wrap_s);
        int j = wrap_side(static_cast<int>(std::floor(y)), l.height, l.pow2_h, wrap_t);
        return decode(stored[texel_row(l, j) + texel_column(l, i)]);
    }
    x -= 0.5f;
    y -= 0.5f;
    float fx = std::floor(x), fy = std::floor(y);
    int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
    float tx = x - fx, ty = y - fy;
    // The 2x2 footprint: two wrapped columns, two wrapped rows.
    const int i0 = texel_column(l, wrap_side(ix, l.width, l.pow2_w, wrap_s));
    const int i1 = texel_column(l, wrap_side(ix + 1, l.width, l.pow2_w, wrap_s));
    const uint32_t* row0 = stored + texel_row(l, wrap_side(iy, l.height, l.pow2_h, wrap_t));
    const uint32_t* row1 = stored + texel_row(l, wrap_side(iy + 1, l.height, l.pow2_h, wrap_t));
    glm::vec4 top = decode(row0[i0]) * (1.0f - tx) + decode(row0[i1]) * tx;
    glm::vec4 bottom = decode(row1[i0]) * (1.0f - tx) + decode(row1[i1]) * tx;
    return top * (1.0f - ty) + bottom * ty;
}

RASTER_ALWAYS_INLINE glm::vec4 Texture::sample_level(int level, Filter filter, float u, float v) const {
    return sample_tamed(level, filter, texture_detail::tame(u, wrap_s), texture_detail::tame(v, wrap_t));
}

RASTER_ALWAYS_INLINE glm::vec4 Texture::sample(float u, float v, float lambda) const {
    if (levels.empty()) return glm::vec4(1.0f);
    const float tu = texture_detail::tame(u, wrap_s), tv = texture_detail::tame(v, wrap_t);
    if (!(lambda > 0.0f)) return sample_tamed(0, mag, tu, tv);
    if (mip == MipMode::None) return sample_tamed(0, min, tu, tv);
    const int last = static_cast<int>(levels.size()) - 1;
    // lambda is finite or +inf here; levels past the last clamp to the last.
    const float capped = std::min(lambda, static_cast<float>(last) + 1.0f);
    if (mip == MipMode::Nearest) {
        int d = capped <= 0.5f ? 0 : static_cast<int>(std::ceil(capped + 0.5f)) - 1;
        return sample_tamed(std::min(d, last), min, tu, tv);
    }
    const float base = std::floor(capped);
    const float frac = capped - base;
    const int d0 = std::min(static_cast<int>(base), last), d1 = std::min(d0 + 1, last);
    glm::vec4 a = sample_tamed(d0, min, tu, tv);
    // frac == 0: a * 1 + b * 0 is a exactly (texels are finite, >= 0).
    if (d1 == d0 || frac == 0.0f) return a;
    return a * (1.0f - frac) + sample_tamed(d1, min, tu, tv) * frac;
}

}  // namespace raster
