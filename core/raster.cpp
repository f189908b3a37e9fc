#include "core/raster.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <numbers>
#include <type_traits>

#include "core/lighting.h"

#if defined(__AVX__) || defined(__SSE4_1__)
#include <immintrin.h>
#endif

#include "core/texture_simd.h"

namespace raster {

namespace {

// out[k] = base[k] + s * slope[k] for the first N attributes: the lab's
// Interpolate step, used for a row end (from an edge's top vertex) and a
// packed pixel (from its row's start). __restrict tells the compiler that
// `out` overlaps neither input, so the fixed-count loop becomes whole vector
// operations; without it GCC 12 emits N scalar multiply-adds (it cannot rule
// out that a row's attributes alias the edge's). Element-wise, so the same bits.
template <int N>
[[gnu::always_inline]] inline void interpolate(float* __restrict out, const float* __restrict base, float s,
                                               const float* __restrict slope) {
    for (int k = 0; k < N; ++k) out[k] = base[k] + s * slope[k];
}

// An edge from its upper endpoint `top` (vertices are sorted by (y, x), so
// the order is fixed whichever triangle the edge belongs to). The lab's
// Interpolate, evaluated at a row: value(yc) = value(top) + (yc - top.y) * slope.
struct Edge {
    const ScreenVertex* top;
    float inv_dy, dxdy;
    float dady[kMaxAttribs];

    void init(const ScreenVertex& t, const ScreenVertex& bottom) {
        top = &t;
        inv_dy = 1.0f / (bottom.y - t.y);
        dxdy = (bottom.x - t.x) * inv_dy;
    }
    // The attribute slopes, needed only once a row turns out to cover a pixel:
    // the first N, a fixed trip count (straight-line vector code).
    template <int N>
    void init_attribs(const ScreenVertex& bottom) {
        for (int k = 0; k < N; ++k) dady[k] = (bottom.a[k] - top->a[k]) * inv_dy;
    }
    float x_at(float yc) const { return top->x + (yc - top->y) * dxdy; }
    template <int N>
    void attribs_at(float yc, float* out) const {
        interpolate<N>(out, top->a, yc - top->y, dady);
    }
};

// Pixels whose centre lies in [xl, xr), inside [lo, hi). Empty (first >=
// end) also when an edge was degenerate enough to give NaN.
[[gnu::always_inline]] inline void span_pixels(float xl, float xr, int lo, int hi, int32_t& first, int32_t& end) {
    float a = std::ceil(xl - 0.5f), b = std::ceil(xr - 0.5f);
    if (!(a < b)) {
        first = end = 0;
        return;
    }
    float flo = static_cast<float>(lo), fhi = static_cast<float>(hi);
    first = static_cast<int32_t>(a > flo ? (a < fhi ? a : fhi) : flo);
    end = static_cast<int32_t>(b < fhi ? (b > flo ? b : flo) : fhi);
}

}  // namespace

namespace {

// The three edges of a triangle, for the rows [j0, j1).
struct TriangleEdges {
    Edge longest, upper, lower;

    [[gnu::always_inline]] TriangleEdges(const ScreenTriangle& tri, int j0, int j1) {
        const ScreenVertex &v0 = tri.v[0], &v1 = tri.v[1], &v2 = tri.v[2];
#if defined(__SSE4_1__)
        if (j1 - j0 > 1) {  // a single row needs two edges: fewer instructions alone
            init_all(v0, v1, v2);
            return;
        }
#endif
        longest.init(v0, v2);
        if (has_upper(tri, j0)) upper.init(v0, v1);
        if (has_lower(tri, j1)) lower.init(v1, v2);
    }
    // Whether any of the rows [j0, j1) is on the upper short edge (the first
    // row's centre is above v1), and any on the lower.
    static bool has_upper(const ScreenTriangle& tri, int j0) { return static_cast<float>(j0) + 0.5f < tri.v[1].y; }
    static bool has_lower(const ScreenTriangle& tri, int j1) { return static_cast<float>(j1 - 1) + 0.5f >= tri.v[1].y; }
#if defined(__SSE4_1__)
    // Edge::init of all three edges in one 4-lane division (lane by lane the
    // same expressions, so the same bits): one division's latency instead of
    // up to three, and every edge set, as row_extents_lanes picks per row.
    [[gnu::always_inline]] void init_all(const ScreenVertex& v0, const ScreenVertex& v1, const ScreenVertex& v2) {
        longest.top = upper.top = &v0;
        lower.top = &v1;
        // The differences as (x, y) pairs straight from the vertices' first
        // 8 bytes (fewer shuffles than lanes of x and of y): longest v2 - v0
        // and upper v1 - v0 in one subtraction, lower v2 - v1 in another;
        // then dx and dy in lanes (longest, upper, lower, lower again).
        static_assert(offsetof(ScreenVertex, y) == offsetof(ScreenVertex, x) + 4, "x, y load as one pair");
        auto xy = [](const ScreenVertex& v) {  // (x, y, 0, 0); an unaligned, may_alias load
            return _mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(&v.x)));
        };
        const __m128 p0 = xy(v0), p1 = xy(v1), p2 = xy(v2);
        const __m128 d01 = _mm_sub_ps(_mm_movelh_ps(p2, p1), _mm_movelh_ps(p0, p0));  // longest, upper
        const __m128 d2 = _mm_sub_ps(p2, p1);                                          // lower
        const __m128 dx = _mm_shuffle_ps(d01, d2, _MM_SHUFFLE(0, 0, 2, 0));
        const __m128 dy = _mm_shuffle_ps(d01, d2, _MM_SHUFFLE(1, 1, 3, 1));
        const __m128 inv_dy = _mm_div_ps(_mm_set1_ps(1.0f), dy);
        const __m128 dxdy = _mm_mul_ps(dx, inv_dy);
        alignas(16) float inv[4], slope[4];
        _mm_store_ps(inv, inv_dy), _mm_store_ps(slope, dxdy);
        longest.inv_dy = inv[0], upper.inv_dy = inv[1], lower.inv_dy = inv[2];
        longest.dxdy = slope[0], upper.dxdy = slope[1], lower.dxdy = slope[2];
    }
#endif
    const Edge& shorter(float yc, const ScreenTriangle& tri) const { return yc < tri.v[1].y ? upper : lower; }
};

// The left and right x of rows [j0, j1) and the pixels each covers inside
// [lo, hi). True when any row covers a pixel.
[[gnu::always_inline]] inline bool row_extents(const ScreenTriangle& tri, const TriangleEdges& e, int j0, int j1, int lo, int hi,
                 RowSpan* rows) {
    bool any = false;
    for (int j = j0; j < j1; ++j) {
        float yc = static_cast<float>(j) + 0.5f;
        RowSpan& row = rows[j - j0];
        float xs = e.shorter(yc, tri).x_at(yc), xl = e.longest.x_at(yc);
        row.xl = tri.short_edges_left ? xs : xl;
        row.xr = tri.short_edges_left ? xl : xs;
        span_pixels(row.xl, row.xr, lo, hi, row.first, row.end);
        any = any || row.first < row.end;
    }
    return any;
}

#if defined(__SSE4_1__)
// Most (triangle, rectangle) pairs of small-triangle scenes cut at most this
// many rows: those of 2 or more take row_extents all at once in 4 SSE lanes,
// one row per lane (row_extents_lanes), their edges all set by
// TriangleEdges::init_all. A single row (the row loop's one pass is fewer
// instructions than the lanes) and 5+ rows keep the row loop.
constexpr int kLaneRows = 4;
static_assert(offsetof(RowSpan, xr) == 4 && offsetof(RowSpan, first) == 8 && offsetof(RowSpan, end) == 12,
              "row_extents_lanes stores a row's {xl, xr, first, end} as one 16-byte vector");

// The rows of a lanes pair as bit masks (bit i: row j0 + i): those that
// cover a pixel, and those whose centre is above v1 (TriangleEdges::shorter
// picks the upper edge), so that row_attribs_lanes visits only the covering
// rows, each edge's attribute slopes only when one of its rows covers a pixel.
struct LaneRows {
    unsigned covering, above;
};

