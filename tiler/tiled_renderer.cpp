#include "tiler/tiled_renderer.h"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <stdexcept>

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
// Triangles per batch: a batch's screen triangles (about 200 bytes each)
// stay within the second-level caches between setup and raster.
constexpr size_t kBatchTriangles = 16384;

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

struct TileRange {
    int tx0, ty0, tx1, ty1;  // inclusive
};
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
    : threads_(options.threads > 0 ? options.threads : default_threads()), tile_(options.tile) {
    if (tile_ < 8) throw std::invalid_argument("tile size must be at least 8");
    // The arena caps concurrency at exactly threads_ (the default is never
    // relied on: TBB does not see container CPU quotas).
    allow_parallelism(threads_);
    arena_ = std::make_unique<tbb::task_arena>(threads_);
    // Row scratch for every arena slot up front, whichever threads turn up.
    rows_.assign(threads_, std::vector<RowSpan>(tile_));
    slot_used_.assign(threads_, 0);
}

TiledRenderer::~TiledRenderer() = default;

void TiledRenderer::setup_chunk(Chunk& chunk, const Scene& scene, size_t begin, size_t end,
                                const FrameSetup& fs) {
    chunk.stats = {};
    size_t n = 0;
    const size_t triangles = end - begin;
    // Sized for the worst case once; steady-state frames never allocate.
    switch (fs.mode) {
        case Mode::Points:
            if (chunk.points.size() < triangles * 3) chunk.points.resize(triangles * 3);
            for (size_t i = begin; i < end; ++i)
                n += setup_points(scene.triangles[i], fs, chunk.stats, &chunk.points[n]);
            break;
        case Mode::Wireframe:
            for (size_t i = begin; i < end; ++i) {
                if (chunk.lines.size() < n + kMaxClippedLines) chunk.lines.resize(2 * (n + kMaxClippedLines) + 3 * triangles);
                n += setup_lines(scene.triangles[i], fs, chunk.stats, &chunk.lines[n]);
            }
            break;
        default:
            for (size_t i = begin; i < end; ++i) {
                if (chunk.triangles.size() < n + kMaxClippedTriangles)
                    chunk.triangles.resize(std::max(2 * (n + kMaxClippedTriangles), triangles + kMaxClippedTriangles));
                n += setup_triangle(scene.triangles[i], fs, chunk.stats, &chunk.triangles[n]);
            }
    }
    chunk.count = n;
    bin_chunk(chunk, fs.mode);
}

void TiledRenderer::bin_chunk(Chunk& chunk, Mode mode) {
    const int tiles = tiles_x_ * tiles_y_;
    const int t = tile_;
    auto range_of = [&](size_t i) -> TileRange {
        switch (mode) {
            case Mode::Points: {
                const ScreenPoint& p = chunk.points[i];
                return {p.x / t, p.y / t, p.x / t, p.y / t};
            }
            case Mode::Wireframe: {
                const ScreenLine& l = chunk.lines[i];
                return {l.x_lo / t, l.y_lo / t, l.x_hi / t, l.y_hi / t};
            }
            default: {
                const ScreenTriangle& s = chunk.triangles[i];
                return {s.x0 / t, s.y0 / t, (s.x1 - 1) / t, (s.y1 - 1) / t};
            }
        }
    };
    // Counting sort of (primitive, tile) pairs by tile, keeping primitive order.
    chunk.offsets.assign(tiles + 1, 0);
    for (size_t i = 0; i < chunk.count; ++i) {
        TileRange r = range_of(i);
        for (int ty = r.ty0; ty <= r.ty1; ++ty)
            for (int tx = r.tx0; tx <= r.tx1; ++tx) ++chunk.offsets[ty * tiles_x_ + tx + 1];
    }
    for (int i = 0; i < tiles; ++i) chunk.offsets[i + 1] += chunk.offsets[i];
    if (chunk.items.size() < chunk.offsets[tiles]) chunk.items.resize(chunk.offsets[tiles]);
    // Fill using offsets[t] as the cursor of tile t - 1's successor, then shift back.
    for (size_t i = 0; i < chunk.count; ++i) {
        TileRange r = range_of(i);
        for (int ty = r.ty0; ty <= r.ty1; ++ty)
            for (int tx = r.tx0; tx <= r.tx1; ++tx)
                chunk.items[chunk.offsets[ty * tiles_x_ + tx]++] = static_cast<uint32_t>(i);
    }
    for (int i = tiles; i > 0; --i) chunk.offsets[i] = chunk.offsets[i - 1];
    chunk.offsets[0] = 0;
}

