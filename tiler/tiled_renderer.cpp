#include "tiler/tiled_renderer.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <mutex>
#include <stdexcept>

#include <time.h>

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

namespace raster {

namespace {
// Setup work per chunk: enough triangles to amortise a task, enough chunks
// for the scheduler to balance clipping-heavy runs.
constexpr size_t kMinChunkTriangles = 512;
constexpr int kChunksPerThread = 4;
// Vertices per task of the vertex pass: a task's overhead is well under a
// percent of this many camera transforms.
constexpr size_t kMinRangeVertices = 2048;

// TBB orders the hand-over of data between the thread that starts a
// parallel_for and the tasks that run it (and back) inside libtbb, where
// ThreadSanitizer cannot see it. A release/acquire pair on one atomic states
// the same order where TSan does see it: when a body is copied into a task
// (published) and when a task runs (received), and when it ends. One atomic
// operation per task, never per pixel.
std::atomic<uint64_t> g_handoff{0};
void publish() { g_handoff.fetch_add(1, std::memory_order_release); }
void receive() { (void)g_handoff.load(std::memory_order_acquire); }

template <class F>
struct HandedOver {
    F f;
    explicit HandedOver(F fn) : f(fn) {}
    HandedOver(const HandedOver& other) : f(received(other.f)) { publish(); }
    static const F& received(const F& fn) {
        receive();
        return fn;
    }
    void operator()(const tbb::blocked_range<size_t>& r) const {
        receive();
        for (size_t i = r.begin(); i != r.end(); ++i) f(i);
        publish();
    }
};

// parallel_for over [0, n), one task per index at most.
template <class F>
void parallel_over(size_t n, F f) {
    HandedOver<F> body(f);
    publish();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n), body);
    receive();
}

uint64_t thread_cpu_ns() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<uint64_t>(ts.tv_sec) * 1000000000u + static_cast<uint64_t>(ts.tv_nsec);
}

uint64_t ns_since(std::chrono::steady_clock::time_point t0) {
    return static_cast<uint64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count());
}
}  // namespace

int TiledRenderer::default_threads() { return std::max(1, tbb::info::default_concurrency()); }

namespace {
// TBB starts at most (its detected cores - 1) workers, which would cap an
// arena asked for more threads; a global_control lifts that. Among live
// global_controls the smallest value wins, so the process keeps exactly one,
// sized for the largest thread count any renderer asked for.
void allow_parallelism(int threads) {
    static std::mutex mutex;
    static std::unique_ptr<tbb::global_control> control;
    static int allowed = 0;
    std::lock_guard<std::mutex> lock(mutex);
    int wanted = std::max(threads, TiledRenderer::default_threads());
    if (wanted <= allowed) return;
    control.reset();
    control = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, wanted);
    allowed = wanted;
}
}  // namespace

TiledRenderer::TiledRenderer(TiledOptions options)
    : threads_(options.threads > 0 ? options.threads : default_threads()),
      tile_(options.tile),
      max_binned_pairs_(options.max_binned_pairs),
      batch_triangles_(options.batch_triangles ? options.batch_triangles
                       : threads_ == 1         ? kBatchTrianglesOneThread
                                               : kBatchTriangles),
      overlap_(options.overlap),
      largest_first_(options.largest_first),
      cpu_clock_jobs_(options.cpu_clock_jobs),
      defer_(options.defer_textured),
      prepass_area_(options.prepass_area) {
    if (tile_ < 8) throw std::invalid_argument("tile size must be at least 8");
    if (max_binned_pairs_ < 1) throw std::invalid_argument("the bins must hold at least one pair");
    if (batch_triangles_ < 1) throw std::invalid_argument("a batch must hold at least one triangle");
    // The arena caps concurrency at exactly threads_ (the default is never
    // relied on: TBB does not see container CPU quotas).
    allow_parallelism(threads_);
    arena_ = std::make_unique<tbb::task_arena>(threads_);
    // Row scratch for every arena slot up front, whichever threads turn up.
    rows_.assign(threads_, std::vector<RowSpan>(tile_));
    saved_depth_.assign(threads_, std::vector<float>(static_cast<size_t>(tile_) * tile_));
    carries_ = std::vector<PackCarry>(static_cast<size_t>(threads_));
    slots_.resize(threads_);
}

TiledRenderer::~TiledRenderer() = default;