// row_extents for the count <= kLaneRows rows from j0: the same expressions
// lane by lane (Edge::x_at, ceil, span_pixels' selects), so the same bits.
[[gnu::always_inline]] inline LaneRows row_extents_lanes(const ScreenTriangle& tri, const TriangleEdges& e, int j0,
                                                         int count, int lo, int hi, RowSpan* rows) {
    const __m128 half = _mm_set1_ps(0.5f);
    const __m128 yc = _mm_add_ps(_mm_cvtepi32_ps(_mm_add_epi32(_mm_set1_epi32(j0), _mm_setr_epi32(0, 1, 2, 3))), half);
    // Each row's short edge, as TriangleEdges::shorter: the upper one above v1.
    const __m128 above = _mm_cmplt_ps(yc, _mm_set1_ps(tri.v[1].y));
    auto pick = [&](float upper, float lower) { return _mm_blendv_ps(_mm_set1_ps(lower), _mm_set1_ps(upper), above); };
    auto x_at = [&](__m128 top_x, __m128 top_y, __m128 dxdy) {
        return _mm_add_ps(top_x, _mm_mul_ps(_mm_sub_ps(yc, top_y), dxdy));
    };
    const Edge &u = e.upper, &l = e.lower, &g = e.longest;
    const __m128 xs = x_at(pick(u.top->x, l.top->x), pick(u.top->y, l.top->y), pick(u.dxdy, l.dxdy));
    const __m128 xg = x_at(_mm_set1_ps(g.top->x), _mm_set1_ps(g.top->y), _mm_set1_ps(g.dxdy));
    const __m128 xl = tri.short_edges_left ? xs : xg, xr = tri.short_edges_left ? xg : xs;
    // span_pixels: min_ps(a, fhi) is `a < fhi ? a : fhi` and max_ps(b, flo)
    // `b > flo ? b : flo`, its selects exactly; rows with !(a < b) get 0, 0.
    const __m128 a = _mm_ceil_ps(_mm_sub_ps(xl, half)), b = _mm_ceil_ps(_mm_sub_ps(xr, half));
    const __m128 flo = _mm_set1_ps(static_cast<float>(lo)), fhi = _mm_set1_ps(static_cast<float>(hi));
    const __m128 first = _mm_blendv_ps(flo, _mm_min_ps(a, fhi), _mm_cmpgt_ps(a, flo));
    const __m128 end = _mm_blendv_ps(fhi, _mm_max_ps(b, flo), _mm_cmplt_ps(b, fhi));
    const __m128i covers = _mm_castps_si128(_mm_cmplt_ps(a, b));
    const __m128i first_i = _mm_and_si128(_mm_cvttps_epi32(first), covers);
    const __m128i end_i = _mm_and_si128(_mm_cvttps_epi32(end), covers);
    __m128 r0 = xl, r1 = xr, r2 = _mm_castsi128_ps(first_i), r3 = _mm_castsi128_ps(end_i);
    _MM_TRANSPOSE4_PS(r0, r1, r2, r3);  // now r<i> is row i's {xl, xr, first, end}
    const __m128 row[kLaneRows] = {r0, r1, r2, r3};
    for (int i = 0; i < count; ++i) _mm_storeu_ps(&rows[i].xl, row[i]);
    const unsigned nonempty = static_cast<unsigned>(_mm_movemask_ps(_mm_castsi128_ps(_mm_cmplt_epi32(first_i, end_i))));
    const unsigned in_clip = (1u << count) - 1;
    return {nonempty & in_clip, static_cast<unsigned>(_mm_movemask_ps(above)) & in_clip};
}
#endif

}  // namespace

namespace {

// The attribute loops run over the first N, core/varyings.h's fixed trip
// count covering used_attribs. Calls f with N as a std::integral_constant.
template <class F>
[[gnu::always_inline]] inline decltype(auto) with_attrib_count(const ScreenTriangle& tri, F&& f) {
    return with_attrib_trip(used_attribs(tri), static_cast<F&&>(f));
}

// The attributes at both ends of the rows [j0, j1) that cover a pixel.
template <int N>
[[gnu::always_inline]] inline void row_attribs(const ScreenTriangle& tri, TriangleEdges& e, int j0, int j1,
                                               RowSpan* rows) {
    e.longest.init_attribs<N>(tri.v[2]);
    if (TriangleEdges::has_upper(tri, j0)) e.upper.init_attribs<N>(tri.v[1]);
    if (TriangleEdges::has_lower(tri, j1)) e.lower.init_attribs<N>(tri.v[2]);
    for (int j = j0; j < j1; ++j) {
        RowSpan& row = rows[j - j0];
        if (row.first >= row.end) continue;
        float yc = static_cast<float>(j) + 0.5f;
        float* short_side = tri.short_edges_left ? row.left : row.right;
        float* long_side = tri.short_edges_left ? row.right : row.left;
        e.shorter(yc, tri).attribs_at<N>(yc, short_side);
        e.longest.attribs_at<N>(yc, long_side);
    }
}

#if defined(__SSE4_1__)
// row_attribs for the rows of `mask` (bit i: row j0 + i), all on the short
// edge `edge` (lower end `bottom`): its slopes only when some row needs them.
template <int N>
[[gnu::always_inline]] inline void edge_row_attribs(const ScreenTriangle& tri, Edge& edge, const ScreenVertex& bottom,
                                                    const Edge& longest, int j0, unsigned mask, RowSpan* rows) {
    if (mask == 0) return;
    edge.init_attribs<N>(bottom);
    for (; mask != 0; mask &= mask - 1) {
        const int i = __builtin_ctz(mask);
        RowSpan& row = rows[i];
        const float yc = static_cast<float>(j0 + i) + 0.5f;
        edge.attribs_at<N>(yc, tri.short_edges_left ? row.left : row.right);
        longest.attribs_at<N>(yc, tri.short_edges_left ? row.right : row.left);
    }
}

// row_attribs for a lanes pair: only its covering rows, upper then lower.
template <int N>
[[gnu::always_inline]] inline void row_attribs_lanes(const ScreenTriangle& tri, TriangleEdges& e, int j0, LaneRows r,
                                                     RowSpan* rows) {
    e.longest.init_attribs<N>(tri.v[2]);
    edge_row_attribs<N>(tri, e.upper, tri.v[1], e.longest, j0, r.covering & r.above, rows);
    edge_row_attribs<N>(tri, e.lower, tri.v[2], e.longest, j0, r.covering & ~r.above, rows);
}
#endif

}  // namespace

namespace {
// compute_polygon_rows' rows with the attributes count(f) names: it calls f
// with the count as a constant (the triangle's own, or depth_rows' fewest).
template <class AttribCount>
[[gnu::always_inline]] inline int polygon_rows(const ScreenTriangle& tri, const Rect& clip, RowSpan* rows,
                                               int* first_row, AttribCount count) {
    int j0 = std::max(tri.y0, clip.y0);
    int j1 = std::min(tri.y1, clip.y1);
    *first_row = j0;
    if (j0 >= j1) return 0;
    const int lo = std::max(tri.x0, clip.x0), hi = std::min(tri.x1, clip.x1);
    TriangleEdges e(tri, j0, j1);
    // First the left and right x of every row, then attributes only for the
    // rows that cover a pixel (tiny triangles often cover none).
#if defined(__SSE4_1__)
    if (j1 - j0 > 1 && j1 - j0 <= kLaneRows) {
        const LaneRows r = row_extents_lanes(tri, e, j0, j1 - j0, lo, hi, rows);
        if (r.covering == 0) return 0;
        count([&](auto n) { row_attribs_lanes<n()>(tri, e, j0, r, rows); });
        return j1 - j0;
    }
#endif
    if (!row_extents(tri, e, j0, j1, lo, hi, rows)) return 0;
    count([&](auto n) { row_attribs<n()>(tri, e, j0, j1, rows); });
    return j1 - j0;
}
}  // namespace

int compute_polygon_rows(const ScreenTriangle& tri, const Rect& clip, RowSpan* rows, int* first_row) {
    return polygon_rows(tri, clip, rows, first_row, [&](auto&& f) { with_attrib_count(tri, f); });
}

namespace {

constexpr float kMinZinv = 1e-30f;

// A span ready to fill: pixel i has attributes start[k] + (i + 0.5 - xl) * step[k].
struct Span {
    float xl;
    float start[kMaxAttribs];
    float step[kMaxAttribs];
};

// Pixels are shaded in blocks of kBlock: a fixed-count loop the compiler
// turns into whole vector operations with no scalar tail, which matters for
// the short spans a tile cuts. Every lane's arithmetic is independent
// element-wise IEEE float, so a pixel's value does not depend on which lane
// or block it falls in, i.e. on where its span was cut.
constexpr int kBlock = 8;

// A shaded block: zinv and the linear colour of each lane. `live` marks
// the lanes that beat the stored zinv (the depth test runs first, so the
// shaders can skip texturing the others).
struct Block {
    alignas(32) float zinv[kBlock];
    alignas(32) float r[kBlock];
    alignas(32) float g[kBlock];
    alignas(32) float b[kBlock];
    // Texture alpha, written by the textured shaders; zeroed (once per span)
    // because GCC 12 sees the untextured kernels read it speculatively.
    alignas(32) float a[kBlock] = {};
    alignas(32) bool live[kBlock];
    // The emissive texture's colours, when the base colour's sampling
    // computed them too (emission_shares_coords; add_emission reads them).
    alignas(32) float emissive[3][kBlock];
};

// zinv at lane l of the block starting at pixel `base`; the shaders compute
// it with the same expression, so the depth test and the shading agree bit for bit.
inline float zinv_at(float start, float step, float xl, int x) {
    float t = (static_cast<float>(x) + 0.5f) - xl;
    return start + t * step;
}
inline float lane_zinv(const Span& s, int base, int l) { return zinv_at(s.start[0], s.step[0], s.xl, base + l); }
#if defined(__AVX__)
// zinv_at of pixels x .. x + 7 (the same IEEE operations in the same
// order, no FMA, so the same bits).
inline __m256 zinv8(float start, float step, float xl, int x) {
    const __m256 lane = _mm256_setr_ps(0.0f, 1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f, 7.0f);
    const __m256 fx = _mm256_add_ps(_mm256_set1_ps(static_cast<float>(x)), lane);  // exact: integers < 2^24
    const __m256 t = _mm256_sub_ps(_mm256_add_ps(fx, _mm256_set1_ps(0.5f)), _mm256_set1_ps(xl));
    return _mm256_add_ps(_mm256_set1_ps(start), _mm256_mul_ps(t, _mm256_set1_ps(step)));
}
#endif

// Where a block's lanes take their attributes: lane l is at t(l) along its
// span, attribute k there is at(k, t, l) = start[k] + t * step[k] of the
// lane's own row. The shaders are written once over this, for the two ways
// of filling a block (the same expression per lane, so the same bits):
// RowLanes, 8 neighbouring pixels of one span; PackedLanes, the pixels of a
// small triangle's rows, packed (draw_rows), whose attributes are evaluated
// by the same expression when the pixel is packed.
struct RowLanes {
    const Span& s;
    int base;  // the pixel of lane 0
    // A local copy: the compiler can then see that the block the shader
    // writes aliases none of it.
    struct Local {
        Span s;
        int base;
        explicit Local(const RowLanes& r) : s(r.s), base(r.base) {}
        float t(int l) const { return (static_cast<float>(base + l) + 0.5f) - s.xl; }
        float at(int k, float t, int) const { return s.start[k] + t * s.step[k]; }
    };
};

// Attribute slots of a packed lane: kMaxAttribs rounded up to whole 8-lane
// vectors, for the transposition in flush_pack.
constexpr int kPackedAttribs = 16;
static_assert(kMaxAttribs <= kPackedAttribs && kPackedAttribs % kBlock == 0);

struct PackedLanes {
    alignas(32) float value[kPackedAttribs][kBlock];  // attribute k of lane l, = start[k] + t * step[k] of its row
    using Local = const PackedLanes& __restrict;  // not copied: restrict tells that the shader's block is elsewhere
    float t(int) const { return 0.0f; }  // unused: at() has the value already
    float at(int k, float, int l) const { return value[k][l]; }
};

// The base-colour texture at a pixel: (u, v) = (U w, V w) with w = 1 / zinv,
// at SPEC.md's level of detail from the analytic derivatives
// d(u)/dx = (d(U)/dx - u d(zinv)/dx) w, in level-0 texels.
// `g` holds the plane gradients of (U, V): du_dx, du_dy, dv_dx, dv_dy.
// (The scalar definition; texture_block computes the same on 8 lanes.)
inline glm::vec4 texture_at(const Texture& tex, const float (&g)[4], float dz_dx, float dz_dy, float U,
                            float V, float w) {
    const float u = U * w, v = V * w;
    const float sw = static_cast<float>(tex.width) * w, sh = static_cast<float>(tex.height) * w;
    float lambda = level_of_detail((g[0] - u * dz_dx) * sw, (g[2] - v * dz_dx) * sh, (g[1] - u * dz_dy) * sw,
                                   (g[3] - v * dz_dy) * sh);
    return tex.sample(u, v, lambda);
}

// A block's texture colours, lane by lane; white for the lanes that are not live.
struct BlockTexels {
    alignas(32) float r[kBlock];
    alignas(32) float g[kBlock];
    alignas(32) float b[kBlock];
    alignas(32) float a[kBlock];
};

#if defined(__AVX2__)
// A block's lanes on 8 vector lanes: t8 their t, attrib8 attribute k there.
// For a row (RowLanes, or its Local) RowLanes::Local's expressions on 8
// lanes at once (the same IEEE operations in the same order, no FMA, so the
// same bits); for a pack the values it holds (evaluated so when packed).
template <class Row>
inline __m256 t8(const Row& r) {
    const __m256 x = _mm256_cvtepi32_ps(_mm256_add_epi32(_mm256_set1_epi32(r.base), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)));
    return _mm256_sub_ps(_mm256_add_ps(x, _mm256_set1_ps(0.5f)), _mm256_set1_ps(r.s.xl));
}
template <class Row>
inline __m256 attrib8(const Row& r, __m256 t, int k) {
    return _mm256_add_ps(_mm256_set1_ps(r.s.start[k]), _mm256_mul_ps(t, _mm256_set1_ps(r.s.step[k])));
}
inline __m256 t8(const PackedLanes&) { return _mm256_setzero_ps(); }  // unused: attrib8 has the values
inline __m256 attrib8(const PackedLanes& p, __m256, int k) { return _mm256_load_ps(p.value[k]); }
#endif

