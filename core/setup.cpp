#include "core/setup.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "core/framebuffer.h"
#include "core/lighting.h"

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace raster {

namespace {

// A vertex in camera space with its raw (not yet zinv-weighted) attributes;
// the unused tail of `a` is zero, so that loops over all of it (fixed trip
// counts vectorise into straight-line code) read defined values.
struct ClipVertex {
    glm::vec3 q;
    float a[kMaxVaryings];
};

// A polygon being clipped: at most 3 + one vertex per plane.
struct Polygon {
    ClipVertex v[8];
    int n = 0;
    bool wide = false;  // varyings past kBaseVaryings in use
};

// Clip planes in camera space, as signed distances (inside when >= 0).
enum Plane { kNear, kLeft, kRight, kTop, kBottom, kPlaneCount };

float plane_distance(int plane, glm::vec3 q, const FrameSetup& fs) {
    float f = fs.camera.focal;
    float gx = 0.5f * fs.width + kGuardBand;  // x = f qx / qz + W/2 within [-G, W + G]
    float gy = 0.5f * fs.height + kGuardBand;
    switch (plane) {
        case kNear: return q.z - fs.near;
        case kLeft: return f * q.x + gx * q.z;
        case kRight: return gx * q.z - f * q.x;
        case kTop: return f * q.y + gy * q.z;
        case kBottom: return gy * q.z - f * q.y;
    }
    return 0.0f;
}

// The planes a vertex is outside of, one bit per plane; the same
// distances as plane_distance, computed all at once.
unsigned outcode(glm::vec3 q, const FrameSetup& fs) {
    float f = fs.camera.focal;
    float gx = 0.5f * fs.width + kGuardBand, gy = 0.5f * fs.height + kGuardBand;
    float fx = f * q.x, fy = f * q.y, zx = gx * q.z, zy = gy * q.z;
    return unsigned(!(q.z - fs.near >= 0.0f)) << kNear | unsigned(!(fx + zx >= 0.0f)) << kLeft |
           unsigned(!(zx - fx >= 0.0f)) << kRight | unsigned(!(fy + zy >= 0.0f)) << kTop |
           unsigned(!(zy - fy >= 0.0f)) << kBottom;
}

bool vertex_less(const ClipVertex& a, const ClipVertex& b) {
    if (a.q.x != b.q.x) return a.q.x < b.q.x;
    if (a.q.y != b.q.y) return a.q.y < b.q.y;
    return a.q.z < b.q.z;
}

// The point where edge (a, b) meets the plane, computed from the endpoints in
// a fixed order so that two triangles sharing the edge get the same vertex.
ClipVertex intersect(const ClipVertex& a, const ClipVertex& b, int plane, const FrameSetup& fs, bool wide) {
    const ClipVertex& p = vertex_less(a, b) ? a : b;
    const ClipVertex& q = vertex_less(a, b) ? b : a;
    float dp = plane_distance(plane, p.q, fs);
    float dq = plane_distance(plane, q.q, fs);
    float t = dp / (dp - dq);
    ClipVertex r;
    r.q = p.q + t * (q.q - p.q);
    if (plane == kNear) r.q.z = fs.near;  // exactly on the plane, never a hair behind it
    for (int k = 0; k < kBaseVaryings; ++k) r.a[k] = p.a[k] + t * (q.a[k] - p.a[k]);
    if (wide)
        for (int k = kBaseVaryings; k < kMaxVaryings; ++k) r.a[k] = p.a[k] + t * (q.a[k] - p.a[k]);
    return r;
}

// Sutherland-Hodgman against one plane.
void clip_polygon(Polygon& poly, int plane, const FrameSetup& fs) {
    Polygon out;
    out.wide = poly.wide;
    for (int i = 0; i < poly.n; ++i) {
        const ClipVertex& cur = poly.v[i];
        const ClipVertex& next = poly.v[(i + 1) % poly.n];
        bool cur_in = plane_distance(plane, cur.q, fs) >= 0.0f;
        bool next_in = plane_distance(plane, next.q, fs) >= 0.0f;
        if (cur_in) out.v[out.n++] = cur;
        if (cur_in != next_in) out.v[out.n++] = intersect(cur, next, plane, fs, poly.wide);
    }
    poly = out;
}

// Clips the polygon against the planes in `mask`. Returns false when nothing is left.
bool clip(Polygon& poly, unsigned mask, const FrameSetup& fs) {
    for (int p = 0; p < kPlaneCount && poly.n >= 3; ++p)
        if (mask & (1u << p)) clip_polygon(poly, p, fs);
    return poly.n >= 3;
}

// The lab's VertexShader: pinhole projection of a camera-space point. The
// one expression of it: per vertex (camera_vertex) and per clipped vertex.
void project_point(glm::vec3 q, const FrameSetup& fs, float& x, float& y, float& zinv) {
    zinv = 1.0f / q.z;
    x = fs.camera.focal * q.x * zinv + 0.5f * fs.width;
    y = fs.camera.focal * q.y * zinv + 0.5f * fs.height;
}

// A screen vertex from its projection and raw attributes (weighted by zinv).
ScreenVertex weighted(float x, float y, float zinv, const float (&a)[kMaxVaryings], bool wide) {
    ScreenVertex s;
    s.x = x;
    s.y = y;
    s.a[0] = zinv;
    for (int k = 0; k < kBaseVaryings; ++k) s.a[k + 1] = a[k] * zinv;
    if (wide)
        for (int k = kBaseVaryings; k < kMaxVaryings; ++k) s.a[k + 1] = a[k] * zinv;
    return s;
}

ScreenVertex project(const ClipVertex& c, const FrameSetup& fs, bool wide) {
    float x, y, zinv;
    project_point(c.q, fs, x, y, zinv);
    return weighted(x, y, zinv, c.a, wide);
}

template <class V>
bool screen_less(const V& a, const V& b) {
    return a.y < b.y || (a.y == b.y && a.x < b.x);
}

// The plane a(x, y) through the three sorted vertices' values of attribute
// k: its gradient from the edges e1 = v1 - v0, e2 = v2 - v0 (`cross` = e1 x e2).
glm::vec2 plane_gradient(const ScreenTriangle& t, int k, float cross) {
    const ScreenVertex &a = t.v[0], &b = t.v[1], &c = t.v[2];
    float e1x = b.x - a.x, e1y = b.y - a.y, e2x = c.x - a.x, e2y = c.y - a.y;
    float d1 = b.a[k] - a.a[k], d2 = c.a[k] - a.a[k];
    return {(d1 * e2y - d2 * e1y) / cross, (d2 * e1x - d1 * e2x) / cross};
}

void set_texture_gradients(ScreenTriangle& t, float cross) {
    glm::vec2 gu = plane_gradient(t, t.uv_attr, cross), gv = plane_gradient(t, t.uv_attr + 1, cross);
    glm::vec2 gz = plane_gradient(t, 0, cross);
    t.du_dx = gu.x, t.du_dy = gu.y, t.dv_dx = gv.x, t.dv_dy = gv.y, t.dz_dx = gz.x, t.dz_dy = gz.y;
}

void set_emissive_gradients(ScreenTriangle& t, float cross) {
    glm::vec2 gu = plane_gradient(t, t.emissive_uv_attr, cross);
    glm::vec2 gv = plane_gradient(t, t.emissive_uv_attr + 1, cross);
    glm::vec2 gz = plane_gradient(t, 0, cross);
    t.deu_dx = gu.x, t.deu_dy = gu.y, t.dev_dx = gv.x, t.dev_dy = gv.y, t.dz_dx = gz.x, t.dz_dy = gz.y;
}

// Sorts the vertices by (y, x) and finds the covered pixel bounds. False
// when the triangle covers no pixel centre: decided before any attribute is
// touched.
template <class V>
bool place(const V (&p)[3], const FrameSetup& fs, Placement& pl) {
    int* v = pl.order;
    v[0] = 0, v[1] = 1, v[2] = 2;
    if (screen_less(p[v[1]], p[v[0]])) std::swap(v[0], v[1]);
    if (screen_less(p[v[2]], p[v[1]])) std::swap(v[1], v[2]);
    if (screen_less(p[v[1]], p[v[0]])) std::swap(v[0], v[1]);
    const V &a = p[v[0]], &b = p[v[1]], &c = p[v[2]];
    pl.cross = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (!(pl.cross != 0.0f)) return false;  // zero area (or NaN)
    float xmin = std::min({a.x, b.x, c.x}), xmax = std::max({a.x, b.x, c.x});
    // Pixels whose centre lies in [min, max): first = ceil(min - 0.5).
    auto first_centre = [](float v, int limit) {
        float f = std::ceil(v - 0.5f);
        return static_cast<int32_t>(std::clamp(f, 0.0f, static_cast<float>(limit)));
    };
    pl.x0 = first_centre(xmin, fs.width);
    pl.x1 = first_centre(xmax, fs.width);
    pl.y0 = first_centre(a.y, fs.height);
    pl.y1 = first_centre(c.y, fs.height);
    return pl.x0 < pl.x1 && pl.y0 < pl.y1;
}

// The placement's bounds and edge side, and the texture gradients of the
// (already sorted) vertices in t.v; `flags` is t.flags, passed in so that
// an assemble whose recipe is known has its tests fold (inlined).
[[gnu::always_inline]] inline void finish_placed(ScreenTriangle& t, const Placement& pl, unsigned flags) {
    t.x0 = pl.x0, t.y0 = pl.y0, t.x1 = pl.x1, t.y1 = pl.y1;
    t.short_edges_left = pl.cross < 0.0f;
    if (flags & kTextured) set_texture_gradients(t, pl.cross);
    if (flags & kEmissiveTextured) set_emissive_gradients(t, pl.cross);
}

// Stores the vertices sorted by (y, x), decides which side the short edges
// are on and the covered pixel bounds. False when the triangle covers no
// pixel centre.
bool finish_triangle(ScreenTriangle& t, const ScreenVertex& p0, const ScreenVertex& p1,
                     const ScreenVertex& p2, const FrameSetup& fs) {
    const ScreenVertex p[3] = {p0, p1, p2};
    Placement pl;
    if (!place(p, fs, pl)) return false;
    for (int k = 0; k < 3; ++k) t.v[k] = p[pl.order[k]];
    finish_placed(t, pl, t.flags);
    return true;
}

bool finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

bool same(const std::array<glm::vec3, 3>& v) { return v[0] == v[1] && v[1] == v[2]; }

// A triangle's corners as setup reads them: from a Triangle (the reference
// path) or in place from a mesh's arrays (the tiled path, which gathers no
// Triangle). One assemble reads both, so the same corner gives the same floats.
struct TriangleCorners {
    static constexpr bool kPlain = false;  // (see MeshCorners)
    const Triangle& t;
    Material material = Material::of(t);
    glm::vec3 pos(int c) const { return t.pos[c]; }
    glm::vec3 normal(int c) const { return t.normal[c]; }
    glm::vec3 rho(int c) const { return t.rho[c]; }
    glm::vec2 uv(int c) const { return t.uv[c]; }
    glm::vec2 emissive_uv(int c) const { return t.emissive_uv[c]; }
    float color_alpha(int c) const { return t.color_alpha[c]; }
    glm::vec3 lit(int c, const Light& light) const { return vertex_color(t.rho[c], t.pos[c], t.normal[c], light); }
};

// kPlain: the mesh's material is plain (plain_material), known at compile
// time, so that assemble's tests of it fold away.
template <bool kPlainMaterial>
struct MeshCorners {
    static constexpr bool kPlain = kPlainMaterial;
    // The arrays every triangle reads, and its vertex numbers, held here so
    // that the stores into the screen triangle (its one-byte fields may alias
    // anything) do not reload them from the mesh.
    MeshCorners(const Mesh& mesh, size_t k, const glm::vec3* lit_colors)
        : m(mesh), material(mesh.material), positions(mesh.positions.data()), normals(mesh.normals.data()),
          colors(mesh.colors.data()), lit_colors(lit_colors),
          v{mesh.indices[3 * k], mesh.indices[3 * k + 1], mesh.indices[3 * k + 2]} {}
    const Mesh& m;
    const Material& material;
    const glm::vec3 *positions, *normals, *colors;
    const glm::vec3* lit_colors;  // vertex_color per vertex, or null
    uint32_t v[3];
    glm::vec3 pos(int c) const { return positions[v[c]]; }
    glm::vec3 normal(int c) const { return normals[v[c]]; }
    glm::vec3 rho(int c) const { return colors[v[c]]; }
    glm::vec2 uv(int c) const { return m.uv_at(v[c]); }
    glm::vec2 emissive_uv(int c) const { return m.emissive_uv_at(v[c]); }
    float color_alpha(int c) const { return m.color_alpha_at(v[c]); }
    glm::vec3 lit(int c, const Light& light) const {
        return lit_colors ? lit_colors[v[c]] : vertex_color(rho(c), pos(c), normal(c), light);
    }
};

// A plain material: no texture, no emission, no MASK (alpha_cutoff < 0) and
// not culled by its alpha, so that none of the tests below depends on it.
bool plain_material(const Material& mat) {
    return mat.texture < 0 && mat.emissive == glm::vec3(0.0f) && !(mat.alpha_cutoff >= 0.0f) &&
           !(mat.alpha < mat.alpha_cutoff);
}

// The material's choices as setup tests them: constants for a plain one.
template <class Corners>
bool textured(const Corners& c) {
    if constexpr (Corners::kPlain) return false;
    else return c.material.texture >= 0;
}
template <class Corners>
bool emits(const Corners& c) {
    if constexpr (Corners::kPlain) return false;
    else return c.material.emissive != glm::vec3(0.0f);
}
template <class Corners>
bool alpha_tested(const Corners& c) {
    if constexpr (Corners::kPlain) return false;
    else return c.material.alpha_cutoff >= 0.0f;
}

template <class Corners, class Get>
bool same_at_corners(const Corners& c, Get get) {
    return get(c, 0) == get(c, 1) && get(c, 1) == get(c, 2);
}

template <class Corners>
bool varies_alpha(const Corners& c) {
    return alpha_tested(c) &&
           !same_at_corners(c, [](const Corners& k, int i) { return k.color_alpha(i); });
}

// The emissive texture reads the base colour's coordinates at every corner.
template <class Corners>
bool emissive_reads_uv(const Corners& c) {
    for (int i = 0; i < 3; ++i)
        if (!(c.emissive_uv(i) == c.uv(i))) return false;
    return true;
}

// What assemble decided: the recipe's flags, where each varying sits and
// each corner's colour (lit per vertex in vertex mode). Held apart from the
// ScreenTriangle so that the per-vertex writes read it from registers.
struct Recipe {
    uint8_t flags;
    VaryingLayout layout;
    uint8_t emissive_uv_attr, alpha_attr;
    bool own_emissive_uv;  // the emissive texture reads its own uv (at emissive_uv_attr)
    bool wide;
    std::array<glm::vec3, 3> color;
};

// The triangle's shading recipe, and its per-triangle fields into `p`
// (flags, constants, varying slots), the same for every piece it is clipped into.
// Inlined: the recipe then stays in registers for the vertex writes.
template <class Corners>
[[gnu::always_inline]] inline Recipe assemble_recipe(const Corners& c, const FrameSetup& fs, ScreenTriangle& p) {
    const Material& mat = c.material;
    Recipe r;
    const bool vary_alpha = varies_alpha(c);
    r.flags = textured(c) ? kTextured : 0;
    // No emission at all (the common case) keeps the kernels without it.
    if (emits(c)) r.flags |= kEmissive;
    if ((r.flags & kEmissive) && mat.emissive_texture >= 0) r.flags |= kEmissiveTextured;
    if (vary_alpha) r.flags |= kVaryAlpha;
    r.own_emissive_uv = (r.flags & kEmissiveTextured) && !((r.flags & kTextured) && emissive_reads_uv(c));
    // Vertex mode lights the corners; the others interpolate rho.
    for (int i = 0; i < 3; ++i) r.color[i] = fs.mode == Mode::Vertex ? c.lit(i, fs.light) : c.rho(i);
    if (fs.mode == Mode::Pixel) {
        r.flags |= kLit;
        if (!same_at_corners(c, [](const Corners& k, int i) { return k.normal(i); })) r.flags |= kSmoothNormal;
    }
    if (!same(r.color)) r.flags |= kVaryColor;
    r.layout = kFixedLayouts[r.flags & kAllFixed];
    int tail = r.layout.tail;
    const int uv_attr = (r.flags & kTextured) ? r.layout.uv : 0;
    r.emissive_uv_attr = 0;
    if (r.own_emissive_uv) r.emissive_uv_attr = static_cast<uint8_t>(tail), tail += kUvSize;
    else if (r.flags & kEmissiveTextured) r.emissive_uv_attr = static_cast<uint8_t>(uv_attr);
    r.alpha_attr = 0;
    if (vary_alpha) r.alpha_attr = static_cast<uint8_t>(tail), tail += kAlphaSize;
    r.wide = tail > kBaseAttribs;

    p.flags = r.flags;
    p.texture = mat.texture;
    p.uv_attr = static_cast<uint8_t>(uv_attr);
    // MASK: the triangle's alpha, times a constant COLOR_0.a; a varying one
    // is tested after the shader, whose own test then never discards.
    p.alpha = alpha_tested(c) && !vary_alpha ? mat.alpha * c.color_alpha(0) : mat.alpha;
    p.alpha_cutoff = vary_alpha ? -1.0f : mat.alpha_cutoff;
    p.mask_cutoff = vary_alpha ? mat.alpha_cutoff : -1.0f;
    p.alpha_attr = r.alpha_attr;
    p.emissive = mat.emissive;
    p.emissive_texture = mat.emissive_texture;
    p.emissive_uv_attr = r.emissive_uv_attr;
    p.rho = r.color[0];
    p.normal = c.normal(0);
    p.wide = r.wide;
    return r;
}

template <class Put>
void put3(Put& put, int k, glm::vec3 v) {
    put(k, v.x);
    put(k + 1, v.y);
    put(k + 2, v.z);
}

template <class Put>
void put2(Put& put, int k, glm::vec2 v) {
    put(k, v.x);
    put(k + 1, v.y);
}

// Calls put(k, value) for each varying of corner i that the recipe carries,
// k its index in ScreenVertex::a: the one place that says which value goes
// where (core/varyings.h). kFixed is the recipe's kAllFixed bits, a constant
// (with_fixed_flags), so that the fixed part's slots are too.
template <unsigned kFixed, class Corners, class Put>
void for_each_varying(const Corners& c, int i, const Recipe& r, Put put) {
    constexpr VaryingLayout layout = varying_layout(kFixed);
    if constexpr (kFixed & kLit) put3(put, layout.position, c.pos(i));
    if constexpr (kFixed & kSmoothNormal) put3(put, layout.normal, c.normal(i));
    if constexpr (kFixed & kVaryColor) put3(put, layout.color, r.color[i]);
    if constexpr (kFixed & kTextured) put2(put, layout.uv, c.uv(i));
    if constexpr (!Corners::kPlain) {  // (a plain material has no tail: no emissive texture, no MASK)
        if (r.own_emissive_uv) put2(put, r.emissive_uv_attr, c.emissive_uv(i));
        if (r.flags & kVaryAlpha) put(r.alpha_attr, c.color_alpha(i));
    }
}

template <class F, unsigned... kFixed>
void with_fixed_flags(unsigned fixed, F& f, std::integer_sequence<unsigned, kFixed...>) {
    (void)((fixed == kFixed ? (f.template operator()<kFixed>(), true) : false) || ...);
}
// Calls f.template operator()<kFixed>() with the recipe's kAllFixed bits.
template <class F>
void with_fixed_flags(const Recipe& r, F f) {
    with_fixed_flags(r.flags & kAllFixed, f, std::make_integer_sequence<unsigned, kAllFixed + 1>());
}

// The triangle as a polygon to clip: raw attributes (ClipVertex::a[k - 1]
// holds ScreenVertex::a[k]), the unused ones zero; v.q is the caller's.
template <class Corners>
void assemble_polygon(const Corners& c, const Recipe& r, Polygon& poly) {
    with_fixed_flags(r, [&]<unsigned kFixed>() {
        for (int i = 0; i < 3; ++i) {
            ClipVertex& v = poly.v[i];
            std::fill(std::begin(v.a), std::end(v.a), 0.0f);
            for_each_varying<kFixed>(c, i, r, [&v](int k, float value) { v.a[k - 1] = value; });
        }
    });
    poly.wide = r.wide;
    poly.n = 3;
}

// An unclipped triangle's vertices in the placement's order, projected as
// camera_vertex did: what project(assemble_polygon's vertex) gives, every
// slot weighted by zinv (the unused ones are 0 x zinv), written in place.
template <class Corners>
void assemble_screen_vertices(const Corners& c, const CameraVertex (&cv)[3], const Placement& pl, const Recipe& r,
                              ScreenVertex (&out)[3]) {
    with_fixed_flags(r, [&]<unsigned kFixed>() {
        for (int k = 0; k < 3; ++k) {
            const int i = pl.order[k];
            ScreenVertex& s = out[k];
            const float zinv = cv[i].zinv, zero = 0.0f * zinv;
            s.x = cv[i].x;
            s.y = cv[i].y;
            s.a[0] = zinv;
            for (int a = 1; a < kBaseAttribs; ++a) s.a[a] = zero;
            if (r.wide)
                for (int a = kBaseAttribs; a < kMaxAttribs; ++a) s.a[a] = zero;
            for_each_varying<kFixed>(c, i, r, [&s, zinv](int a, float value) { s.a[a] = value * zinv; });
        }
    });
}

glm::vec3 mean(const std::array<glm::vec3, 3>& v) { return (v[0] + v[1] + v[2]) / 3.0f; }

}  // namespace

namespace {

// MASK without a texture or a varying alpha: all of the triangle or none
// (assemble's alpha, decided without assembling).
template <class Corners>
bool masked_out(const Corners& c) {
    if constexpr (Corners::kPlain) return false;
    const Material& mat = c.material;
    if (textured(c) || varies_alpha(c)) return false;
    const float alpha = alpha_tested(c) ? mat.alpha * c.color_alpha(0) : mat.alpha;
    return alpha < mat.alpha_cutoff;
}

// The per-triangle fields every piece of a triangle shares.
void copy_recipe(const ScreenTriangle& proto, ScreenTriangle& t) {
    t.rho = proto.rho;
    t.normal = proto.normal;
    t.texture = proto.texture;
    t.uv_attr = proto.uv_attr;
    t.alpha = proto.alpha;
    t.alpha_cutoff = proto.alpha_cutoff;
    t.emissive = proto.emissive;
    t.emissive_texture = proto.emissive_texture;
    t.emissive_uv_attr = proto.emissive_uv_attr;
    t.mask_cutoff = proto.mask_cutoff;
    t.alpha_attr = proto.alpha_attr;
    t.flags = proto.flags;
    t.wide = proto.wide;
}

// A triangle cut by clip planes (`mask`): clipped in camera space with its
// attributes, then fanned into at most kMaxClippedTriangles.
template <class Corners>
int setup_clipped(const Corners& c, unsigned mask, const FrameSetup& fs, SetupStats& stats, ScreenTriangle* out) {
    ++stats.clipped;
    ScreenTriangle proto;
    const Recipe r = assemble_recipe(c, fs, proto);
    Polygon poly;
    assemble_polygon(c, r, poly);
    for (int i = 0; i < 3; ++i) poly.v[i].q = fs.camera.to_camera(c.pos(i));  // camera_vertex's q
    if (!clip(poly, mask, fs)) {
        ++stats.culled;
        return 0;
    }
    ScreenVertex projected[8];
    for (int i = 0; i < poly.n; ++i) projected[i] = project(poly.v[i], fs, poly.wide);
    int n = 0;
    for (int i = 1; i + 1 < poly.n; ++i) {  // fan; its inner edges share vertices exactly
        ScreenTriangle& t = out[n];
        copy_recipe(proto, t);
        if (finish_triangle(t, projected[0], projected[i], projected[i + 1], fs)) ++n;
    }
    if (n == 0) ++stats.culled;
    return n;
}

// Only a triangle that draws something has its attributes assembled; an
// unclipped one straight into `out`, its corners in the placement's order.
template <class Corners>
int setup_planned_corners(const Corners& c, const CameraVertex (&cv)[3], const SetupPlan& plan,
                          const FrameSetup& fs, SetupStats& stats, ScreenTriangle* out) {
    if (masked_out(c)) {
        ++stats.culled;
        return 0;
    }
    if (plan.clip) return setup_clipped(c, plan.clip, fs, stats, out);
    const Placement& pl = plan.placement;
    ScreenTriangle& t = out[0];
    const Recipe r = assemble_recipe(c, fs, t);
    assemble_screen_vertices(c, cv, pl, r, t.v);
    finish_placed(t, pl, r.flags);
    return 1;
}

}  // namespace

CameraVertex camera_vertex(glm::vec3 p, const FrameSetup& fs) {
    CameraVertex v{};
    const glm::vec3 q = fs.camera.to_camera(p);
    if (!finite(q)) {
        v.outcode = kNonfinite;
        return v;
    }
    v.outcode = outcode(q, fs);
    if (v.outcode == 0) project_point(q, fs, v.x, v.y, v.zinv);
    return v;
}

#if defined(__AVX2__)
namespace {
// Eight camera_vertex results, one lane each.
struct Camera8 {
    __m256 x, y, zinv;
    __m256i outcode;
};

// !(a >= 0) per lane, as plane bit `bit` (the unordered compare: a NaN is
// outside, as !(NaN >= 0) is in C++).
__m256i outside8(__m256 a, int bit) {
    const __m256i out = _mm256_castps_si256(_mm256_cmp_ps(a, _mm256_setzero_ps(), _CMP_NGE_UQ));
    return _mm256_and_si256(out, _mm256_set1_epi32(1 << bit));
}

struct Vec8 {
    __m256 x, y, z;
};

// Camera::to_camera: R (p - position), glm's mat3 x vec3 summing
// m[0][r] x + m[1][r] y + m[2][r] z left to right.
Vec8 to_camera8(const Vec8& p, const Camera& camera) {
    const glm::mat3& m = camera.rotation;
    const glm::vec3& o = camera.position;
    const __m256 dx = _mm256_sub_ps(p.x, _mm256_set1_ps(o.x)), dy = _mm256_sub_ps(p.y, _mm256_set1_ps(o.y)),
                 dz = _mm256_sub_ps(p.z, _mm256_set1_ps(o.z));
    auto row = [&](int r) {
        const __m256 xy = _mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(m[0][r]), dx), _mm256_mul_ps(_mm256_set1_ps(m[1][r]), dy));
        return _mm256_add_ps(xy, _mm256_mul_ps(_mm256_set1_ps(m[2][r]), dz));
    };
    return {row(0), row(1), row(2)};
}

