// raster_bench: the Google Benchmark driver (issue 5, docs/benchmarking.md).
//
// Every benchmark renders one whole frame per iteration (clear + setup +
// binning + rasterization), for one scene, resolution, mode and path:
//
//   reference/<scene>/<W>x<H>/<mode>
//   tiled/<scene>/<W>x<H>/<mode>/threads:<T>/tile:<S>
//
// (Google Benchmark appends /real_time). Scenes are loaded once, before any
// benchmark runs; a scene that fails to load (e.g. glTF before its loader
// lands) is skipped with a message on stderr.
//
// Counters: frames, triangles and pixels per second (rates), and on tiled
// rows ref_ms (the reference path's time per frame for the same scene, size
// and mode, measured in this run) with speedup = ref_ms / tiled ms, and
// speedup_1t = the same tiled configuration's 1-thread time / this time.
//
// Driver options (the rest go to Google Benchmark, e.g. --benchmark_filter):
//   --suite quick|default|full   which matrix to register (default: default)
//   --scene SPEC                 add a scene (cornell, sphere-grid:N, PATH.gltf/.glb) to the
//                                suite's main matrix; repeatable
//   --gltf-dir DIR               where the suite's glTF models are looked for
//   --max-threads N              N in "tiled at 1 and N threads" (default: the machine's cores)
//   --images DIR                 render each benchmarked scene/size/mode once to DIR/*.png
//                                (and check that the tiled path matches the reference)
//   --list-suite                 print the registered names and exit
//   --peer llvmpipe              add peer/<scene>/<W>x<H>/<mode>/threads:<T> rows (Mesa's llvmpipe
//                                through EGL, bench/peer_gl.h) before each tiled configuration; the
//                                tiled rows gain peer_ms, vs_peer and the images' agreement
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <time.h>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/peer_gl.h"
#include "core/reference.h"
#include "scenes/builtin.h"
#include "scenes/registry.h"
#include "tiler/tiled_renderer.h"

#include "raster_bench_build_info.h"  // generated: RASTER_BENCH_SOURCE_DIR, RASTER_BENCH_BUILD_INFO


// The tiled path's default tile size: the sweeps vary around it.
constexpr int kDefaultTile = raster::TiledOptions{}.tile;
namespace {

using namespace raster;
namespace fs = std::filesystem;

struct Size {
    int w, h;
    std::string str() const { return std::to_string(w) + "x" + std::to_string(h); }
};

// A loaded scene with the settings `raster render` would use for it.
struct LoadedScene {
    std::string spec;   // as given
    std::string label;  // in benchmark names: no ':' or '/'
    Scene scene;
};

std::map<std::string, std::unique_ptr<LoadedScene>> g_scenes;

std::string label_for(const std::string& spec) {
    if (spec.size() > 5 && (spec.ends_with(".gltf") || spec.ends_with(".glb")))
        return fs::path(spec).stem().string();
    std::string s = spec;
    std::replace(s.begin(), s.end(), ':', '-');
    std::replace(s.begin(), s.end(), '/', '-');
    return s;
}

// Loads once; nullptr (and a message) when the scene cannot be loaded.
// Untextured: the scene's twin without textures (SceneOptions::textures),
// labelled "<label>-untextured".
const LoadedScene* get_scene(const std::string& spec, bool textured = true) {
    const std::string key = textured ? spec : spec + "\n-untextured";
    auto it = g_scenes.find(key);
    if (it != g_scenes.end()) return it->second.get();
    std::unique_ptr<LoadedScene> ls;
    try {
        auto p = std::make_unique<LoadedScene>();
        p->spec = spec;
        p->label = label_for(spec) + (textured ? "" : "-untextured");
        SceneOptions options;
        options.textures = textured;
        p->scene = load_scene(spec, options);
        ls = std::move(p);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "raster_bench: skipping scene '%s': %s\n", spec.c_str(), e.what());
    }
    const LoadedScene* out = ls.get();
    g_scenes[key] = std::move(ls);
    return out;
}

// The scene's automatic view, as `raster render` draws it without view flags.
RenderSettings settings_for(const Scene& scene, Size size, Mode mode) {
    RenderSettings s = settings_for_scene(scene, size.w, size.h);
    s.mode = mode;
    return s;
}

// Times per frame (ms) measured by this process, per configuration, so that
// tiled rows can report a speedup against the reference measured in the same run.
std::map<std::string, std::vector<double>> g_ms;

struct Registered {
    const LoadedScene* scene;
    Size size;
    Mode mode;
};
std::vector<Registered> g_ran;  // configurations that ran, for --images
std::vector<std::string> g_names;

