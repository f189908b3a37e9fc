// Texture::sample on 8 lanes at once (AVX2), for the span kernels.
//
// The contract is byte identity with the scalar sampler in core/texture.h,
// which stays the readable definition: every lane goes through the same IEEE
// operations in the same order (add, sub, mul, div, floor, ceil, min and
// compares are exact per lane, and the build has no FMA contraction), the
// sRGB decode is a gather from the same 256-entry table, and the level of
// detail's log2 is lod_log2's operations on 8 lanes (lod_log2_8). tests/test_texture.cpp checks
// sample8 against Texture::sample bit for bit on random inputs.
//
// Texels are fetched with gathers masked by the live lanes, so a lane that
// failed the depth test (or lies past the span) never reads memory; the
// addresses of live lanes are clamped into the level (see wrap8) and laid
// out by texel_row / texel_column (row8 / column8), as the scalar sampler's.
#pragma once

#if defined(__AVX2__)
#include <immintrin.h>

#include <array>
#include <cmath>
#include <cstddef>

#include "core/texture.h"

namespace raster {

// Eight samples, lane by lane (alpha linear).
struct Texel8 {
    __m256 r, g, b, a;
};

// N textures sampled as one: they share a sampling geometry (same_sampling:
// sides, wrap modes, filters, mip mode, hence the same levels), so their
// texels lie at the same addresses from each texture's own store and take
// the same weights. N = 2 is DamagedHelmet's base colour and emissive maps.
template <int N>
using Texels8 = std::array<Texel8, N>;

namespace texture_simd {

RASTER_ALWAYS_INLINE __m256 select(__m256i mask, __m256 yes, __m256 no) { return _mm256_blendv_ps(no, yes, _mm256_castsi256_ps(mask)); }
RASTER_ALWAYS_INLINE __m256i select(__m256i mask, __m256i yes, __m256i no) { return _mm256_blendv_epi8(no, yes, mask); }
RASTER_ALWAYS_INLINE __m256i as_mask(__m256 compare) { return _mm256_castps_si256(compare); }
RASTER_ALWAYS_INLINE unsigned lanes_of(__m256i mask) { return static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(mask))); }
RASTER_ALWAYS_INLINE Texel8 select(__m256i mask, const Texel8& yes, const Texel8& no) {
    return {select(mask, yes.r, no.r), select(mask, yes.g, no.g), select(mask, yes.b, no.b), select(mask, yes.a, no.a)};
}

// texture_detail::tame on 8 lanes.
RASTER_ALWAYS_INLINE __m256 tame8(__m256 t, Wrap mode) {
    const __m256i nan = as_mask(_mm256_cmp_ps(t, t, _CMP_UNORD_Q));
    __m256 tamed;
    if (mode == Wrap::ClampToEdge) {
        tamed = select(as_mask(_mm256_cmp_ps(t, _mm256_set1_ps(2.0f), _CMP_GT_OQ)), _mm256_set1_ps(2.0f), t);
        tamed = select(as_mask(_mm256_cmp_ps(t, _mm256_set1_ps(-1.0f), _CMP_LT_OQ)), _mm256_set1_ps(-1.0f), tamed);
    } else {
        const __m256 magnitude = _mm256_andnot_ps(_mm256_set1_ps(-0.0f), t);
        const __m256i infinite = as_mask(_mm256_cmp_ps(magnitude, _mm256_set1_ps(INFINITY), _CMP_EQ_OQ));
        const __m256 periods = _mm256_floor_ps(_mm256_mul_ps(t, _mm256_set1_ps(0.5f)));
        tamed = select(infinite, _mm256_setzero_ps(), _mm256_sub_ps(t, _mm256_mul_ps(periods, _mm256_set1_ps(2.0f))));
    }
    return select(nan, _mm256_setzero_ps(), tamed);
}

// A texel coordinate into [0, n) by the wrap mode, for tamed coordinates:
// then i lies in [-1, 2n] (repeat, mirrored: tamed t is in [0, 2], so
// t * n is in [0, 2n]) or [-n - 1, 2n] (clamp), where wrap_index's compare
// chain and wrap_index_pow2's masks both give SPEC.md's modulo, i.e. the
// same index. The final clamp keeps every address inside the level
// whatever i is (the gathers rely on it).
RASTER_ALWAYS_INLINE __m256i wrap8(__m256i i, __m256i n, Wrap mode) {
    const __m256i zero = _mm256_setzero_si256(), one = _mm256_set1_epi32(1);
    if (mode == Wrap::Repeat) {
        i = select(_mm256_cmpgt_epi32(zero, i), _mm256_add_epi32(i, n), i);
        i = select(_mm256_cmpgt_epi32(n, i), i, _mm256_sub_epi32(i, n));
        i = select(_mm256_cmpgt_epi32(n, i), i, _mm256_sub_epi32(i, n));
    } else if (mode == Wrap::MirroredRepeat) {
        const __m256i period = _mm256_add_epi32(n, n);
        i = select(_mm256_cmpgt_epi32(zero, i), _mm256_add_epi32(i, period), i);
        i = select(_mm256_cmpgt_epi32(period, i), i, _mm256_sub_epi32(i, period));
        i = select(_mm256_cmpgt_epi32(n, i), i, _mm256_sub_epi32(_mm256_sub_epi32(period, one), i));
    }
    return _mm256_max_epi32(_mm256_min_epi32(i, _mm256_sub_epi32(n, one)), zero);
}