// finite(q): every coordinate's magnitude below infinity (false for NaN).
__m256i finite8(const Vec8& q) {
    const __m256 inf = _mm256_set1_ps(std::numeric_limits<float>::infinity()), sign = _mm256_set1_ps(-0.0f);
    auto below = [&](__m256 v) { return _mm256_cmp_ps(_mm256_andnot_ps(sign, v), inf, _CMP_LT_OQ); };
    return _mm256_castps_si256(_mm256_and_ps(_mm256_and_ps(below(q.x), below(q.y)), below(q.z)));
}

// camera_vertex on eight points: outcode's distances (fx = f q.x, zx = gx q.z,
// ...), kNonfinite where q is not finite, and project_point (zinv = 1 / q.z,
// x = (f q.x) zinv + W / 2) where every plane is passed, else 0 (as v{}).
Camera8 camera8(const Vec8& p, const FrameSetup& fs) {
    const Vec8 q = to_camera8(p, fs.camera);
    const __m256 f = _mm256_set1_ps(fs.camera.focal);
    const __m256 gx = _mm256_set1_ps(0.5f * fs.width + kGuardBand), gy = _mm256_set1_ps(0.5f * fs.height + kGuardBand);
    const __m256 fx = _mm256_mul_ps(f, q.x), fy = _mm256_mul_ps(f, q.y);
    const __m256 zx = _mm256_mul_ps(gx, q.z), zy = _mm256_mul_ps(gy, q.z);
    __m256i code = outside8(_mm256_sub_ps(q.z, _mm256_set1_ps(fs.near)), kNear);
    code = _mm256_or_si256(code, outside8(_mm256_add_ps(fx, zx), kLeft));
    code = _mm256_or_si256(code, outside8(_mm256_sub_ps(zx, fx), kRight));
    code = _mm256_or_si256(code, outside8(_mm256_add_ps(fy, zy), kTop));
    code = _mm256_or_si256(code, outside8(_mm256_sub_ps(zy, fy), kBottom));
    code = _mm256_blendv_epi8(_mm256_set1_epi32(static_cast<int>(kNonfinite)), code, finite8(q));
    const __m256 inside = _mm256_castsi256_ps(_mm256_cmpeq_epi32(code, _mm256_setzero_si256()));
    const __m256 zinv = _mm256_div_ps(_mm256_set1_ps(1.0f), q.z);
    const __m256 x = _mm256_add_ps(_mm256_mul_ps(fx, zinv), _mm256_set1_ps(0.5f * fs.width));
    const __m256 y = _mm256_add_ps(_mm256_mul_ps(fy, zinv), _mm256_set1_ps(0.5f * fs.height));
    return {_mm256_and_ps(x, inside), _mm256_and_ps(y, inside), _mm256_and_ps(zinv, inside), code};
}

