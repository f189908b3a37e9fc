// glTF 2.0 scenes through tinygltf, mapped per SPEC.md's glTF section; see
// docs/gltf.md for what is supported and the choices made where SPEC is silent.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scenes/framing.h"  // scene_bounds, automatic_view: declared there, used with every scene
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

// Writes the scene as .glb or .gltf (by the extension; .gltf embeds its
// buffers as data URIs). Returns warnings (e.g. a texture that 8-bit sRGB
// cannot hold exactly). Throws SceneError.
std::vector<std::string> write_gltf(const Scene& scene, const std::string& path);

}  // namespace raster