// texture_detail::decode on 8 packed texels.
RASTER_ALWAYS_INLINE Texel8 decode8(__m256i c) {
    const float* table = kSrgbToLinear.data();
    const __m256i byte = _mm256_set1_epi32(0xff);
    return {_mm256_i32gather_ps(table, _mm256_and_si256(c, byte), 4),
            _mm256_i32gather_ps(table, _mm256_and_si256(_mm256_srli_epi32(c, 8), byte), 4),
            _mm256_i32gather_ps(table, _mm256_and_si256(_mm256_srli_epi32(c, 16), byte), 4),
            _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_srli_epi32(c, 24)), _mm256_set1_ps(1.0f / 255.0f))};
}

// The texels at index `at` (from the level's first texel) for the lanes of
// `mask`; the other lanes get 0 and read nothing.
RASTER_ALWAYS_INLINE __m256i fetch8(const uint32_t* texels, __m256i at, __m256i mask) {
    return _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), reinterpret_cast<const int*>(texels), at, mask, 4);
}

// Whether the live lanes of `mask` (non-empty) read one texel value in
// every vector of `c` (then `value` holds it): a uniform region, e.g. most
// of DamagedHelmet's emissive map (black) and flat parts of base colour maps.
template <int N>
RASTER_ALWAYS_INLINE bool one_value(const __m256i (&c)[N], __m256i mask, uint32_t& value) {
    const __m256i first = _mm256_permutevar8x32_epi32(c[0], _mm256_set1_epi32(__builtin_ctz(lanes_of(mask))));
    __m256i same = _mm256_cmpeq_epi32(c[0], first);
    for (int k = 1; k < N; ++k) same = _mm256_and_si256(same, _mm256_cmpeq_epi32(c[k], first));
    value = static_cast<uint32_t>(_mm256_cvtsi256_si32(first));
    return lanes_of(_mm256_or_si256(same, _mm256_xor_si256(mask, _mm256_set1_epi32(-1)))) == 0xffu;
}

// The N texel vectors `c` of one filter footprint (1 nearest, 4 bilinear),
// decoded for the lanes of `mask` (non-empty); the other lanes' values are
// unspecified (every caller selects them away). When one value fills the
// whole footprint, one scalar decode is broadcast instead of 3 N table
// gathers: the same table entries, so the same bits. One test per
// footprint, after all its texel gathers are issued: a test per gather put
// a branch on each gather's result between it and the next gather, which
// a misprediction serialised (DamagedHelmet: -6 % of a frame's time).
template <int N>
RASTER_ALWAYS_INLINE void decode_footprint8(const __m256i (&c)[N], __m256i mask, Texel8 (&out)[N]) {
    uint32_t value;
    if (!one_value(c, mask, value)) {
        for (int k = 0; k < N; ++k) out[k] = decode8(c[k]);
        return;
    }
    const glm::vec4 d = texture_detail::decode(value);
    for (int k = 0; k < N; ++k) out[k] = {_mm256_set1_ps(d.r), _mm256_set1_ps(d.g), _mm256_set1_ps(d.b), _mm256_set1_ps(d.a)};
}

// x * s + y * t in this order (s = 1 - t).
RASTER_ALWAYS_INLINE __m256 mix8(__m256 x, __m256 y, __m256 s, __m256 t) {
    return _mm256_add_ps(_mm256_mul_ps(x, s), _mm256_mul_ps(y, t));
}

// a * (1 - t) + b * t, glm's vec4 expression component by component.
RASTER_ALWAYS_INLINE Texel8 lerp8(const Texel8& a, const Texel8& b, __m256 t) {
    const __m256 s = _mm256_sub_ps(_mm256_set1_ps(1.0f), t);
    return {mix8(a.r, b.r, s, t), mix8(a.g, b.g, s, t), mix8(a.b, b.b, s, t), mix8(a.a, b.a, s, t)};
}

// Each lane's mip level: its sides (int and float) and first texel, for
// blocks whose live lanes want different levels (sample_levels8; when they
// all want one, sample_level8 uses the MipLevel's scalars instead).
struct Level8 {
    __m256i width, height, offset;
    __m256 width_f, height_f;
    __m256i tile_shift, tiles_per_row;
    __m256i tile_shift2, tile_mask;  // 2 tile_shift, 2^tile_shift - 1: computed once per level
};

RASTER_ALWAYS_INLINE Level8 with_tiling(Level8 l) {
    const __m256i one = _mm256_set1_epi32(1);
    l.tile_shift2 = _mm256_add_epi32(l.tile_shift, l.tile_shift);
    l.tile_mask = _mm256_sub_epi32(_mm256_sllv_epi32(one, l.tile_shift), one);
    return l;
}

