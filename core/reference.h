// The reference path: the lab's single-threaded loop over triangles in
// submission order. It is the oracle every other path is tested against.
#pragma once

#include <vector>

#include "core/frame.h"
#include "core/framebuffer.h"
#include "core/raster.h"
#include "core/scene.h"
#include "core/setup.h"

namespace raster {

class ReferenceRenderer {
public:
    // Clears `fb` and draws the scene into it.
    FrameStats render(const Scene& scene, const RenderSettings& settings, Framebuffer& fb);

private:
    std::vector<RowSpan> rows_;  // the lab's left/right arrays, one entry per image row
};

}  // namespace raster
