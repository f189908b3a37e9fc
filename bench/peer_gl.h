// A production peer for the benchmark (issue 12 §1): the same Scene rendered
// through OpenGL by Mesa's llvmpipe, headless (EGL surfaceless), so that
// raster_bench and `raster render --path llvmpipe` can time it and compare
// its picture with ours in the same run. docs/benchmarking.md describes how
// it maps SPEC.md onto GL and where GL cannot follow SPEC exactly.
//
// The GL half is compiled only when CMake found EGL and GL (Debian's
// libegl-dev, libgl-dev); without it every call reports what is missing.
#pragma once

#include <memory>
#include <string>

#include "core/framebuffer.h"
#include "core/frame.h"
#include "core/scene.h"

namespace raster::peer {

// Why the llvmpipe peer cannot run here, naming the Debian package to
// install, or "" when it can. Checks the build, then the runtime (an EGL
// surfaceless display with a GL 4.5 llvmpipe context). The environment
// variable RASTER_PEER_SIMULATE_MISSING=<package> makes it report that
// package as missing (tests of the message path).
std::string unavailable_reason();

// llvmpipe's LP_NUM_THREADS for a benchmark thread count: 1 thread is
// llvmpipe's single-threaded mode (0), N > 1 is N rasterizer threads.
int lp_threads_for(int threads);

class LlvmpipePeer {
public:
    // Opens a display and context with LP_NUM_THREADS = lp_threads. Mesa
    // reads the variable when the display is initialised, so only one peer
    // should live at a time (each re-initialises the display). nullptr and
    // `error` set on failure.
    static std::unique_ptr<LlvmpipePeer> create(int lp_threads, std::string& error);
    virtual ~LlvmpipePeer() = default;

    // Uploads the scene (vertex buffers, textures), compiles the shaders and
    // sizes the W x H framebuffer: everything a frame does not time.
    // false and `error` set on failure.
    virtual bool prepare(const Scene& scene, const RenderSettings& settings, int width, int height,
                         std::string& error) = 0;
    // One frame: clear + draw + glFinish.
    virtual void render() = 0;
    // The last frame's colour (RGBA8, top row first, as ours) and depth (zinv).
    virtual void read(Framebuffer& fb) = 0;
};

// How far two images of the same size differ: the fraction of pixels with
// any RGB channel more than 16/255 apart, and the PSNR over RGB (capped at
// kPsnrCapDb for identical images).
struct ImageAgreement {
    double frac_gt16 = 0;
    double psnr_db = 0;
};
inline constexpr double kPsnrCapDb = 100.0;  // finite, for JSON; any real difference is far below
ImageAgreement compare_images(const Framebuffer& a, const Framebuffer& b);

}  // namespace raster::peer
