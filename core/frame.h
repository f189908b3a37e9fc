// What one frame is drawn with and what it did, shared by both paths and by
// every program that renders (the CLI, the viewer, the benchmark): the one
// definition of these contracts (docs/architecture.md "Frame settings").
#pragma once

#include <cstdint>

#include "core/framebuffer.h"
#include "core/scene.h"

namespace raster {

// How to draw a frame: everything but the image size, which is the
// framebuffer's (so it cannot disagree with the image drawn into).
struct RenderSettings {
    Camera camera;
    Light light;
    Mode mode = Mode::Pixel;
    float near = 1e-3f;                    // near clipping distance (SPEC.md "Clipping")
    Encoding encoding = Encoding::Linear;  // of the output bytes (SPEC.md)
};

// What setup reads: the settings and the size of the image they draw into.
struct FrameSetup : RenderSettings {
    int width = 0;
    int height = 0;
};

inline FrameSetup make_frame_setup(const RenderSettings& settings, int width, int height) {
    return FrameSetup{settings, width, height};
}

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

struct FrameStats {
    uint64_t triangles = 0;  // submitted
    SetupStats setup;
    uint64_t pixels_shaded = 0;   // fragments generated: pixels a span or line sample covered
    uint64_t pixels_written = 0;  // fragments that passed the depth test and were stored
};

// The automatic view of `scene` for a width x height image: the view the
// scene proposes (a glTF camera or automatic framing: its position,
// rotation, focal_over_height * height, near plane and encoding) and its
// light, each where the scene has one, else SPEC.md's defaults (focal = H).
// The view depends on the height alone today; the width is taken so callers
// pass the image size as one.
RenderSettings settings_for_scene(const Scene& scene, int width, int height);

}  // namespace raster