namespace {
int setup_one(const Triangle& t, const FrameSetup& fs, SetupStats& st, ScreenLine* out) {
    return setup_lines(t, fs, st, out);
}
int setup_one(const Triangle& t, const FrameSetup& fs, SetupStats& st, ScreenPoint* out) {
    return setup_points(t, fs, st, out);
}
// The most primitives setup makes of one triangle (ScreenTriangle:
// kMaxClippedTriangles).
size_t most_pieces(const ScreenLine*) { return kMaxClippedLines; }
size_t most_pieces(const ScreenPoint*) { return 3; }

// Sets up scene triangles [begin, end) into prims from index n on, and
// ends[i - begin] = one past triangle i's last primitive; returns the new n.
// The array grows geometrically, so steady-state frames never allocate.
template <class Prim>
size_t setup_run(const Scene& scene, const VertexPass&, size_t begin, size_t end, const FrameSetup& fs,
                 SetupStats& stats, std::vector<Prim>& prims, uint32_t* ends, size_t n, uint8_t&) {
    const size_t most = most_pieces(prims.data());
    scene.for_each_triangle(begin, end, [&](const Triangle& t) {
        if (prims.size() < n + most) prims.resize(2 * (n + most) + (end - begin));
        n += setup_one(t, fs, stats, &prims[n]);
        *ends++ = static_cast<uint32_t>(n);
    });
    return n;
}

// Triangles planned at once (core/setup.h plan_triangles): the survivors'
// numbers and plans (64 x 40 bytes) stay on the stack.
constexpr size_t kPlanBlock = 64;

// Filled triangles read their vertices from this frame's vertex pass and are
// planned eight at a time; a mesh triangle is assembled only when its plan
// says it draws. Setup writes its pieces to a local array (L1), and the
// chunk keeps them packed.
// `flags` gets kTextured when a mesh of the run has a texture (what
// raster_tile's deferral asks; a superset of the triangles that sample one).
size_t setup_run(const Scene& scene, const VertexPass& vp, size_t begin, size_t end, const FrameSetup& fs,
                 SetupStats& stats, PackedTriangles& prims, uint32_t* ends, size_t n, uint8_t& flags) {
    prims.truncate(n);
    ScreenTriangle pieces[kMaxClippedTriangles];
    uint32_t survivors[kPlanBlock];
    SetupPlan plans[kPlanBlock];
    vp.for_each_run(scene, begin, end, [&](const Mesh& mesh, size_t first, size_t count, const CameraVertex* v,
                                           const glm::vec3* colors) {
        const uint32_t* index = mesh.indices.data();
        const MeshSetup setup(mesh, colors);
        // Per run, not per triangle: only a mesh with a texture makes sampling triangles.
        if (mesh.material.texture >= 0 || mesh.material.emissive_texture >= 0) flags |= kTextured;
        for (size_t b = 0; b < count; b += kPlanBlock) {
            const size_t k0 = first + b, block = std::min(kPlanBlock, count - b);
            const size_t planned = plan_triangles(v, index + 3 * k0, block, fs, stats, survivors, plans);
            uint32_t* const block_ends = ends;  // ends[t] of the block's triangle t
            for (size_t s = 0; s < planned; ++s) {
                const size_t k = k0 + survivors[s];
                const uint32_t before = static_cast<uint32_t>(prims.size());
                while (ends < block_ends + survivors[s]) *ends++ = before;  // the culled before it
                const CameraVertex cv[3] = {v[index[3 * k]], v[index[3 * k + 1]], v[index[3 * k + 2]]};
                const int made = setup(k, cv, plans[s], fs, stats, pieces);
                for (int i = 0; i < made; ++i) prims.push(pieces[i]);
                *ends++ = static_cast<uint32_t>(prims.size());
            }
            while (ends < block_ends + block) *ends++ = static_cast<uint32_t>(prims.size());
        }
    });
    return prims.size();
}

// What binning takes: an array's first primitive, or the packed store.
template <class Prim>
const Prim* binnable(const std::vector<Prim>& prims) {
    return prims.data();
}
const PackedTriangles& binnable(const PackedTriangles& prims) { return prims; }

void subtract(SetupStats& s, const SetupStats& d) {
    s.nonfinite -= d.nonfinite;
    s.culled -= d.culled;
    s.clipped -= d.clipped;
}
}  // namespace