#if defined(__AVX2__)
// What sample8 takes from a block's lanes (texture_at's first part): the
// live lanes, (u, v) and the level of detail.
struct SampleCoords8 {
    __m256i live;
    __m256 u, v;
    Lod8 lod;
};

template <class Lanes>
inline SampleCoords8 sample_coords8(const Texture& tex, const float (&g)[4], float dz_dx, float dz_dy, const Lanes& L,
                                    int k, const Block& block) {
    auto splat = [](float f) { return _mm256_set1_ps(f); };
    const __m256i live = _mm256_sub_epi32(
        _mm256_setzero_si256(), _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(block.live))));
    const __m256 t = t8(L);
    const __m256 z = attrib8(L, t, 0);
    const __m256 w = _mm256_div_ps(splat(1.0f), _mm256_blendv_ps(splat(kMinZinv), z, _mm256_cmp_ps(z, splat(kMinZinv), _CMP_GT_OQ)));
    const __m256 u = _mm256_mul_ps(attrib8(L, t, k), w);
    const __m256 v = _mm256_mul_ps(attrib8(L, t, k + 1), w);
    const __m256 sw = _mm256_mul_ps(splat(static_cast<float>(tex.width)), w);
    const __m256 sh = _mm256_mul_ps(splat(static_cast<float>(tex.height)), w);
    auto derivative = [&](float grad, __m256 c, float dz, __m256 side) {
        return _mm256_mul_ps(_mm256_sub_ps(splat(grad), _mm256_mul_ps(c, splat(dz))), side);
    };
    const __m256 du_dx = derivative(g[0], u, dz_dx, sw), dv_dx = derivative(g[2], v, dz_dx, sh);
    const __m256 du_dy = derivative(g[1], u, dz_dy, sw), dv_dy = derivative(g[3], v, dz_dy, sh);
    const __m256 lambda = sampling_lod8(du_dx, dv_dx, du_dy, dv_dy, live);
    return {live, u, v, {lambda, rho2_8(du_dx, dv_dx, du_dy, dv_dy)}};
}

inline void store_texels(const Texel8& c, float* r, float* g, float* b) {
    _mm256_store_ps(r, c.r), _mm256_store_ps(g, c.g), _mm256_store_ps(b, c.b);
}
#endif

// texture_at for every live lane of a block (RowLanes::Local or
// PackedLanes), whose (U, V) are attributes k and k + 1: with AVX2 the same
// expressions on 8 lanes (core/texture_simd.h), so the same bits. The level
// of detail needs only the triangle's gradients and the lane's own values,
// so a lane samples the same wherever it was placed.
template <class Lanes>
inline void texture_block(const Texture& tex, const float (&g)[4], float dz_dx, float dz_dy, const Lanes& L,
                          int k, const Block& block, BlockTexels& out) {
#if defined(__AVX2__)
    const SampleCoords8 at = sample_coords8(tex, g, dz_dx, dz_dy, L, k, block);
    const Texel8 c = sample8(tex, at.u, at.v, at.lod, at.live);
    store_texels(c, out.r, out.g, out.b), _mm256_store_ps(out.a, c.a);
#else
    for (int l = 0; l < kBlock; ++l) {
        glm::vec4 c(1.0f);
        if (block.live[l]) {
            float t = L.t(l);
            float z = L.at(0, t, l);
            float w = 1.0f / (z > kMinZinv ? z : kMinZinv);
            c = texture_at(tex, g, dz_dx, dz_dy, L.at(k, t, l), L.at(k + 1, t, l), w);
        }
        out.r[l] = c.r, out.g[l] = c.g, out.b[l] = c.b, out.a[l] = c.a;
    }
#endif
}

// Whether a textured shader whose uv is attribute k samples the emissive
// texture at the base colour's (u, v) and level of detail, bit for bit:
// the same uv attribute, the same gradients (setup computes them from the
// same attributes; compared as bits all the same) and the same level-0
// sides (texture_at scales the derivatives by them), as DamagedHelmet's.
// The base colour's sampling then samples both textures from one
// sample_coords8 (AVX2 only).
inline bool emission_shares_coords(const ScreenTriangle& tri, const ShadeContext& ctx, int k) {
#if defined(__AVX2__)
    if (!(tri.flags & kEmissiveTextured) || tri.emissive_uv_attr != k) return false;
    const float base_g[4] = {tri.du_dx, tri.du_dy, tri.dv_dx, tri.dv_dy};
    const float emissive_g[4] = {tri.deu_dx, tri.deu_dy, tri.dev_dx, tri.dev_dy};
    if (std::memcmp(base_g, emissive_g, sizeof base_g) != 0) return false;
    const Texture& base = (*ctx.textures)[tri.texture];
    const Texture& emissive = (*ctx.textures)[tri.emissive_texture];
    return base.width == emissive.width && base.height == emissive.height;
#else
    (void)tri, (void)ctx, (void)k;
    return false;
#endif
}

#if defined(__AVX2__)
// texture_block for the base colour and, at the same coordinates, the
// emissive texture into block.emissive (emission_shares_coords). Out of
// line: inlined, it made base_texture_block too large to inline.
template <class Lanes>
[[gnu::noinline]] void texture_pair_block(const ScreenTriangle& tri, const ShadeContext& ctx, const Lanes& L, int k,
                                          Block& block, BlockTexels& out) {
    const float g[4] = {tri.du_dx, tri.du_dy, tri.dv_dx, tri.dv_dy};
    const Texture& tex = (*ctx.textures)[tri.texture];
    const SampleCoords8 at = sample_coords8(tex, g, tri.dz_dx, tri.dz_dy, L, k, block);
    const Texture& emissive = (*ctx.textures)[tri.emissive_texture];
    Texel8 c, e;
    if (same_sampling(tex, emissive)) {  // one set of addresses and weights for both
        const Texture* const both[2] = {&tex, &emissive};
        const Texels8<2> ce = sample8N<2>(both, at.u, at.v, at.lod, at.live);
        c = ce[0], e = ce[1];
    } else {
        c = sample8(tex, at.u, at.v, at.lod, at.live);
        e = sample8(emissive, at.u, at.v, at.lod, at.live);
    }
    store_texels(c, out.r, out.g, out.b), _mm256_store_ps(out.a, c.a);
    store_texels(e, block.emissive[0], block.emissive[1], block.emissive[2]);
}
#endif

// The base colour texture of a block (and the emissive one's into
// block.emissive where emission_shares_coords).
template <class Lanes>
inline void base_texture_block(const ScreenTriangle& tri, const ShadeContext& ctx, const Lanes& L, int k,
                               Block& block, BlockTexels& out) {
#if defined(__AVX2__)
    if (emission_shares_coords(tri, ctx, k)) return texture_pair_block(tri, ctx, L, k, block, out);
#endif
    const float g[4] = {tri.du_dx, tri.du_dy, tri.dv_dx, tri.dv_dy};
    texture_block((*ctx.textures)[tri.texture], g, tri.dz_dx, tri.dz_dy, L, k, block, out);
}

