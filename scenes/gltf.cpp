#include "scenes/gltf.h"

namespace raster {

Scene load_gltf(const std::string& path, const SceneOptions&) {
    throw SceneError(path + ": glTF scenes are not supported yet");
}

}  // namespace raster
