#include "tiler/vertices.h"

namespace raster {

size_t VertexPass::prepare(const Scene& scene, Mode mode) {
    const std::vector<Mesh>& meshes = scene.meshes();
    vertex_start_.resize(meshes.size() + 1);
    triangle_start_.resize(meshes.size() + 1);
    vertex_start_[0] = triangle_start_[0] = 0;
    for (size_t m = 0; m < meshes.size(); ++m) {
        vertex_start_[m + 1] = vertex_start_[m] + meshes[m].vertex_count();
        triangle_start_[m + 1] = triangle_start_[m] + meshes[m].triangle_count();
    }
    vertices_.resize(vertex_start_.back());
    if (mode == Mode::Vertex) colors_.resize(vertices_.size());
    else colors_.clear();
    return vertices_.size();
}

void VertexPass::compute(const Scene& scene, const FrameSetup& fs, size_t begin, size_t end) {
    if (begin >= end) return;
    for (size_t m = mesh_at(vertex_start_, begin), v = begin; v < end; ++m) {
        const Mesh& mesh = scene.meshes()[m];
        const size_t first = vertex_start_[m], stop = std::min(end, vertex_start_[m + 1]);
        camera_vertices(mesh.positions.data() + (v - first), stop - v, fs, vertices_.data() + v);
        if (!colors_.empty())
            for (size_t i = v; i < stop; ++i)
                colors_[i] = vertex_color(mesh.colors[i - first], mesh.positions[i - first], mesh.normals[i - first],
                                          fs.light);
        v = stop;
    }
}

}  // namespace raster
