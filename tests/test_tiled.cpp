// The tiled path equals the reference byte for byte: colour and depth, over
// seeded random scenes, sizes that are not tile multiples, every tile size
// and thread count asked for, and every mode.
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "core/framebuffer.h"
#include "core/reference.h"
#include "scenes/builtin.h"
#include "tiler/tiled_renderer.h"

namespace raster {
namespace {

constexpr int kTiles[] = {8, 16, 32, 64, 128, 256};
constexpr int kThreads[] = {1, 2, 3, 8};
constexpr int kSizes[][2] = {{333, 257}, {64, 64}, {100, 37}, {257, 333}, {17, 9}};

// Renderers are kept per (threads, tile): a renderer renders many frames.
TiledRenderer& tiled(int threads, int tile) {
    static std::map<std::pair<int, int>, std::unique_ptr<TiledRenderer>> cache;
    auto& r = cache[{threads, tile}];
    if (!r) r = std::make_unique<TiledRenderer>(TiledOptions{threads, tile});
    return *r;
}

::testing::AssertionResult same_bytes(const Framebuffer& a, const Framebuffer& b) {
    for (size_t i = 0; i < a.color.size(); ++i) {
        if (a.color[i] != b.color[i] || std::memcmp(&a.depth[i], &b.depth[i], sizeof(float)) != 0)
            return ::testing::AssertionFailure()
                   << "first difference at pixel " << i % a.width << "," << i / a.width << ": colour "
                   << std::hex << a.color[i] << " vs " << b.color[i] << std::dec << ", zinv " << a.depth[i]
                   << " vs " << b.depth[i];
    }
    return ::testing::AssertionSuccess();
}

void expect_paths_equal(const Scene& scene, const RenderSettings& set, int w, int h, int threads,
                        int tile, const std::string& what) {
    static ReferenceRenderer reference;
    Framebuffer ref(w, h), til(w, h);
    reference.render(scene, set, ref);
    std::fill(til.color.begin(), til.color.end(), 0x12345678u);  // the tiled path must clear it
    std::fill(til.depth.begin(), til.depth.end(), 7.0f);
    tiled(threads, tile).render(scene, set, til);
    ASSERT_TRUE(same_bytes(ref, til)) << what << " " << mode_name(set.mode) << " " << w << "x" << h
                                      << " threads " << threads << " tile " << tile;
}

RenderSettings random_view(std::mt19937_64& rng, int h) {
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    RenderSettings set;
    set.camera.position = glm::vec3(u(rng) * 0.5f, u(rng) * 0.5f, -3.0f + u(rng) * 1.5f);
    set.camera.rotation = rotation_from_angles(u(rng) * 0.6f, u(rng) * 0.6f, u(rng) * 3.14f);
    set.camera.focal = h * (1.0f + 0.5f * u(rng));
    set.light.position = glm::vec3(u(rng), u(rng), -1.0f + u(rng));
    set.near = rng() % 4 == 0 ? 0.3f : 1e-3f;
    return set;
}

int seed_count() {
    const char* env = std::getenv("RASTER_PROPERTY_SEEDS");
    return env ? std::atoi(env) : 2000;
}

// 2000 scenes (RASTER_PROPERTY_SEEDS overrides), each in all five modes; the
// size, tile and thread count cycle so that every combination occurs.
TEST(TiledEqualsReference, RandomScenes) {
    const int seeds = seed_count();
    std::set<std::tuple<int, int, int>> combos;
    for (int seed = 0; seed < seeds; ++seed) {
        std::mt19937_64 rng(seed);
        const auto& size = kSizes[seed % std::size(kSizes)];
        int tile = kTiles[(seed / 5) % std::size(kTiles)];
        int threads = kThreads[(seed / 30) % std::size(kThreads)];
        combos.insert({seed % 5, tile, threads});
        Scene scene = random_scene(seed, {static_cast<int>(10 + rng() % 60), true});
        RenderSettings set = random_view(rng, size[1]);
        for (Mode mode : kAllModes) {
            set.mode = mode;
            expect_paths_equal(scene, set, size[0], size[1], threads, tile, "seed " + std::to_string(seed));
            if (HasFatalFailure()) return;
        }
    }
    if (seeds >= 120) {
        EXPECT_EQ(combos.size(), std::size(kSizes) * std::size(kTiles) * std::size(kThreads));
    }
}

// The Cornell box in every mode from cameras moving through and around it.
TEST(TiledEqualsReference, CornellMovingCameras) {
    Scene box = cornell_box();
    for (int step = 0; step < 24; ++step) {
        RenderSettings set;
        float a = step * 0.27f;
        set.camera.position = step < 12 ? glm::vec3(0.0f, 0.0f, -3.0f + step * 0.35f)  // flying in
                                        : glm::vec3(2.5f * std::sin(a), 0.3f, -2.5f * std::cos(a));
        set.camera.rotation = rotation_from_angles(step < 12 ? 0.0f : -a, 0.1f * step, 0.05f * step);
        set.camera.focal = 240.0f;
        for (Mode mode : kAllModes) {
            set.mode = mode;
            expect_paths_equal(box, set, 333, 240, kThreads[step % 4], kTiles[step % 6], "step " + std::to_string(step));
        }
    }
}

TEST(TiledEqualsReference, SphereGrid8) {
    Scene grid = sphere_grid(8);
    RenderSettings set;
    set.camera.focal = 257;
    for (Mode mode : kAllModes) {
        set.mode = mode;
        expect_paths_equal(grid, set, 333, 257, 2, 32, "sphere-grid:8");
        expect_paths_equal(grid, set, 333, 257, 3, 8, "sphere-grid:8");
    }
}

// A renderer asked for N threads uses at most N, and can use all N at once.
TEST(TiledThreads, CountIsHonouredExactly) {
    Scene grid = sphere_grid(8);
    RenderSettings set;
    set.camera.focal = 480;
    for (int n : {1, 2, 3}) {
        TiledRenderer r({n, 8});
        EXPECT_EQ(r.threads(), n);
        Framebuffer fb(640, 480);
        int most = 0;
        // Workers may be slow to wake on a loaded machine: wait (bounded) until all joined.
        auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
        while (most < n && std::chrono::steady_clock::now() < give_up) {
            TiledFrameStats st = r.render(grid, set, fb);
            EXPECT_LE(st.threads_used, n);
            most = std::max(most, st.threads_used);
        }
        EXPECT_EQ(most, n) << "never saw all " << n << " threads at work";
    }
    EXPECT_GE(TiledRenderer::default_threads(), 1);
}

TEST(TiledOptions, RejectsTilesBelowEight) {
    EXPECT_THROW(TiledRenderer({1, 7}), std::invalid_argument);
}

}  // namespace
}  // namespace raster
