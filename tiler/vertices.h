// The tiled path's vertex stage: every vertex of the scene goes through the
// lab's VertexShader (core/setup.h camera_vertex: camera space, outcode,
// projection) once per frame, in parallel over ranges, into an array kept
// across frames. Triangle setup then reads three results by index.
#pragma once

#include <cstddef>
#include <vector>

#include "core/scene.h"
#include "core/setup.h"

namespace raster {

class VertexPass {
public:
    // Sizes the array for the scene (reused: no allocation in steady state)
    // and returns how many vertices there are to compute.
    size_t prepare(const Scene& scene);
    // Computes vertices [begin, end); disjoint ranges may run in parallel.
    void compute(const Scene& scene, const FrameSetup& fs, size_t begin, size_t end);
    // Scene triangle i's vertex k (0..2).
    const CameraVertex& vertex(size_t i, int k) const { return vertices_[3 * i + k]; }

private:
    // Vertex 3 i + k is scene.triangles[i].pos[k].
    std::vector<CameraVertex> vertices_;
};

}  // namespace raster
