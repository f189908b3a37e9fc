// The tiled path's vertex stage: every vertex of every mesh goes through the
// lab's VertexShader (core/setup.h camera_vertex: camera space, outcode,
// projection) once per frame, in parallel over ranges, into one array kept
// across frames. Triangle setup then reads each corner's result by index,
// so a vertex shared by six triangles is transformed once, not six times.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "core/scene.h"
#include "core/setup.h"

namespace raster {

class VertexPass {
public:
    // Numbers the scene's vertices (mesh 0's first, ...) and sizes the arrays
    // for them, reused from frame to frame (the lit colours only in vertex
    // mode); returns how many there are.
    size_t prepare(const Scene& scene, Mode mode);
    // Computes vertices [begin, end) of that numbering; disjoint ranges may
    // run in parallel.
    void compute(const Scene& scene, const FrameSetup& fs, size_t begin, size_t end);
    // Calls f(mesh, first, count, vertices, colors) for each mesh's share of
    // scene triangles [begin, end) in submission order: its triangles
    // [first, first + count), vertices its vertices' results (indexed by its
    // own vertex numbers, as its triangles' corners are), colors its
    // vertices' colours in vertex mode (core/setup.h vertex_color), else null.
    template <class F>
    void for_each_run(const Scene& scene, size_t begin, size_t end, F&& f) const;

private:
    static size_t mesh_at(const std::vector<size_t>& starts, size_t i) {
        return static_cast<size_t>(std::upper_bound(starts.begin(), starts.end(), i) - starts.begin()) - 1;
    }
    std::vector<CameraVertex> vertices_;
    // Vertex mode's lit colour per vertex (12 bytes each), computed once
    // instead of once per triangle corner (~6 times: an illumination is a
    // square root and a division). Empty in the other modes.
    std::vector<glm::vec3> colors_;
    // Mesh m's vertices are [vertex_start_[m], vertex_start_[m + 1]), its
    // triangles [triangle_start_[m], triangle_start_[m + 1]).
    std::vector<size_t> vertex_start_, triangle_start_;
};

template <class F>
void VertexPass::for_each_run(const Scene& scene, size_t begin, size_t end, F&& f) const {
    if (begin >= end) return;
    for (size_t m = mesh_at(triangle_start_, begin), i = begin; i < end; ++m) {
        const size_t stop = std::min(end, triangle_start_[m + 1]);
        if (stop > i) {  // (an empty mesh shares its start with the next)
            const glm::vec3* colors = colors_.empty() ? nullptr : colors_.data() + vertex_start_[m];
            f(scene.meshes()[m], i - triangle_start_[m], stop - i, vertices_.data() + vertex_start_[m], colors);
        }
        i = stop;
    }
}

}  // namespace raster