// The PixelShader for triangles whose colour comes straight from the
// attributes (flat and vertex modes); varyings as core/varyings.h lays them out.
template <bool VaryColor, bool Textured>
struct ColorShader {
    static constexpr VaryingLayout kLayout = varying_layout((VaryColor ? kVaryColor : 0) | (Textured ? kTextured : 0));
    static constexpr int kColor = kLayout.color;
    static constexpr int kUv = kLayout.uv;

    template <class Lanes>
    [[gnu::always_inline]] void operator()(const Lanes& __restrict lanes, const ScreenTriangle& tri,
                                           const ShadeContext& ctx, Block& __restrict out) const {
        // Local copies: the compiler can then see that `out` aliases none of them.
        const typename Lanes::Local L(lanes);
        const glm::vec3 rho = tri.rho;
        const float alpha = tri.alpha, cutoff = tri.alpha_cutoff;
        BlockTexels c;
        if constexpr (Textured) base_texture_block(tri, ctx, L, kUv, out, c);
        for (int l = 0; l < kBlock; ++l) {
            float t = L.t(l);
            float z = L.at(0, t, l);
            float w = 1.0f / (z > kMinZinv ? z : kMinZinv);
            float r = rho.r, g = rho.g, b = rho.b;
            if constexpr (VaryColor) {
                r = L.at(kColor, t, l) * w;
                g = L.at(kColor + 1, t, l) * w;
                b = L.at(kColor + 2, t, l) * w;
            }
            if constexpr (Textured) {  // white on dead lanes, whose colour is never written
                r *= c.r[l], g *= c.g[l], b *= c.b[l];
                out.a[l] = c.a[l];
                // MASK: discarded, zinv 0 never beats the stored one (a dead
                // lane fails the depth test either way).
                z = alpha * c.a[l] < cutoff ? 0.0f : z;
            }
            out.zinv[l] = z;
            out.r[l] = r, out.g[l] = g, out.b[l] = b;
        }
    }
};

// The PixelShader with per-pixel illumination (SPEC.md): position and
// normal interpolated perspective-correctly, normal renormalised, then
// rho * (P max(n . l, 0) / (4 pi r^2) + N), core/lighting.h's light_scale.
// Varyings as core/varyings.h lays them out.
template <bool Smooth, bool VaryRho, bool Textured>
struct LitShader {
    static constexpr VaryingLayout kLayout =
        varying_layout(kLit | (Smooth ? kSmoothNormal : 0) | (VaryRho ? kVaryColor : 0) | (Textured ? kTextured : 0));
    static constexpr int kPosition = kLayout.position;
    static constexpr int kNormal = kLayout.normal;
    static constexpr int kRho = kLayout.color;
    static constexpr int kUv = kLayout.uv;

    template <class Lanes>
    [[gnu::always_inline]] void operator()(const Lanes& __restrict lanes, const ScreenTriangle& tri,
                                           const ShadeContext& ctx, Block& __restrict out) const {
        // Local copies: the compiler can then see that `out` aliases none of them.
        const typename Lanes::Local L(lanes);
        const glm::vec3 rho = tri.rho, normal = tri.normal;
        const Light light = ctx.light;
        const float alpha = tri.alpha, cutoff = tri.alpha_cutoff;
        BlockTexels c;
        if constexpr (Textured) base_texture_block(tri, ctx, L, kUv, out, c);
        for (int l = 0; l < kBlock; ++l) {
            float t = L.t(l);
            float z = L.at(0, t, l);
            const float zc = z > kMinZinv ? z : kMinZinv;
            float w = 1.0f / zc;  // only where rho or uv need it: unused, the compiler drops it
            // Position and normal stay zinv-weighted: light_scale takes them so (no 1 / zinv).
            float px = L.at(kPosition, t, l);
            float py = L.at(kPosition + 1, t, l);
            float pz = L.at(kPosition + 2, t, l);
            float nx = normal.x, ny = normal.y, nz = normal.z, len2 = 1.0f;  // the face normal is unit
            if constexpr (Smooth) {
                nx = L.at(kNormal, t, l);
                ny = L.at(kNormal + 1, t, l);
                nz = L.at(kNormal + 2, t, l);
                len2 = nx * nx + ny * ny + nz * nz;
            }
            float r = rho.r, g = rho.g, b = rho.b;
            if constexpr (VaryRho) {
                r = L.at(kRho, t, l) * w;
                g = L.at(kRho + 1, t, l) * w;
                b = L.at(kRho + 2, t, l) * w;
            }
            if constexpr (Textured) {  // white on dead lanes, whose colour is never written
                r *= c.r[l], g *= c.g[l], b *= c.b[l];
                out.a[l] = c.a[l];
                // MASK: discarded, zinv 0 never beats the stored one (a dead
                // lane fails the depth test either way).
                z = alpha * c.a[l] < cutoff ? 0.0f : z;
            }
            const float scale = light_scale(light.position, zc, px, py, pz, nx, ny, nz, len2);
            out.zinv[l] = z;
            out.r[l] = lit(r, light.power.r, light.indirect.r, scale);
            out.g[l] = lit(g, light.power.g, light.indirect.g, scale);
            out.b[l] = lit(b, light.power.b, light.indirect.b, scale);
        }
    }
};

// Emission (SPEC.md "Emissive"), added to a shaded block: colour + E with
// E = emissive x the emissive texture at its own uv and level of detail
// (the base colour's texture_at rule), for the live lanes. A constant E on
// every lane first (dead lanes too: their colour is never written).
inline void add_constant_emission(glm::vec3 e, Block& out) {
    for (int l = 0; l < kBlock; ++l) out.r[l] += e.r, out.g[l] += e.g, out.b[l] += e.b;
}
// `uv`: the shader's uv attribute, -1 for an untextured shader.
template <class Lanes>
inline void add_emission(const Lanes& lanes, const ScreenTriangle& tri, const ShadeContext& ctx, int uv, Block& out) {
    const glm::vec3 e = tri.emissive;
    if (!(tri.flags & kEmissiveTextured)) return add_constant_emission(e, out);
    // Dead lanes too (white there): their colour is never written.
    if (uv >= 0 && emission_shares_coords(tri, ctx, uv)) {  // sampled with the base colour
        for (int l = 0; l < kBlock; ++l)
            out.r[l] += e.r * out.emissive[0][l], out.g[l] += e.g * out.emissive[1][l], out.b[l] += e.b * out.emissive[2][l];
        return;
    }
    const typename Lanes::Local L(lanes);
    const float g[4] = {tri.deu_dx, tri.deu_dy, tri.dev_dx, tri.dev_dy};
    BlockTexels c;
    texture_block((*ctx.textures)[tri.emissive_texture], g, tri.dz_dx, tri.dz_dy, L, tri.emissive_uv_attr, out, c);
    for (int l = 0; l < kBlock; ++l) out.r[l] += e.r * c.r[l], out.g[l] += e.g * c.g[l], out.b[l] += e.b * c.b[l];
}

// MASK with COLOR_0.a interpolated (kVaryAlpha): alpha x COLOR_0.a x
// texture.a < cutoff discards the lane (zinv 0 never beats the stored one).
template <class Lanes>
inline void mask_by_vertex_alpha(const Lanes& lanes, const ScreenTriangle& tri, bool textured, Block& out) {
    const typename Lanes::Local L(lanes);
    const int k = tri.alpha_attr;
    for (int l = 0; l < kBlock; ++l) {
        if (!out.live[l]) continue;
        float t = L.t(l);
        float z = L.at(0, t, l);
        float w = 1.0f / (z > kMinZinv ? z : kMinZinv);
        float alpha = tri.alpha * (L.at(k, t, l) * w) * (textured ? out.a[l] : 1.0f);
        if (alpha < tri.mask_cutoff) out.zinv[l] = 0.0f;
    }
}

// What a few triangles add after the shader: MASK with a varying alpha,
// emission. For a row's block (RowLanes) or a pack (PackedLanes), after
// `Shader` (whose block has texture alpha when it is textured).
template <class Shader, class Lanes>
inline void finish_block(const Lanes& lanes, const ScreenTriangle& tri, const ShadeContext& ctx, Block& out) {
    constexpr bool textured = Shader::kUv != VaryingLayout::kAbsent;
    if (tri.flags & kVaryAlpha) mask_by_vertex_alpha(lanes, tri, textured, out);
    if (tri.flags & kEmissive) add_emission(lanes, tri, ctx, textured ? Shader::kUv : -1, out);
}

// The depth test and write of a block's first n lanes: strictly greater
// zinv wins. The colour is encoded here (SPEC.md "Output encoding"). (The
// scalar definition; with AVX2 resolve_lanes computes the same on 8 lanes.)
// Returns the number written.
template <Encoding E>
inline int resolve_block(const Block& __restrict b, int n, uint32_t* __restrict color, float* __restrict depth) {
    int written = 0;
    for (int l = 0; l < n; ++l) {
        float old = depth[l];
        bool pass = b.zinv[l] > old;
        uint32_t c = E == Encoding::Srgb ? pack_srgb(b.r[l], b.g[l], b.b[l]) : pack_rgb(b.r[l], b.g[l], b.b[l]);
        depth[l] = pass ? b.zinv[l] : old;
        color[l] = pass ? c : color[l];
        written += pass;
    }
    return written;
}