// Stores eight results as eight CameraVertex (x, y, zinv, outcode: a 4 x 8 transpose).
void store8(const Camera8& c, CameraVertex* out) {
    const __m256 code = _mm256_castsi256_ps(c.outcode);
    const __m256 xy_lo = _mm256_unpacklo_ps(c.x, c.y), xy_hi = _mm256_unpackhi_ps(c.x, c.y);
    const __m256 zc_lo = _mm256_unpacklo_ps(c.zinv, code), zc_hi = _mm256_unpackhi_ps(c.zinv, code);
    const __m256 v04 = _mm256_shuffle_ps(xy_lo, zc_lo, _MM_SHUFFLE(1, 0, 1, 0));  // vertices 0 and 4
    const __m256 v15 = _mm256_shuffle_ps(xy_lo, zc_lo, _MM_SHUFFLE(3, 2, 3, 2));
    const __m256 v26 = _mm256_shuffle_ps(xy_hi, zc_hi, _MM_SHUFFLE(1, 0, 1, 0));
    const __m256 v37 = _mm256_shuffle_ps(xy_hi, zc_hi, _MM_SHUFFLE(3, 2, 3, 2));
    float* p = &out[0].x;
    _mm256_storeu_ps(p + 0, _mm256_permute2f128_ps(v04, v15, 0x20));
    _mm256_storeu_ps(p + 8, _mm256_permute2f128_ps(v26, v37, 0x20));
    _mm256_storeu_ps(p + 16, _mm256_permute2f128_ps(v04, v15, 0x31));
    _mm256_storeu_ps(p + 24, _mm256_permute2f128_ps(v26, v37, 0x31));
}
}  // namespace

