#include "tiler/vertices.h"

namespace raster {

size_t VertexPass::prepare(const Scene& scene) {
    vertices_.resize(3 * scene.triangles.size());
    return vertices_.size();
}

void VertexPass::compute(const Scene& scene, const FrameSetup& fs, size_t begin, size_t end) {
    for (size_t v = begin; v < end; ++v) vertices_[v] = camera_vertex(scene.triangles[v / 3].pos[v % 3], fs);
}

}  // namespace raster