#if defined(__AVX2__)
// Lanes [0, n) of a block as a vector mask (n in [0, 8]): a span's last,
// partial block loads and stores through it, so it pays no per-lane loop
// (and no branch that depends on n) and touches no pixel past the span.
// Masked-off lanes of vmaskmov neither read nor write memory, nor fault.
inline __m256i first_lanes(int n) {
    return _mm256_cmpgt_epi32(_mm256_set1_epi32(n), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
}
#endif

#if defined(__AVX2__)
// resolve_block on 8 lanes: the same test and colour per lane. A whole
// block blends into plain loads and stores; a span's last, partial one
// stores through the mask of its lanes that are inside the span and pass
// (masked stores are slow on some AMD cores: once per span at most).
template <Encoding E>
inline int resolve_lanes(const Block& __restrict b, int n, uint32_t* __restrict color, float* __restrict depth) {
    const __m256 z = _mm256_load_ps(b.zinv);
    const __m256i c = pack8<E>(_mm256_load_ps(b.r), _mm256_load_ps(b.g), _mm256_load_ps(b.b));
    if (n == kBlock) {
        const __m256 old = _mm256_loadu_ps(depth);
        const __m256 pass = _mm256_cmp_ps(z, old, _CMP_GT_OQ);
        _mm256_storeu_ps(depth, _mm256_blendv_ps(old, z, pass));
        const __m256i old_color = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(color));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(color), _mm256_blendv_epi8(old_color, c, _mm256_castps_si256(pass)));
        return __builtin_popcount(static_cast<unsigned>(_mm256_movemask_ps(pass)));
    }
    const __m256i in = first_lanes(n);
    const __m256i pass = _mm256_and_si256(_mm256_castps_si256(_mm256_cmp_ps(z, _mm256_maskload_ps(depth, in), _CMP_GT_OQ)), in);
    _mm256_maskstore_ps(depth, pass, z);
    _mm256_maskstore_epi32(reinterpret_cast<int*>(color), pass, c);
    return __builtin_popcount(static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(pass))));
}
#endif

// A span's block of n pixels (n in [1, 8]) through the depth test and
// write; returns the number written (for the statistics: the test's mask,
// counted where it is computed).
template <Encoding E>
inline int resolve(const Block& __restrict b, int n, uint32_t* __restrict color, float* __restrict depth) {
#if defined(__AVX2__)
    return resolve_lanes<E>(b, n, color, depth);
#else
    return resolve_block<E>(b, n, color, depth);
#endif
}

// The depth test first: bit l set when lane l of the block at `base` (n of
// them inside the span) beats the stored zinv.
inline unsigned live_lanes(const Span& s, int base, int n, const float* depth) {
#if defined(__AVX__)
    // lane_zinv's expression on 8 lanes at once (the same IEEE operations in
    // the same order, no FMA, so the same bits) and one compare; a partial
    // block (the short rows of small triangles) loads only its n pixels.
    const __m256 z = zinv8(s.start[0], s.step[0], s.xl, base);
    if (n >= kBlock)
        return static_cast<unsigned>(_mm256_movemask_ps(_mm256_cmp_ps(z, _mm256_loadu_ps(depth + base), _CMP_GT_OQ)));
    const __m256 lane = _mm256_setr_ps(0.0f, 1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f, 7.0f);
    const __m256 inside = _mm256_cmp_ps(lane, _mm256_set1_ps(static_cast<float>(n)), _CMP_LT_OQ);
    const __m256 stored = _mm256_maskload_ps(depth + base, _mm256_castps_si256(inside));  // reads the n pixels only
    return static_cast<unsigned>(_mm256_movemask_ps(_mm256_and_ps(inside, _mm256_cmp_ps(z, stored, _CMP_GT_OQ))));
#else
    unsigned pass = 0;
    for (int l = 0; l < kBlock; ++l)
        pass |= static_cast<unsigned>(l < n && lane_zinv(s, base, l) > depth[base + (l < n ? l : 0)]) << l;
    return pass;
#endif
}

// Marks the block's live lanes; false when none is, and the block is then
// not shaded at all.
inline bool depth_first(const Span& s, int base, int n, const float* depth, Block& b) {
    const unsigned pass = live_lanes(s, base, n, depth);
    for (int l = 0; l < kBlock; ++l) b.live[l] = (pass >> l) & 1u;
    return pass != 0;
}

// Span filling: pixels [i0, i1) of one row, block by block. Returns the
// number written.
// AllLive: whole blocks whose lanes all passed the depth test already
// (route_blocks), which is not repeated.
template <class Shader, Encoding E, bool Finish, bool AllLive>
int fill_span(const Span& s, int i0, int i1, const ScreenTriangle& tri, const ShadeContext& ctx,
              uint32_t* color, float* depth) {
    const Shader shade;
    Block block;
    if constexpr (AllLive) std::fill(block.live, block.live + kBlock, true);
    int written = 0;
    for (int base = i0; base < i1; base += kBlock) {
        int n = i1 - base;
        if (!AllLive && !depth_first(s, base, n, depth, block)) continue;
        shade(RowLanes{s, base}, tri, ctx, block);
        if constexpr (Finish) finish_block<Shader>(RowLanes{s, base}, tri, ctx, block);
        written += resolve<E>(block, n < kBlock ? n : kBlock, color + base, depth + base);
    }
    return written;
}

using SpanFn = int (*)(const Span&, int, int, const ScreenTriangle&, const ShadeContext&,
                       uint32_t*, float*);

template <Encoding E, bool Em, bool AllLive>
constexpr SpanFn span_function(uint8_t flags) {
    const bool vary = flags & kVaryColor, tex = flags & kTextured, smooth = flags & kSmoothNormal;
    if (!(flags & kLit)) {
        if (vary) return tex ? fill_span<ColorShader<true, true>, E, Em, AllLive> : fill_span<ColorShader<true, false>, E, Em, AllLive>;
        return tex ? fill_span<ColorShader<false, true>, E, Em, AllLive> : fill_span<ColorShader<false, false>, E, Em, AllLive>;
    }
    if (smooth) {
        if (vary) return tex ? fill_span<LitShader<true, true, true>, E, Em, AllLive> : fill_span<LitShader<true, true, false>, E, Em, AllLive>;
        return tex ? fill_span<LitShader<true, false, true>, E, Em, AllLive> : fill_span<LitShader<true, false, false>, E, Em, AllLive>;
    }
    if (vary) return tex ? fill_span<LitShader<false, true, true>, E, Em, AllLive> : fill_span<LitShader<false, true, false>, E, Em, AllLive>;
    return tex ? fill_span<LitShader<false, false, true>, E, Em, AllLive> : fill_span<LitShader<false, false, false>, E, Em, AllLive>;
}

// A small triangle's pixels gathered from several rows into one block
// (draw_rows): the lanes' attributes and each lane's own pixel, as an index
// from the pack's base (its triangle's first row, or the framebuffer's
// first pixel: any pixel's index fits an int32), so that the depth test loads the 8 stored
// zinv in one gather. One triangle's pixels are all different, so no two
// lanes write the same one.
struct PixelPack {
    PackedLanes lanes;  // filled from by_lane by flush_pack
    alignas(32) float by_lane[kBlock][kPackedAttribs];  // the lanes' attributes as packed, lane-major
    alignas(32) int32_t pixel[kBlock];  // lane l's pixel: color[pixel[l]], depth[pixel[l]]; lanes [0, n) set
    uint32_t* color = nullptr;  // the base the indices count from
    float* depth = nullptr;
    int n = 0;  // lanes filled; flush_pack copies lane 0 to the others (shaded, never written)
};

// The pixel indices of a pack are int32 (the gather's indices): a whole
// framebuffer's pixels fit.
static_assert(int64_t{kMaxFramebufferSide} * kMaxFramebufferSide <= INT32_MAX);

// fill_span's depth test and write of the pack's n lanes, each at its own
// pixel: bit l of the first set when lane l's zinv beats its stored one;
// `stored` the stored zinv of lanes [0, n), which no lane of the pack changes
// before the write (their pixels differ), so the write tests against it again.
struct PackTest {
#if defined(__AVX2__)
    __m256i in;      // lanes [0, n)
    __m256 stored;   // the stored zinv of those lanes, 0 in the others
    explicit PackTest(const PixelPack& p)
        : in(first_lanes(p.n)),
          stored(_mm256_mask_i32gather_ps(_mm256_setzero_ps(), p.depth,
                                          _mm256_maskload_epi32(p.pixel, in),
                                          _mm256_castsi256_ps(in), sizeof(float))) {}
    unsigned beats(const float* zinv) const {
        const __m256 pass = _mm256_and_ps(_mm256_cmp_ps(_mm256_load_ps(zinv), stored, _CMP_GT_OQ), _mm256_castsi256_ps(in));
        return static_cast<unsigned>(_mm256_movemask_ps(pass));
    }
#else
    alignas(32) float stored[kBlock];
    int n;
    explicit PackTest(const PixelPack& p) : n(p.n) {
        for (int l = 0; l < kBlock; ++l) stored[l] = l < n ? p.depth[p.pixel[l]] : 0.0f;
    }
    unsigned beats(const float* zinv) const {
        unsigned pass = 0;
        for (int l = 0; l < kBlock; ++l) pass |= static_cast<unsigned>(l < n && zinv[l] > stored[l]) << l;
        return pass;
    }
#endif
};