void camera_vertices(const glm::vec3* points, size_t n, const FrameSetup& fs, CameraVertex* out) {
    static_assert(sizeof(CameraVertex) == 4 * sizeof(float) && sizeof(glm::vec3) == 3 * sizeof(float));
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        const glm::vec3* p = points + i;
        const Vec8 v{_mm256_setr_ps(p[0].x, p[1].x, p[2].x, p[3].x, p[4].x, p[5].x, p[6].x, p[7].x),
                     _mm256_setr_ps(p[0].y, p[1].y, p[2].y, p[3].y, p[4].y, p[5].y, p[6].y, p[7].y),
                     _mm256_setr_ps(p[0].z, p[1].z, p[2].z, p[3].z, p[4].z, p[5].z, p[6].z, p[7].z)};
        store8(camera8(v, fs), out + i);
    }
    for (; i < n; ++i) out[i] = camera_vertex(points[i], fs);  // the last 0-7
}
#else
void camera_vertices(const glm::vec3* points, size_t n, const FrameSetup& fs, CameraVertex* out) {
    for (size_t i = 0; i < n; ++i) out[i] = camera_vertex(points[i], fs);
}
#endif

glm::vec3 vertex_color(glm::vec3 rho, glm::vec3 position, glm::vec3 normal, const Light& light) {
    return rho * illumination(position, normal, light);
}