// texel_row and texel_column on 8 lanes (each lane its level's tiling).
RASTER_ALWAYS_INLINE __m256i row8(const Level8& l, __m256i j) {
    const __m256i s = l.tile_shift;
    const __m256i tiles = _mm256_mullo_epi32(_mm256_srlv_epi32(j, s), l.tiles_per_row);
    return _mm256_add_epi32(_mm256_sllv_epi32(tiles, l.tile_shift2), _mm256_sllv_epi32(_mm256_and_si256(j, l.tile_mask), s));
}
RASTER_ALWAYS_INLINE __m256i column8(const Level8& l, __m256i i) {
    return _mm256_add_epi32(_mm256_sllv_epi32(_mm256_srlv_epi32(i, l.tile_shift), l.tile_shift2), _mm256_and_si256(i, l.tile_mask));
}

// The level every live lane wants, or -1 when they differ.
RASTER_ALWAYS_INLINE int one_level(__m256i level, __m256i mask) {
    const __m256i first = _mm256_permutevar8x32_epi32(level, _mm256_set1_epi32(__builtin_ctz(lanes_of(mask))));
    const __m256i same = _mm256_or_si256(_mm256_cmpeq_epi32(level, first), _mm256_xor_si256(mask, _mm256_set1_epi32(-1)));
    return lanes_of(same) == 0xffu ? _mm256_cvtsi256_si32(first) : -1;
}

// Each lane's level's constants, gathered from Texture::levels (every index in [0, last]).
RASTER_ALWAYS_INLINE Level8 levels8(const Texture& t, __m256i level) {
    // MipLevel fields as 32-bit words; `offset` (size_t, < 2^31 texels: the
    // loader's image budget) read as its low word (x86 is little-endian).
    static_assert(sizeof(MipLevel) % 4 == 0);
    const char* base = reinterpret_cast<const char*>(t.levels.data());
    const __m256i row = _mm256_mullo_epi32(level, _mm256_set1_epi32(sizeof(MipLevel) / 4));
    const __m256i width = _mm256_i32gather_epi32(reinterpret_cast<const int*>(base + offsetof(MipLevel, width)), row, 4);
    const __m256i height = _mm256_i32gather_epi32(reinterpret_cast<const int*>(base + offsetof(MipLevel, height)), row, 4);
    const __m256i offset = _mm256_i32gather_epi32(reinterpret_cast<const int*>(base + offsetof(MipLevel, offset)), row, 4);
    const __m256i shift = _mm256_i32gather_epi32(reinterpret_cast<const int*>(base + offsetof(MipLevel, tile_shift)), row, 4);
    const __m256i tiles = _mm256_i32gather_epi32(reinterpret_cast<const int*>(base + offsetof(MipLevel, tiles_per_row)), row, 4);
    return with_tiling({width, height, offset, _mm256_cvtepi32_ps(width), _mm256_cvtepi32_ps(height), shift, tiles,
                        _mm256_setzero_si256(), _mm256_setzero_si256()});
}

// A filter footprint's texels, gathered but not decoded yet: corner k of
// texture n in c[n][k] (00, 01, 10, 11 bilinear; Nearest uses c[n][0]),
// with the bilinear weights. Gathering is split from decoding so that a
// trilinear sample issues both levels' texel gathers (of all N textures)
// before the first branch on a texel value (decode_footprint8's uniform
// test): a mispredicted one then no longer waits for one level's cache
// misses before the next level's gathers even start.
template <int N>
struct Footprint8 {
    __m256i c[N][4];
    __m256 tx, ty;
    __m256i mask;  // the lanes gathered (the others read nothing, hold 0)
    Filter filter;
};

// The texels of the Nearest texel or the bilinear footprint around (x, y)
// (texel units of the level, Texture::sample_tamed's order of operations)
// for the lanes of `mask`, whatever the level's addressing: `at.column(i)`
// and `at.row(j)` give the wrapped address parts of column i and row j,
// from each of `texels`. The addresses and weights are computed once for all N.
template <int N, class Address>
RASTER_ALWAYS_INLINE Footprint8<N> gather_footprint8(const uint32_t* const (&texels)[N], const Address& at,
                                                     Filter filter, __m256 x, __m256 y, __m256i mask) {
    Footprint8<N> f;
    f.mask = mask, f.filter = filter;
    f.tx = f.ty = _mm256_setzero_ps();
    if (filter == Filter::Nearest) {
        const __m256i j = _mm256_cvttps_epi32(_mm256_floor_ps(y)), i = _mm256_cvttps_epi32(_mm256_floor_ps(x));
        const __m256i place = _mm256_add_epi32(at.row(j), at.column(i));
        for (int n = 0; n < N; ++n) {
            f.c[n][0] = fetch8(texels[n], place, mask);
            f.c[n][1] = f.c[n][2] = f.c[n][3] = _mm256_setzero_si256();  // unused
        }
        return f;
    }
    x = _mm256_sub_ps(x, _mm256_set1_ps(0.5f));
    y = _mm256_sub_ps(y, _mm256_set1_ps(0.5f));
    const __m256 fx = _mm256_floor_ps(x), fy = _mm256_floor_ps(y);
    const __m256i ix = _mm256_cvttps_epi32(fx), iy = _mm256_cvttps_epi32(fy);
    f.tx = _mm256_sub_ps(x, fx), f.ty = _mm256_sub_ps(y, fy);
    const __m256i one = _mm256_set1_epi32(1);
    const __m256i i0 = at.column(ix), i1 = at.column(_mm256_add_epi32(ix, one));
    const __m256i row0 = at.row(iy), row1 = at.row(_mm256_add_epi32(iy, one));
    const __m256i p00 = _mm256_add_epi32(row0, i0), p01 = _mm256_add_epi32(row0, i1);
    const __m256i p10 = _mm256_add_epi32(row1, i0), p11 = _mm256_add_epi32(row1, i1);
    for (int n = 0; n < N; ++n) {
        f.c[n][0] = fetch8(texels[n], p00, mask), f.c[n][1] = fetch8(texels[n], p01, mask);
        f.c[n][2] = fetch8(texels[n], p10, mask), f.c[n][3] = fetch8(texels[n], p11, mask);
    }
    return f;
}