// Shades and resolves the pack's n lanes: fill_span's steps, lane by lane
// against each lane's own pixel. Returns the number written.
template <class Shader, Encoding E, bool Finish>
int fill_pack(const PixelPack& p, const ScreenTriangle& tri, const ShadeContext& ctx) {
    const Shader shade;
    Block block;
    const PackTest test(p);
    const unsigned live = test.beats(p.lanes.value[0]);
    if (live == 0) return 0;
    for (int l = 0; l < kBlock; ++l) block.live[l] = (live >> l) & 1u;
    shade(p.lanes, tri, ctx, block);
    if constexpr (Finish) finish_block<Shader>(p.lanes, tri, ctx, block);
    alignas(32) uint32_t packed[kBlock];  // every lane's colour, encoded 8 lanes at once
#if defined(__AVX2__)
    _mm256_store_si256(reinterpret_cast<__m256i*>(packed),
                       pack8<E>(_mm256_load_ps(block.r), _mm256_load_ps(block.g), _mm256_load_ps(block.b)));
#else
    for (int l = 0; l < kBlock; ++l)
        packed[l] = E == Encoding::Srgb ? pack_srgb(block.r[l], block.g[l], block.b[l])
                                        : pack_rgb(block.r[l], block.g[l], block.b[l]);
#endif
    // resolve_block's test again (the shader may have discarded lanes: zinv
    // 0), then only the passing lanes are written.
    unsigned pass = test.beats(block.zinv);
    const int written = __builtin_popcount(pass);
    for (; pass != 0; pass &= pass - 1) {
        const int l = __builtin_ctz(pass);
        p.depth[p.pixel[l]] = block.zinv[l];
        p.color[p.pixel[l]] = packed[l];
    }
    return written;
}

using PackFn = int (*)(const PixelPack&, const ScreenTriangle&, const ShadeContext&);

template <Encoding E, bool Em>
constexpr PackFn pack_function(uint8_t flags) {
    const bool vary = flags & kVaryColor, tex = flags & kTextured, smooth = flags & kSmoothNormal;
    if (!(flags & kLit)) {
        if (vary) return tex ? fill_pack<ColorShader<true, true>, E, Em> : fill_pack<ColorShader<true, false>, E, Em>;
        return tex ? fill_pack<ColorShader<false, true>, E, Em> : fill_pack<ColorShader<false, false>, E, Em>;
    }
    if (smooth) {
        if (vary) return tex ? fill_pack<LitShader<true, true, true>, E, Em> : fill_pack<LitShader<true, true, false>, E, Em>;
        return tex ? fill_pack<LitShader<true, false, true>, E, Em> : fill_pack<LitShader<true, false, false>, E, Em>;
    }
    if (vary) return tex ? fill_pack<LitShader<false, true, true>, E, Em> : fill_pack<LitShader<false, true, false>, E, Em>;
    return tex ? fill_pack<LitShader<false, false, true>, E, Em> : fill_pack<LitShader<false, false, false>, E, Em>;
}

// Whether a recipe samples a texture (base colour or emissive): draw_rows
// then packs the live lanes of sparse blocks (route_blocks), else whole
// short rows.
constexpr bool samples_texture(uint8_t flags) { return flags & (kTextured | kEmissiveTextured); }

// A recipe's kernels: by row, and packed.
struct Kernels {
    SpanFn fill;
    PackFn pack;
    SpanFn fill_live;  // fill on blocks all of whose lanes passed (route_blocks), for the sampling recipes
};

template <Encoding E>
constexpr Kernels kernels_of(uint8_t flags) {
    const bool em = flags & (kEmissive | kVaryAlpha);
    return {em ? span_function<E, true, false>(flags) : span_function<E, false, false>(flags),
            em ? pack_function<E, true>(flags) : pack_function<E, false>(flags),
            !samples_texture(flags) ? nullptr
            : em                    ? span_function<E, true, true>(flags)
                                    : span_function<E, false, true>(flags)};
}

// Every recipe's kernels, looked up once per (triangle, rectangle).
constexpr int kRecipes = 2 * kVaryAlpha;  // ShadeFlags' bits
template <Encoding E>
constexpr std::array<Kernels, kRecipes> kKernels = [] {
    std::array<Kernels, kRecipes> k{};
    for (int f = 0; f < kRecipes; ++f) k[f] = kernels_of<E>(static_cast<uint8_t>(f));
    return k;
}();

inline Kernels kernels(uint8_t flags, Encoding e) {
    const int recipe = flags & (kRecipes - 1);
    return e == Encoding::Srgb ? kKernels<Encoding::Srgb>[recipe] : kKernels<Encoding::Linear>[recipe];
}

// Rows covering at most this many pixels are packed (when the recipe has a
// packed kernel) instead of paying a block of their own: a row of n < 8
// pixels costs a whole block on its own, against n lanes of one plus
// evaluating its attributes per pixel and a transposition per block. Chosen
// by instruction counts (docs/tiling.md): 3-4 best on 2CylinderEngine,
// 4-7 on sphere-grid:32. Any value in [0, kBlock) gives the same bytes.
constexpr int kPackWidth = 4;

// Blocks of a textured row with at most this many live lanes are packed
// (route_blocks): a block's texturing costs the same whatever its live
// lanes, against evaluating N attributes per packed lane and a
// transposition per pack. Chosen by instruction counts (docs/tiling.md).
// Any value in [0, kBlock] gives the same bytes (tests set it through
// set_textured_pack_limit).
constexpr int kTexturedPackLimit = 7;
constexpr unsigned kAllLanes = (1u << kBlock) - 1;  // live_lanes of a whole live block
std::atomic<int> textured_pack_limit{kTexturedPackLimit};

// out[c][l] = in[l][c] for an 8 x 8 block of floats (rows 16 floats apart).
inline void transpose8(const float (*in)[kPackedAttribs], int col, float (*out)[kBlock]) {
#if defined(__AVX__)
    __m256 r[kBlock], u[kBlock], v[kBlock];
    for (int l = 0; l < kBlock; ++l) r[l] = _mm256_load_ps(in[l] + col);
    for (int i = 0; i < kBlock; i += 2) u[i] = _mm256_unpacklo_ps(r[i], r[i + 1]), u[i + 1] = _mm256_unpackhi_ps(r[i], r[i + 1]);
    for (int i = 0; i < kBlock; i += 4) {
        v[i] = _mm256_shuffle_ps(u[i], u[i + 2], 0x44), v[i + 1] = _mm256_shuffle_ps(u[i], u[i + 2], 0xEE);
        v[i + 2] = _mm256_shuffle_ps(u[i + 1], u[i + 3], 0x44), v[i + 3] = _mm256_shuffle_ps(u[i + 1], u[i + 3], 0xEE);
    }
    for (int i = 0; i < 4; ++i) {
        _mm256_store_ps(out[col + i], _mm256_permute2f128_ps(v[i], v[i + 4], 0x20));
        _mm256_store_ps(out[col + i + 4], _mm256_permute2f128_ps(v[i], v[i + 4], 0x31));
    }
#else
    for (int c = 0; c < kBlock; ++c)
        for (int l = 0; l < kBlock; ++l) out[col + c][l] = in[l][col + c];
#endif
}

// Shades the pack's lanes and empties it; returns the number written.
template <int N>
int flush_pack(PixelPack& p, PackFn flush, const ScreenTriangle& tri, const ShadeContext& ctx) {
    for (int l = p.n; l < kBlock; ++l)  // ordinary numbers in the unfilled lanes
        for (int k = 0; k < N; ++k) p.by_lane[l][k] = p.by_lane[0][k];
    for (int col = 0; col < N; col += kBlock) transpose8(p.by_lane, col, p.lanes.value);
    int written = flush(p, tri, ctx);
    p.n = 0;
    return written;
}

// interpolate<N> into a packed lane (out 32-byte aligned), whole vectors
// spelled out: inlined into draw_rows, GCC 12 otherwise may split it into N
// scalar multiply-adds. The same expression per attribute, so the same bits.
template <int N>
[[gnu::always_inline]] inline void pack_lane(float* __restrict out, const float* __restrict start, float t,
                                             const float* __restrict step) {
#if defined(__AVX__)
    int k = 0;
    for (const __m256 t8 = _mm256_set1_ps(t); k + 8 <= N; k += 8)
        _mm256_store_ps(out + k, _mm256_add_ps(_mm256_loadu_ps(start + k), _mm256_mul_ps(t8, _mm256_loadu_ps(step + k))));
    if constexpr (N % 8 >= 4) {
        _mm_store_ps(out + k, _mm_add_ps(_mm_loadu_ps(start + k), _mm_mul_ps(_mm_set1_ps(t), _mm_loadu_ps(step + k))));
        k += 4;
    }
    for (; k < N; ++k) out[k] = start[k] + t * step[k];
#else
    interpolate<N>(out, start, t, step);
#endif
}

// Adds pixel x of the row whose pixel 0 is at index `row` from the pack's
// base, with attributes start[k] + t * step[k] of the span from xl, to the
// pack, flushing it when full; returns the number written.
template <int N>
int pack_at(float xl, const float* start, const float* step, int x, int32_t row, PixelPack& p, PackFn flush,
            const ScreenTriangle& tri, const ShadeContext& ctx) {
    const int l = p.n++;
    const float t = (static_cast<float>(x) + 0.5f) - xl;  // RowLanes::Local's t and at
    pack_lane<N>(p.by_lane[l], start, t, step);
    p.pixel[l] = row + x;  // < 2^28 (kMaxFramebufferSide)
    return p.n == kBlock ? flush_pack<N>(p, flush, tri, ctx) : 0;
}

// The index from the pack's base of the row whose pixels start at `depth`
// (the same in the colour buffer: one layout).
inline int32_t row_index(const PixelPack& p, const float* depth) { return static_cast<int32_t>(depth - p.depth); }

// Adds pixels [i0, i1) of the row at `depth` to the pack.
template <int N>
int pack_pixels(float xl, const float* start, const float* step, int i0, int i1, const float* depth, PixelPack& p,
                PackFn flush, const ScreenTriangle& tri, const ShadeContext& ctx) {
    const int32_t row = row_index(p, depth);
    int written = 0;
    for (int x = i0; x < i1; ++x) written += pack_at<N>(xl, start, step, x, row, p, flush, tri, ctx);
    return written;
}

