// A renderer renders many frames without reallocating: after the first
// frames, neither path calls operator new (counted by replacing it).
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "core/reference.h"
#include "scenes/builtin.h"
#include "tiler/tiled_renderer.h"

namespace {
std::atomic<long> g_news{0};
}

// GCC cannot tell that these replace the global operator new and delete as a
// pair, and warns that free() meets memory from "operator new".
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

void* operator new(std::size_t n) {
    g_news.fetch_add(1, std::memory_order_relaxed);
    if (void* p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace raster {
namespace {

template <class Renderer>
long news_in_steady_state(Renderer& r, const Scene& scene, Mode mode) {
    RenderSettings set;
    set.camera.focal = 240;
    set.mode = mode;
    Framebuffer fb(320, 240);
    for (int i = 0; i < 3; ++i) r.render(scene, set, fb);  // warm-up: buffers grow to size
    long before = g_news.load();
    for (int i = 0; i < 5; ++i) r.render(scene, set, fb);
    return g_news.load() - before;
}

TEST(SteadyState, NoAllocationPerFrame) {
    Scene box = cornell_box();
    Scene grid = sphere_grid(4);
    for (Mode mode : kAllModes) {
        ReferenceRenderer reference;
        EXPECT_EQ(news_in_steady_state(reference, box, mode), 0) << mode_name(mode);
        EXPECT_EQ(news_in_steady_state(reference, grid, mode), 0) << mode_name(mode);
        TiledRenderer tiled({2, 32});
        EXPECT_EQ(news_in_steady_state(tiled, box, mode), 0) << mode_name(mode);
        EXPECT_EQ(news_in_steady_state(tiled, grid, mode), 0) << mode_name(mode);
    }
}

}  // namespace
}  // namespace raster