// A gathered footprint decoded and filtered: the Nearest texel or the
// bilinear blend, for each of the N textures.
template <int N>
RASTER_ALWAYS_INLINE Texels8<N> filter_footprint8(const Footprint8<N>& f) {
    Texels8<N> out;
    for (int n = 0; n < N; ++n) {
        if (f.filter == Filter::Nearest) {
            const __m256i c[1] = {f.c[n][0]};
            Texel8 d[1];
            decode_footprint8(c, f.mask, d);
            out[n] = d[0];
            continue;
        }
        Texel8 d[4];
        decode_footprint8(f.c[n], f.mask, d);
        out[n] = lerp8(lerp8(d[0], d[1], f.tx), lerp8(d[2], d[3], f.tx), f.ty);
    }
    return out;
}

// gather_footprint8 then filter_footprint8.
template <int N, class Address>
RASTER_ALWAYS_INLINE Texels8<N> filter8(const uint32_t* const (&texels)[N], const Address& at, Filter filter, __m256 x,
                                        __m256 y, __m256i mask) {
    return filter_footprint8<N>(gather_footprint8<N>(texels, at, filter, x, y, mask));
}

// Addresses with each lane at its own level (the general case: per-lane
// sides, wrap compare chains, variable tile shifts), from the first texel
// of the whole chain.
struct LanesAddress {
    const Texture& t;
    const Level8& l;
    RASTER_ALWAYS_INLINE __m256i column(__m256i i) const { return column8(l, wrap8(i, l.width, t.wrap_s)); }
    RASTER_ALWAYS_INLINE __m256i row(__m256i j) const { return _mm256_add_epi32(l.offset, row8(l, wrap8(j, l.height, t.wrap_t))); }
};

// Texture::sample_tamed on 8 lanes, each lane at its own level, one
// filter, for the lanes of `mask` (non-empty), for the N textures of `t`
// (one sampling geometry: t[0]'s levels are every one's). Out of line:
// inlined at each of sample8's call sites beside the one-level path, it
// made GCC inline less elsewhere in the span kernels (+50 M Ir a helmet frame).
template <int N>
[[gnu::noinline]] Texels8<N> sample_levels8(const Texture* const (&t)[N], __m256i level, Filter filter, __m256 tu,
                                            __m256 tv, __m256i mask) {
    const Level8 l = levels8(*t[0], level);
    const uint32_t* texels[N];
    for (int n = 0; n < N; ++n) texels[n] = t[n]->texels.data();
    return filter8<N>(texels, LanesAddress{*t[0], l}, filter, _mm256_mul_ps(tu, l.width_f), _mm256_mul_ps(tv, l.height_f),
                      mask);
}

// The common case, every live lane at one level `l`: its constants are
// scalars, so the wrap of a power-of-two side is wrap_index_pow2's masks
// (valid for every int, no clamp) instead of wrap8's compare chain, and the
// address has compile-time tile shifts, with a shift instead of the
// multiply by the row length when that is a power of two. The same
// integers as the general path, so the same texels.
RASTER_ALWAYS_INLINE __m256i wrap_side8(__m256i i, int n, bool pow2, Wrap mode) {
    if (!pow2 || mode == Wrap::ClampToEdge) return wrap8(i, _mm256_set1_epi32(n), mode);
    if (mode == Wrap::Repeat) return _mm256_and_si256(i, _mm256_set1_epi32(n - 1));
    const __m256i m = _mm256_and_si256(i, _mm256_set1_epi32(2 * n - 1));  // mirrored repeat: period 2n
    return select(_mm256_cmpgt_epi32(_mm256_set1_epi32(n), m), m, _mm256_sub_epi32(_mm256_set1_epi32(2 * n - 1), m));
}

// `x` times `factor` (> 0), as a shift when `factor` is a power of two.
RASTER_ALWAYS_INLINE __m256i times8(__m256i x, int factor) {
    if ((factor & (factor - 1)) == 0) return _mm256_sll_epi32(x, _mm_cvtsi32_si128(__builtin_ctz(static_cast<unsigned>(factor))));
    return _mm256_mullo_epi32(x, _mm256_set1_epi32(factor));
}

