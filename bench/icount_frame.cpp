// raster_icount: renders a fixed scene for scripts/check-icount, which runs it
// under `valgrind --tool=callgrind --collect-atstart=no
// --toggle-collect=raster_icount_frames` so that only the measured frames
// are counted (not scene building, the warm-up frame, or process start-up).
//
// usage: raster_icount SCENE WxH MODE reference|tiled [THREADS [TILE [FRAMES]]]
// Prints the frame count, so the caller can divide the instruction total.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <string>

#include "core/reference.h"
#include "scenes/registry.h"
#include "tiler/tiled_renderer.h"

using namespace raster;

namespace {
struct Job {
    const Scene* scene;
    RenderSettings settings;
    Framebuffer* fb;
    ReferenceRenderer* reference;
    TiledRenderer* tiled;
    int frames;
};
}  // namespace

// The only code callgrind counts: `frames` whole frames, clear included.
extern "C" [[gnu::noinline]] void raster_icount_frames(Job* job) {
    for (int i = 0; i < job->frames; ++i) {
        if (job->tiled) job->tiled->render(*job->scene, job->settings, *job->fb);
        else job->reference->render(*job->scene, job->settings, *job->fb);
    }
    asm volatile("" ::: "memory");
}

int main(int argc, char** argv) {
    if (argc < 5) {
        std::fprintf(stderr, "usage: raster_icount SCENE WxH MODE reference|tiled [THREADS [TILE [FRAMES]]]\n");
        return 2;
    }
    try {
        Scene scene = load_scene(argv[1]);
        int w = 0, h = 0;
        if (std::sscanf(argv[2], "%dx%d", &w, &h) != 2 || w < 1 || h < 1) throw std::runtime_error("bad size");
        auto mode = parse_mode(argv[3]);
        if (!mode) throw std::runtime_error("bad mode");
        std::string path = argv[4];
        int threads = argc > 5 ? std::atoi(argv[5]) : 1;
        int tile = argc > 6 ? std::atoi(argv[6]) : 64;
        int frames = argc > 7 ? std::atoi(argv[7]) : 1;
        if (path != "reference" && path != "tiled") throw std::runtime_error("path must be reference or tiled");

        RenderSettings s = settings_for_scene(scene, w, h);
        s.mode = *mode;
        Framebuffer fb(w, h);
        ReferenceRenderer reference;
        std::unique_ptr<TiledRenderer> tiled;
        TiledOptions options{threads, tile};
        // RASTER_BENCH_BATCH=N: the largest batch, as in raster_bench (for cache simulations).
        if (const char* env = std::getenv("RASTER_BENCH_BATCH"); env && std::atol(env) > 0)
            options.batch_triangles = static_cast<size_t>(std::atol(env));
        if (path == "tiled") tiled = std::make_unique<TiledRenderer>(options);
        Job job{&scene, s, &fb, &reference, tiled.get(), 1};
        if (tiled) tiled->render(scene, s, fb);  // warm-up, not counted
        else reference.render(scene, s, fb);
        job.frames = frames;
        raster_icount_frames(&job);
        std::printf("frames=%d triangles=%zu\n", frames, scene.triangle_count());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "raster_icount: %s\n", e.what());
        return 2;
    }
    return 0;
}
