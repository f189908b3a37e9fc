// Per-triangle setup, shared by both paths: the lab's VertexShader (camera
// transform and pinhole projection), clipping in camera space, and the
// per-triangle constants that row and span filling need.
#pragma once

#include <cstdint>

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
    uint8_t uv_attr;  // index of u zinv in ScreenVertex::a (v zinv follows)
    // Triangle's alpha MASK, tested in the textured shaders (alpha x
    // texture.a); with kVaryAlpha that cutoff is -1 and the whole product
    // alpha x COLOR_0.a (at alpha_attr) x texture.a is tested against mask_cutoff.
    float alpha, alpha_cutoff;
    float mask_cutoff;
    uint8_t alpha_attr;
    glm::vec3 emissive;         // Triangle's emissive (factor x strength)
    int32_t emissive_texture;
    // Emissive-textured: the gradients of its u zinv, v zinv (zinv's are
    // dz_dx, dz_dy) and where they sit in ScreenVertex::a (the base colour's
    // when both textures read the same coordinates).
    float deu_dx, deu_dy, dev_dx, dev_dy;
    uint8_t emissive_uv_attr;
    uint8_t flags;
    bool wide;              // uses attributes past kBaseAttribs
    bool short_edges_left;  // v1 lies left of the long edge v0 -> v2
    int32_t x0, y0, x1, y1;  // covered pixel bounds inside the image, half-open
};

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

struct FrameSetup {
    Camera camera;
    Light light;
    Mode mode = Mode::Pixel;
    float near = 1e-3f;
    Encoding encoding = Encoding::Linear;  // of point and line colours
    int width = 0;
    int height = 0;
};

struct SetupStats {
    uint64_t nonfinite = 0;  // dropped: NaN or infinite coordinates
    uint64_t culled = 0;     // behind the camera, off-screen, degenerate or between pixel centres
    uint64_t clipped = 0;    // cut by the near plane or the guard band
    void add(const SetupStats& o) {
        nonfinite += o.nonfinite;
        culled += o.culled;
        clipped += o.clipped;
    }
};

// Filled modes (flat, vertex, pixel): writes at most kMaxClippedTriangles
// screen triangles to `out`, returns how many.
int setup_triangle(const Triangle& tri, const FrameSetup& fs, SetupStats& stats,
                   ScreenTriangle* out);
// Wireframe: the clipped outline's edges, clipped to the image; at most kMaxClippedLines.
int setup_lines(const Triangle& tri, const FrameSetup& fs, SetupStats& stats, ScreenLine* out);
// Points: the pixels holding the triangle's visible vertices; at most 3.
int setup_points(const Triangle& tri, const FrameSetup& fs, SetupStats& stats, ScreenPoint* out);

}  // namespace raster
