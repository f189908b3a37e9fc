// libFuzzer target for the glTF loader and the renderers behind it: any
// bytes, as .gltf text or (by their magic) GLB, must end in a scene or a
// SceneError, never a crash, a hang or an out-of-bounds read; external files
// are refused in memory mode. A scene that loads is drawn small by both
// paths (so fuzzed geometry, materials and texels reach setup, clipping,
// binning and the samplers under the sanitizers), and the two must agree
// byte for byte, as they must for every input.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "core/reference.h"
#include "scenes/gltf.h"
#include "tiler/tiled_renderer.h"

namespace {

// Small enough to keep thousands of inputs a second, large enough for
// several 8-pixel tiles and clipping at every side.
constexpr int kWidth = 40, kHeight = 24;

void draw_both(const raster::Scene& scene, raster::Mode mode) {
    raster::RenderSettings settings = raster::settings_for_scene(scene, kWidth, kHeight);
    settings.mode = mode;
    static raster::ReferenceRenderer reference;
    static raster::TiledRenderer tiled(raster::TiledOptions{1, 8});
    raster::Framebuffer a(kWidth, kHeight), b(kWidth, kHeight);
    reference.render(scene, settings, a);
    tiled.render(scene, settings, b);
    if (a.color != b.color || a.depth != b.depth) std::abort();  // the paths must agree (a finding)
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    raster::SceneOptions options;
    for (int camera : {-1, 0}) {  // automatic framing, then the first camera node
        options.camera = camera;
        try {
            const raster::GltfLoad load = raster::read_gltf_memory(data, size, "fuzz.gltf", options);
            // Pixel mode (textures, lighting) always; one other mode by the input's size.
            draw_both(load.scene, raster::Mode::Pixel);
            constexpr raster::Mode kOthers[] = {raster::Mode::Points, raster::Mode::Wireframe, raster::Mode::Flat,
                                                raster::Mode::Vertex};
            draw_both(load.scene, kOthers[size % 4]);
        } catch (const raster::SceneError&) {
        }
    }
    return 0;
}