void note_ran(const LoadedScene* ls, Size size, Mode mode) {
    for (auto& r : g_ran)
        if (r.scene == ls && r.mode == mode) return;  // one image per scene and mode (first size)
    g_ran.push_back({ls, size, mode});
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string config_key(const LoadedScene& ls, Size size, Mode mode) {
    return ls.label + "/" + size.str() + "/" + mode_name(mode);
}

double process_cpu_ms() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

// Times the loop itself (ms per frame, returned) and sets `cpu_per_wall`:
// the process's CPU time over wall time, i.e. how many cores it kept busy on
// average. A 2-thread row whose cpu_per_wall stays near 1 did not get a
// second core (another process had it, or the work did not split).
template <class F>
double time_loop(benchmark::State& state, F&& frame) {
    auto t0 = std::chrono::steady_clock::now();
    const double c0 = process_cpu_ms();
    for (auto _ : state) {
        frame();
        benchmark::ClobberMemory();
    }
    double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = process_cpu_ms() - c0;
    if (ms > 0) state.counters["cpu_per_wall"] = cpu / ms;
    return state.iterations() ? ms / static_cast<double>(state.iterations()) : 0.0;
}

void set_rates(benchmark::State& state, const LoadedScene& ls, Size size) {
    using C = benchmark::Counter;
    state.counters["frames"] = C(1.0, C::kIsIterationInvariantRate);
    state.counters["triangles"] = C(static_cast<double>(ls.scene.triangle_count()), C::kIsIterationInvariantRate);
    state.counters["pixels"] = C(static_cast<double>(size.w) * size.h, C::kIsIterationInvariantRate);
}

// The reference time for a configuration: from this run's reference rows,
// else (reference rows filtered out) measured here on a few frames.
double reference_ms(const LoadedScene& ls, Size size, Mode mode, Framebuffer& fb) {
    const std::string key = "reference/" + config_key(ls, size, mode);
    auto it = g_ms.find(key);
    if (it != g_ms.end() && !it->second.empty()) return median(it->second);
    ReferenceRenderer ref;
    RenderSettings s = settings_for(ls.scene, size, mode);
    ref.render(ls.scene, s, fb);  // (fb is shared: the caller re-renders before timing)
    std::vector<double> ms;
    auto start = std::chrono::steady_clock::now();
    do {
        auto t0 = std::chrono::steady_clock::now();
        ref.render(ls.scene, s, fb);
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    } while (ms.size() < 3 || (ms.size() < 50 && std::chrono::steady_clock::now() - start < std::chrono::milliseconds(200)));
    g_ms[key] = ms;
    return median(ms);
}

// State kept across calls of the benchmark functions (Google Benchmark calls
// one several times: iteration-count trials, then each repetition), so that
// a framebuffer is made and a renderer warmed up once per benchmark, not per
// call. Only the current one is kept: a warmed-up tiled renderer holds
// per-triangle buffers as large as the scene.
struct Current {
    std::unique_ptr<Framebuffer> fb;
    ReferenceRenderer reference;
    std::unique_ptr<TiledRenderer> tiled;
    int threads = 0, tile = 0;
    std::string warm;  // the configuration the renderers last rendered
    std::unique_ptr<peer::LlvmpipePeer> peer;
    int peer_lp_threads = -1;
    std::string peer_prepared;  // the configuration the peer holds
} g_cur;

bool g_with_peer = false;  // --peer llvmpipe
// Per configuration (config_key): how the peer's image agrees with ours.
std::map<std::string, peer::ImageAgreement> g_agreement;
// Images differing on more than this fraction of pixels (by > 16/255) are
// flagged: SPEC-conforming renderers differ only on edge and rounding
// pixels, far fewer than 1 % at these sizes (docs/benchmarking.md).
constexpr double kPeerDisagreeFrac = 0.01;
std::set<std::string> g_disagreeing;  // configurations flagged

Framebuffer& framebuffer(Size size) {
    if (!g_cur.fb || g_cur.fb->width != size.w || g_cur.fb->height != size.h)
        g_cur.fb = std::make_unique<Framebuffer>(size.w, size.h);
    return *g_cur.fb;
}

// RASTER_BENCH_SCHEDULE=plain|overlap|largest-first turns the tiler's
// scheduling off in part or whole (default: both on), and
// RASTER_BENCH_BATCH=N sets the largest batch (RASTER_BENCH_CPU_CLOCK=1:
// jobs timed by CPU clock, TiledOptions::cpu_clock_jobs), to measure what each buys on
// the same build (docs/tiling.md, "Scheduling").
TiledOptions tiled_options(int threads, int tile) {
    TiledOptions o{threads, tile};
    if (const char* env = std::getenv("RASTER_BENCH_SCHEDULE")) {
        const std::string v = env;
        o.overlap = v != "plain" && v != "largest-first";
        o.largest_first = v != "plain" && v != "overlap";
    }
    if (const char* env = std::getenv("RASTER_BENCH_CPU_CLOCK")) o.cpu_clock_jobs = std::string(env) == "1";
    if (const char* env = std::getenv("RASTER_BENCH_BATCH"); env && std::atol(env) > 0)
        o.batch_triangles = static_cast<size_t>(std::atol(env));
    return o;
}

TiledRenderer& tiled_renderer(int threads, int tile) {
    if (!g_cur.tiled || g_cur.threads != threads || g_cur.tile != tile) {
        g_cur.tiled.reset();
        g_cur.tiled = std::make_unique<TiledRenderer>(tiled_options(threads, tile));
        g_cur.threads = threads;
        g_cur.tile = tile;
        g_cur.warm.clear();
    }
    return *g_cur.tiled;
}

// The peer for a thread count, re-created when the count changes (Mesa
// reads LP_NUM_THREADS when the display is initialised); nullptr + error.
peer::LlvmpipePeer* peer_for(int threads, std::string& error) {
    const int lp = peer::lp_threads_for(threads);
    if (!g_cur.peer || g_cur.peer_lp_threads != lp) {
        g_cur.peer.reset();  // one display at a time
        g_cur.peer_prepared.clear();
        g_cur.peer = peer::LlvmpipePeer::create(lp, error);
        g_cur.peer_lp_threads = g_cur.peer ? lp : -1;
    }
    return g_cur.peer.get();
}

// Compares the peer's current image with the reference path's (which the
// tiled path equals byte for byte) and remembers the agreement.
void note_agreement(const LoadedScene& ls, Size size, Mode mode, peer::LlvmpipePeer& p) {
    const std::string cfg = config_key(ls, size, mode);
    if (g_agreement.count(cfg)) return;
    Framebuffer ours(size.w, size.h), theirs;
    ReferenceRenderer().render(ls.scene, settings_for(ls.scene, size, mode), ours);
    p.read(theirs);
    const peer::ImageAgreement a = peer::compare_images(ours, theirs);
    g_agreement[cfg] = a;
    if (a.frac_gt16 > kPeerDisagreeFrac) {
        g_disagreeing.insert(cfg);
        std::fprintf(stderr, "raster_bench: PEER DISAGREES: %s: %.2f %% of pixels differ by > 16/255 (PSNR %.1f dB)\n",
                     cfg.c_str(), 100.0 * a.frac_gt16, a.psnr_db);
    }
}

void set_agreement(benchmark::State& state, const std::string& cfg) {
    auto it = g_agreement.find(cfg);
    if (it == g_agreement.end()) return;
    state.counters["peer_frac_gt16"] = it->second.frac_gt16;
    state.counters["peer_psnr_db"] = it->second.psnr_db;
}

std::string peer_key(const LoadedScene& ls, Size size, Mode mode, int threads) {
    return "peer/" + config_key(ls, size, mode) + "/threads:" + std::to_string(threads);
}

void bm_peer(benchmark::State& state, const LoadedScene* ls, Size size, Mode mode, int threads) {
    std::string error;
    peer::LlvmpipePeer* p = peer_for(threads, error);
    const std::string cfg = config_key(*ls, size, mode);
    if (p && g_cur.peer_prepared != cfg) {
        if (p->prepare(ls->scene, settings_for(ls->scene, size, mode), size.w, size.h, error)) {
            p->render();  // warm-up: llvmpipe compiles its shaders on first use
            note_agreement(*ls, size, mode, *p);
            g_cur.peer_prepared = cfg;
        } else {
            g_cur.peer_prepared.clear();
        }
    }
    if (!error.empty()) {
        state.SkipWithError(error.c_str());
        return;
    }
    double ms = time_loop(state, [&] { p->render(); });
    g_ms[peer_key(*ls, size, mode, threads)].push_back(ms);
    set_rates(state, *ls, size);
    set_agreement(state, cfg);
}

void bm_reference(benchmark::State& state, const LoadedScene* ls, Size size, Mode mode) {
    Framebuffer& fb = framebuffer(size);
    ReferenceRenderer& ref = g_cur.reference;
    const RenderSettings s = settings_for(ls->scene, size, mode);
    const std::string key = "reference/" + config_key(*ls, size, mode);
    if (g_cur.warm != key) {
        ref.render(ls->scene, s, fb);  // warm-up: scratch buffers reach their size
        g_cur.warm = key;
    }
    double ms = time_loop(state, [&] { ref.render(ls->scene, s, fb); });
    g_ms[key].push_back(ms);
    set_rates(state, *ls, size);
    note_ran(ls, size, mode);
}

// Per-stage times summed over a repetition's frames (TiledFrameStats).
struct StageSums {
    double setup_ns = 0, binning_ns = 0, raster_ns = 0, wall_ns = 0, wait = 0, bound_ns = 0;
    std::vector<double> busy_ns;  // per thread (arena slot)
    int frames = 0;
    void add(const TiledFrameStats& s) {
        setup_ns += s.setup_ns, binning_ns += s.binning_ns, raster_ns += s.raster_ns;
        wall_ns += s.wall_ns, wait += s.wait_fraction, bound_ns += s.bound_ns;
        if (busy_ns.size() < s.thread_busy_ns.size()) busy_ns.resize(s.thread_busy_ns.size());
        for (size_t i = 0; i < s.thread_busy_ns.size(); ++i) busy_ns[i] += s.thread_busy_ns[i];
        ++frames;
    }
};

// How the threads' time was spent (docs/tiling.md, "Scheduling"): wait_t<i>,
// the fraction of the frames' wall time thread i was not in a stage;
// join_wait, the fraction of the threads' time no order of the jobs could
// have filled, their phases' joins being where they are (1 - work /
// (threads x the phases' shortest walls)); busy_ms and bound_ms, the
// threads' busy time and the phases' bound per frame; phases per frame.
void set_schedule_counters(benchmark::State& state, const TiledFrameStats& last, const StageSums& sums) {
    auto& c = state.counters;
    if (!sums.frames || sums.wall_ns <= 0) return;
    for (size_t i = 0; i < sums.busy_ns.size(); ++i)
        c["wait_t" + std::to_string(i)] = std::clamp(1.0 - sums.busy_ns[i] / sums.wall_ns, 0.0, 1.0);
    double work = 0;
    for (double ns : sums.busy_ns) work += ns;
    const double threads = static_cast<double>(sums.busy_ns.size());
    if (sums.bound_ns > 0 && threads > 0) c["join_wait"] = std::clamp(1.0 - work / (threads * sums.bound_ns), 0.0, 1.0);
    c["busy_ms"] = work / sums.frames * 1e-6;
    c["bound_ms"] = sums.bound_ns / sums.frames * 1e-6;
    c["phases"] = last.phases;
}

// Where the time goes (issue 12 §2): stage times per frame (summed over
// threads), the fraction threads waited, and the frame's work counts.
// Times and pixel counts are left out while the tiler does not measure them
// (all zero), so that a zero never reads as "free".
void set_stage_counters(benchmark::State& state, const TiledFrameStats& last, const StageSums& sums,
                        const Framebuffer& fb) {
    auto& c = state.counters;
    if (sums.frames && sums.wall_ns > 0) {
        c["setup_ns"] = sums.setup_ns / sums.frames;
        c["binning_ns"] = sums.binning_ns / sums.frames;
        c["raster_ns"] = sums.raster_ns / sums.frames;
        c["wait_fraction"] = sums.wait / sums.frames;
    }
    c["tri_in"] = static_cast<double>(last.triangles);
    c["tri_culled"] = static_cast<double>(last.setup.culled);
    c["tri_clipped"] = static_cast<double>(last.setup.clipped);
    c["pairs"] = static_cast<double>(last.binned);
    if (last.pixels_shaded > 0) {
        // Overdraw: fragments generated per pixel that ended up covered.
        const auto covered = std::count_if(fb.depth.begin(), fb.depth.end(), [](float z) { return z > 0.0f; });
        c["pixels_shaded"] = static_cast<double>(last.pixels_shaded);
        c["pixels_written"] = static_cast<double>(last.pixels_written);
        if (covered > 0) c["overdraw"] = static_cast<double>(last.pixels_shaded) / static_cast<double>(covered);
    }
}

void bm_tiled(benchmark::State& state, const LoadedScene* ls, Size size, Mode mode, int threads, int tile) {
    Framebuffer& fb = framebuffer(size);
    const double ref_ms = reference_ms(*ls, size, mode, fb);
    const RenderSettings s = settings_for(ls->scene, size, mode);
    TiledRenderer& tiled = tiled_renderer(threads, tile);
    const std::string cfg = config_key(*ls, size, mode) + "/tile:" + std::to_string(tile);
    const std::string key = "tiled/" + cfg + "/threads:" + std::to_string(threads);
    TiledFrameStats stats;
    if (g_cur.warm != key) {
        stats = tiled.render(ls->scene, s, fb);  // warm-up
        g_cur.warm = key;
    }
    StageSums sums;
    double ms = time_loop(state, [&] {
        stats = tiled.render(ls->scene, s, fb);
        sums.add(stats);
    });
    g_ms[key].push_back(ms);
    set_rates(state, *ls, size);
    state.counters["ref_ms"] = ref_ms;
    if (ms > 0) state.counters["speedup"] = ref_ms / ms;
    auto one = g_ms.find("tiled/" + cfg + "/threads:1");
    if (one != g_ms.end() && !one->second.empty() && ms > 0) state.counters["speedup_1t"] = median(one->second) / ms;
    state.counters["threads_used"] = stats.threads_used;
    set_stage_counters(state, stats, sums, fb);
    set_schedule_counters(state, stats, sums);
    auto peer_ms = g_ms.find(peer_key(*ls, size, mode, threads));
    if (peer_ms != g_ms.end() && !peer_ms->second.empty() && ms > 0) {
        state.counters["peer_ms"] = median(peer_ms->second);
        state.counters["vs_peer"] = median(peer_ms->second) / ms;
        set_agreement(state, config_key(*ls, size, mode));
    }
    note_ran(ls, size, mode);
}

// ---------------------------------------------------------------- suites

void add_reference(const LoadedScene* ls, Size size, Mode mode) {
    std::string name = "reference/" + ls->label + "/" + size.str() + "/" + mode_name(mode);
    if (std::find(g_names.begin(), g_names.end(), name + "/real_time") != g_names.end()) return;
    benchmark::RegisterBenchmark(name.c_str(), bm_reference, ls, size, mode)
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
    g_names.push_back(name + "/real_time");
}

// The peer's row for a configuration and thread count, registered once,
// before the first tiled row it belongs to (which then reads its times).
void add_peer(const LoadedScene* ls, Size size, Mode mode, int threads) {
    std::string name = peer_key(*ls, size, mode, threads);
    if (std::find(g_names.begin(), g_names.end(), name + "/real_time") != g_names.end()) return;
    benchmark::RegisterBenchmark(name.c_str(), bm_peer, ls, size, mode, threads)
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
    g_names.push_back(name + "/real_time");
}

void add_tiled(const LoadedScene* ls, Size size, Mode mode, int threads, int tile) {
    if (g_with_peer) add_peer(ls, size, mode, threads);
    std::string name = "tiled/" + ls->label + "/" + size.str() + "/" + mode_name(mode) +
                       "/threads:" + std::to_string(threads) + "/tile:" + std::to_string(tile);
    if (std::find(g_names.begin(), g_names.end(), name + "/real_time") != g_names.end()) return;
    benchmark::RegisterBenchmark(name.c_str(), bm_tiled, ls, size, mode, threads, tile)
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
    g_names.push_back(name + "/real_time");
}

// reference, tiled at 1 thread and at N threads (default tile).
void add_triple(const LoadedScene* ls, Size size, Mode mode, int n) {
    if (!ls) return;
    add_reference(ls, size, mode);
    add_tiled(ls, size, mode, 1, kDefaultTile);
    if (n > 1) add_tiled(ls, size, mode, n, kDefaultTile);
}
void add_triple(const std::string& spec, Size size, Mode mode, int n) { add_triple(get_scene(spec), size, mode, n); }

std::vector<std::string> gltf_models(const fs::path& dir, bool all) {
    // PERF-NOTES.md's models for the default suite; every model found for full.
    std::vector<std::string> out;
    if (!fs::is_directory(dir)) {
        std::fprintf(stderr, "raster_bench: no glTF models: '%s' is not a directory (see --gltf-dir)\n",
                     dir.string().c_str());
        return out;
    }
    std::vector<std::string> names;
    if (all) {
        for (auto& e : fs::directory_iterator(dir))
            if (e.is_directory()) names.push_back(e.path().filename().string());
        std::sort(names.begin(), names.end());
    } else {
        names = {"DamagedHelmet", "CesiumMilkTruck", "2CylinderEngine", "ReciprocatingSaw"};
    }
    for (auto& n : names) {
        for (const char* ext : {".gltf", ".glb"}) {
            fs::path p = dir / n / "glTF" / (n + ext);
            if (fs::exists(p)) {
                out.push_back(p.string());
                break;
            }
        }
    }
    return out;
}

void register_suite(const std::string& suite, std::vector<std::string> extra, const fs::path& gltf_dir, int n) {
    const Size hd{1920, 1080}, uhd{3840, 2160}, small{640, 360};
    if (suite == "quick") {
        std::vector<std::string> scenes = {"cornell", "sphere-grid:8"};
        scenes.insert(scenes.end(), extra.begin(), extra.end());
        for (auto& s : scenes) add_triple(s, small, Mode::Pixel, n);
        return;
    }
    const bool full = suite == "full";
    // The main matrix: every scene at 1080p, per-pixel lighting.
    std::vector<std::string> scenes = {"cornell", "sphere-grid:32", "textured-plane"};
    for (auto& g : gltf_models(gltf_dir, full)) scenes.push_back(g);
    scenes.insert(scenes.end(), extra.begin(), extra.end());
    for (auto& s : scenes) add_triple(s, hd, Mode::Pixel, n);
    // What texturing costs: each textured scene's untextured twin, the same rows.
    for (auto& s : scenes)
        if (const LoadedScene* ls = get_scene(s); ls && !ls->scene.textures.empty())
            add_triple(get_scene(s, false), hd, Mode::Pixel, n);
    // 4K: every scene in full; else Cornell, and sphere-grid:32 without its slow 1-thread row.
    if (full) {
        for (auto& s : scenes) add_triple(s, uhd, Mode::Pixel, n);
    } else {
        add_triple("cornell", uhd, Mode::Pixel, n);
        if (const LoadedScene* ls = get_scene("sphere-grid:32")) {
            add_reference(ls, uhd, Mode::Pixel);
            add_tiled(ls, uhd, Mode::Pixel, n, kDefaultTile);
        }
    }
    // Every mode on a small and a medium scene.
    for (const char* s : {"cornell", "sphere-grid:8"})
        for (Mode m : kAllModes) add_triple(s, hd, m, n);
    if (full)
        for (Mode m : kAllModes) add_triple("sphere-grid:32", hd, m, n);
    // Thread sweep (1 .. N+1, 2N in full: past N shows oversubscription) and
    // tile sweep at N threads, on a tiny and a large scene.
    for (const char* s : {"cornell", full ? "sphere-grid:32" : "sphere-grid:16"}) {
        const LoadedScene* ls = get_scene(s);
        if (!ls) continue;
        if (!full) add_reference(ls, hd, Mode::Pixel);
        for (int t = 1; t <= (full ? 2 * n : n + 1); ++t) add_tiled(ls, hd, Mode::Pixel, t, kDefaultTile);
        std::vector<int> tiles = full ? std::vector<int>{8, 16, 32, 64, 128, 256, 512} : std::vector<int>{16, 32, 64, 128, 256};
        for (int tile : tiles) add_tiled(ls, hd, Mode::Pixel, n, tile);
        if (full)
            for (int tile : tiles) add_tiled(ls, hd, Mode::Pixel, 1, tile);
    }
    if (full) add_triple("sphere-grid:64", hd, Mode::Pixel, n);
}

// ---------------------------------------------------------------- images

// A colour map from black through purple, red and orange to pale yellow
// (inferno-like): t in [0, 1].
uint32_t heat_color(double t) {
    static const double stops[][3] = {{0, 0, 4}, {87, 16, 110}, {188, 55, 84}, {249, 142, 9}, {252, 255, 164}};
    t = std::clamp(t, 0.0, 1.0) * 4.0;
    const int i = std::min(3, static_cast<int>(t));
    const double f = t - i;
    float rgb[3];
    for (int k = 0; k < 3; ++k) rgb[k] = static_cast<float>((stops[i][k] * (1 - f) + stops[i + 1][k] * f) / 255.0);
    return pack_rgb(rgb[0], rgb[1], rgb[2]);
}

// The tile heat map: each tile's raster time (the median over a few frames,
// so that one frame preempted by another process does not paint a hot
// tile), colour-mapped against the slowest tile, each tile drawn as its own
// rectangle of the frame (so the map lines up with the render).
void write_heat_map(const Registered& r, const fs::path& file, int n) {
    constexpr int kFrames = 5;
    TiledRenderer tiled(TiledOptions{n, kDefaultTile});
    Framebuffer fb(r.size.w, r.size.h);
    const RenderSettings s = settings_for(r.scene->scene, r.size, r.mode);
    std::vector<std::vector<double>> per_tile;
    TiledFrameStats st = tiled.render(r.scene->scene, s, fb);  // warm-up
    per_tile.resize(st.tile_ns.size());
    for (int frame = 0; frame < kFrames; ++frame) {
        st = tiled.render(r.scene->scene, s, fb);
        for (size_t i = 0; i < per_tile.size() && i < st.tile_ns.size(); ++i)
            per_tile[i].push_back(static_cast<double>(st.tile_ns[i]));
    }
    std::vector<double> ns;
    for (auto& t : per_tile) ns.push_back(t.empty() ? 0.0 : median(t));
    const double top = ns.empty() ? 0.0 : *std::max_element(ns.begin(), ns.end());
    if (top <= 0 || st.tiles_x * st.tiles_y != static_cast<int>(ns.size())) return;  // the tiler does not time tiles
    Framebuffer map(r.size.w, r.size.h);
    const int tile = tiled.tile_size();
    for (int y = 0; y < map.height; ++y)
        for (int x = 0; x < map.width; ++x)
            map.color_row(y)[x] = heat_color(ns[static_cast<size_t>(y / tile) * st.tiles_x + x / tile] / top);
    if (std::string err = write_png(map, file.string()); !err.empty())
        std::fprintf(stderr, "raster_bench: %s\n", err.c_str());
}

void write_peer_image(const Registered& r, const fs::path& file, int n) {
    std::string error;
    peer::LlvmpipePeer* p = peer_for(n, error);
    if (p && p->prepare(r.scene->scene, settings_for(r.scene->scene, r.size, r.mode), r.size.w, r.size.h, error)) {
        g_cur.peer_prepared.clear();
        p->render();
        Framebuffer fb;
        p->read(fb);
        error = write_png(fb, file.string());
    }
    if (!error.empty()) std::fprintf(stderr, "raster_bench: %s: %s\n", file.string().c_str(), error.c_str());
}

int write_images(const fs::path& dir, int n) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    std::set<std::string> done;
    int mismatches = 0;
    for (const Registered& r : g_ran) {
        std::string file = r.scene->label + "-" + r.size.str() + "-" + mode_name(r.mode) + ".png";
        if (!done.insert(file).second) continue;
        const RenderSettings s = settings_for(r.scene->scene, r.size, r.mode);
        Framebuffer ref_fb(r.size.w, r.size.h), tiled_fb(r.size.w, r.size.h);
        ReferenceRenderer ref;
        ref.render(r.scene->scene, s, ref_fb);
        TiledRenderer tiled(TiledOptions{n, kDefaultTile});
        tiled.render(r.scene->scene, s, tiled_fb);
        if (ref_fb.color != tiled_fb.color || ref_fb.depth != tiled_fb.depth) {
            ++mismatches;
            std::fprintf(stderr, "raster_bench: %s: tiled output differs from the reference\n", file.c_str());
        }
        std::string err = write_png(ref_fb, (dir / file).string());
        if (!err.empty()) std::fprintf(stderr, "raster_bench: %s\n", err.c_str());
        const std::string stem = file.substr(0, file.size() - 4);
        write_heat_map(r, dir / (stem + "-tiles.png"), n);
        if (g_with_peer) write_peer_image(r, dir / (stem + "-llvmpipe.png"), n);
    }
    std::fprintf(stderr, "raster_bench: wrote %zu images to %s\n", done.size(), dir.string().c_str());
    return mismatches;
}

