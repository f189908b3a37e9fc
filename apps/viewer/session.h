// What `raster view` does apart from the window: resolves the flags into a
// starting state, owns the scene, the framebuffer and the renderers, renders
// the controller's current view and writes screenshots. No SDL here.
#pragma once

#include <memory>
#include <string>

#include "apps/options.h"
#include "apps/viewer/controller.h"
#include "core/framebuffer.h"
#include "core/reference.h"
#include "tiler/tiled_renderer.h"

namespace raster::viewer {

struct ViewerOptions {
    cli::ViewFlags view;
    std::string path = "tiled";  // the starting path
    std::string threads, tile;   // as `raster render`
    std::string script;          // empty: interactive
    bool print_camera = false;
};

// The starting state the flags give. Angles: --yaw/--pitch/--roll when any
// is given (a missing one is 0, as in `raster render`), else the scene's own
// view decomposed into angles, else 0. Throws cli::UsageError.
ViewState initial_state(const ViewerOptions& options, const cli::ResolvedView& view, int threads);

class Session {
public:
    // Throws cli::UsageError or SceneError.
    explicit Session(const ViewerOptions& options);

    Controller& controller() { return *controller_; }
    const Framebuffer& framebuffer() const { return fb_; }
    int width() const { return fb_.width; }
    int height() const { return fb_.height; }

    // Renders the current state into the framebuffer with the current path;
    // returns the time it took in milliseconds.
    double render();
    // Makes the renderer match the controller's path and thread count.
    void update_renderer();
    // Renders the current state and writes it; throws cli::UsageError naming
    // the file when it cannot be written.
    void screenshot(const std::string& path);
    // A file name for P that does not exist yet: raster-view-NNN.png.
    std::string next_screenshot_name();

    // The `raster render` flags that reproduce the current view.
    std::string camera_flags() const;

private:
    ViewerOptions options_;
    cli::ResolvedView view_;
    int tile_ = 64;
    std::unique_ptr<Controller> controller_;
    Framebuffer fb_;
    ReferenceRenderer reference_;
    std::unique_ptr<TiledRenderer> tiled_;
    int shots_ = 0;
};

}  // namespace raster::viewer
