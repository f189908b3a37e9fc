// glTF 2.0 scenes through tinygltf, mapped per SPEC.md's glTF section.
#pragma once

#include <string>

#include "scenes/registry.h"

namespace raster {

// Throws SceneError naming the file and the problem.
Scene load_gltf(const std::string& path, const SceneOptions& options);

}  // namespace raster