// ---------------------------------------------------------------- context

std::string run_command(const std::string& cmd) {
    std::string out;
    if (FILE* p = popen(cmd.c_str(), "r")) {
        char buf[256];
        while (fgets(buf, sizeof buf, p)) out += buf;
        pclose(p);
    }
    while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
    return out;
}

void add_context(const std::string& suite, int n) {
    const std::string src = RASTER_BENCH_SOURCE_DIR;
    std::string rev = run_command("git -C '" + src + "' rev-parse HEAD 2>/dev/null");
    std::string dirty = run_command("git -C '" + src + "' status --porcelain --untracked-files=no -- core tiler scenes bench 2>/dev/null");
    benchmark::AddCustomContext("git_revision", rev.empty() ? "unknown" : rev);
    benchmark::AddCustomContext("git_dirty", rev.empty() ? "unknown" : (dirty.empty() ? "no" : "yes"));
    char date[64];
    std::time_t now = std::time(nullptr);
    std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
    benchmark::AddCustomContext("date_utc", date);
    benchmark::AddCustomContext("suite", suite);
    benchmark::AddCustomContext("max_threads", std::to_string(n));
    benchmark::AddCustomContext("build", RASTER_BENCH_BUILD_INFO);
    std::string cpu = run_command("grep -m1 'model name' /proc/cpuinfo 2>/dev/null | sed 's/.*: //'");
    if (!cpu.empty()) benchmark::AddCustomContext("cpu_model", cpu);
    std::string kernel = run_command("uname -sr 2>/dev/null");
    if (!kernel.empty()) benchmark::AddCustomContext("kernel", kernel);
}