// Calls f with the chunk's primitives of the mode's kind.
template <class F>
void TiledRenderer::with_primitives(Chunk& chunk, Mode mode, F f) {
    switch (mode) {
        case Mode::Points: f(chunk.points); break;
        case Mode::Wireframe: f(chunk.lines); break;
        default: f(chunk.triangles);
    }
}

void TiledRenderer::setup_chunk(Chunk& chunk, const Scene& scene, size_t begin, size_t end,
                                const FrameSetup& fs) {
    chunk.begin = begin;
    chunk.submitted = end - begin;
    if (chunk.primitive_end.size() < chunk.submitted) chunk.primitive_end.resize(chunk.submitted);
    chunk.stats = {};
    chunk.flags = 0;
    chunk.triangles.clear(grid_.tile);  // (its bytes count in the statistics whatever the mode)
    with_primitives(chunk, fs.mode, [&](auto& prims) {
        setup_run(scene, vertices_, begin, end, fs, chunk.stats, prims, chunk.primitive_end.data(), 0, chunk.flags);
    });
}

void TiledRenderer::bin_chunk(Chunk& chunk, Mode mode, uint64_t budget, bool take_first) {
    with_primitives(chunk, mode, [&](auto& prims) {
        chunk.taken = chunk.bins.bin(binnable(prims), chunk.primitive_end.data(), chunk.submitted, grid_, budget,
                                     take_first);
    });
}

// The triangles a chunk's bins could not take are set up again by the next
// batch: their setup statistics count there, not here. Setting them up once
// more (rare: only on a flush, into the same places) finds what to take off.
void TiledRenderer::discount_untaken(Chunk& chunk, const Scene& scene, const FrameSetup& fs) {
    if (chunk.taken == chunk.submitted) return;
    const size_t n = chunk.taken ? chunk.primitive_end[chunk.taken - 1] : 0;
    SetupStats untaken;
    uint8_t flags = 0;  // (chunk.flags stays a superset of its taken triangles')
    with_primitives(chunk, fs.mode, [&](auto& prims) {
        setup_run(scene, vertices_, chunk.begin + chunk.taken, chunk.begin + chunk.submitted, fs, untaken, prims,
                  chunk.primitive_end.data() + chunk.taken, n, flags);
    });
    subtract(chunk.stats, untaken);
}

namespace {
// The depth rectangle `rect` of fb to `saved` (its width packed).
void save_depth(const Framebuffer& fb, const Rect& rect, float* saved) {
    const int w = rect.x1 - rect.x0;
    for (int y = rect.y0; y < rect.y1; ++y, saved += w)
        std::copy_n(fb.depth.data() + static_cast<size_t>(y) * fb.width + rect.x0, w, saved);
}
// Every pixel pass 1 raised (> saved >= 0, so > 0) one ulp lower: the bits
// of a positive float minus one are the next float below it.
// Returns how many.
uint64_t lower_raised(Framebuffer& fb, const Rect& rect, const float* saved) {
    const int w = rect.x1 - rect.x0;
    uint64_t raised = 0;
    for (int y = rect.y0; y < rect.y1; ++y, saved += w) {
        float* depth = fb.depth_row(y) + rect.x0;
        for (int x = 0; x < w; ++x) {
            const uint32_t bits = std::bit_cast<uint32_t>(depth[x]);
            const bool up = depth[x] > saved[x];
            depth[x] = up ? std::bit_cast<float>(bits - 1u) : depth[x];
            raised += up;
        }
    }
    return raised;
}
}  // namespace

