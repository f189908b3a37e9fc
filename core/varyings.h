// The varyings a screen triangle carries and where each sits in
// ScreenVertex::a: written by setup's `assemble`, read by the span kernels.
// One table, so that the two cannot drift apart.
#pragma once

#include <array>
#include <cstdint>
#include <type_traits>

namespace raster {

// A triangle's shading recipe, fixed at setup.
enum ShadeFlags : uint8_t {
    kLit = 1,           // per-pixel illumination (else colour straight from attributes)
    kVaryColor = 2,     // colour / reflectance interpolated (else ScreenTriangle::rho)
    kSmoothNormal = 4,  // normal interpolated (else ScreenTriangle::normal); only with kLit
    kTextured = 8,      // times the base-colour texture at the interpolated uv
    kEmissive = 16,     // plus ScreenTriangle::emissive (SPEC.md "Emissive"), else no emission
    kEmissiveTextured = 32,  // emission times the emissive texture at its own uv
    kVaryAlpha = 64,    // MASK with an interpolated COLOR_0.a: tested after the shader
};

// Attributes carried across a triangle, beyond zinv: position (3), normal (3),
// reflectance or colour (3), base-colour texture coordinates (2), emissive
// texture coordinates (2, only when they differ from the base colour's),
// MASK's per-vertex alpha (1, only when it varies) at most.
inline constexpr int kMaxVaryings = 14;
inline constexpr int kMaxAttribs = kMaxVaryings + 1;  // a[0] is zinv
// A triangle is wide when it has more varyings than kBaseVaryings (the
// emissive texture's own uv, MASK's alpha): setup and the tiler's packing
// handle the slots past kBaseAttribs only then. The raster loops run over
// the recipe's own count rounded up to a fixed trip (core/raster.cpp,
// with_attrib_count), so the common case pays for none of the tail.
inline constexpr int kBaseVaryings = 11;
inline constexpr int kBaseAttribs = kBaseVaryings + 1;

// The fixed trip count that attribute loops over a triangle's first n
// attributes run (a fixed count is straight-line vector code; the few extra
// entries are computed and never read): 4, 8, kBaseAttribs or kMaxAttribs.
// The raster loops (core/raster.cpp) and the tiler's packed copies
// (tiler/packed_triangle.cpp) both take it from here, so what packing keeps
// is exactly what rasterization reads. Calls f with the trip as a
// std::integral_constant.
template <class F>
[[gnu::always_inline]] inline decltype(auto) with_attrib_trip(int n, F&& f) {
    if (n <= 4) return f(std::integral_constant<int, 4>{});
    if (n <= 8) return f(std::integral_constant<int, 8>{});
    if (n <= kBaseAttribs) return f(std::integral_constant<int, kBaseAttribs>{});
    return f(std::integral_constant<int, kMaxAttribs>{});
}

// Where a triangle's varyings sit in ScreenVertex::a (index 0 is zinv), in
// this order: [position 3 if kLit] [normal 3 if kSmoothNormal]
// [colour or rho 3 if kVaryColor] [uv 2 if kTextured], then the tail that
// only some triangles have and whose place the triangle records
// (ScreenTriangle::emissive_uv_attr, alpha_attr): the emissive texture's
// own uv (2) unless it reads the base colour's, then MASK's alpha (1) with
// kVaryAlpha. kAbsent where the recipe has no such varying.
struct VaryingLayout {
    static constexpr int kAbsent = -1;
    int position = kAbsent, normal = kAbsent, color = kAbsent, uv = kAbsent;
    int tail = 1;  // the first index after the fixed part
};

inline constexpr int kPositionSize = 3, kNormalSize = 3, kColorSize = 3, kUvSize = 2, kAlphaSize = 1;

constexpr VaryingLayout varying_layout(unsigned flags) {
    VaryingLayout v;
    int k = 1;
    if (flags & kLit) v.position = k, k += kPositionSize;
    if (flags & kSmoothNormal) v.normal = k, k += kNormalSize;
    if (flags & kVaryColor) v.color = k, k += kColorSize;
    if (flags & kTextured) v.uv = k, k += kUvSize;
    v.tail = k;
    return v;
}

// The fixed part always fits the straight-line loops; the tail is what
// makes a triangle wide; the widest fits ScreenVertex::a.
inline constexpr unsigned kAllFixed = kLit | kSmoothNormal | kVaryColor | kTextured;
static_assert(varying_layout(kAllFixed).tail == kBaseAttribs);
static_assert(varying_layout(kAllFixed).tail + kUvSize + kAlphaSize == kMaxAttribs);
static_assert(varying_layout(kLit).position == 1 && varying_layout(kLit | kSmoothNormal).normal == 4);
static_assert(varying_layout(kVaryColor | kTextured).uv == 4 && varying_layout(kTextured).uv == 1);


// varying_layout of each combination of the fixed flags, computed once: a
// lookup per triangle (setup, the raster loops, the tiler's packing) rather
// than the layout's arithmetic.
inline constexpr auto kFixedLayouts = [] {
    std::array<VaryingLayout, kAllFixed + 1> layouts{};
    for (unsigned fixed = 0; fixed <= kAllFixed; ++fixed) layouts[fixed] = varying_layout(fixed);
    return layouts;
}();

// How many attributes (zinv first) a triangle's kernels read: its recipe's
// fixed part, then the emissive texture's own uv and MASK's alpha where the
// triangle has them (at the places it records). The attribute loops run
// over with_attrib_trip of it, and the tiler packs exactly those.
constexpr int used_attribs(unsigned flags, int emissive_uv_attr, int alpha_attr) {
    int n = kFixedLayouts[flags & kAllFixed].tail;
    if ((flags & kEmissiveTextured) && emissive_uv_attr + kUvSize > n) n = emissive_uv_attr + kUvSize;
    if ((flags & kVaryAlpha) && alpha_attr + kAlphaSize > n) n = alpha_attr + kAlphaSize;
    return n;
}
}  // namespace raster