int setup_triangle(const Triangle& tri, const FrameSetup& fs, SetupStats& stats,
                   ScreenTriangle* out) {
    const CameraVertex cv[3] = {camera_vertex(tri.pos[0], fs), camera_vertex(tri.pos[1], fs),
                                camera_vertex(tri.pos[2], fs)};
    return setup_triangle(tri, cv, fs, stats, out);
}

int setup_triangle(const Triangle& tri, const CameraVertex (&cv)[3], const FrameSetup& fs,
                   SetupStats& stats, ScreenTriangle* out) {
    SetupPlan plan;
    if (!plan_triangle(cv, fs, stats, plan)) return 0;
    return setup_planned(tri, cv, plan, fs, stats, out);
}

// The rejections that need positions only: non-finite, outside a plane,
// between pixel centres.
bool plan_triangle(const CameraVertex (&cv)[3], const FrameSetup& fs, SetupStats& stats, SetupPlan& plan) {
    const unsigned all = cv[0].outcode | cv[1].outcode | cv[2].outcode;
    if (all & kNonfinite) {
        ++stats.nonfinite;
        return false;
    }
    if (cv[0].outcode & cv[1].outcode & cv[2].outcode) {  // wholly outside one plane
        ++stats.culled;
        return false;
    }
    plan.clip = all;
    if (all == 0 && !place(cv, fs, plan.placement)) {
        ++stats.culled;
        return false;
    }
    return true;
}

