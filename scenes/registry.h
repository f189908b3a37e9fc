// Resolves a scene name from the command line: cornell, sphere-grid:N, or a
// .gltf / .glb path.
#pragma once

#include <stdexcept>
#include <string>

#include "core/scene.h"

namespace raster {

// Bad input: a message naming the file (or scene) and the problem.
struct SceneError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct SceneOptions {
    int gltf_scene = -1;  // -1: the file's default scene (or scene 0)
    int camera = -1;      // >= 0: view through the file's camera node of that index (Scene::view)
    // false: the scene's untextured twin (remove_textures), which is what
    // texturing's cost is measured against (`raster render --untextured`);
    // a glTF file's images are then not even decoded.
    bool textures = true;
};

// Every material as if it named no texture: base colour and emissive
// textures and their texture coordinates dropped, the factors kept (the
// emission of a textured emissive material becomes its factor alone), the
// texels freed. Renders like the same file with its textures, images and
// samplers removed.
void remove_textures(Scene& scene);

// Throws SceneError.
Scene load_scene(const std::string& spec, const SceneOptions& options = {});

}  // namespace raster
