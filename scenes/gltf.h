// glTF 2.0 scenes through tinygltf, mapped per SPEC.md's glTF section; see
// docs/gltf.md for what is supported and the choices made where SPEC is silent.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scenes/registry.h"

namespace raster {

struct GltfLoad {
    Scene scene;
    std::vector<std::string> warnings;  // recoverable problems, each naming the file
    int camera_nodes = 0;               // nodes of the chosen scene that hold a camera
};

// Throws SceneError (one line: the file and the problem).
GltfLoad read_gltf_file(const std::string& path, const SceneOptions& options);
// The same from memory, named `name` in messages; external files (buffers,
// images) are refused, as for the fuzzer.
GltfLoad read_gltf_memory(const uint8_t* bytes, size_t size, const std::string& name,
                          const SceneOptions& options);

// read_gltf_file, printing the warnings on stderr. Throws SceneError.
Scene load_gltf(const std::string& path, const SceneOptions& options);

// Renderer-world bounds of a scene's vertices and the bounding sphere used
// for automatic framing (centre of the box, radius to the farthest vertex).
struct SceneBounds {
    bool empty = true;
    glm::vec3 min{0.0f}, max{0.0f};
    glm::vec3 centre{0.0f};
    float radius = 1.0f;
};
SceneBounds scene_bounds(const Scene& scene);

// The view automatic framing proposes (docs/gltf.md): identity rotation,
// camera on the -z side of the bounding sphere so that it fits a square
// image with focal = H, light at the camera with power scaled to the distance.
Scene::View automatic_view(const SceneBounds& bounds);
Light light_at(glm::vec3 position, const SceneBounds& bounds);

// Writes the scene as .glb or .gltf (by the extension; .gltf embeds its
// buffers as data URIs). Returns warnings (e.g. a texture that 8-bit sRGB
// cannot hold exactly). Throws SceneError.
std::vector<std::string> write_gltf(const Scene& scene, const std::string& path);

}  // namespace raster
