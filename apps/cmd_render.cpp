// raster render: one frame (or a timed run of frames) to PNG and raw depth.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <vector>

#include "apps/commands.h"
#include "apps/options.h"
#include "apps/output_file.h"
#include "bench/peer_gl.h"
#include "core/reference.h"
#include "tiler/tiled_renderer.h"

namespace raster::cli {

namespace {
struct RenderFlags {
    ViewFlags view;
    std::string path = "tiled";
    std::string threads, tile, frames;
    std::string out, depth_out;
};

// A black picture is never silent: says why nothing was drawn. The exit
// code stays 0, since an empty view of a valid scene is not an error.
void warn_if_nothing_drawn(const std::string& scene, const FrameStats& stats, const Framebuffer& fb) {
    if (std::any_of(fb.depth.begin(), fb.depth.end(), [](float z) { return z > 0.0f; })) return;
    const char* why = stats.triangles == 0 ? "the scene has no triangles"
                      : stats.setup.nonfinite == stats.triangles
                          ? "every triangle has non-finite coordinates"
                          : "no triangle lands on a pixel in this view (behind the camera, off-screen, "
                            "degenerate or between pixel centres)";
    std::fprintf(stderr, "raster: warning: %s: %s; the image is black\n", scene.c_str(), why);
}

std::unique_ptr<peer::LlvmpipePeer> make_peer(int threads, const ResolvedView& view, Framebuffer& fb) {
    std::string error;
    auto gl = peer::LlvmpipePeer::create(peer::lp_threads_for(threads), error);
    if (!gl || !gl->prepare(view.scene, view.settings, fb.width, fb.height, error))
        throw UsageError("--path llvmpipe: " + error);
    return gl;
}

int run_render(const RenderFlags& f) {
    if (f.path != "reference" && f.path != "tiled" && f.path != "llvmpipe")
        throw UsageError("--path: unknown path '" + f.path + "' (reference, tiled, llvmpipe)");
    TiledOptions topt;
    if (!f.threads.empty()) topt.threads = parse_int("--threads", f.threads, 1, 256);
    if (!f.tile.empty()) topt.tile = parse_int("--tile", f.tile, 8, 4096);
    int frames = f.frames.empty() ? 0 : parse_int("--frames", f.frames, 1, 100000);
    if (!ends_with_ignoring_case(f.out, ".png"))
        throw UsageError("--out: '" + f.out + "' must end in .png (PNG is the only format written)");
    if (!f.depth_out.empty() && same_output(f.out, f.depth_out))
        throw UsageError("--depth-out: '" + f.depth_out + "' is the same file as --out '" + f.out + "'");
    ResolvedView view = resolve(f.view);
    // Created now, so an unwritable folder fails before rendering; renamed
    // into place only once every output is written.
    OutputFile out("--out", f.out);
    std::optional<OutputFile> depth_out;
    if (!f.depth_out.empty()) depth_out.emplace("--depth-out", f.depth_out);

    Framebuffer fb(view.width, view.height);
    const bool tiled = f.path == "tiled";
    ReferenceRenderer reference;
    std::unique_ptr<TiledRenderer> tiler;
    if (tiled) tiler = std::make_unique<TiledRenderer>(topt);
    // llvmpipe (bench/peer_gl.h): the benchmark's peer; --threads as for tiled.
    std::unique_ptr<peer::LlvmpipePeer> gl;
    const int gl_threads = topt.threads ? topt.threads : TiledRenderer::default_threads();
    if (f.path == "llvmpipe") gl = make_peer(gl_threads, view, fb);
    auto frame = [&]() -> FrameStats {
        if (gl) {
            gl->render();
            return {};
        }
        if (tiled) return tiler->render(view.scene, view.settings, fb);
        return reference.render(view.scene, view.settings, fb);
    };
    FrameStats stats = frame();  // the warm-up, or the only frame
    if (gl) gl->read(fb);
    else warn_if_nothing_drawn(f.view.scene, stats, fb);
    if (frames > 0) {
        std::vector<double> ms;
        for (int i = 0; i < frames; ++i) {
            auto t0 = std::chrono::steady_clock::now();
            frame();
            ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        }
        std::sort(ms.begin(), ms.end());
        double median = ms.size() % 2 ? ms[ms.size() / 2] : 0.5 * (ms[ms.size() / 2 - 1] + ms[ms.size() / 2]);
        std::printf("{\"frames\": %d, \"ms_min\": %.4f, \"ms_median\": %.4f, \"triangles\": %zu, "
                    "\"width\": %d, \"height\": %d, \"path\": \"%s\", \"threads\": %d}\n",
                    frames, ms.front(), median, view.scene.triangle_count(), view.width, view.height,
                    f.path.c_str(), tiled ? tiler->threads() : (gl ? gl_threads : 1));
    }
    // The scene and the renderers' scratch go before the encoding, so the
    // process's peak memory is the larger of the two steps, not their sum.
    tiler.reset();
    gl.reset();
    view.scene = Scene{};
    std::vector<uint8_t> png = encode_png(fb);
    if (png.empty()) out.fail("PNG encoding failed");
    out.write(png.data(), png.size());
    if (depth_out) depth_out->write(fb.depth.data(), fb.depth.size() * sizeof(float));
    out.commit();
    if (depth_out) depth_out->commit();
    return 0;
}
}  // namespace

Command add_render_command(CLI::App& app) {
    auto flags = std::make_shared<RenderFlags>();
    CLI::App* sub = app.add_subcommand("render", "render a scene to PNG");
    flags->view.add_to(*sub);
    sub->add_option("--path", flags->path, "reference | tiled | llvmpipe (Mesa, through EGL)")->capture_default_str();
    sub->add_option("--threads", flags->threads, "tiled: worker threads (default: the machine's cores)");
    sub->add_option("--tile", flags->tile, "tiled: tile side in pixels, >= 8 (default 128)");
    sub->add_option("--frames", flags->frames, "render N timed frames after a warm-up; print JSON timing");
    sub->add_option("--out", flags->out, "output PNG (the name must end in .png)")->required();
    sub->add_option("--depth-out", flags->depth_out, "raw float32 zinv, row-major, top row first");
    return [flags] { return run_render(*flags); };
}

}  // namespace raster::cli
