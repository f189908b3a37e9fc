#include "apps/viewer/session.h"

#include <chrono>
#include <cstdio>
#include <filesystem>

namespace raster::viewer {

ViewState initial_state(const ViewerOptions& o, const cli::ResolvedView& view, int threads) {
    using cli::parse_float;
    const cli::ViewFlags& f = o.view;
    const RenderSettings& s = view.settings;
    ViewState st;
    st.position = s.camera.position;
    if (!f.yaw.empty() || !f.pitch.empty() || !f.roll.empty()) {
        // Exactly as resolve() reads them, so the rotation is the same matrix.
        st.angles = {f.yaw.empty() ? 0.0f : parse_float("--yaw", f.yaw),
                     f.pitch.empty() ? 0.0f : parse_float("--pitch", f.pitch),
                     f.roll.empty() ? 0.0f : parse_float("--roll", f.roll)};
    } else if (view.scene.view) {
        st.angles = angles_from_rotation(s.camera.rotation);
    }
    st.focal = s.camera.focal;
    st.near = s.near;
    st.light = s.light;
    st.mode = s.mode;
    st.encoding = s.encoding;
    st.path = o.path == "reference" ? Path::Reference : Path::Tiled;
    st.threads = threads;
    return st;
}

Session::Session(const ViewerOptions& options) : options_(options) {
    if (options_.path != "reference" && options_.path != "tiled")
        throw cli::UsageError("--path: unknown path '" + options_.path + "' (reference, tiled)");
    int threads = options_.threads.empty()
                      ? TiledRenderer::default_threads()
                      : cli::parse_int("--threads", options_.threads, 1, Controller::kMaxThreads);
    if (!options_.tile.empty()) tile_ = cli::parse_int("--tile", options_.tile, 8, 4096);
    view_ = cli::resolve(options_.view);
    controller_ = std::make_unique<Controller>(initial_state(options_, view_, threads),
                                               speeds_for_scene(scene_bounds(view_.scene)));
    fb_.resize(view_.width, view_.height);
    update_renderer();
}

void Session::update_renderer() {
    const ViewState& st = controller_->state();
    if (st.path != Path::Tiled) return;  // the tiled renderer is kept for when T comes back
    if (tiled_ && tiled_->threads() == st.threads) return;
    tiled_.reset();  // its thread limit goes before the next one is set
    tiled_ = std::make_unique<TiledRenderer>(TiledOptions{st.threads, tile_});
}

double Session::render() {
    update_renderer();
    const RenderSettings settings = controller_->settings();
    auto t0 = std::chrono::steady_clock::now();
    if (controller_->state().path == Path::Tiled) tiled_->render(view_.scene, settings, fb_);
    else reference_.render(view_.scene, settings, fb_);
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void Session::screenshot(const std::string& path) {
    render();
    if (std::string err = write_png(fb_, path); !err.empty())
        throw cli::UsageError("screenshot: " + err);
}

std::string Session::next_screenshot_name() {
    for (;;) {
        char name[64];
        std::snprintf(name, sizeof name, "raster-view-%03d.png", ++shots_);
        std::error_code ec;
        if (!std::filesystem::exists(name, ec)) return name;
    }
}

std::string Session::camera_flags() const {
    std::string flags = cli::view_flags(controller_->settings(), controller_->state().angles);
    if (!options_.view.gltf_scene.empty()) flags += " --gltf-scene " + options_.view.gltf_scene;
    return flags;
}

}  // namespace raster::viewer