[[noreturn]] void usage_error(const std::string& msg) {
    std::fprintf(stderr, "raster_bench: %s\n(run with --help for the options)\n", msg.c_str());
    std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
    std::string suite = "default";
    std::vector<std::string> extra;
    fs::path gltf_dir = fs::path(RASTER_BENCH_SOURCE_DIR) / ".." / "shared" / "gltf-samples";
    int n = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    if (n > 1) n = std::max(1, TiledRenderer::default_threads());
    std::string images;
    bool list = false;
    std::vector<char*> rest = {argv[0]};
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        auto value = [&](const std::string& flag) -> std::string {
            if (a.rfind(flag + "=", 0) == 0) return a.substr(flag.size() + 1);
            if (i + 1 >= argc) usage_error(flag + " needs a value");
            return argv[++i];
        };
        auto is = [&](const std::string& flag) { return a == flag || a.rfind(flag + "=", 0) == 0; };
        if (is("--suite")) suite = value("--suite");
        else if (is("--scene")) extra.push_back(value("--scene"));
        else if (is("--gltf-dir")) gltf_dir = value("--gltf-dir");
        else if (is("--images")) images = value("--images");
        else if (is("--max-threads")) {
            std::string v = value("--max-threads");
            n = std::atoi(v.c_str());
            if (n < 1 || n > 256) usage_error("--max-threads: '" + v + "' is not in 1..256");
        } else if (is("--peer")) {
            std::string v = value("--peer");
            if (v != "llvmpipe") usage_error("--peer: unknown peer '" + v + "' (llvmpipe)");
            g_with_peer = true;
        } else if (a == "--list-suite") list = true;
        else if (a == "--help" || a == "-h") {
            std::printf(
                "usage: raster_bench [--suite quick|default|full] [--scene SPEC]... [--gltf-dir DIR]\n"
                "                    [--max-threads N] [--images DIR] [--peer llvmpipe] [--list-suite]\n"
                "                    [benchmark flags]\n"
                "Benchmark names: reference/<scene>/<W>x<H>/<mode> and\n"
                "tiled/<scene>/<W>x<H>/<mode>/threads:<T>/tile:<S>; select with --benchmark_filter=REGEX.\n"
                "Google Benchmark's own flags follow.\n\n");
            rest.push_back(argv[i]);
        } else rest.push_back(argv[i]);
    }
    if (suite != "quick" && suite != "default" && suite != "full")
        usage_error("--suite: unknown suite '" + suite + "' (quick, default, full)");

    int gb_argc = static_cast<int>(rest.size());
    rest.push_back(nullptr);
    benchmark::Initialize(&gb_argc, rest.data());
    if (benchmark::ReportUnrecognizedArguments(gb_argc, rest.data())) return 2;

    if (g_with_peer && !list) {
        if (std::string why = peer::unavailable_reason(); !why.empty()) {
            std::fprintf(stderr, "raster_bench: --peer llvmpipe: %s\n", why.c_str());
            return 2;
        }
    }
    register_suite(suite, extra, gltf_dir, n);
    if (list) {
        for (auto& name : g_names) std::printf("%s\n", name.c_str());
        return 0;
    }
    add_context(suite, n);
    std::fprintf(stderr, "raster_bench: %s suite, %zu benchmarks registered (before --benchmark_filter); "
                 "each prints its line when done\n", suite.c_str(), g_names.size());
    const size_t ran = benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    g_cur.tiled.reset();
    g_cur.fb.reset();
    int bad = 0;
    if (!images.empty()) bad = write_images(images, n);
    g_cur.peer.reset();
    for (const std::string& cfg : g_disagreeing)
        std::fprintf(stderr, "raster_bench: PEER DISAGREES on %s (> %.0f %% of pixels by > 16/255)\n", cfg.c_str(),
                     100.0 * kPeerDisagreeFrac);
    if (ran == 0) {
        std::fprintf(stderr, "raster_bench: no benchmark ran (see --list-suite for the names)\n");
        return 1;
    }
    return bad ? 1 : 0;
}
