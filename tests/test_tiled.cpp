// The tiled path equals the reference byte for byte: colour and depth, over
// seeded random scenes, sizes that are not tile multiples, every tile size
// and thread count asked for, and every mode.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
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
#include "test_util.h"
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
        RenderSettings set = test::random_view(rng, size[1]);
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

// A random indexed mesh: a (cols + 1) x (rows + 1) grid of vertices over a
// wavy patch, each shared by the (up to 6) triangles around it, listed in a
// shuffled order; per-vertex normals, colours, uvs and alphas, sometimes
// constant, and a random material. Some patches reach behind the camera.
Mesh random_grid_mesh(std::mt19937_64& rng, bool textured) {
    std::uniform_real_distribution<float> u(-1.0f, 1.0f), unit(0.0f, 1.0f);
    const int cols = 1 + static_cast<int>(rng() % 40), rows = 1 + static_cast<int>(rng() % 40);
    const glm::vec3 centre(u(rng) * 1.5f, u(rng) * 1.5f, u(rng) * 2.0f + 0.5f);
    const float size = rng() % 4 == 0 ? 8.0f : 0.3f + unit(rng) * 2.0f, wave = u(rng) * 0.5f;
    const glm::vec3 tilt(u(rng), u(rng), u(rng));
    const bool smooth = rng() % 3 != 0, shaded = rng() % 2 != 0, with_uv = rng() % 2 != 0, with_alpha = rng() % 4 == 0;
    const glm::vec3 flat_rho(unit(rng), unit(rng), unit(rng)), flat_normal = glm::normalize(tilt + glm::vec3(0, 0, -2));
    Mesh mesh;
    for (int r = 0; r <= rows; ++r)
        for (int c = 0; c <= cols; ++c) {
            const float x = (c / float(cols) - 0.5f) * size, y = (r / float(rows) - 0.5f) * size;
            const glm::vec3 p = centre + glm::vec3(x, y, tilt.z * x + wave * std::sin(3.0f * y));
            const glm::vec3 n = smooth ? glm::normalize(glm::vec3(u(rng), u(rng), -1.5f)) : flat_normal;
            const uint32_t v = mesh.add_vertex(p, n, shaded ? glm::vec3(unit(rng), unit(rng), unit(rng)) : flat_rho);
            if (with_uv) mesh.set_uv(v, glm::vec2(u(rng) * 3.0f, u(rng) * 3.0f));
            if (with_uv && rng() % 2) mesh.set_emissive_uv(v, glm::vec2(u(rng), u(rng)));
            if (with_alpha) mesh.set_color_alpha(v, unit(rng));
        }
    std::vector<std::array<uint32_t, 3>> triangles;
    auto at = [&](int r, int c) { return static_cast<uint32_t>(r * (cols + 1) + c); };
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) {
            triangles.push_back({at(r, c), at(r, c + 1), at(r + 1, c + 1)});
            triangles.push_back({at(r, c), at(r + 1, c + 1), at(r + 1, c)});
        }
    std::shuffle(triangles.begin(), triangles.end(), rng);
    for (const auto& t : triangles) mesh.add_triangle(t[0], t[1], t[2]);
    if (textured && rng() % 2) mesh.material.texture = 0;
    if (rng() % 4 == 0) mesh.material.alpha = unit(rng), mesh.material.alpha_cutoff = 0.4f;
    if (rng() % 4 == 0) mesh.material.emissive = glm::vec3(unit(rng), 0.2f, 0.1f);
    if (textured && rng() % 4 == 0) mesh.material.emissive_texture = 0;
    return mesh;
}

// Scenes of random indexed meshes with shared vertices (up to ~13000
// triangles, so chunk and batch boundaries fall inside meshes), both paths,
// every mode; half the renders with bins small enough to flush mid-mesh.
TEST(TiledEqualsReference, RandomIndexedMeshes) {
    const int seeds = std::max(1, seed_count() / 20);
    for (int seed = 0; seed < seeds; ++seed) {
        std::mt19937_64 rng(1000 + seed);
        Scene scene = random_scene(seed, {static_cast<int>(rng() % 20), true});  // a soup first, and its texture
        const int meshes = 1 + static_cast<int>(rng() % 8);
        for (int m = 0; m < meshes; ++m) scene.add_mesh(random_grid_mesh(rng, true));
        const auto& size = kSizes[seed % std::size(kSizes)];
        const int tile = kTiles[seed % std::size(kTiles)], threads = kThreads[seed / 2 % std::size(kThreads)];
        RenderSettings set = test::random_view(rng, size[1]);
        const uint64_t pairs = seed % 2 ? 300 : kMaxBinnedPairs;
        TiledRenderer flushing({threads, tile, pairs});
        for (Mode mode : kAllModes) {
            set.mode = mode;
            Framebuffer ref(size[0], size[1]), til(size[0], size[1]);
            ReferenceRenderer().render(scene, set, ref);
            flushing.render(scene, set, til);
            ASSERT_TRUE(same_bytes(ref, til)) << "seed " << seed << " " << mode_name(mode) << " threads " << threads
                                              << " tile " << tile << " pairs " << pairs;
        }
    }
}

