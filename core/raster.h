// Rasterization, the lab's way: each edge interpolated into per-row left and
// right values (ComputePolygonRows), then each row's span filled
// (DrawPolygonRows) through the PixelShader's strict-greater zinv test.
//
// Every function takes a clip rectangle: the reference path passes the whole
// image, the tiled path one tile. Each value at a pixel is evaluated from the
// triangle's vertices directly (never accumulated from the rectangle's edge),
// so a pixel gets the same bytes whichever rectangle it is drawn through.
#pragma once

#include <memory>
#include <vector>

#include "core/framebuffer.h"
#include "core/setup.h"

namespace raster {

struct Rect {
    int x0, y0, x1, y1;  // half-open
};

// One row of a triangle: the span [xl, xr), the pixels [first, end) whose
// centres it covers inside the clip rectangle, and the attributes (zinv
// first) at its two ends (filled only when the row covers a pixel).
struct RowSpan {
    float xl, xr;
    int32_t first, end;
    float left[kMaxAttribs];
    float right[kMaxAttribs];
};

// Per-frame constants of the pixel shaders.
struct ShadeContext {
    Light light;
    const std::vector<Texture>* textures = nullptr;
    Encoding encoding = Encoding::Linear;
};

// Fragments that draw calls generated (pixels a span or line sample covered
// inside the clip rectangle) and how many of them passed the depth test and
// were stored. Counted per span and per block of pixels, for the statistics.
struct PixelCounts {
    uint64_t shaded = 0;
    uint64_t written = 0;
    void add(const PixelCounts& o) {
        shaded += o.shaded;
        written += o.written;
    }
};

// Fills rows[0 ..) with the triangle's rows whose centres lie inside the
// clip rectangle; returns how many, the first being row `*first_row`, or 0
// when none of them covers a pixel (tiny triangles often cover none).
int compute_polygon_rows(const ScreenTriangle& tri, const Rect& clip, RowSpan* rows, int* first_row);

// Fills the spans of `count` rows starting at `first_row`.
void draw_polygon_rows(const ScreenTriangle& tri, const RowSpan* rows, int first_row, int count,
                       const ShadeContext& ctx, Framebuffer& fb, PixelCounts& counts);

// Test-only: blocks of a textured row with at most `lanes` live lanes are
// packed with other rows' (0: none, 8: all); negative restores the default.
// Every value gives the same bytes, which is what the tests check with it.
void set_textured_pack_limit(int lanes);

// Both together for one triangle; `rows` holds at least clip.y1 - clip.y0 entries.
void draw_triangle(const ScreenTriangle& tri, const Rect& clip, const ShadeContext& ctx,
                   RowSpan* rows, Framebuffer& fb, PixelCounts& counts);

// Whether shading can discard some of the triangle's pixels (MASK: zinv 0
// after the depth test), so that which pixels it writes depends on more
// than its zinv: a textured triangle whose alpha x texture alpha can fall
// below its cutoff, and any with an interpolated alpha (kVaryAlpha).
bool may_discard(const ScreenTriangle& tri);

// The depth test and write of draw_triangle without shading: each covered
// pixel's zinv (the same rows and the same expression as the shading
// kernels, so the same bits) is stored where it is strictly greater than the
// stored one; colour is not touched. Returns how many pixels passed. Only for
// a triangle that does not discard (may_discard): its pixels pass here
// exactly as they would in draw_triangle. `rows` as draw_triangle's.
uint64_t draw_triangle_depth(const ScreenTriangle& tri, const Rect& clip, RowSpan* rows, Framebuffer& fb);

// Small triangles' packed pixels carried from one draw_triangle call to the
// next (core/raster.cpp, draw_rows_carried), so that consecutive triangles
// of one untextured recipe and the same per-triangle values share 8-lane
// blocks instead of shading one mostly empty block each. Pending pixels are
// written before any other pixel is (a later call's, flush_carry), in
// submission order; between start_carry and flush_carry only
// draw_triangle(..., carry) may write the framebuffer. Every value is the
// same whichever block a pixel is shaded in, so the bytes do not change.
class PackCarry {
public:
    struct State;
    PackCarry();
    ~PackCarry();
    PackCarry(PackCarry&&) noexcept;
    PackCarry& operator=(PackCarry&&) noexcept;
    State& state() { return *state_; }

private:
    std::unique_ptr<State> state_;
};

// Starts carrying into `fb` (empty).
void start_carry(PackCarry& carry, Framebuffer& fb);
// draw_triangle, its small rows' pixels added to the carry.
void draw_triangle(const ScreenTriangle& tri, const Rect& clip, const ShadeContext& ctx, RowSpan* rows,
                   Framebuffer& fb, PixelCounts& counts, PackCarry& carry);
// Writes the pixels the carry still holds.
void flush_carry(PackCarry& carry, const ShadeContext& ctx, PixelCounts& counts);

// Interpolated stepping, one pixel per step along the longer axis; writes
// only pixels inside `clip`.
void draw_line(const ScreenLine& line, const Rect& clip, Framebuffer& fb, PixelCounts& counts);

// The PixelShader's depth test for a single pixel (points mode).
void draw_point(const ScreenPoint& point, Framebuffer& fb, PixelCounts& counts);

}  // namespace raster