void TiledRenderer::raster_tile(int tile_index, Mode mode, bool clear, const ShadeContext& ctx,
                                Framebuffer& fb) {
    const int tx = tile_index % tiles_x_, ty = tile_index / tiles_x_;
    const Rect rect{tx * tile_, ty * tile_, std::min(fb.width, (tx + 1) * tile_),
                    std::min(fb.height, (ty + 1) * tile_)};
    if (clear) fb.clear_rect(rect.x0, rect.y0, rect.x1, rect.y1);
    const int slot = tbb::this_task_arena::current_thread_index();
    slot_used_[slot] = 1;
    std::vector<RowSpan>& rows = rows_[slot];
    for (size_t c = 0; c < chunk_count_; ++c) {  // chunk order = submission order
        const Chunk& chunk = chunks_[c];
        const uint32_t* item = chunk.items.data() + chunk.offsets[tile_index];
        const uint32_t* end = chunk.items.data() + chunk.offsets[tile_index + 1];
        for (; item != end; ++item) {
            switch (mode) {
                case Mode::Points: draw_point(chunk.points[*item], fb); break;
                case Mode::Wireframe: draw_line(chunk.lines[*item], rect, fb); break;
                default: draw_triangle(chunk.triangles[*item], rect, ctx, rows.data(), fb);
            }
        }
    }
}

TiledFrameStats TiledRenderer::render(const Scene& scene, const RenderSettings& settings,
                                      Framebuffer& fb) {
    const FrameSetup fs = make_frame_setup(settings, fb.width, fb.height);
    const ShadeContext ctx{settings.light, &scene.textures, settings.encoding};
    tiles_x_ = (fb.width + tile_ - 1) / tile_;
    tiles_y_ = (fb.height + tile_ - 1) / tile_;
    const size_t n = scene.triangles.size();
    std::fill(slot_used_.begin(), slot_used_.end(), 0);
    TiledFrameStats stats;
    stats.triangles = n;
    stats.tiles = tiles_x_ * tiles_y_;

    // The submission goes through in batches, each set up and binned, then
    // rasterized, before the next: a batch's screen triangles stay in cache
    // between the two phases instead of a whole frame's going to memory and
    // back. Batches run in submission order, so the result is the same.
    arena_->execute([&] {
        size_t begin = 0;
        do {
            const size_t end = std::min(n, begin + kBatchTriangles), count = end - begin;
            chunk_count_ = std::max<size_t>(
                1, std::min<size_t>(static_cast<size_t>(threads_) * kChunksPerThread, count / kMinChunkTriangles));
            if (chunks_.size() < chunk_count_) chunks_.resize(chunk_count_);
            parallel_over(chunk_count_, [&](size_t c) {
                setup_chunk(chunks_[c], scene, begin + count * c / chunk_count_,
                            begin + count * (c + 1) / chunk_count_, fs);
            });
            const bool first_batch = begin == 0;
            parallel_over(static_cast<size_t>(stats.tiles), [&](size_t tile) {
                raster_tile(static_cast<int>(tile), settings.mode, first_batch, ctx, fb);
            });
            for (size_t c = 0; c < chunk_count_; ++c) {
                stats.setup.add(chunks_[c].stats);
                stats.binned += chunks_[c].offsets[stats.tiles];
            }
            begin = end;
        } while (begin < n);
    });
    for (uint8_t used : slot_used_) stats.threads_used += used;
    return stats;
}

}  // namespace raster