// Fans whose centre vertex is shared by triangles on both sides of the near
// plane: wholly in front, crossing it, and (the second fan) with the shared
// centre itself behind it.
TEST(TiledEqualsReference, VertexSharedAcrossTheNearPlane) {
    const float near = 0.05f;
    Scene scene;
    for (float centre_z : {near + 0.01f, near - 0.02f, -0.5f}) {
        Mesh fan;
        fan.add_vertex({0.1f, 0.05f, centre_z}, glm::vec3(0, 0, -1), glm::vec3(1, 0.5f, 0.25f));
        const float ring_z[] = {2.0f, 2.0f, -1.0f, -1.0f, 2.0f, -1.0f, 3.0f, near + 0.001f, -0.2f};
        const int ring = static_cast<int>(std::size(ring_z));
        for (int i = 0; i < ring; ++i) {
            const float a = 2.0f * 3.14159265f * i / ring;
            const uint32_t v = fan.add_vertex({std::cos(a), std::sin(a), ring_z[i]}, glm::normalize(glm::vec3(std::cos(a), std::sin(a), -1.0f)),
                                              glm::vec3(0.2f, 0.1f * i, 0.9f));
            fan.set_uv(v, glm::vec2(std::cos(a), std::sin(a)));
        }
        for (int i = 0; i < ring; ++i) fan.add_triangle(0, 1 + i, 1 + (i + 1) % ring);
        scene.add_mesh(fan);
    }
    RenderSettings set;
    set.camera = Camera{};
    set.camera.position = glm::vec3(0.0f);
    set.camera.focal = 120.0f;
    set.near = near;
    set.light.position = glm::vec3(0.2f, -0.3f, 0.5f);
    for (Mode mode : kAllModes) {
        set.mode = mode;
        expect_paths_equal(scene, set, 333, 257, 2, 32, "near-plane fans");
        expect_paths_equal(scene, set, 100, 37, 3, 8, "near-plane fans");
    }
    // Something of each fan is drawn (the test would be empty otherwise).
    Framebuffer fb(333, 257);
    FrameStats st = ReferenceRenderer().render(scene, set, fb);
    EXPECT_GT(st.setup.clipped, 0u);
    EXPECT_GT(st.pixels_written, 1000u);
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

// Many small batches, each set up while the one before is rasterized, with
// bins so small that batches also flush: every thread count, with the
// overlap and the largest-tile-first order each on and off. The bytes and
// the setup counts equal the reference's.
TEST(TiledEqualsReference, OverlappedBatchesAndFlushes) {
    ReferenceRenderer reference;
    const size_t batches[] = {1, 7, 37};
    const uint64_t caps[] = {1, 5, 64, kMaxBinnedPairs};
    for (int seed = 0; seed < 12; ++seed) {
        std::mt19937_64 rng(500 + seed);
        const int w = seed % 2 ? 333 : 100, h = seed % 2 ? 257 : 37, tile = seed % 3 ? 16 : 8;
        Scene scene = random_scene(7000 + seed, {static_cast<int>(150 + rng() % 200), true});
        RenderSettings set = test::random_view(rng, h);
        set.mode = kAllModes[seed % std::size(kAllModes)];
        Framebuffer ref(w, h), fb(w, h);
        const FrameStats ref_stats = reference.render(scene, set, ref);
        for (int threads = 1; threads <= 4; ++threads) {
            for (int variant = 0; variant < 4; ++variant) {
                TiledOptions o{threads, tile, caps[(seed + variant + threads) % 4],
                               batches[(seed + variant) % 3], variant % 2 == 0, variant < 2};
                TiledRenderer r(o);
                std::fill(fb.color.begin(), fb.color.end(), 0x12345678u);
                const TiledFrameStats st = r.render(scene, set, fb);
                SCOPED_TRACE("seed " + std::to_string(seed) + " " + mode_name(set.mode) + " threads " +
                             std::to_string(threads) + " variant " + std::to_string(variant));
                ASSERT_TRUE(same_bytes(ref, fb));
                EXPECT_EQ(st.setup.culled, ref_stats.setup.culled);
                EXPECT_EQ(st.setup.clipped, ref_stats.setup.clipped);
                // Deferred (textured) tiles store fewer: their second pass skips overdraw.
                if (st.deferred_tiles == 0) {
                    EXPECT_EQ(st.pixels_written, ref_stats.pixels_written);
                } else {
                    EXPECT_LE(st.pixels_written, ref_stats.pixels_written);
                }
            }
        }
    }
}

// Without flushes, B triangles a batch: ceil(n / B) batches, each set up in
// one phase and rasterized in the next, the setup of one beside the raster
// of the one before (n / B + 1 phases), or in phases of their own (2 n / B);
// the filled modes' vertex pass comes first, a phase of its own.
TEST(TiledSchedule, PhasesOfOverlappedBatches) {
    Scene scene = random_scene(11, {120, true});
    std::mt19937_64 rng(11);
    RenderSettings set = test::random_view(rng, 64);
    Framebuffer fb(64, 64);
    for (size_t b : {1, 8, 40, 120, 500}) {
        const size_t batches = (scene.triangle_count() + b - 1) / b;
        TiledRenderer overlapped({2, 16, kMaxBinnedPairs, b, true});
        TiledRenderer serial({2, 16, kMaxBinnedPairs, b, false});
        EXPECT_EQ(overlapped.render(scene, set, fb).phases, static_cast<int>(1 + batches + 1)) << b;
        EXPECT_EQ(serial.render(scene, set, fb).phases, static_cast<int>(1 + 2 * batches)) << b;
    }
}

// The per-thread busy times and the phases' bound are consistent with the
// frame's wall time: no thread is busy longer than the frame, the threads
// together are busy at least as long as the stages they ran, and the bound
// lies between the work shared evenly and the wall time.
TEST(TiledSchedule, BusyTimesAndBound) {
    Scene grid = sphere_grid(8);
    RenderSettings set;
    set.camera.focal = 240;
    Framebuffer fb(320, 240);
    for (int threads : {1, 2, 3}) {
        TiledRenderer r({threads, 32, kMaxBinnedPairs, 1000});
        for (int frame = 0; frame < 2; ++frame) {
            const TiledFrameStats& st = r.render(grid, set, fb);
            ASSERT_EQ(st.thread_busy_ns.size(), static_cast<size_t>(threads));
            uint64_t busy = 0;
            for (uint64_t ns : st.thread_busy_ns) {
                EXPECT_LE(ns, st.wall_ns);
                busy += ns;
            }
            EXPECT_GE(busy, st.setup_ns + st.binning_ns + st.raster_ns);
            EXPECT_GE(st.bound_ns + st.phases, busy / threads);  // (+1 ns a phase: integer division)
            EXPECT_LE(st.bound_ns, st.wall_ns);
            EXPECT_GT(st.phases, 2);
        }
    }
}

// One batch: each tile is one job of the raster phase, and no phase can be
// shorter than its longest job. A small sphere in the middle of many tiles
// makes that one tile, not the work shared out, the bound.
TEST(TiledSchedule, BoundIsAtLeastTheLongestTile) {
    Scene sphere = sphere_grid(1);
    RenderSettings set;
    set.camera.focal = 60;
    Framebuffer fb(320, 240);
    TiledRenderer r({4, 8});
    for (int frame = 0; frame < 3; ++frame) {
        const TiledFrameStats& st = r.render(sphere, set, fb);
        ASSERT_EQ(st.phases, 3);  // vertex pass, setup, raster
        EXPECT_GE(st.bound_ns, *std::max_element(st.tile_ns.begin(), st.tile_ns.end()));
    }
}

TEST(TiledOptions, RejectsTilesBelowEight) {
    EXPECT_THROW(TiledRenderer({1, 7}), std::invalid_argument);
}

}  // namespace
}  // namespace raster