// Visible pixels are shaded once, or nearly (docs/tiling.md, "Deferred
// shading"). In a tile whose batch samples textures, pass 1 draws some of
// its triangles depth only (draw_triangle_depth, into fb's depth) and each
// pixel it raised is then lowered to one ulp below what pass 1 left; pass 2
// is the ordinary draw of every triangle. Why pass 2 writes exactly what
// the single pass would, whichever triangles pass 1 drew as long as none of
// them may discard (may_discard): at a pixel of initial zinv S, let M be
// the single pass's final zinv and W its final writer, the first triangle
// in submission order whose (kept) zinv there is M (strict `zinv > stored`:
// every one before W has less). Pass 1 leaves B = max(S, its triangles'
// zinv) <= M (they never discard, so each of their zinv counts in M). If B
// > S, pass 2 starts from L, the largest float below B (B > S >= 0, so B >
// 0 and its bits minus one are L), S <= L < M; else from S, and then either
// nothing beats S (M = S: no triangle writes in either pass) or W does. So
// pass 2 starts at a value in [S, M), and the stored zinv only grows: every
// triangle before W has zinv < M and at most raises it below M, so W
// (zinv M) passes and stores M and its colour; every later one has <= M
// and fails. The final colour and depth are the single pass's. When pass 1
// drew every triangle that wins a pixel, B = M and no triangle before W
// passes (its zinv < M means <= L): each visible pixel is shaded once.
// Pass 1 draws only the triangles that cover at least `prepass_area_`
// pixels of the tile's bounds: a small triangle's rows cost about what
// shading the few pixels it would save does (docs/tiling.md, measured).
bool TiledRenderer::depth_pass(const Batch& batch, int tile_index, const Rect& rect, RowSpan* rows,
                               Framebuffer& fb, float* saved, uint64_t& passed) {
    ScreenTriangle tri;
    PackedTriangles::Run run;
    bool drawn = false;
    passed = 0;
    for (size_t c = 0; c < batch.raster_chunks; ++c) {
        const Chunk& chunk = batch.chunks[c];
        const uint32_t* const end = chunk.bins.end(tile_index);
        for (const uint32_t* item = chunk.bins.begin(tile_index); item != end; ++item) {
            if (item + 1 != end) chunk.triangles.prefetch(item[1]);
            chunk.triangles.unpack(*item, tri, run);
            const int64_t w = std::min(tri.x1, rect.x1) - std::max(tri.x0, rect.x0);
            const int64_t h = std::min(tri.y1, rect.y1) - std::max(tri.y0, rect.y0);
            if (w <= 0 || h <= 0 || w * h < prepass_area_ || may_discard(tri)) continue;
            if (!drawn) save_depth(fb, rect, saved);  // what "raised" is measured against
            drawn = true;
            passed += draw_triangle_depth(tri, rect, rows, fb);
        }
    }
    return drawn;
}

// Each tile is drawn in two passes this frame when it paid last frame:
// pass 1's overdraw (its depth-test passes beyond the first at a pixel,
// which pass 2 does not shade) at least 1 / kOverdrawShare of its passes.
// Every kRetryFrames-th frame (and the first, and after a resize) every
// tile tries again. Any choice gives the same bytes.
void TiledRenderer::plan_deferral() {
    const bool retry = tile_deferral_.size() != static_cast<size_t>(grid_.count()) || frame_ % kRetryFrames == 0;
    ++frame_;
    if (retry) {
        tile_deferral_.assign(static_cast<size_t>(grid_.count()), TileDeferral{});
        return;
    }
    for (TileDeferral& t : tile_deferral_) {
        if (t.defer) t.defer = t.passed > 0 && (t.passed - t.raised) * kOverdrawShare >= t.passed;
        t.passed = t.raised = 0;
    }
}

// Whether the batch's tiles may be drawn in two passes: filled modes, and
// only when one of its meshes has a texture (shading an untextured pixel
// costs about what pass 1 would).
bool TiledRenderer::defers(const Batch& batch, Mode mode) const {
    if (!defer_ || mode == Mode::Points || mode == Mode::Wireframe) return false;
    for (size_t c = 0; c < batch.raster_chunks; ++c)
        if (batch.chunks[c].flags & (kTextured | kEmissiveTextured)) return true;
    return false;
}