// texel_row and texel_column for one level on 8 lanes, tile_shift = 2 or 0.
RASTER_ALWAYS_INLINE __m256i level_row8(const MipLevel& l, __m256i j) {
    if (l.tile_shift == 0) return times8(j, l.width);
    static_assert(MipLevel::kTileShift == 2);
    const __m256i tile_row = times8(_mm256_srli_epi32(j, 2), l.tiles_per_row);
    return _mm256_add_epi32(_mm256_slli_epi32(tile_row, 4), _mm256_slli_epi32(_mm256_and_si256(j, _mm256_set1_epi32(3)), 2));
}
RASTER_ALWAYS_INLINE __m256i level_column8(const MipLevel& l, __m256i i) {
    if (l.tile_shift == 0) return i;
    return _mm256_add_epi32(_mm256_slli_epi32(_mm256_srli_epi32(i, 2), 4), _mm256_and_si256(i, _mm256_set1_epi32(3)));
}

// The address parts of texel column i and row j of level `l`, wrapped.
RASTER_ALWAYS_INLINE __m256i wrapped_column8(const Texture& t, const MipLevel& l, __m256i i) {
    return level_column8(l, wrap_side8(i, l.width, l.pow2_w, t.wrap_s));
}
RASTER_ALWAYS_INLINE __m256i wrapped_row8(const Texture& t, const MipLevel& l, __m256i j) {
    return level_row8(l, wrap_side8(j, l.height, l.pow2_h, t.wrap_t));
}

// Addresses with every live lane at level `l`, from the level's first texel.
struct LevelAddress {
    const Texture& t;
    const MipLevel& l;
    RASTER_ALWAYS_INLINE __m256i column(__m256i i) const { return wrapped_column8(t, l, i); }
    RASTER_ALWAYS_INLINE __m256i row(__m256i j) const { return wrapped_row8(t, l, j); }
};

// sample_levels8's footprint with every live lane at level `l` (of t[0]'s chain), gathered.
template <int N>
RASTER_ALWAYS_INLINE Footprint8<N> gather_level8(const Texture* const (&t)[N], const MipLevel& l, Filter filter,
                                                 __m256 tu, __m256 tv, __m256i mask) {
    const uint32_t* texels[N];
    for (int n = 0; n < N; ++n) texels[n] = t[n]->texels.data() + l.offset;
    return gather_footprint8<N>(texels, LevelAddress{*t[0], l}, filter, _mm256_mul_ps(tu, _mm256_set1_ps(l.width_f)),
                                _mm256_mul_ps(tv, _mm256_set1_ps(l.height_f)), mask);
}

// sample_levels8 with every live lane at level `l`.
template <int N>
RASTER_ALWAYS_INLINE Texels8<N> sample_level8(const Texture* const (&t)[N], const MipLevel& l, Filter filter, __m256 tu,
                                              __m256 tv, __m256i mask) {
    return filter_footprint8<N>(gather_level8<N>(t, l, filter, tu, tv, mask));
}

template <int N>
RASTER_ALWAYS_INLINE Texels8<N> select(__m256i mask, const Texels8<N>& yes, const Texels8<N>& no) {
    Texels8<N> out;
    for (int n = 0; n < N; ++n) out[n] = select(mask, yes[n], no[n]);
    return out;
}

// Texture::sample_tamed on 8 lanes, each lane at its own level, one filter,
// for the lanes of `mask` (non-empty).
template <int N>
RASTER_ALWAYS_INLINE Texels8<N> sample_tamed8(const Texture* const (&t)[N], __m256i level, Filter filter, __m256 tu,
                                              __m256 tv, __m256i mask) {
    const int first = one_level(level, mask);
    if (first >= 0) return sample_level8<N>(t, t[0]->levels[static_cast<size_t>(first)], filter, tu, tv, mask);
    return sample_levels8<N>(t, level, filter, tu, tv, mask);
}

// One level per lane with the lane's filter: `mag` for the lanes of
// `magnified`, `min` for the others (both only within `mask`).
template <int N>
RASTER_ALWAYS_INLINE Texels8<N> sample_filtered8(const Texture* const (&t)[N], __m256i level, __m256i magnified,
                                                 __m256 tu, __m256 tv, __m256i mask) {
    const Texture& s = *t[0];
    if (s.mag == s.min) return sample_tamed8<N>(t, level, s.min, tu, tv, mask);
    // Two filters: one call site for both (a loop GCC keeps rolled), since
    // each inlined copy of sample_tamed8 is large and more of them made GCC
    // inline less elsewhere in the span kernels.
    Texels8<N> out;
    for (int n = 0; n < N; ++n) out[n] = {_mm256_setzero_ps(), _mm256_setzero_ps(), _mm256_setzero_ps(), _mm256_setzero_ps()};
    for (int pass = 0; pass < 2; ++pass) {
        const __m256i lanes = pass == 0 ? _mm256_and_si256(mask, magnified) : _mm256_andnot_si256(magnified, mask);
        if (lanes_of(lanes)) out = select<N>(lanes, sample_tamed8<N>(t, level, pass == 0 ? s.mag : s.min, tu, tv, lanes), out);
    }
    return out;
}

}  // namespace texture_simd