#if defined(__AVX2__)
namespace {
// Corner c of eight triangles, one lane each: a CameraVertex's four words
// (x, y, zinv, outcode) loaded whole, transposed into x, y and outcode.
struct Corners8 {
    __m256 x, y;
    __m256i code;
};

// Corner c of triangle l is vertices[index[3 l + c]].
[[gnu::always_inline]] inline Corners8 load_corners(const CameraVertex* vertices, const uint32_t* index, int c) {
    auto row = [&](int l) { return _mm_loadu_ps(&vertices[index[3 * l + c]].x); };
    auto pair = [&](int l) { return _mm256_insertf128_ps(_mm256_castps128_ps256(row(l)), row(l + 4), 1); };
    const __m256 a0 = pair(0), a1 = pair(1), a2 = pair(2), a3 = pair(3);  // lanes l and l + 4
    const __m256 xy01 = _mm256_unpacklo_ps(a0, a1), xy23 = _mm256_unpacklo_ps(a2, a3);
    const __m256 zc01 = _mm256_unpackhi_ps(a0, a1), zc23 = _mm256_unpackhi_ps(a2, a3);
    return {_mm256_shuffle_ps(xy01, xy23, _MM_SHUFFLE(1, 0, 1, 0)), _mm256_shuffle_ps(xy01, xy23, _MM_SHUFFLE(3, 2, 3, 2)),
            _mm256_castps_si256(_mm256_shuffle_ps(zc01, zc23, _MM_SHUFFLE(3, 2, 3, 2)))};
}

// A sorting slot of place(): a vertex's position and which corner it is.
struct Slot8 {
    __m256 x, y;
    __m256i corner;
};

// screen_less(p, q) per lane (ordered compares: false with a NaN, as in C++).
__m256 screen_less8(const Slot8& p, const Slot8& q) {
    const __m256 below = _mm256_cmp_ps(p.y, q.y, _CMP_LT_OQ);
    const __m256 level_left = _mm256_and_ps(_mm256_cmp_ps(p.y, q.y, _CMP_EQ_OQ), _mm256_cmp_ps(p.x, q.x, _CMP_LT_OQ));
    return _mm256_or_ps(below, level_left);
}

// if (screen_less(q, p)) std::swap(p, q), per lane.
void sort_pair8(Slot8& p, Slot8& q) {
    const __m256 swap = screen_less8(q, p);
    const __m256i swapi = _mm256_castps_si256(swap);
    const Slot8 lo{_mm256_blendv_ps(p.x, q.x, swap), _mm256_blendv_ps(p.y, q.y, swap),
                   _mm256_blendv_epi8(p.corner, q.corner, swapi)};
    q = {_mm256_blendv_ps(q.x, p.x, swap), _mm256_blendv_ps(q.y, p.y, swap), _mm256_blendv_epi8(q.corner, p.corner, swapi)};
    p = lo;
}

// place()'s first_centre: static_cast<int32_t>(std::clamp(std::ceil(v - 0.5f), 0.0f, limit)).
// std::clamp(f, lo, hi) is (f < lo ? lo : hi < f ? hi : f): max_ps(lo, f)
// then min_ps(hi, that), operands in that order so that a NaN passes as in C++.
__m256i first_centre8(__m256 v, __m256 limit) {
    const __m256 f = _mm256_round_ps(_mm256_sub_ps(v, _mm256_set1_ps(0.5f)), _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC);
    return _mm256_cvttps_epi32(_mm256_min_ps(limit, _mm256_max_ps(_mm256_setzero_ps(), f)));
}

// std::min({a, b, c}) (the first smallest: r = b < r ? b : r, then c) and
// std::max({a, b, c}) (r = r < b ? b : r, then c).
__m256 min3(__m256 a, __m256 b, __m256 c) { return _mm256_min_ps(c, _mm256_min_ps(b, a)); }
__m256 max3(__m256 a, __m256 b, __m256 c) { return _mm256_max_ps(c, _mm256_max_ps(b, a)); }

int lanes_of(__m256i m) { return _mm256_movemask_ps(_mm256_castsi256_ps(m)); }

// What plan_triangle decides for eight triangles, lane by lane.
struct Plans8 {
    alignas(32) int32_t order[3][8];
    alignas(32) float cross[8];
    alignas(32) int32_t x0[8], y0[8], x1[8], y1[8];
    alignas(32) uint32_t clip[8];
    int nonfinite, culled, survive;  // lane bits
};

// place() on eight triangles at once: the sorting network, the cross
// product of the sorted vertices, and the covered pixel bounds; the lanes
// that cover a pixel centre as bits.
[[gnu::always_inline]] inline int place8(const Corners8 (&c)[3], const FrameSetup& fs, Plans8& out) {
    Slot8 s[3];
    for (int k = 0; k < 3; ++k) s[k] = {c[k].x, c[k].y, _mm256_set1_epi32(k)};
    sort_pair8(s[0], s[1]);
    sort_pair8(s[1], s[2]);
    sort_pair8(s[0], s[1]);
    const Slot8 &a = s[0], &b = s[1], &d = s[2];
    const __m256 cross = _mm256_sub_ps(_mm256_mul_ps(_mm256_sub_ps(b.x, a.x), _mm256_sub_ps(d.y, a.y)),
                                       _mm256_mul_ps(_mm256_sub_ps(b.y, a.y), _mm256_sub_ps(d.x, a.x)));
    const __m256 width = _mm256_set1_ps(static_cast<float>(fs.width));
    const __m256 height = _mm256_set1_ps(static_cast<float>(fs.height));
    const __m256i x0 = first_centre8(min3(a.x, b.x, d.x), width), x1 = first_centre8(max3(a.x, b.x, d.x), width);
    const __m256i y0 = first_centre8(a.y, height), y1 = first_centre8(d.y, height);
    for (int k = 0; k < 3; ++k) _mm256_store_si256(reinterpret_cast<__m256i*>(out.order[k]), s[k].corner);
    _mm256_store_ps(out.cross, cross);
    _mm256_store_si256(reinterpret_cast<__m256i*>(out.x0), x0);
    _mm256_store_si256(reinterpret_cast<__m256i*>(out.y0), y0);
    _mm256_store_si256(reinterpret_cast<__m256i*>(out.x1), x1);
    _mm256_store_si256(reinterpret_cast<__m256i*>(out.y1), y1);
    const __m256i covers = _mm256_and_si256(_mm256_cmpgt_epi32(x1, x0), _mm256_cmpgt_epi32(y1, y0));
    const int area = _mm256_movemask_ps(_mm256_cmp_ps(cross, _mm256_setzero_ps(), _CMP_NEQ_UQ));  // C++'s !=
    return area & lanes_of(covers);
}

// plan_triangle's decisions for the eight triangles whose corners are
// vertices[index[3 l + c]]; lanes from `live` on (a tail) are masked off.
[[gnu::always_inline]] inline void plan8(const CameraVertex* vertices, const uint32_t* index, int live,
                                         const FrameSetup& fs, Plans8& out) {
    const Corners8 c[3] = {load_corners(vertices, index, 0), load_corners(vertices, index, 1),
                           load_corners(vertices, index, 2)};
    const __m256i all = _mm256_or_si256(_mm256_or_si256(c[0].code, c[1].code), c[2].code);
    const __m256i both = _mm256_and_si256(_mm256_and_si256(c[0].code, c[1].code), c[2].code);
    const __m256i zero = _mm256_setzero_si256();
    const int nonfinite = lanes_of(_mm256_cmpgt_epi32(_mm256_and_si256(all, _mm256_set1_epi32(kNonfinite)), zero));
    const int outside = ~lanes_of(_mm256_cmpeq_epi32(both, zero)) & 0xff;  // wholly outside one plane
    const int inside = lanes_of(_mm256_cmpeq_epi32(all, zero));             // drawn as is, if placed
    _mm256_store_si256(reinterpret_cast<__m256i*>(out.clip), all);
    const int placed = place8(c, fs, out);
    const int mask = (1 << live) - 1;
    out.nonfinite = nonfinite & mask;
    out.culled = mask & ~nonfinite & (outside | (inside & ~placed));
    out.survive = mask & ~nonfinite & ~outside & (~inside | placed);
}
}  // namespace