void TiledRenderer::raster_tile(const Batch& batch, int tile_index, Mode mode, bool clear,
                                const ShadeContext& ctx, Framebuffer& fb) {
    const int tx = tile_index % grid_.tiles_x, ty = tile_index / grid_.tiles_x;
    const Rect rect{tx * tile_, ty * tile_, std::min(fb.width, (tx + 1) * tile_),
                    std::min(fb.height, (ty + 1) * tile_)};
    if (clear) fb.clear_rect(rect.x0, rect.y0, rect.x1, rect.y1);
    const int slot_index = tbb::this_task_arena::current_thread_index();
    SlotWork& slot = slots_[slot_index];
    slot.used = true;
    RowSpan* rows = rows_[slot_index].data();
    // Whether two passes pay is learnt per tile (plan_deferral); a tile that
    // pass 1 finds nothing to draw for is measured as not paying.
    TileDeferral& learnt = tile_deferral_[tile_index];
    uint64_t passed = 0;
    const bool deferred = learnt.defer && defers(batch, mode) &&
                          depth_pass(batch, tile_index, rect, rows, fb, saved_depth_[slot_index].data(), passed);
    if (deferred) {
        learnt.passed += passed;
        learnt.raised += lower_raised(fb, rect, saved_depth_[slot_index].data());
    }
    PixelCounts pixels;
    ScreenTriangle tri;  // the triangle being drawn, unpacked (L1)
    PackedTriangles::Run run;  // tri's recipe and its unpack
    // Neighbouring small triangles share packs (core/raster.h), flushed at
    // the tile's end: only this tile's triangles write its pixels meanwhile.
    PackCarry& carry = carries_[slot_index];
    const bool carried = mode != Mode::Points && mode != Mode::Wireframe;
    if (carried) start_carry(carry, fb);
    for (size_t c = 0; c < batch.raster_chunks; ++c) {  // chunk order = submission order
        const Chunk& chunk = batch.chunks[c];
        const uint32_t* const end = chunk.bins.end(tile_index);
        for (const uint32_t* item = chunk.bins.begin(tile_index); item != end; ++item) {
            switch (mode) {
                case Mode::Points: draw_point(chunk.points[*item], fb, pixels); break;
                case Mode::Wireframe: draw_line(chunk.lines[*item], rect, fb, pixels); break;
                default:
                    // The next pair's words are known: fetched while this one draws.
                    if (item + 1 != end) chunk.triangles.prefetch(item[1]);
                    chunk.triangles.unpack(*item, tri, run);
                    if (carried) draw_triangle(tri, rect, ctx, rows, fb, pixels, carry);
                    else draw_triangle(tri, rect, ctx, rows, fb, pixels);
            }
        }
    }
    if (carried) flush_carry(carry, ctx, pixels);
    if (deferred) slot.deferred_tiles += 1, slot.deferred_writes += pixels.written;
    slot.pixels.add(pixels);
}

// Splits triangles [begin, end) into chunks and queues a setup job for each.
void TiledRenderer::start_setup(Batch& batch, size_t begin, size_t end) {
    batch.begin = begin;
    batch.end = end;
    batch.chunk_count = std::max<size_t>(
        1, std::min<size_t>(static_cast<size_t>(threads_) * kChunksPerThread, (end - begin) / kMinChunkTriangles));
    if (batch.chunks.size() < batch.chunk_count) batch.chunks.resize(batch.chunk_count);
    for (size_t c = 0; c < batch.chunk_count; ++c) jobs_.push_back({true, static_cast<int>(c)});
}

// Sets up and bins chunk c. The batch's pair budget is shared out evenly
// between its chunks; chunk 0 always takes its first triangle, so every
// batch makes progress.
void TiledRenderer::setup_and_bin(Batch& batch, size_t c, const Scene& scene, const FrameSetup& fs) {
    Chunk& chunk = batch.chunks[c];
    const size_t count = batch.end - batch.begin, n = batch.chunk_count;
    const uint64_t share = std::max<uint64_t>(1, max_binned_pairs_ / n);
    const auto t0 = std::chrono::steady_clock::now();
    setup_chunk(chunk, scene, batch.begin + count * c / n, batch.begin + count * (c + 1) / n, fs);
    chunk.setup_ns = ns_since(t0);
    const auto t1 = std::chrono::steady_clock::now();
    bin_chunk(chunk, fs.mode, share, c == 0);
    chunk.binning_ns = ns_since(t1);
    const auto t2 = std::chrono::steady_clock::now();
    discount_untaken(chunk, scene, fs);
    chunk.setup_ns += ns_since(t2);
}

// After a batch's setup: which of its chunks are rasterized and where the
// next batch starts (`end`, or the first triangle that did not fit in the
// bins: a flush). A chunk that could not take all its triangles ends the
// batch: the chunks after it are dropped and done again by the next batch,
// so submission order is kept exactly.
void TiledRenderer::settle(Batch& batch) {
    batch.next = batch.end;
    batch.raster_chunks = 0;
    bool flushed = false;
    uint64_t pairs = 0, packed_bytes = 0;
    for (size_t c = 0; c < batch.chunk_count; ++c) {
        const Chunk& chunk = batch.chunks[c];
        stats_.setup_ns += chunk.setup_ns;  // a dropped chunk's time was spent too
        stats_.binning_ns += chunk.binning_ns;
        if (flushed) continue;
        batch.raster_chunks = c + 1;
        stats_.setup.add(chunk.stats);
        pairs += chunk.bins.pairs();
        packed_bytes += chunk.triangles.words() * sizeof(uint32_t);
        if (chunk.taken < chunk.submitted) {
            flushed = true;
            batch.next = chunk.begin + chunk.taken;
        }
    }
    stats_.flushes += flushed;
    stats_.binned += pairs;
    stats_.most_binned = std::max(stats_.most_binned, pairs);
    stats_.most_packed_bytes = std::max(stats_.most_packed_bytes, packed_bytes);
}

