// libFuzzer target for the glTF loader: any bytes, as .gltf text or (by
// their magic) GLB, must end in a scene or a SceneError, never a crash, a
// hang or an out-of-bounds read. External files are refused in memory mode.
#include <cstddef>
#include <cstdint>

#include "scenes/gltf.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    raster::SceneOptions options;
    for (int camera : {-1, 0}) {  // automatic framing, then the first camera node
        options.camera = camera;
        try {
            raster::read_gltf_memory(data, size, "fuzz.gltf", options);
        } catch (const raster::SceneError&) {
        }
    }
    return 0;
}
