// Triangle setup from a mesh's arrays in place (the tiled path) against
// setup from the gathered Triangle (the reference path), field by field and
// bit for bit, over random indexed meshes of every material recipe; and the
// unclipped vertices' slots against the layout's definition (core/varyings.h:
// each carried attribute times zinv, the rest zero), computed here from the
// mesh's own arrays. Vertex mode also with the tiled path's per-vertex lit
// colours (vertex_color per vertex) in place of the per-corner ones. And the
// tiled path's eight-wide planner (plan_triangles) against plan_triangle, and
// its bounds, order and orientation against pixel centres counted in double.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/lighting.h"
#include "core/setup.h"
#include "test_util.h"

namespace raster {
namespace {

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(glm::vec3 a, glm::vec3 b) { return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z); }

// The slots a piece's kernel reads: the fixed ones, and the tail when wide.
int slots(const ScreenTriangle& t) { return t.wide ? kMaxAttribs : kBaseAttribs; }

void expect_same(const ScreenTriangle& m, const ScreenTriangle& r, const std::string& where) {
    SCOPED_TRACE(where);
    ASSERT_EQ(m.flags, r.flags);
    ASSERT_EQ(m.wide, r.wide);
    for (int k = 0; k < 3; ++k) {
        EXPECT_TRUE(same_bits(m.v[k].x, r.v[k].x) && same_bits(m.v[k].y, r.v[k].y)) << "vertex " << k;
        for (int a = 0; a < slots(r); ++a) EXPECT_TRUE(same_bits(m.v[k].a[a], r.v[k].a[a])) << "vertex " << k << " slot " << a;
    }
    EXPECT_TRUE(same_bits(m.rho, r.rho));
    EXPECT_TRUE(same_bits(m.normal, r.normal));
    EXPECT_EQ(m.texture, r.texture);
    EXPECT_TRUE(same_bits(m.alpha, r.alpha) && same_bits(m.alpha_cutoff, r.alpha_cutoff) &&
                same_bits(m.mask_cutoff, r.mask_cutoff));
    EXPECT_TRUE(same_bits(m.emissive, r.emissive));
    EXPECT_EQ(m.emissive_texture, r.emissive_texture);
    EXPECT_EQ(m.x0, r.x0);
    EXPECT_EQ(m.y0, r.y0);
    EXPECT_EQ(m.x1, r.x1);
    EXPECT_EQ(m.y1, r.y1);
    EXPECT_EQ(m.uv_attr, r.uv_attr);
    EXPECT_EQ(m.alpha_attr, r.alpha_attr);
    EXPECT_EQ(m.emissive_uv_attr, r.emissive_uv_attr);
    EXPECT_EQ(m.short_edges_left, r.short_edges_left);
    // The texture gradients are set only for the textures the piece reads.
    if (r.flags & (kTextured | kEmissiveTextured)) {
        EXPECT_TRUE(same_bits(m.dz_dx, r.dz_dx) && same_bits(m.dz_dy, r.dz_dy));
    }
    if (r.flags & kTextured) {
        EXPECT_TRUE(same_bits(m.du_dx, r.du_dx) && same_bits(m.du_dy, r.du_dy) && same_bits(m.dv_dx, r.dv_dx) &&
                    same_bits(m.dv_dy, r.dv_dy));
    }
    if (r.flags & kEmissiveTextured) {
        EXPECT_TRUE(same_bits(m.deu_dx, r.deu_dx) && same_bits(m.deu_dy, r.deu_dy) && same_bits(m.dev_dx, r.dev_dx) &&
                    same_bits(m.dev_dy, r.dev_dy));
    }
}

// One material recipe: what the mesh has and how its values vary.
struct Recipe {
    bool textured;
    int emission;     // 0 none, 1 constant, 2 textured
    int emissive_uv;  // 0 array left empty, 1 the base colour's uv, 2 its own
    bool uvs;         // uv array given (else empty: every uv 0)
    int alpha;        // 0 opaque, 1 MASK with no COLOR_0.a, 2 with a constant one, 3 with a varying one
    bool smooth;      // a normal per vertex (else one for all: a mesh without normals)
    bool vary_color;  // a colour per vertex (else one for all)
};
constexpr int kRecipes = 2 * 3 * 3 * 2 * 4 * 2 * 2;

Recipe recipe(int i) {
    Recipe r;
    r.textured = i % 2, i /= 2;
    r.emission = i % 3, i /= 3;
    r.emissive_uv = i % 3, i /= 3;
    r.uvs = i % 2, i /= 2;
    r.alpha = i % 4, i /= 4;
    r.smooth = i % 2, i /= 2;
    r.vary_color = i % 2;
    return r;
}

Mesh random_mesh(const Recipe& r, std::mt19937_64& rng) {
    std::uniform_real_distribution<float> u(-1.0f, 1.0f), u01(0.0f, 1.0f);
    auto vec3 = [&] { return glm::vec3(u(rng), u(rng), u(rng)); };
    auto vec2 = [&] { return glm::vec2(2.0f * u(rng), 2.0f * u(rng)); };
    Mesh m;
    const glm::vec3 one_normal = glm::normalize(vec3() + glm::vec3(0.0f, 0.0f, -2.0f)), one_color = 0.5f + 0.5f * vec3();
    constexpr uint32_t kVertices = 24;
    for (uint32_t v = 0; v < kVertices; ++v) {
        m.add_vertex(2.5f * vec3(), r.smooth ? glm::normalize(vec3() + glm::vec3(0.0f, 0.0f, -0.5f)) : one_normal,
                     r.vary_color ? 0.5f + 0.5f * vec3() : one_color);
        glm::vec2 uv = vec2();
        if (r.uvs) m.set_uv(v, uv);
        if (r.emissive_uv == 1) m.set_emissive_uv(v, m.uv_at(v));
        if (r.emissive_uv == 2) m.set_emissive_uv(v, vec2());
    }
    const float constant_alpha = u01(rng);
    for (uint32_t v = 0; v < kVertices; ++v) {
        if (r.alpha == 2) m.set_color_alpha(v, constant_alpha);
        if (r.alpha == 3) m.set_color_alpha(v, u01(rng));
    }
    for (int k = 0; k < 40; ++k) m.add_triangle(rng() % kVertices, rng() % kVertices, rng() % kVertices);
    m.material.texture = r.textured ? 0 : -1;
    m.material.emissive = r.emission ? 0.5f + 0.5f * vec3() : glm::vec3(0.0f);
    m.material.emissive_texture = r.emission == 2 ? 1 : -1;
    m.material.alpha = u01(rng);
    m.material.alpha_cutoff = r.alpha ? 0.3f : -1.0f;
    return m;
}

// Which corner of the mesh triangle a screen vertex is (by its projection).
int corner_of(const ScreenVertex& s, const CameraVertex (&cv)[3]) {
    for (int i = 0; i < 3; ++i)
        if (same_bits(s.x, cv[i].x) && same_bits(s.y, cv[i].y)) return i;
    return -1;
}

// The recipe flags SPEC.md and core/varyings.h call for, from the mesh alone.
unsigned expected_flags(const Mesh& m, const uint32_t* index, const FrameSetup& fs, const glm::vec3 (&color)[3]) {
    auto differ = [&](auto get) { return !(get(index[0]) == get(index[1]) && get(index[1]) == get(index[2])); };
    const Material& mat = m.material;
    unsigned flags = mat.texture >= 0 ? kTextured : 0;
    if (mat.emissive != glm::vec3(0.0f)) flags |= kEmissive | (mat.emissive_texture >= 0 ? kEmissiveTextured : 0);
    if (mat.alpha_cutoff >= 0.0f && differ([&](uint32_t v) { return m.color_alpha_at(v); })) flags |= kVaryAlpha;
    if (fs.mode == Mode::Pixel) flags |= kLit;
    if (fs.mode == Mode::Pixel && differ([&](uint32_t v) { return m.normals[v]; })) flags |= kSmoothNormal;
    if (!(color[0] == color[1] && color[1] == color[2])) flags |= kVaryColor;
    return flags;
}

// Slot by slot from the layout's definition: a[0] zinv, each carried
// attribute of corner v times zinv, every other fixed slot zero; the tail
// (the emissive texture's own uv, then MASK's alpha) after the fixed part.
void expect_layout(const ScreenTriangle& t, const Mesh& m, const uint32_t* index, const CameraVertex (&cv)[3],
                   const FrameSetup& fs) {
    glm::vec3 color[3];
    for (int c = 0; c < 3; ++c) {
        const uint32_t v = index[c];
        color[c] = m.colors[v];
        if (fs.mode == Mode::Vertex) color[c] = color[c] * illumination(m.positions[v], m.normals[v], fs.light);
    }
    const unsigned flags = expected_flags(m, index, fs, color);
    ASSERT_EQ(t.flags, flags);
    bool reads_uv = true;
    for (int c = 0; c < 3; ++c) reads_uv = reads_uv && m.emissive_uv_at(index[c]) == m.uv_at(index[c]);
    const bool own_emissive_uv = (flags & kEmissiveTextured) && !((flags & kTextured) && reads_uv);
    const VaryingLayout layout = varying_layout(flags);
    const int emissive_at = own_emissive_uv ? layout.tail : layout.uv;
    const int alpha_at = layout.tail + (own_emissive_uv ? 2 : 0);
    EXPECT_EQ(t.wide, alpha_at + ((flags & kVaryAlpha) ? 1 : 0) > kBaseAttribs);
    for (int k = 0; k < 3; ++k) {
        const int c = corner_of(t.v[k], cv);
        ASSERT_GE(c, 0);
        const uint32_t v = index[c];
        const float z = cv[c].zinv;
        float want[kMaxAttribs] = {z};
        auto put = [&](int at, const float* values, int n) {
            for (int i = 0; i < n; ++i) want[at + i] = values[i] * z;
        };
        if (flags & kLit) put(layout.position, &m.positions[v].x, 3);
        if (flags & kSmoothNormal) put(layout.normal, &m.normals[v].x, 3);
        if (flags & kVaryColor) put(layout.color, &color[c].x, 3);
        const glm::vec2 uv = m.uv_at(v), euv = m.emissive_uv_at(v);
        const float alpha = m.color_alpha_at(v);
        if (flags & kTextured) put(layout.uv, &uv.x, 2);
        if (own_emissive_uv) put(emissive_at, &euv.x, 2);
        if (flags & kVaryAlpha) put(alpha_at, &alpha, 1);
        for (int a = 0; a < slots(t); ++a) EXPECT_TRUE(same_bits(t.v[k].a[a], want[a])) << "vertex " << k << " slot " << a;
    }
    if (flags & kEmissiveTextured) {
        EXPECT_EQ(t.emissive_uv_attr, emissive_at);
    }
    if (flags & kVaryAlpha) {
        EXPECT_EQ(t.alpha_attr, alpha_at);
    }
}

TEST(MeshSetup, EqualsTriangleSetupForEveryRecipe) {
    std::mt19937_64 rng(11);
    int compared = 0, clipped = 0, laid_out = 0;
    for (int i = 0; i < kRecipes; ++i) {
        const Recipe r = recipe(i);
        const Mesh mesh = random_mesh(r, rng);
        for (Mode mode : {Mode::Flat, Mode::Vertex, Mode::Pixel}) {
            RenderSettings set = test::random_view(rng, 90);
            set.mode = mode;
            const FrameSetup fs = make_frame_setup(set, 160, 90);
            // Vertex mode: the tiled path's per-vertex lit colours (tiler/vertices.h).
            std::vector<glm::vec3> lit;
            for (uint32_t v = 0; mode == Mode::Vertex && v < mesh.vertex_count(); ++v)
                lit.push_back(vertex_color(mesh.colors[v], mesh.positions[v], mesh.normals[v], fs.light));
            for (size_t k = 0; k < mesh.triangle_count(); ++k) {
                const uint32_t* index = &mesh.indices[3 * k];
                const CameraVertex cv[3] = {camera_vertex(mesh.positions[index[0]], fs),
                                            camera_vertex(mesh.positions[index[1]], fs),
                                            camera_vertex(mesh.positions[index[2]], fs)};
                SetupStats plan_stats;
                SetupPlan plan;
                if (!plan_triangle(cv, fs, plan_stats, plan)) continue;
                ScreenTriangle from_mesh[kMaxClippedTriangles], from_lit[kMaxClippedTriangles],
                    from_triangle[kMaxClippedTriangles];
                SetupStats mesh_stats, lit_stats, triangle_stats;
                const int n = setup_planned(mesh, k, cv, plan, fs, mesh_stats, from_mesh);
                const int n_lit = setup_planned(mesh, k, cv, plan, fs, lit_stats, from_lit, lit.empty() ? nullptr : lit.data());
                const int want = setup_planned(mesh.triangle(k), cv, plan, fs, triangle_stats, from_triangle);
                const std::string where = "recipe " + std::to_string(i) + " " + mode_name(mode) + " triangle " +
                                          std::to_string(k);
                ASSERT_EQ(n, want) << where;
                ASSERT_EQ(n_lit, want) << where;
                EXPECT_EQ(mesh_stats.culled, triangle_stats.culled) << where;
                EXPECT_EQ(mesh_stats.clipped, triangle_stats.clipped) << where;
                EXPECT_EQ(lit_stats.culled, triangle_stats.culled) << where;
                for (int p = 0; p < n; ++p) {
                    expect_same(from_mesh[p], from_triangle[p], where);
                    expect_same(from_lit[p], from_triangle[p], where + " (lit per vertex)");
                }
                compared += n;
                clipped += plan.clip != 0;
                if (n == 1 && plan.clip == 0) {
                    SCOPED_TRACE(where);
                    expect_layout(from_mesh[0], mesh, index, cv, fs);
                    expect_layout(from_lit[0], mesh, index, cv, fs);
                    ++laid_out;
                }
                if (HasFailure()) return;
            }
        }
    }
    // The meshes exercise both setup routes in bulk.
    std::printf("compared %d pieces, %d clipped triangles, %d laid out\n", compared, clipped, laid_out);
    EXPECT_GT(laid_out, 5000);
    EXPECT_GT(clipped, 500);
    EXPECT_GT(compared, laid_out);
}

// The vertex pass's eight-wide camera_vertex against camera_vertex itself,
// field by field and bit for bit, on points in front of random cameras,
// behind them, on and around the near plane, far outside the guard band,
// huge, NaN and infinite; at every length mod 8 (the scalar tail) and from
// every offset.
TEST(CameraVertices, EqualCameraVertexEightAtATime) {
    std::mt19937_64 rng(12);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    int inside = 0, outside = 0, nonfinite = 0;
    for (int round = 0; round < 200; ++round) {
        const FrameSetup fs = make_frame_setup(test::random_view(rng, 90), 160, 90);
        std::vector<glm::vec3> points;
        const size_t n = round % 20 + (round % 3) * 8;
        for (size_t i = 0; i < n + 3; ++i) {
            glm::vec3 p = glm::vec3(u(rng), u(rng), u(rng)) * (rng() % 4 == 0 ? 1e5f : 3.0f);
            switch (rng() % 10) {
                case 0: p[rng() % 3] = rng() % 2 ? nan : (rng() % 2 ? inf : -inf); break;
                case 1: p = fs.camera.position + fs.near * fs.camera.forward() + 1e-3f * p; break;  // near the near plane
                case 2: p = glm::vec3(3e38f, -3e38f, 3e38f) * u(rng); break;  // overflows in camera space
                default: break;
            }
            points.push_back(p);
        }
        const size_t offset = rng() % 4;
        std::vector<CameraVertex> got(n);
        camera_vertices(points.data() + offset, n, fs, got.data());
        for (size_t i = 0; i < n; ++i) {
            const CameraVertex want = camera_vertex(points[offset + i], fs);
            SCOPED_TRACE("round " + std::to_string(round) + " point " + std::to_string(i));
            ASSERT_EQ(got[i].outcode, want.outcode);
            ASSERT_TRUE(same_bits(got[i].x, want.x) && same_bits(got[i].y, want.y) && same_bits(got[i].zinv, want.zinv));
            inside += want.outcode == 0, nonfinite += want.outcode == kNonfinite;
            outside += want.outcode != 0 && want.outcode != kNonfinite;
        }
    }
    std::printf("%d inside, %d outside, %d non-finite\n", inside, outside, nonfinite);
    EXPECT_GT(inside, 300);
    EXPECT_GT(outside, 300);
    EXPECT_GT(nonfinite, 100);
}

// A material culled whole by its own alpha without MASK's test (alpha below
// a negative cutoff) is not plain: the mesh path culls it as the triangle
// path does, and sets up the same one when the alpha is just above.
TEST(MeshSetup, AlphaBelowANegativeCutoffCullsLikeTheTriangle) {
    std::mt19937_64 rng(3);
    Mesh mesh = random_mesh(recipe(0), rng);  // untextured, no emission, opaque
    const FrameSetup fs = make_frame_setup(test::random_view(rng, 90), 160, 90);
    int drawn = 0;
    for (float alpha : {-2.0f, -0.5f}) {
        mesh.material.alpha = alpha;
        mesh.material.alpha_cutoff = -1.0f;
        for (size_t k = 0; k < mesh.triangle_count(); ++k) {
            const uint32_t* index = &mesh.indices[3 * k];
            const CameraVertex cv[3] = {camera_vertex(mesh.positions[index[0]], fs),
                                        camera_vertex(mesh.positions[index[1]], fs),
                                        camera_vertex(mesh.positions[index[2]], fs)};
            SetupStats stats;
            SetupPlan plan;
            if (!plan_triangle(cv, fs, stats, plan)) continue;
            ScreenTriangle from_mesh[kMaxClippedTriangles], from_triangle[kMaxClippedTriangles];
            const int n = setup_planned(mesh, k, cv, plan, fs, stats, from_mesh);
            ASSERT_EQ(n, setup_planned(mesh.triangle(k), cv, plan, fs, stats, from_triangle));
            if (alpha < -1.0f) {
                EXPECT_EQ(n, 0);  // SPEC: alpha below the cutoff draws nothing
            }
            for (int p = 0; p < n; ++p) expect_same(from_mesh[p], from_triangle[p], "triangle " + std::to_string(k));
            drawn += n;
        }
    }
    EXPECT_GT(drawn, 0);
}

// A pool of camera vertices of every kind plan_triangle tells apart: from
// world points seen by a random camera (in front, behind, straddling the
// near plane, far off-screen), non-finite ones, and on-screen projections
// set directly on a half-pixel lattice or a hair off pixel centres (ties in
// y and x, zero areas, sub-pixel triangles, bounds at the image's edges).
std::vector<CameraVertex> vertex_pool(std::mt19937_64& rng, const FrameSetup& fs) {
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    std::vector<CameraVertex> pool;
    for (int i = 0; i < 60; ++i) pool.push_back(camera_vertex(glm::vec3(u(rng), u(rng), u(rng)) * 3.0f, fs));
    for (int i = 0; i < 20; ++i) pool.push_back(camera_vertex(glm::vec3(u(rng), u(rng), u(rng)) * 300.0f, fs));
    for (glm::vec3 p : {glm::vec3(nan, 0, 0), glm::vec3(0, inf, 0), glm::vec3(0, 0, -inf)})
        pool.push_back(camera_vertex(p, fs));
    for (int i = 0; i < 60; ++i) {
        CameraVertex v{};
        v.x = 0.5f * static_cast<float>(static_cast<int>(rng() % (2 * fs.width + 40)) - 20);
        v.y = 0.5f * static_cast<float>(static_cast<int>(rng() % (2 * fs.height + 40)) - 20);
        if (rng() % 2) v.x += 1e-3f * u(rng), v.y += 1e-3f * u(rng);  // a hair off a centre or an edge
        v.zinv = 0.5f + 0.5f * u(rng);
        pool.push_back(v);
    }
    pool.push_back(pool.back());  // an exact duplicate: zero area
    for (int i = 0; i < 10; ++i) pool.push_back(CameraVertex{0, 0, 0, static_cast<uint32_t>(1 + rng() % 31)});
    return pool;
}

bool same_plan(const SetupPlan& a, const SetupPlan& b) {
    if (a.clip != b.clip) return false;
    if (a.clip) return true;  // the placement is set only when drawn as is
    const Placement &p = a.placement, &q = b.placement;
    return std::equal(p.order, p.order + 3, q.order) && same_bits(p.cross, q.cross) && p.x0 == q.x0 &&
           p.y0 == q.y0 && p.x1 == q.x1 && p.y1 == q.y1;
}

// An unclipped plan from first principles: the corners sorted by (y, x), the
// orientation of the sorted corners, and the pixels whose centres lie in
// the corners' [min, max) in x and y, counted in double.
void expect_placement(const Placement& pl, const CameraVertex (&cv)[3], const FrameSetup& fs) {
    const CameraVertex &a = cv[pl.order[0]], &b = cv[pl.order[1]], &c = cv[pl.order[2]];
    auto before = [](const CameraVertex& p, const CameraVertex& q) { return p.y < q.y || (p.y == q.y && p.x <= q.x); };
    EXPECT_TRUE(before(a, b) && before(b, c));
    const double cross = (double(b.x) - a.x) * (double(c.y) - a.y) - (double(b.y) - a.y) * (double(c.x) - a.x);
    const double scale = (std::abs(double(b.x) - a.x) + std::abs(double(b.y) - a.y)) *
                         (std::abs(double(c.x) - a.x) + std::abs(double(c.y) - a.y));
    if (std::abs(cross) > 1e-5 * scale) {  // beyond float's rounding
        EXPECT_EQ(cross > 0, pl.cross > 0);
    }
    auto centres = [](double lo, double hi, int size, int& first, int& last) {
        first = size, last = size;
        for (int p = size - 1; p >= 0; --p) {
            if (p + 0.5 >= lo) first = p;
            if (p + 0.5 >= hi) last = p;
        }
    };
    int x0, x1, y0, y1;
    centres(std::min({a.x, b.x, c.x}), std::max({a.x, b.x, c.x}), fs.width, x0, x1);
    centres(a.y, c.y, fs.height, y0, y1);
    EXPECT_EQ(pl.x0, x0);
    EXPECT_EQ(pl.x1, x1);
    EXPECT_EQ(pl.y0, y0);
    EXPECT_EQ(pl.y1, y1);
}

TEST(PlanTriangles, EqualsPlanTriangleEightAtATime) {
    std::mt19937_64 rng(8);
    uint64_t survived = 0, placed = 0, culled = 0, nonfinite = 0;
    for (int round = 0; round < 400; ++round) {
        const FrameSetup fs = make_frame_setup(test::random_view(rng, 90), 160, 90);
        const std::vector<CameraVertex> pool = vertex_pool(rng, fs);
        // Lengths of every remainder mod 8, and blocks of many eights.
        const size_t count = round % 40 < 34 ? round % 40 : 64 + rng() % 100;
        std::vector<uint32_t> index(3 * count);
        for (uint32_t& i : index) i = static_cast<uint32_t>(rng() % pool.size());
        // Some triangles of one or two lattice vertices shared: degenerate or sub-pixel.
        for (size_t t = 0; t < count; t += 5) index[3 * t + 1] = index[3 * t];
        std::vector<uint32_t> survivors(count);
        std::vector<SetupPlan> plans(count);
        SetupStats stats;
        const size_t n = plan_triangles(pool.data(), index.data(), count, fs, stats, survivors.data(), plans.data());
        SetupStats want_stats;
        size_t s = 0;
        for (size_t t = 0; t < count; ++t) {
            const CameraVertex cv[3] = {pool[index[3 * t]], pool[index[3 * t + 1]], pool[index[3 * t + 2]]};
            SetupPlan want;
            if (!plan_triangle(cv, fs, want_stats, want)) continue;
            SCOPED_TRACE("round " + std::to_string(round) + " triangle " + std::to_string(t));
            ASSERT_LT(s, n);
            ASSERT_EQ(survivors[s], t);
            EXPECT_TRUE(same_plan(plans[s], want));
            if (want.clip == 0) expect_placement(plans[s].placement, cv, fs), ++placed;
            ++s;
        }
        ASSERT_EQ(n, s) << "round " << round;
        EXPECT_EQ(stats.nonfinite, want_stats.nonfinite) << "round " << round;
        EXPECT_EQ(stats.culled, want_stats.culled) << "round " << round;
        EXPECT_EQ(stats.clipped, 0u);
        if (HasFailure()) return;
        survived += n, culled += stats.culled, nonfinite += stats.nonfinite;
    }
    std::printf("%llu survived (%llu placed), %llu culled, %llu non-finite\n", (unsigned long long)survived,
                (unsigned long long)placed, (unsigned long long)culled, (unsigned long long)nonfinite);
    EXPECT_GT(placed, 500u);
    EXPECT_GT(survived, placed + 200);  // clipped ones too
    EXPECT_GT(culled, 1000u);
    EXPECT_GT(nonfinite, 50u);
}

}  // namespace
}  // namespace raster