size_t plan_triangles(const CameraVertex* vertices, const uint32_t* index, size_t count, const FrameSetup& fs,
                      SetupStats& stats, uint32_t* survivors, SetupPlan* plans) {
    size_t n = 0;
    Plans8 p;
    for (size_t t0 = 0; t0 < count; t0 += 8) {
        const int live = static_cast<int>(std::min<size_t>(8, count - t0));
        const uint32_t* corners = index + 3 * t0;
        uint32_t tail[3 * 8];
        if (live < 8) {  // a tail: its missing lanes repeat its first triangle
            for (int k = 0; k < 3 * 8; ++k) tail[k] = corners[k < 3 * live ? k : k % 3];
            corners = tail;
        }
        plan8(vertices, corners, live, fs, p);
        stats.nonfinite += static_cast<uint64_t>(std::popcount(static_cast<unsigned>(p.nonfinite)));
        stats.culled += static_cast<uint64_t>(std::popcount(static_cast<unsigned>(p.culled)));
        for (unsigned bits = static_cast<unsigned>(p.survive); bits; bits &= bits - 1) {
            const int l = std::countr_zero(bits);
            SetupPlan& plan = plans[n];
            plan.clip = p.clip[l];
            Placement& pl = plan.placement;
            pl.order[0] = p.order[0][l], pl.order[1] = p.order[1][l], pl.order[2] = p.order[2][l];
            pl.cross = p.cross[l];
            pl.x0 = p.x0[l], pl.y0 = p.y0[l], pl.x1 = p.x1[l], pl.y1 = p.y1[l];
            survivors[n++] = static_cast<uint32_t>(t0 + static_cast<size_t>(l));
        }
    }
    return n;
}
#else
size_t plan_triangles(const CameraVertex* vertices, const uint32_t* index, size_t count, const FrameSetup& fs,
                      SetupStats& stats, uint32_t* survivors, SetupPlan* plans) {
    size_t n = 0;
    for (size_t t = 0; t < count; ++t) {
        const CameraVertex cv[3] = {vertices[index[3 * t]], vertices[index[3 * t + 1]], vertices[index[3 * t + 2]]};
        if (plan_triangle(cv, fs, stats, plans[n])) survivors[n++] = static_cast<uint32_t>(t);
    }
    return n;
}
#endif