// Queues a raster job for every tile the batch draws into (all tiles when
// they are cleared), the tiles with the most pairs first: the longest jobs
// start early, so the phase does not end waiting for one heavy tile.
void TiledRenderer::queue_raster(const Batch& batch, bool clear) {
    tile_pairs_.assign(static_cast<size_t>(grid_.count()), 0);
    for (size_t c = 0; c < batch.raster_chunks; ++c) {
        const std::vector<uint32_t>& offsets = batch.chunks[c].bins.offsets();
        for (int t = 0; t < grid_.count(); ++t) tile_pairs_[t] += offsets[t + 1] - offsets[t];
    }
    const size_t first = jobs_.size();
    for (int t = 0; t < grid_.count(); ++t)
        if (clear || tile_pairs_[t] > 0) jobs_.push_back({false, t});
    if (!largest_first_) return;
    std::sort(jobs_.begin() + static_cast<std::ptrdiff_t>(first), jobs_.end(),
              [&](const Job& a, const Job& b) { return tile_pairs_[a.index] > tile_pairs_[b.index]; });
}

// Runs the queued jobs: setup jobs on `setup`, raster jobs on `raster`.
// Each thread takes the next job until none is left (the order queued), and
// the call returns when all are done.
void TiledRenderer::run_phase(const Batch* raster, Batch* setup, const Scene& scene, const FrameSetup& fs,
                              const ShadeContext& ctx, Framebuffer& fb) {
    job_ns_.resize(jobs_.size());
    next_job_.store(0, std::memory_order_relaxed);
    const bool clear = raster && raster->begin == 0;
    parallel_over(std::min<size_t>(static_cast<size_t>(threads_), jobs_.size()), [&](size_t) {
        SlotWork& slot = slots_[tbb::this_task_arena::current_thread_index()];
        for (size_t j; (j = next_job_.fetch_add(1, std::memory_order_relaxed)) < jobs_.size();) {
            const Job job = jobs_[j];
            const auto t0 = std::chrono::steady_clock::now();
            const uint64_t cpu0 = cpu_clock_jobs_ ? thread_cpu_ns() : 0;
            if (job.setup) setup_and_bin(*setup, static_cast<size_t>(job.index), scene, fs);
            else raster_tile(*raster, job.index, fs.mode, clear, ctx, fb);
            const uint64_t ns = cpu_clock_jobs_ ? thread_cpu_ns() - cpu0 : ns_since(t0);
            job_ns_[j] = ns;
            slot.busy_ns += ns;
            if (!job.setup) stats_.tile_ns[job.index] += ns;
        }
    });
    note_phase();
}

// The phase's shortest possible wall time, whatever the order of its jobs.
void TiledRenderer::note_phase() {
    uint64_t longest = 0, sum = 0;
    for (uint64_t ns : job_ns_) {
        longest = std::max(longest, ns);
        sum += ns;
    }
    stats_.bound_ns += std::max(longest, sum / static_cast<uint64_t>(threads_));
    ++stats_.phases;
}

// Every vertex through the VertexShader once, in parallel; the filled
// modes' setup reads the results.
void TiledRenderer::run_vertex_pass(const Scene& scene, const FrameSetup& fs) {
    const size_t n = vertices_.prepare(scene, fs.mode);
    const size_t ranges = std::max<size_t>(1, std::min<size_t>(static_cast<size_t>(threads_) * kChunksPerThread,
                                                               n / kMinRangeVertices));
    // A phase of its own: its ranges count as setup time, as the threads'
    // busy time and in the phases' bound, like the batches' jobs.
    job_ns_.assign(ranges, 0);
    parallel_over(ranges, [&](size_t r) {
        const auto t0 = std::chrono::steady_clock::now();
        const uint64_t cpu0 = cpu_clock_jobs_ ? thread_cpu_ns() : 0;
        vertices_.compute(scene, fs, n * r / ranges, n * (r + 1) / ranges);
        const uint64_t ns = cpu_clock_jobs_ ? thread_cpu_ns() - cpu0 : ns_since(t0);
        job_ns_[r] = ns;
        slots_[tbb::this_task_arena::current_thread_index()].busy_ns += ns;
    });
    for (uint64_t ns : job_ns_) stats_.setup_ns += ns;
    note_phase();
}

