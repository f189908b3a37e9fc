#include "core/frame.h"

namespace raster {

RenderSettings settings_for_scene(const Scene& scene, int /*width*/, int height) {
    RenderSettings s;
    s.camera.focal = static_cast<float>(height);  // SPEC.md's default: f = H
    if (scene.view) {
        s.camera.position = scene.view->position;
        s.camera.rotation = scene.view->rotation;
        s.camera.focal = scene.view->focal_over_height * static_cast<float>(height);
        s.near = scene.view->near;
        s.encoding = scene.view->encoding;
    }
    if (scene.light) s.light = *scene.light;
    return s;
}

}  // namespace raster
