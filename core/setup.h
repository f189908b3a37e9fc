// Per-triangle setup, shared by both paths: the lab's VertexShader (camera
// transform and pinhole projection), clipping in camera space, and the
// per-triangle constants that row and span filling need.
#pragma once

#include <cstdint>

#include "core/frame.h"  // FrameSetup, SetupStats
#include "core/framebuffer.h"
#include "core/scene.h"
#include "core/varyings.h"

namespace raster {

// Screen-space guard band: triangles are clipped (in camera space) to at most
// this many pixels outside the image, so every projected coordinate is a
// modest finite float.
inline constexpr float kGuardBand = 32768.0f;
// Clipping a triangle against the near plane and four guard planes yields a
// convex polygon of at most 8 vertices: at most 6 triangles, 8 edges.
inline constexpr int kMaxClippedTriangles = 6;
inline constexpr int kMaxClippedLines = 8;

// A projected vertex: screen position and attributes premultiplied by zinv
// (the lab's pos3d * zinv), so that they interpolate linearly on screen.
struct ScreenVertex {
    float x, y;
    float a[kMaxAttribs];  // a[0] = zinv = 1 / q.z
};

struct ScreenTriangle {
    ScreenVertex v[3];  // sorted by (y, x): every edge's fixed endpoint order
    glm::vec3 rho;      // colour or reflectance when constant over the triangle
    glm::vec3 normal;   // face normal when not interpolated
    int32_t texture;
    // Textured: the screen-space plane gradients (d/dx, d/dy) of u zinv, v zinv
    // and zinv, for SPEC.md's analytic level of detail.
    float du_dx, du_dy, dv_dx, dv_dy, dz_dx, dz_dy;
    // Triangle's alpha MASK, tested in the textured shaders (alpha x
    // texture.a); with kVaryAlpha that cutoff is -1 and the whole product
    // alpha x COLOR_0.a (at alpha_attr) x texture.a is tested against mask_cutoff.
    float alpha, alpha_cutoff;
    float mask_cutoff;
    glm::vec3 emissive;         // Triangle's emissive (factor x strength)
    int32_t emissive_texture;
    // Emissive-textured: the gradients of its u zinv, v zinv (zinv's are
    // dz_dx, dz_dy) and where they sit in ScreenVertex::a (the base colour's
    // when both textures read the same coordinates).
    float deu_dx, deu_dy, dev_dx, dev_dy;
    int32_t x0, y0, x1, y1;  // covered pixel bounds inside the image, half-open
    // The one-byte fields together (no padding between them):
    uint8_t uv_attr;  // index of u zinv in ScreenVertex::a (v zinv follows)
    uint8_t alpha_attr;
    uint8_t emissive_uv_attr;
    uint8_t flags;
    bool wide;              // uses attributes past kBaseAttribs
    bool short_edges_left;  // v1 lies left of the long edge v0 -> v2
};

// The attributes of `t` its kernels read (core/varyings.h's used_attribs).
inline int used_attribs(const ScreenTriangle& t) { return used_attribs(t.flags, t.emissive_uv_attr, t.alpha_attr); }

struct ScreenLine {
    float x0, y0, z0;  // z is zinv; endpoints inside the image, ordered by (y, x)
    float x1, y1, z1;
    uint32_t color;
    int32_t steps;           // samples are k = 0 .. steps
    int32_t x_lo, y_lo, x_hi, y_hi;  // pixel bounds, inclusive
};

struct ScreenPoint {
    int32_t x, y;
    float zinv;
    uint32_t color;
};

// A world-space vertex after the lab's VertexShader: the clip planes its
// camera-space position lies outside of and (inside all of them) its
// projection. It depends on the vertex alone, so the tiled path computes it
// once per vertex per frame and every triangle sharing the vertex reads the
// same floats. 16 bytes: the camera-space position itself is recomputed
// (same expression, same floats) only for the few triangles that are clipped.
struct CameraVertex {
    float x, y, zinv;   // SPEC.md projection; set only when outcode == 0
    uint32_t outcode;   // one bit per clip plane it is outside of, or kNonfinite
};
// Outcode of a vertex with a NaN or infinite camera-space coordinate: its
// triangles are dropped (SetupStats::nonfinite), never clipped or projected.
inline constexpr uint32_t kNonfinite = 1u << 5;

CameraVertex camera_vertex(glm::vec3 p, const FrameSetup& fs);
// camera_vertex of points[0 .. n) into out[0 .. n) (the tiled path's vertex
// pass): eight points a step with AVX2, lane by lane camera_vertex's IEEE
// operations in its order, so the same floats and outcodes; else one by one.
void camera_vertices(const glm::vec3* points, size_t n, const FrameSetup& fs, CameraVertex* out);

// Vertex mode's colour at a vertex: rho x the lab's illumination there
// (SPEC.md), interpolated across the triangle. It depends on the vertex
// alone: the tiled path computes it once per vertex per frame (tiler/
// vertices.h), the reference per triangle corner; one function, the same floats.
glm::vec3 vertex_color(glm::vec3 rho, glm::vec3 position, glm::vec3 normal, const Light& light);

// Filled modes (flat, vertex, pixel): writes at most kMaxClippedTriangles
// screen triangles to `out`, returns how many.
int setup_triangle(const Triangle& tri, const FrameSetup& fs, SetupStats& stats,
                   ScreenTriangle* out);
// The same from the triangle's three vertices already through camera_vertex
// (cv[i] of tri.pos[i]): the reference's setup_triangle is this call, which
// is plan_triangle then setup_planned.
int setup_triangle(const Triangle& tri, const CameraVertex (&cv)[3], const FrameSetup& fs,
                   SetupStats& stats, ScreenTriangle* out);

// Where a triangle lands on screen, from its vertices' positions alone.
struct Placement {
    int order[3];  // the vertices sorted by (y, x)
    float cross;   // e1 x e2 of the sorted vertices
    int32_t x0, y0, x1, y1;  // covered pixel bounds, half-open
};
// What the positions decide before any attribute is read.
struct SetupPlan {
    unsigned clip = 0;    // outcodes to clip against; 0: drawn as is, at `placement`
    Placement placement;  // set when clip == 0
};
// False (and counted: non-finite, or culled when outside a clip plane or
// between pixel centres) when the triangle draws nothing, decided from its
// vertices alone; a mesh's triangle need not even be assembled then.
bool plan_triangle(const CameraVertex (&cv)[3], const FrameSetup& fs, SetupStats& stats, SetupPlan& plan);
// plan_triangle for `count` triangles at once (the tiled path's; the
// reference plans one by one): triangle t's corners are
// vertices[index[3 t + c]]. The same survivors, the same plans (bit for bit;
// the placement where clip == 0) and the same statistics as plan_triangle on
// each, eight triangles a step with AVX2 (lane by lane plan_triangle's IEEE
// operations in its order), else plan_triangle itself. Writes the
// survivors' numbers t (ascending) to `survivors` and their plans to `plans`,
// each with room for `count`; returns how many survived.
size_t plan_triangles(const CameraVertex* vertices, const uint32_t* index, size_t count, const FrameSetup& fs,
                      SetupStats& stats, uint32_t* survivors, SetupPlan* plans);
// The rest of setup_triangle for a planned triangle: a whole-MASK cull, the
// attributes the kernel reads, clipping.
int setup_planned(const Triangle& tri, const CameraVertex (&cv)[3], const SetupPlan& plan, const FrameSetup& fs,
                  SetupStats& stats, ScreenTriangle* out);
// The same for triangle k of `mesh`, read in place from its arrays (no
// Triangle gathered, only the attributes the recipe carries): the same bytes
// as setup_planned(mesh.triangle(k), ...), by the same code. In vertex mode
// `colors` may hold vertex_color of each of the mesh's vertices (else null:
// computed here per corner).
int setup_planned(const Mesh& mesh, size_t k, const CameraVertex (&cv)[3], const SetupPlan& plan,
                  const FrameSetup& fs, SetupStats& stats, ScreenTriangle* out, const glm::vec3* colors = nullptr);
// setup_planned(mesh, k, ..., colors) for many triangles of one mesh: what
// depends on the mesh alone (whether its material is plain: no texture,
// emission or MASK, so that its tests fold at compile time) decided once.
class MeshSetup {
public:
    MeshSetup(const Mesh& mesh, const glm::vec3* colors = nullptr);
    int operator()(size_t k, const CameraVertex (&cv)[3], const SetupPlan& plan, const FrameSetup& fs,
                   SetupStats& stats, ScreenTriangle* out) const;

private:
    const Mesh& mesh_;
    const glm::vec3* colors_;
    bool plain_;
};
// Wireframe: the clipped outline's edges, clipped to the image; at most kMaxClippedLines.
int setup_lines(const Triangle& tri, const FrameSetup& fs, SetupStats& stats, ScreenLine* out);
// Points: the pixels holding the triangle's visible vertices; at most 3.
int setup_points(const Triangle& tri, const FrameSetup& fs, SetupStats& stats, ScreenPoint* out);

}  // namespace raster