void TiledRenderer::start_stats(size_t triangles) {
    std::vector<uint64_t> tile_ns = std::move(stats_.tile_ns);  // kept: no allocation per frame
    std::vector<uint64_t> busy_ns = std::move(stats_.thread_busy_ns);
    stats_ = {};
    stats_.tile_ns = std::move(tile_ns);
    stats_.tile_ns.assign(static_cast<size_t>(grid_.count()), 0);
    stats_.thread_busy_ns = std::move(busy_ns);
    stats_.thread_busy_ns.assign(static_cast<size_t>(threads_), 0);
    stats_.triangles = triangles;
    stats_.tiles = grid_.count();
    stats_.tiles_x = grid_.tiles_x;
    stats_.tiles_y = grid_.tiles_y;
    for (SlotWork& slot : slots_) slot = {};
}

void TiledRenderer::finish_stats(uint64_t wall_ns) {
    for (size_t i = 0; i < slots_.size(); ++i) {
        const SlotWork& slot = slots_[i];
        stats_.thread_busy_ns[i] = slot.busy_ns;
        stats_.threads_used += slot.used;
        stats_.pixels_shaded += slot.pixels.shaded;
        stats_.pixels_written += slot.pixels.written;
        stats_.deferred_tiles += slot.deferred_tiles;
        stats_.deferred_writes += slot.deferred_writes;
    }
    for (uint64_t ns : stats_.tile_ns) stats_.raster_ns += ns;
    stats_.wall_ns = wall_ns;
    const double busy = static_cast<double>(stats_.setup_ns + stats_.binning_ns + stats_.raster_ns);
    const double available = static_cast<double>(threads_) * static_cast<double>(wall_ns);
    stats_.wait_fraction = available > 0 ? std::clamp(1.0 - busy / available, 0.0, 1.0) : 0.0;
}

const TiledFrameStats& TiledRenderer::render(const Scene& scene, const RenderSettings& settings,
                                             Framebuffer& fb) {
    const auto t0 = std::chrono::steady_clock::now();
    const FrameSetup fs = make_frame_setup(settings, fb.width, fb.height);
    const ShadeContext ctx{settings.light, &scene.textures, settings.encoding};
    grid_ = {tile_, (fb.width + tile_ - 1) / tile_, (fb.height + tile_ - 1) / tile_};
    plan_deferral();
    const size_t n = scene.triangle_count();
    start_stats(n);

    // The submission goes through in batches, each set up and binned, then
    // rasterized: a batch's screen triangles stay in cache between the two
    // instead of a whole frame's going to memory and back. Each phase
    // rasterizes one batch while it sets up the next, so the threads have
    // both to share and few wait at the phase's end. Tiles take their
    // batches in submission order, so the result is the same. After a flush
    // the next batch is only a little larger than what fitted (it grows back
    // when it fits), so that little set-up work is dropped.
    arena_->execute([&] {
        if (fs.mode == Mode::Flat || fs.mode == Mode::Vertex || fs.mode == Mode::Pixel) run_vertex_pass(scene, fs);
        Batch* now = &batches_[0];
        Batch* after = &batches_[1];
        size_t size = batch_triangles_;
        jobs_.clear();
        start_setup(*now, 0, std::min(n, size));
        run_phase(nullptr, now, scene, fs, ctx, fb);
        for (;;) {
            settle(*now);
            const size_t next = now->next;
            size = next < now->end ? std::clamp<size_t>(2 * (next - now->begin), 1, batch_triangles_)
                                   : std::min(batch_triangles_, 2 * size);
            jobs_.clear();
            Batch* following = next < n ? after : nullptr;
            if (following && overlap_) start_setup(*following, next, std::min(n, next + size));
            queue_raster(*now, now->begin == 0);
            run_phase(now, following, scene, fs, ctx, fb);
            if (!following) break;
            if (!overlap_) {  // (for measuring what the overlap buys)
                jobs_.clear();
                start_setup(*following, next, std::min(n, next + size));
                run_phase(nullptr, following, scene, fs, ctx, fb);
            }
            std::swap(now, after);
        }
    });
    finish_stats(ns_since(t0));
    return stats_;
}

}  // namespace raster