int setup_planned(const Triangle& tri, const CameraVertex (&cv)[3], const SetupPlan& plan, const FrameSetup& fs,
                  SetupStats& stats, ScreenTriangle* out) {
    return setup_planned_corners(TriangleCorners{tri}, cv, plan, fs, stats, out);
}

int setup_planned(const Mesh& mesh, size_t k, const CameraVertex (&cv)[3], const SetupPlan& plan,
                  const FrameSetup& fs, SetupStats& stats, ScreenTriangle* out, const glm::vec3* colors) {
    return MeshSetup(mesh, colors)(k, cv, plan, fs, stats, out);
}

MeshSetup::MeshSetup(const Mesh& mesh, const glm::vec3* colors)
    : mesh_(mesh), colors_(colors), plain_(plain_material(mesh.material)) {}

int MeshSetup::operator()(size_t k, const CameraVertex (&cv)[3], const SetupPlan& plan, const FrameSetup& fs,
                          SetupStats& stats, ScreenTriangle* out) const {
    if (plain_) return setup_planned_corners(MeshCorners<true>(mesh_, k, colors_), cv, plan, fs, stats, out);
    return setup_planned_corners(MeshCorners<false>(mesh_, k, colors_), cv, plan, fs, stats, out);
}

namespace {
// Liang-Barsky clip of a screen segment to [0, W] x [0, H]; zinv follows.
bool clip_segment(ScreenLine& l, const FrameSetup& fs) {
    float t0 = 0.0f, t1 = 1.0f;
    float dx = l.x1 - l.x0, dy = l.y1 - l.y0;
    auto edge = [&](float p, float q) {  // inside when p * t <= q
        if (p == 0.0f) return q >= 0.0f;
        float t = q / p;
        if (p < 0.0f) t0 = std::max(t0, t);
        else t1 = std::min(t1, t);
        return t0 <= t1;
    };
    if (!(edge(-dx, l.x0) && edge(dx, fs.width - l.x0) && edge(-dy, l.y0) &&
          edge(dy, fs.height - l.y0)))
        return false;
    float dz = l.z1 - l.z0;
    ScreenLine c = l;
    c.x0 = l.x0 + t0 * dx, c.y0 = l.y0 + t0 * dy, c.z0 = l.z0 + t0 * dz;
    c.x1 = l.x0 + t1 * dx, c.y1 = l.y0 + t1 * dy, c.z1 = l.z0 + t1 * dz;
    l = c;
    return true;
}
}  // namespace

int setup_lines(const Triangle& tri, const FrameSetup& fs, SetupStats& stats, ScreenLine* out) {
    Polygon poly;
    for (int i = 0; i < 3; ++i) {
        poly.v[i] = ClipVertex{};
        poly.v[i].q = fs.camera.to_camera(tri.pos[i]);
        if (!finite(poly.v[i].q)) {
            ++stats.nonfinite;
            return 0;
        }
    }
    poly.n = 3;
    unsigned codes[3];
    for (int i = 0; i < 3; ++i) codes[i] = outcode(poly.v[i].q, fs);
    if (codes[0] & codes[1] & codes[2]) {
        ++stats.culled;
        return 0;
    }
    if (unsigned mask = codes[0] | codes[1] | codes[2]) {
        ++stats.clipped;
        if (!clip(poly, mask, fs)) {
            ++stats.culled;
            return 0;
        }
    }
    uint32_t color = pack_color(mean(tri.rho), fs.encoding);
    int n = 0;
    for (int i = 0; i < poly.n; ++i) {
        ScreenVertex a = project(poly.v[i], fs, false);
        ScreenVertex b = project(poly.v[(i + 1) % poly.n], fs, false);
        if (screen_less(b, a)) std::swap(a, b);  // the same edge steps the same way in both triangles
        ScreenLine l{a.x, a.y, a.a[0], b.x, b.y, b.a[0], color, 0, 0, 0, 0, 0};
        if (!clip_segment(l, fs)) continue;
        float len = std::max(std::abs(l.x1 - l.x0), std::abs(l.y1 - l.y0));
        l.steps = static_cast<int32_t>(std::ceil(len));
        auto lo = [](float a, float b, int limit) {
            return std::clamp(static_cast<int32_t>(std::floor(std::min(a, b))), 0, limit - 1);
        };
        auto hi = [](float a, float b, int limit) {
            return std::clamp(static_cast<int32_t>(std::floor(std::max(a, b))), 0, limit - 1);
        };
        l.x_lo = lo(l.x0, l.x1, fs.width);
        l.x_hi = hi(l.x0, l.x1, fs.width);
        l.y_lo = lo(l.y0, l.y1, fs.height);
        l.y_hi = hi(l.y0, l.y1, fs.height);
        out[n++] = l;
    }
    return n;
}

int setup_points(const Triangle& tri, const FrameSetup& fs, SetupStats& stats, ScreenPoint* out) {
    int n = 0;
    for (int i = 0; i < 3; ++i) {
        glm::vec3 q = fs.camera.to_camera(tri.pos[i]);
        if (!finite(q)) {
            ++stats.nonfinite;
            return 0;
        }
        if (!(q.z >= fs.near)) continue;
        ClipVertex c{};
        c.q = q;
        ScreenVertex s = project(c, fs, false);
        if (!(s.x >= 0.0f && s.x < fs.width && s.y >= 0.0f && s.y < fs.height)) continue;
        out[n++] = {static_cast<int32_t>(s.x), static_cast<int32_t>(s.y), s.a[0], pack_color(tri.rho[i], fs.encoding)};
    }
    if (n == 0) ++stats.culled;
    return n;
}

}  // namespace raster
