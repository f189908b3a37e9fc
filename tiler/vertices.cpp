#include "tiler/vertices.h"

namespace raster {

size_t VertexPass::prepare(const Scene& scene) {
    const std::vector<Mesh>& meshes = scene.meshes();
    vertex_start_.resize(meshes.size() + 1);
    triangle_start_.resize(meshes.size() + 1);
    vertex_start_[0] = triangle_start_[0] = 0;
    for (size_t m = 0; m < meshes.size(); ++m) {
        vertex_start_[m + 1] = vertex_start_[m] + meshes[m].vertex_count();
        triangle_start_[m + 1] = triangle_start_[m] + meshes[m].triangle_count();
    }
    vertices_.resize(vertex_start_.back());
    return vertices_.size();
}

void VertexPass::compute(const Scene& scene, const FrameSetup& fs, size_t begin, size_t end) {
    if (begin >= end) return;
    for (size_t m = mesh_at(vertex_start_, begin), v = begin; v < end; ++m) {
        const glm::vec3* positions = scene.meshes()[m].positions.data();
        const size_t first = vertex_start_[m], stop = std::min(end, vertex_start_[m + 1]);
        for (; v < stop; ++v) vertices_[v] = camera_vertex(positions[v - first], fs);
    }
}

}  // namespace raster