// The pixels [i0, i1) of a textured span, block by block: a block with more
// than `limit` live lanes (depth test first) is shaded on the row, runs of
// whole live blocks in one call (fill_live: not tested again); the live
// lanes of the others go to the pack, so that
// texturing, whose cost is per block whatever its live lanes, is paid on
// full blocks. The depth test here is only a filter: stored zinv only grows,
// so a lane that fails now fails at the write, which tests again.
template <int N>
int route_blocks(const Span& s, int i0, int i1, uint32_t* color, float* depth, int limit, PixelPack& p,
                 const Kernels& k, const ScreenTriangle& tri, const ShadeContext& ctx) {
    const int32_t row = row_index(p, depth);
    int written = 0, run = i0;  // [run, base): whole live blocks not filled yet
    for (int base = i0; base < i1; base += kBlock) {
        unsigned live = live_lanes(s, base, i1 - base, depth);
        if (live == kAllLanes && limit < kBlock) continue;
        if (run < base) written += k.fill_live(s, run, base, tri, ctx, color, depth);
        run = std::min(base + kBlock, i1);
        if (__builtin_popcount(live) > limit) {  // only with a limit below kBlock - 1 (tests)
            written += k.fill(s, base, run, tri, ctx, color, depth);
            continue;
        }
        for (; live != 0; live &= live - 1)
            written += pack_at<N>(s.xl, s.start, s.step, base + __builtin_ctz(live), row, p, k.pack, tri, ctx);
    }
    if (run < i1) written += k.fill_live(s, run, i1, tri, ctx, color, depth);
    return written;
}

// A span's attribute steps per pixel: (right[k] - left[k]) / width, as a
// product with 1 / width (whole vector operations: see interpolate).
template <int N>
[[gnu::always_inline]] inline void span_steps(const float* __restrict left, const float* __restrict right, float inv_width,
                                              float* __restrict step) {
    for (int k = 0; k < N; ++k) step[k] = (right[k] - left[k]) * inv_width;
}

#ifdef RASTER_SLOW_SPANS
// Test-only (cmake -DRASTER_SLOW_SPANS=ON): a busy loop per span, so the
// benchmark comparison and the instruction-count check can be shown to catch
// a slowdown.
[[gnu::noinline]] void slow_down_span() {
    static volatile unsigned sink = 0;
    for (unsigned i = 0; i < 64; ++i) sink = sink + i;
}
#endif

// The spans of rows [first_row, first_row + count), N attributes each
// (with_attrib_count). Sampled (samples_texture): every row through
// route_blocks; else short rows packed, the others block by block.
// A covered row's 1 / (xr - xl) (and the slow-spans demo's delay, once per row).
RASTER_ALWAYS_INLINE float row_inv_width(const RowSpan& row) {
#ifdef RASTER_SLOW_SPANS
    slow_down_span();
#endif
    return 1.0f / (row.xr - row.xl);
}

// A long row as fill_span's Span.
template <int N>
RASTER_ALWAYS_INLINE void row_span(const RowSpan& row, float inv_width, Span& span) {
    span.xl = row.xl;
    for (int k = 0; k < N; ++k) span.start[k] = row.left[k];
    span_steps<N>(row.left, row.right, inv_width, span.step);
}

// Out of line, so the dispatch on N calls it with its arguments in
// registers rather than through a lambda's captures (and, for the sampling
// recipes, so that GCC inlines no less into the untextured loop).
template <int N, bool Sampled>
[[gnu::noinline]] void draw_rows(const ScreenTriangle& tri, const RowSpan* rows, int first_row, int count,
                                 const ShadeContext& ctx, Framebuffer& fb, PixelCounts& counts) {
    const Kernels recipe = kernels(tri.flags, ctx.encoding);
    const int limit = Sampled ? textured_pack_limit.load(std::memory_order_relaxed) : 0;
    uint32_t* color = fb.color_row(first_row);
    float* depth = fb.depth_row(first_row);
    PixelPack pack;
    pack.color = color, pack.depth = depth;
    Span span;
    uint64_t shaded = 0, written = 0;
    for (int r = 0; r < count; ++r, color += fb.width, depth += fb.width) {
        const RowSpan& row = rows[r];
        if (row.first >= row.end) continue;
        const float inv_width = row_inv_width(row);
        const int n = row.end - row.first;
        shaded += static_cast<uint64_t>(n);
        if (!Sampled && n <= kPackWidth) {  // the row's own values, no Span copy
            alignas(32) float step[N];
            span_steps<N>(row.left, row.right, inv_width, step);
            written += static_cast<uint64_t>(
                pack_pixels<N>(row.xl, row.left, step, row.first, row.end, depth, pack, recipe.pack, tri, ctx));
            continue;
        }
        row_span<N>(row, inv_width, span);
        if constexpr (Sampled)
            written += static_cast<uint64_t>(route_blocks<N>(span, row.first, row.end, color, depth, limit, pack, recipe, tri, ctx));
        else
            written += static_cast<uint64_t>(recipe.fill(span, row.first, row.end, tri, ctx, color, depth));
    }
    if (pack.n > 0) written += static_cast<uint64_t>(flush_pack<N>(pack, recipe.pack, tri, ctx));
    counts.shaded += shaded;
    counts.written += written;
}

}  // namespace

// Triangles of more rows than this in the clip, wider than kPackWidth, are
// drawn with a pack of their own (draw_triangle with a carry): those are the
// large ones. Any value gives the same bytes.
constexpr int kCarryRows = 8;

// A PixelPack kept from one draw_triangle call to the next, based at the
// framebuffer's pixel 0, with what its lanes' triangles share.
struct PackCarry::State {
    PixelPack pack;
    ScreenTriangle tri{};    // their per-triangle values (a copy: the caller reuses its triangle)
    PackFn shade = nullptr;  // their recipe's packed kernel
    int (*flush)(PixelPack&, PackFn, const ScreenTriangle&, const ShadeContext&) = nullptr;  // flush_pack<their N>
    int earlier = 0;  // lanes [0, earlier) hold earlier triangles' pixels
    int flush_now(const ShadeContext& ctx) {
        earlier = 0;
        return pack.n > 0 ? flush(pack, shade, tri, ctx) : 0;
    }
};

namespace {

// Whether two triangles' kernels read the same per-triangle values: every
// field but the vertices, the bounds and the edge side, bit for bit.
[[gnu::always_inline]] inline bool same_values(const ScreenTriangle& a, const ScreenTriangle& b) {
    constexpr size_t lo = offsetof(ScreenTriangle, rho), hi = offsetof(ScreenTriangle, x0);
    constexpr size_t small_lo = offsetof(ScreenTriangle, uv_attr), small_hi = offsetof(ScreenTriangle, short_edges_left);
    const auto* pa = reinterpret_cast<const unsigned char*>(&a);
    const auto* pb = reinterpret_cast<const unsigned char*>(&b);
#if defined(__AVX2__)
    // The same bytes in whole vectors (memcmp is a call): three of 32 and the small fields' 5.
    static_assert(hi - lo == 96 && small_hi - small_lo == 5);
    auto at = [](const unsigned char* q) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q)); };
    __m256i diff = _mm256_xor_si256(at(pa + lo), at(pb + lo));
    diff = _mm256_or_si256(diff, _mm256_xor_si256(at(pa + lo + 32), at(pb + lo + 32)));
    diff = _mm256_or_si256(diff, _mm256_xor_si256(at(pa + lo + 64), at(pb + lo + 64)));
    uint32_t small_a, small_b;  // uv_attr .. flags, then wide
    std::memcpy(&small_a, pa + small_lo, 4), std::memcpy(&small_b, pb + small_lo, 4);
    return _mm256_testz_si256(diff, diff) && small_a == small_b && pa[small_lo + 4] == pb[small_lo + 4];
#else
    return std::memcmp(pa + lo, pb + lo, hi - lo) == 0 && std::memcmp(pa + small_lo, pb + small_lo, small_hi - small_lo) == 0;
#endif
}

// Whether lanes [0, lanes) of the pack hold pixel `index`.
inline bool holds(const PixelPack& p, int lanes, int32_t index) {
#if defined(__AVX2__)
    const __m256i in = first_lanes(lanes);
    const __m256i eq = _mm256_cmpeq_epi32(_mm256_maskload_epi32(p.pixel, in), _mm256_set1_epi32(index));
    return _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_and_si256(eq, in))) != 0;
#else
    for (int l = 0; l < lanes; ++l)
        if (p.pixel[l] == index) return true;
    return false;
#endif
}

// pack_pixels into the carry: a pixel an earlier triangle's lane holds
// (overlapping neighbours) first flushes the pack, so that the earlier one
// is written first.
template <int N>
int carry_pixels(float xl, const float* start, const float* step, int i0, int i1, int32_t row, PackCarry::State& c,
                 const ShadeContext& ctx) {
    int written = 0;
    for (int x = i0; x < i1; ++x) {
        if (c.earlier > 0 && holds(c.pack, c.earlier, row + x)) written += c.flush_now(ctx);
        written += pack_at<N>(xl, start, step, x, row, c.pack, c.shade, c.tri, ctx);
        if (c.pack.n == 0) c.earlier = 0;  // flushed when full
    }
    return written;
}