// The vertex pass: vertices shared between triangles the tiled path sets up
// from one per-vertex result each. These scenes put shared vertices where the
// per-vertex classification decides the triangle's path (clipped or not,
// dropped or not), with the camera at the origin looking along +z, so that
// camera space is world space.
namespace raster {
namespace {
namespace vertex_pass {

Triangle facing(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 rho) {
    Triangle t;
    t.pos = {a, b, c};
    t.normal = {glm::vec3(0, 0, -1), glm::vec3(0, 0, -1), glm::vec3(0, 0, -1)};
    t.rho = {rho, rho * 0.5f, glm::vec3(1.0f) - rho};
    t.uv = {glm::vec2(0, 0), glm::vec2(1, 0), glm::vec2(0, 1)};
    return t;
}

// One indexed mesh of the triangles, corners at the same position sharing
// one vertex (the first corner's attributes).
Mesh shared(const std::vector<Triangle>& triangles) {
    Mesh mesh;
    for (const Triangle& t : triangles) {
        uint32_t index[3];
        for (int c = 0; c < 3; ++c) {
            auto it = std::find(mesh.positions.begin(), mesh.positions.end(), t.pos[c]);
            if (it != mesh.positions.end()) {
                index[c] = static_cast<uint32_t>(it - mesh.positions.begin());
            } else {
                index[c] = mesh.add_vertex(t.pos[c], t.normal[c], t.rho[c]);
                mesh.set_uv(index[c], t.uv[c]);
            }
        }
        mesh.add_triangle(index[0], index[1], index[2]);
    }
    return mesh;
}

Scene scene_of(const std::vector<Triangle>& triangles) {
    Scene scene;
    scene.add_mesh(shared(triangles));
    return scene;
}

RenderSettings at_origin(float focal, float near) {
    RenderSettings set;
    set.camera.position = glm::vec3(0.0f);
    set.camera.focal = focal;
    set.near = near;
    set.light.position = glm::vec3(0.2f, -0.3f, 0.5f);
    return set;
}

// Renders both paths in every filled mode over a few tiles and thread counts;
// returns the reference's statistics of the last mode.
FrameStats expect_filled_equal(const Scene& scene, RenderSettings set, int w, int h, const std::string& what) {
    static ReferenceRenderer reference;
    FrameStats stats;
    for (Mode mode : {Mode::Flat, Mode::Vertex, Mode::Pixel}) {
        set.mode = mode;
        for (int threads : {1, 2})
            for (int tile : {8, 32}) expect_paths_equal(scene, set, w, h, threads, tile, what);
        Framebuffer fb(w, h);
        stats = reference.render(scene, set, fb);
        const TiledFrameStats& t = tiled(2, 8).render(scene, set, fb);
        EXPECT_EQ(t.setup.nonfinite, stats.setup.nonfinite) << what;
        EXPECT_EQ(t.setup.culled, stats.setup.culled) << what;
        EXPECT_EQ(t.setup.clipped, stats.setup.clipped) << what;
    }
    return stats;
}

}  // namespace vertex_pass

// A fan around one vertex in front of the near plane whose rim dips behind
// it: the shared centre belongs to clipped and unclipped triangles alike.
TEST(VertexPass, SharedVertexOnBothSidesOfTheNearPlane) {
    using namespace vertex_pass;
    const glm::vec3 centre(0.05f, -0.03f, 1.0f);
    const float rim_z[8] = {2.0f, 2.0f, 2.0f, 0.2f, 0.2f, 2.0f, 0.1f, 2.0f};  // near = 0.5
    std::vector<Triangle> fan;
    int behind = 0;
    for (int k = 0; k < 8; ++k) {
        auto rim = [&](int i) {
            const float a = 0.785398f * (i % 8);
            return glm::vec3(1.3f * std::cos(a), 1.1f * std::sin(a), rim_z[i % 8]);
        };
        fan.push_back(facing(centre, rim(k), rim(k + 1), glm::vec3(0.1f * k, 0.6f, 0.3f)));
        behind += rim_z[k] < 0.5f || rim_z[(k + 1) % 8] < 0.5f;
    }
    const Scene scene = scene_of(fan);
    ASSERT_EQ(scene.meshes()[0].vertex_count(), 9u);  // the centre and 8 rim vertices, each shared
    FrameStats stats = expect_filled_equal(scene, at_origin(90.0f, 0.5f), 97, 71, "near-plane fan");
    EXPECT_EQ(stats.setup.clipped, static_cast<uint64_t>(behind));  // 5 of the 8 cross the plane
    EXPECT_EQ(stats.setup.nonfinite, 0u);
    EXPECT_GT(stats.pixels_written, 97u * 71u / 2);  // the fan covers most of the view
}

// Vertices exactly on the near plane and exactly on the guard band are inside
// (a plane distance of 0 is >= 0): their triangles take the unclipped path;
// the next float outward is clipped.
TEST(VertexPass, VerticesExactlyOnTheNearPlaneAndGuardBand) {
    using namespace vertex_pass;
    const int w = 64, h = 48;
    const float f = 256.0f, near = 0.5f;
    // Left guard plane: f qx + (W/2 + G) qz = 0 at qz = 1: qx = -(32 + 32768) / 256, exact.
    const float band_x = -(0.5f * w + kGuardBand) / f;
    ASSERT_EQ(f * band_x + (0.5f * w + kGuardBand) * 1.0f, 0.0f);
    const glm::vec3 on_near(0.0f, 0.0f, near), on_band(band_x, 0.01f, 1.0f);
    std::vector<Triangle> tris;
    tris.push_back(facing(on_near, glm::vec3(0.2f, 0.02f, 1.0f), glm::vec3(0.03f, 0.15f, 1.0f),
                                     glm::vec3(0.9f, 0.2f, 0.1f)));
    tris.push_back(facing(on_band, glm::vec3(0.1f, -0.05f, 1.0f), glm::vec3(0.05f, 0.09f, 1.0f),
                                     glm::vec3(0.2f, 0.8f, 0.4f)));
    // Both share their plane vertex with a second triangle further back.
    tris.push_back(facing(on_near, glm::vec3(-0.1f, 0.1f, 2.0f), glm::vec3(-0.2f, -0.1f, 2.0f),
                                     glm::vec3(0.3f, 0.3f, 0.9f)));
    tris.push_back(facing(on_band, glm::vec3(-0.1f, 0.1f, 1.5f), glm::vec3(0.05f, 0.12f, 1.5f),
                                     glm::vec3(0.6f, 0.6f, 0.1f)));
    FrameStats stats = expect_filled_equal(scene_of(tris), at_origin(f, near), w, h, "on the planes");
    EXPECT_EQ(stats.setup.clipped, 0u);
    EXPECT_EQ(stats.setup.culled, 0u);
    // One float outward on each plane: now all four are clipped.
    const glm::vec3 past_near(0.0f, 0.0f, std::nextafter(near, 0.0f));
    const glm::vec3 past_band(std::nextafter(band_x, -1e9f), 0.01f, 1.0f);
    for (Triangle& t : tris) t.pos[0] = t.pos[0] == on_near ? past_near : past_band;
    stats = expect_filled_equal(scene_of(tris), at_origin(f, near), w, h, "past the planes");
    EXPECT_EQ(stats.setup.clipped, 4u);
}

// A NaN vertex shared by three triangles drops all three (counted as
// non-finite), and the rest of the picture is what it is without them.
TEST(VertexPass, SharedNaNVertexDropsAllItsTriangles) {
    using namespace vertex_pass;
    const glm::vec3 bad(std::numeric_limits<float>::quiet_NaN(), 0.0f, 1.0f);
    std::vector<Triangle> good;
    good.push_back(facing(glm::vec3(-0.5f, -0.4f, 1.5f), glm::vec3(0.4f, -0.3f, 1.2f),
                                    glm::vec3(0.0f, 0.5f, 1.8f), glm::vec3(0.7f, 0.5f, 0.2f)));
    good.push_back(facing(glm::vec3(-0.6f, 0.4f, 1.0f), glm::vec3(0.6f, 0.5f, 1.0f),
                                    glm::vec3(0.1f, -0.6f, 2.5f), glm::vec3(0.1f, 0.4f, 0.8f)));
    std::vector<Triangle> all = good;
    for (int k = 0; k < 3; ++k)
        all.insert(all.begin() + k,
                               facing(bad, glm::vec3(0.1f * k, 0.2f, 1.0f), glm::vec3(0.3f, -0.2f * k, 1.1f),
                                      glm::vec3(1.0f, 1.0f, 1.0f)));
    const RenderSettings set = at_origin(60.0f, 1e-3f);
    // NaN != NaN: shared() would give each corner its own vertex, so the
    // NaN one is made shared by hand.
    Mesh mesh = shared(all);
    ASSERT_EQ(mesh.indices[0], 0u);
    for (int k = 1; k < 3; ++k) mesh.indices[3 * k] = 0;
    Scene scene;
    scene.add_mesh(mesh);
    FrameStats stats = expect_filled_equal(scene, set, 80, 60, "NaN vertex");
    EXPECT_EQ(stats.setup.nonfinite, 3u);
    for (Mode mode : {Mode::Flat, Mode::Vertex, Mode::Pixel}) {
        RenderSettings m = set;
        m.mode = mode;
        Framebuffer with(80, 60), without(80, 60);
        tiled(2, 16).render(scene, m, with);
        ReferenceRenderer().render(scene_of(good), m, without);
        EXPECT_TRUE(same_bytes(with, without)) << mode_name(mode);
        EXPECT_NE(std::count(without.depth.begin(), without.depth.end(), 0.0f), 80 * 60) << "drew nothing";
    }
}

}  // namespace
}  // namespace raster
