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
};

// Throws SceneError.
Scene load_scene(const std::string& spec, const SceneOptions& options = {});

}  // namespace raster
