// The reference path: the lab's single-threaded loop over triangles in
// submission order. It is the oracle every other path is tested against.
#pragma once

#include <vector>

#include "core/framebuffer.h"
#include "core/raster.h"
#include "core/scene.h"
#include "core/setup.h"

namespace raster {

struct RenderSettings {
    Camera camera;
    Light light;
    Mode mode = Mode::Pixel;
    float near = 1e-3f;
    Encoding encoding = Encoding::Linear;  // of the output bytes (SPEC.md)
};

struct FrameStats {
    uint64_t triangles = 0;  // submitted
    SetupStats setup;
    uint64_t pixels_shaded = 0;   // fragments generated: pixels a span or line sample covered
    uint64_t pixels_written = 0;  // fragments that passed the depth test and were stored
};

FrameSetup make_frame_setup(const RenderSettings& settings, int width, int height);

class ReferenceRenderer {
public:
    // Clears `fb` and draws the scene into it.
    FrameStats render(const Scene& scene, const RenderSettings& settings, Framebuffer& fb);

private:
    std::vector<RowSpan> rows_;  // the lab's left/right arrays, one entry per image row
};

}  // namespace raster