// draw_rows for an untextured recipe, the short rows' pixels into the carry
// (continuing the previous triangle's pack when its lanes share the recipe
// and the per-triangle values); the pack is flushed before any longer row
// is filled, so pixels are written in submission order.
template <int N>
[[gnu::noinline]] void draw_rows_carried(const ScreenTriangle& tri, const RowSpan* rows, int first_row, int count,
                                         const ShadeContext& ctx, Framebuffer& fb, PixelCounts& counts,
                                         PackCarry::State& c) {
    const Kernels recipe = kernels(tri.flags, ctx.encoding);
    uint64_t shaded = 0, written = 0;
    if (c.pack.n > 0 && !(c.shade == recipe.pack && c.flush == &flush_pack<N> && same_values(c.tri, tri)))
        written += static_cast<uint64_t>(c.flush_now(ctx));
    if (c.pack.n == 0) c.tri = tri, c.shade = recipe.pack, c.flush = &flush_pack<N>;
    c.earlier = c.pack.n;
    uint32_t* color = fb.color_row(first_row);
    float* depth = fb.depth_row(first_row);
    Span span;
    for (int r = 0; r < count; ++r, color += fb.width, depth += fb.width) {
        const RowSpan& row = rows[r];
        if (row.first >= row.end) continue;
        const float inv_width = row_inv_width(row);
        const int n = row.end - row.first;
        shaded += static_cast<uint64_t>(n);
        if (n <= kPackWidth) {
            alignas(32) float step[N];
            span_steps<N>(row.left, row.right, inv_width, step);
            written += static_cast<uint64_t>(
                carry_pixels<N>(row.xl, row.left, step, row.first, row.end, row_index(c.pack, depth), c, ctx));
            continue;
        }
        written += static_cast<uint64_t>(c.flush_now(ctx));
        row_span<N>(row, inv_width, span);
        written += static_cast<uint64_t>(recipe.fill(span, row.first, row.end, tri, ctx, color, depth));
    }
    counts.shaded += shaded;
    counts.written += written;
}

}  // namespace

void set_textured_pack_limit(int lanes) {
    textured_pack_limit.store(lanes < 0 ? kTexturedPackLimit : std::min(lanes, kBlock), std::memory_order_relaxed);
}

namespace {
// The spans of the rows, through the recipe's draw_rows.
[[gnu::always_inline]] inline void draw_rows_of(const ScreenTriangle& tri, const RowSpan* rows, int first_row, int count,
                                                const ShadeContext& ctx, Framebuffer& fb, PixelCounts& counts) {
    const bool sampled = samples_texture(tri.flags);
    with_attrib_count(tri, [&](auto n) {
        if (sampled) draw_rows<n(), true>(tri, rows, first_row, count, ctx, fb, counts);
        else draw_rows<n(), false>(tri, rows, first_row, count, ctx, fb, counts);
    });
}

[[gnu::always_inline]] inline void polygon_rows(const ScreenTriangle& tri, const RowSpan* rows, int first_row, int count,
                                                const ShadeContext& ctx, Framebuffer& fb, PixelCounts& counts) {
    draw_rows_of(tri, rows, first_row, count, ctx, fb, counts);
}
}  // namespace

void draw_polygon_rows(const ScreenTriangle& tri, const RowSpan* rows, int first_row, int count,
                       const ShadeContext& ctx, Framebuffer& fb, PixelCounts& counts) {
    polygon_rows(tri, rows, first_row, count, ctx, fb, counts);
}

void draw_triangle(const ScreenTriangle& tri, const Rect& clip, const ShadeContext& ctx,
                   RowSpan* rows, Framebuffer& fb, PixelCounts& counts) {
    int first_row = 0;
    int count = compute_polygon_rows(tri, clip, rows, &first_row);
    if (count > 0) polygon_rows(tri, rows, first_row, count, ctx, fb, counts);
}

PackCarry::PackCarry() : state_(std::make_unique<State>()) {}
PackCarry::~PackCarry() = default;
PackCarry::PackCarry(PackCarry&&) noexcept = default;
PackCarry& PackCarry::operator=(PackCarry&&) noexcept = default;

void start_carry(PackCarry& carry, Framebuffer& fb) {
    PackCarry::State& c = carry.state();
    c.pack.n = 0, c.earlier = 0;
    c.pack.color = fb.color.data(), c.pack.depth = fb.depth.data();
}

void flush_carry(PackCarry& carry, const ShadeContext& ctx, PixelCounts& counts) {
    counts.written += static_cast<uint64_t>(carry.state().flush_now(ctx));
}

void draw_triangle(const ScreenTriangle& tri, const Rect& clip, const ShadeContext& ctx, RowSpan* rows,
                   Framebuffer& fb, PixelCounts& counts, PackCarry& carry) {
    int first_row = 0;
    const int count = compute_polygon_rows(tri, clip, rows, &first_row);
    if (count <= 0) return;
    PackCarry::State& c = carry.state();
    // Textured triangles have their own packs, and so do wide ones of more
    // than kCarryRows rows (mostly long rows, whose check for pending pixels
    // would cost more than the few short rows gain): the carried pixels first.
    if (samples_texture(tri.flags) ||
        (count > kCarryRows && std::min(tri.x1, clip.x1) - std::max(tri.x0, clip.x0) > kPackWidth)) {
        counts.written += static_cast<uint64_t>(c.flush_now(ctx));
        return polygon_rows(tri, rows, first_row, count, ctx, fb, counts);
    }
    with_attrib_count(tri, [&](auto n) { draw_rows_carried<n()>(tri, rows, first_row, count, ctx, fb, counts, c); });
}

bool may_discard(const ScreenTriangle& tri) {
    if (tri.flags & kVaryAlpha) return true;  // mask_by_vertex_alpha
    // The textured shaders discard where alpha x a < cutoff, a in [0, 1]:
    // that product lies between 0 and alpha, so a cutoff at or below both
    // never discards (NaN alpha or cutoff: assumed to).
    return (tri.flags & kTextured) && !(tri.alpha_cutoff <= std::min(tri.alpha, 0.0f));
}

namespace {

// compute_polygon_rows with the fewest attributes (zinv among them): the
// same edges and rows, and attribute 0 by the same element-wise
// expressions, so the same bits.
constexpr int kDepthAttribs = 4;
int depth_rows(const ScreenTriangle& tri, const Rect& clip, RowSpan* rows, int* first_row) {
    return polygon_rows(tri, clip, rows, first_row,
                        [](auto&& f) { f(std::integral_constant<int, kDepthAttribs>{}); });
}

// One row's pixels [first, end) through the depth test and write, zinv as
// the shading kernels compute it (zinv_at / zinv8 with span_steps' step).
int depth_row(const RowSpan& row, float* depth) {
    float step;
    span_steps<1>(row.left, row.right, row_inv_width(row), &step);
    const float start = row.left[0], xl = row.xl;
    int passed = 0, x = row.first;
#if defined(__AVX__)
    for (; x + kBlock <= row.end; x += kBlock) {
        const __m256 z = zinv8(start, step, xl, x);
        const __m256 old = _mm256_loadu_ps(depth + x);
        const __m256 pass = _mm256_cmp_ps(z, old, _CMP_GT_OQ);
        _mm256_storeu_ps(depth + x, _mm256_blendv_ps(old, z, pass));
        passed += __builtin_popcount(static_cast<unsigned>(_mm256_movemask_ps(pass)));
    }
#endif
    for (; x < row.end; ++x) {
        const float z = zinv_at(start, step, xl, x);
        const bool pass = z > depth[x];
        depth[x] = pass ? z : depth[x];
        passed += pass;
    }
    return passed;
}

}  // namespace

uint64_t draw_triangle_depth(const ScreenTriangle& tri, const Rect& clip, RowSpan* rows, Framebuffer& fb) {
    int first_row = 0;
    const int count = depth_rows(tri, clip, rows, &first_row);
    uint64_t passed = 0;
    float* depth = fb.depth_row(first_row);
    for (int r = 0; r < count; ++r, depth += fb.width)
        if (rows[r].first < rows[r].end) passed += static_cast<uint64_t>(depth_row(rows[r], depth));
    return passed;
}

namespace {
inline void depth_tested_write(Framebuffer& fb, int x, int y, float zinv, uint32_t color, PixelCounts& counts) {
    size_t i = static_cast<size_t>(y) * fb.width + x;
    ++counts.shaded;
    if (zinv > fb.depth[i]) {
        fb.depth[i] = zinv;
        fb.color[i] = color;
        ++counts.written;
    }
}
}  // namespace

void draw_line(const ScreenLine& l, const Rect& clip, Framebuffer& fb, PixelCounts& counts) {
    int k0 = 0, k1 = l.steps;
    float dx = l.x1 - l.x0, dy = l.y1 - l.y0, dz = l.z1 - l.z0;
    if (l.steps > 0) {
        // Only the samples that can land in the clip rectangle, with a margin:
        // sample k is at start + (k / steps) * delta either way.
        bool x_major = std::abs(dx) >= std::abs(dy);
        float d = x_major ? dx : dy, start = x_major ? l.x0 : l.y0;
        float lo = static_cast<float>(x_major ? clip.x0 : clip.y0) - 2.0f;
        float hi = static_cast<float>(x_major ? clip.x1 : clip.y1) + 2.0f;
        if (d != 0.0f) {
            float ka = (lo - start) / d * l.steps, kb = (hi - start) / d * l.steps;
            float kmin = std::floor(std::min(ka, kb)), kmax = std::ceil(std::max(ka, kb));
            k0 = static_cast<int>(std::clamp(kmin, 0.0f, static_cast<float>(l.steps)));
            k1 = static_cast<int>(std::clamp(kmax, 0.0f, static_cast<float>(l.steps)));
        }
    }
    const float inv_steps = l.steps > 0 ? 1.0f / static_cast<float>(l.steps) : 0.0f;
    PixelCounts line_counts;  // a local: kept in registers through the loop
    for (int k = k0; k <= k1; ++k) {
        float t = static_cast<float>(k) * inv_steps;
        float x = l.x0 + t * dx, y = l.y0 + t * dy;
        int px = static_cast<int>(std::floor(x)), py = static_cast<int>(std::floor(y));
        if (px < clip.x0 || px >= clip.x1 || py < clip.y0 || py >= clip.y1) continue;
        depth_tested_write(fb, px, py, l.z0 + t * dz, l.color, line_counts);
    }
    counts.add(line_counts);
}

void draw_point(const ScreenPoint& p, Framebuffer& fb, PixelCounts& counts) {
    depth_tested_write(fb, p.x, p.y, p.zinv, p.color, counts);
}

}  // namespace raster