namespace texture_simd {
// texture_detail::log2_reduced on 4 lanes of double.
RASTER_ALWAYS_INLINE __m256d log2_reduced4(__m256d m) {
    const __m256d one = _mm256_set1_pd(1.0);
    const __m256d s = _mm256_div_pd(_mm256_sub_pd(m, one), _mm256_add_pd(m, one)), s2 = _mm256_mul_pd(s, s);
    __m256d p = _mm256_set1_pd(texture_detail::kLog2Series[5]);
    for (int k = 4; k >= 0; --k) p = _mm256_add_pd(_mm256_mul_pd(p, s2), _mm256_set1_pd(texture_detail::kLog2Series[k]));
    return _mm256_mul_pd(s, p);
}

// e + log2_reduced(m) on 4 lanes, rounded to float.
RASTER_ALWAYS_INLINE __m128 log2_wide4(__m128i e, __m128 m) {
    return _mm256_cvtpd_ps(_mm256_add_pd(_mm256_cvtepi32_pd(e), log2_reduced4(_mm256_cvtps_pd(m))));
}
}  // namespace texture_simd

// lod_log2 on 8 lanes: the same operations (texture_detail::log2_wide), the
// double part on two halves of 4 lanes.
RASTER_ALWAYS_INLINE __m256 lod_log2_8(__m256 x) {
    using namespace texture_simd;
    const __m256i subnormal = as_mask(_mm256_cmp_ps(x, _mm256_set1_ps(texture_detail::kMinNormal), _CMP_LT_OQ));
    const __m256 normal = select(subnormal, _mm256_mul_ps(x, _mm256_set1_ps(0x1p23f)), x);
    const __m256i bits = _mm256_castps_si256(normal);
    const __m256i e = _mm256_srai_epi32(_mm256_sub_epi32(bits, _mm256_set1_epi32(texture_detail::kSqrtHalfBits)), 23);
    const __m256 m = _mm256_castsi256_ps(_mm256_sub_epi32(bits, _mm256_slli_epi32(e, 23)));
    const __m256i exponent = _mm256_sub_epi32(e, _mm256_and_si256(subnormal, _mm256_set1_epi32(23)));
    __m256 log2 = _mm256_set_m128(log2_wide4(_mm256_extracti128_si256(exponent, 1), _mm256_extractf128_ps(m, 1)),
                                  log2_wide4(_mm256_castsi256_si128(exponent), _mm256_castps256_ps128(m)));
    log2 = select(as_mask(_mm256_cmp_ps(x, _mm256_set1_ps(INFINITY), _CMP_EQ_OQ)), _mm256_set1_ps(INFINITY), log2);
    log2 = select(as_mask(_mm256_cmp_ps(x, _mm256_setzero_ps(), _CMP_NGT_UQ)), _mm256_set1_ps(NAN), log2);
    return select(as_mask(_mm256_cmp_ps(x, _mm256_setzero_ps(), _CMP_EQ_OQ)), _mm256_set1_ps(-INFINITY), log2);
}

// level_of_detail's rho2 = max(lx, ly) on 8 lanes.
RASTER_ALWAYS_INLINE __m256 rho2_8(__m256 du_dx, __m256 dv_dx, __m256 du_dy, __m256 dv_dy) {
    const __m256 lx = _mm256_add_ps(_mm256_mul_ps(du_dx, du_dx), _mm256_mul_ps(dv_dx, dv_dx));
    const __m256 ly = _mm256_add_ps(_mm256_mul_ps(du_dy, du_dy), _mm256_mul_ps(dv_dy, dv_dy));
    return texture_simd::select(texture_simd::as_mask(_mm256_cmp_ps(lx, ly, _CMP_GT_OQ)), lx, ly);
}

// The level of detail of 8 lanes: level_of_detail's expression on 8 lanes
// (lod_log2_8 gives lod_log2's bits). Dead lanes get 0.
RASTER_ALWAYS_INLINE __m256 level_of_detail8(__m256 du_dx, __m256 dv_dx, __m256 du_dy, __m256 dv_dy, __m256i live) {
    const __m256 lambda = _mm256_mul_ps(_mm256_set1_ps(0.5f), lod_log2_8(rho2_8(du_dx, dv_dx, du_dy, dv_dy)));
    return texture_simd::select(live, lambda, _mm256_setzero_ps());
}

// The level of detail as sample8 needs it: level_of_detail8's, except 0 on
// every lane when no live lane is minified, where sample8 reads lambda
// only through `lambda > 0` (false for all), so it samples the same bits
// without the log2 (two double divisions per 8 lanes). Minified <=>
// rho2 > 1: lod_log2(x) is 0 for x = 1, below 0 for x < 1, NaN for NaN,
// and for x > 1 at least log2(1 + 2^-23) ~ 1.7e-7 (+inf for +inf), which
// neither rounding to float nor the 0.5 x takes to 0.
RASTER_ALWAYS_INLINE __m256 sampling_lod8(__m256 du_dx, __m256 dv_dx, __m256 du_dy, __m256 dv_dy, __m256i live) {
    const __m256 rho2 = rho2_8(du_dx, dv_dx, du_dy, dv_dy);
    const __m256 minified = _mm256_cmp_ps(rho2, _mm256_set1_ps(1.0f), _CMP_GT_OQ);
    if (_mm256_testz_si256(_mm256_castps_si256(minified), live)) return _mm256_setzero_ps();
    return texture_simd::select(live, _mm256_mul_ps(_mm256_set1_ps(0.5f), lod_log2_8(rho2)), _mm256_setzero_ps());
}

// Whether textures a and b sample alike (sample8N): the same sides (so
// the same levels and layout, MipLevel::of over the same chain), wrap
// modes, filters and mip mode, and both non-empty.
inline bool same_sampling(const Texture& a, const Texture& b) {
    return !a.levels.empty() && a.width == b.width && a.height == b.height && a.levels.size() == b.levels.size() &&
           a.texels.size() == b.texels.size() && a.wrap_s == b.wrap_s && a.wrap_t == b.wrap_t && a.mag == b.mag &&
           a.min == b.min && a.mip == b.mip;
}

namespace texture_simd {
// The first level's samples `a`, blended with the second level's `b` by
// frac on the lanes of `blend` (Texture::sample's last line).
template <int N>
RASTER_ALWAYS_INLINE Texels8<N> blend_levels8(const Texels8<N>& a, const Texels8<N>& b, __m256 frac, __m256i blend) {
    Texels8<N> out;
    for (int n = 0; n < N; ++n) out[n] = select(blend, lerp8(a[n], b[n], frac), a[n]);
    return out;
}

// sample8N's general case: live lanes at different levels of one mip
// level (d0, or d1 for the lanes of `blend`), or magnified and minified
// lanes with different filters. Out of line: rarer than the one-level
// case, and inlined beside it it made GCC inline less in the span kernels.
template <int N>
[[gnu::noinline]] Texels8<N> sample_mixed8(const Texture* const (&t)[N], __m256i d0, __m256i d1, __m256 frac,
                                           __m256i magnified, __m256i blend, __m256 tu, __m256 tv, __m256i live) {
    const Texels8<N> a = sample_filtered8<N>(t, d0, magnified, tu, tv, live);
    if (lanes_of(blend) == 0) return a;
    return blend_levels8<N>(a, sample_tamed8<N>(t, d1, t[0]->min, tu, tv, blend), frac, blend);
}
}  // namespace texture_simd

// A block's level of detail as the span kernels compute it: lambda =
// sampling_lod8 of derivatives whose rho2_8 is rho2 (both on every lane).
struct Lod8 {
    __m256 lambda, rho2;
};

// MipMode::Linear's two levels from rho2's bits instead of lambda, so that
// the texel gathers need not wait for lambda's log2 (a chain of ~90 cycles:
// the double division and series of lod_log2_8), which only the blend
// weight frac then waits for. For rho2 > 1 with exponent E and a mantissa
// at least 2^-10 away from 1 and from 2, log2(rho2) lies in (E + 0.0014,
// E + 1 - 0.0014), lod_log2 is within 0.501 ulp of it (< 2^-17 below 128,
// and a float rho2 < 2^128), so L = lod_log2(rho2) is in (E, E + 1),
// lambda = L / 2 is not an integer and floor(lambda) = E >> 1: d0 =
// min(E >> 1, last), and frac != 0 wherever d0 < last (lambda < last + 1,
// so capped = lambda). False (use lambda) when a minified lane is nearer
// a power of two (or is +inf: mantissa 0).
RASTER_ALWAYS_INLINE bool levels_from_rho2(__m256 rho2, __m256i minified, __m256i last8, __m256i& d0, __m256i& d1,
                                           __m256i& blend) {
    const __m256i bits = _mm256_castps_si256(rho2);
    const __m256i mantissa = _mm256_and_si256(bits, _mm256_set1_epi32(0x7fffff));
    constexpr int kMargin = 1 << 13;  // 2^-10 of the mantissa's 2^23
    const __m256i near_pow2 = _mm256_or_si256(_mm256_cmpgt_epi32(_mm256_set1_epi32(kMargin), mantissa),
                                              _mm256_cmpgt_epi32(mantissa, _mm256_set1_epi32((1 << 23) - kMargin)));
    if (!_mm256_testz_si256(near_pow2, minified)) return false;
    const __m256i e = _mm256_sub_epi32(_mm256_srli_epi32(bits, 23), _mm256_set1_epi32(127));  // >= 0: rho2 > 1
    d0 = _mm256_and_si256(minified, _mm256_min_epi32(_mm256_srai_epi32(e, 1), last8));
    d1 = _mm256_min_epi32(_mm256_add_epi32(d0, _mm256_set1_epi32(1)), last8);
    blend = _mm256_andnot_si256(_mm256_cmpeq_epi32(d1, d0), minified);
    return true;
}

// Texture::sample(u, v, lambda) for the lanes of `live` (all bits of a
// lane set or clear), for each of the N textures of `t`, which sample
// alike (same_sampling with t[0]); the other lanes get white and read no texel.
// The common case (one filter, and one level per mip level, for all live
// lanes) gathers the texels of both trilinear levels before decoding either.
// FromRho2: `rho2` is the rho2 whose sampling_lod8 `lambda` is (Lod8),
// and the levels come from it where they can (levels_from_rho2).
template <int N, bool FromRho2>
RASTER_ALWAYS_INLINE Texels8<N> sample8N_lod(const Texture* const (&t)[N], __m256 u, __m256 v, __m256 lambda,
                                             __m256 rho2, __m256i live) {
    using namespace texture_simd;
    const Texture& s = *t[0];
    const __m256 one = _mm256_set1_ps(1.0f);
    Texels8<N> white;
    for (int n = 0; n < N; ++n) white[n] = {one, one, one, one};
    if (s.levels.empty() || lanes_of(live) == 0) return white;
    const __m256 tu = tame8(u, s.wrap_s), tv = tame8(v, s.wrap_t);
    // Minified lanes (lambda > 0, never NaN) get their level; the others
    // level 0 with magFilter.
    // (lambda > 0 <=> rho2 > 1: see sampling_lod8.)
    const __m256i minified = _mm256_and_si256(
        live, as_mask(FromRho2 ? _mm256_cmp_ps(rho2, one, _CMP_GT_OQ) : _mm256_cmp_ps(lambda, _mm256_setzero_ps(), _CMP_GT_OQ)));
    const __m256i magnified = _mm256_andnot_si256(minified, live);
    // Each lane's level d0 and, for the lanes of `blend` (a second level
    // with a non-zero weight: MipMode::Linear only), d1 weighted by frac;
    // when no lane is minified, level 0 with magFilter.
    __m256i d0 = _mm256_setzero_si256(), d1 = d0, blend = d0;
    __m256 frac = _mm256_setzero_ps();
    int level_a = 0, level_b = 0;
    Filter filter_a = s.mag;
    if (lanes_of(minified) != 0) {
        const int last = static_cast<int>(s.levels.size()) - 1;
        const __m256i last8 = _mm256_set1_epi32(last);
        const __m256 capped = _mm256_min_ps(_mm256_set1_ps(static_cast<float>(last) + 1.0f), lambda);
        if (s.mip == MipMode::Nearest) {
            const __m256i high = as_mask(_mm256_cmp_ps(capped, _mm256_set1_ps(0.5f), _CMP_GT_OQ));
            const __m256i d = _mm256_sub_epi32(
                _mm256_cvttps_epi32(_mm256_ceil_ps(_mm256_add_ps(capped, _mm256_set1_ps(0.5f)))), _mm256_set1_epi32(1));
            d0 = _mm256_and_si256(minified, _mm256_and_si256(high, _mm256_min_epi32(d, last8)));
        } else if (s.mip == MipMode::Linear) {
            const __m256 base = _mm256_floor_ps(capped);
            frac = _mm256_sub_ps(capped, base);
            if (!FromRho2 || !levels_from_rho2(rho2, minified, last8, d0, d1, blend)) {
                d0 = _mm256_and_si256(minified, _mm256_min_epi32(_mm256_cvttps_epi32(base), last8));
                d1 = _mm256_min_epi32(_mm256_add_epi32(d0, _mm256_set1_epi32(1)), last8);
                blend = _mm256_andnot_si256(
                    _mm256_or_si256(_mm256_cmpeq_epi32(d1, d0), as_mask(_mm256_cmp_ps(frac, _mm256_setzero_ps(), _CMP_EQ_OQ))),
                    minified);
            }
        }
        level_a = one_level(d0, live);
        level_b = lanes_of(blend) != 0 ? one_level(d1, blend) : 0;
        // The common case (one level, one filter for the live lanes) goes on inline.
        if (level_a < 0 || level_b < 0 || (s.mag != s.min && lanes_of(magnified) != 0))
            return select<N>(live, sample_mixed8<N>(t, d0, d1, frac, magnified, blend, tu, tv, live), white);
        filter_a = s.min;  // = s.mag where a lane is magnified
    }
    const bool two_levels = lanes_of(blend) != 0;
    const Footprint8<N> fa = gather_level8<N>(t, s.levels[static_cast<size_t>(level_a)], filter_a, tu, tv, live);
    if (!two_levels) return select<N>(live, filter_footprint8<N>(fa), white);
    const Footprint8<N> fb = gather_level8<N>(t, s.levels[static_cast<size_t>(level_b)], s.min, tu, tv, blend);
    const Texels8<N> a = filter_footprint8<N>(fa);
    return select<N>(live, blend_levels8<N>(a, filter_footprint8<N>(fb), frac, blend), white);
}

// sample8N_lod from lambda alone, or from a Lod8.
template <int N>
RASTER_ALWAYS_INLINE Texels8<N> sample8N(const Texture* const (&t)[N], __m256 u, __m256 v, __m256 lambda, __m256i live) {
    return sample8N_lod<N, false>(t, u, v, lambda, _mm256_setzero_ps(), live);
}
template <int N>
RASTER_ALWAYS_INLINE Texels8<N> sample8N(const Texture* const (&t)[N], __m256 u, __m256 v, Lod8 lod, __m256i live) {
    return sample8N_lod<N, true>(t, u, v, lod.lambda, lod.rho2, live);
}

// Texture::sample(u, v, lambda) for the lanes of `live` (all bits of a
// lane set or clear); the other lanes get white and read no texel.
template <class Lod>
RASTER_ALWAYS_INLINE Texel8 sample8(const Texture& t, __m256 u, __m256 v, Lod lambda, __m256i live) {
    const Texture* const one[1] = {&t};
    return sample8N<1>(one, u, v, lambda, live)[0];
}

}  // namespace raster

#endif  // __AVX2__
