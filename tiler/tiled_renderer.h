// The tiled parallel path, in llvmpipe's shape: setup and binning per
// triangle (once, in parallel over contiguous chunks of the submission),
// then rasterization per tile (in parallel over tiles, no shared mutable
// state). Each tile runs core/'s row and span filling restricted to its
// rectangle, over its bins read back in chunk order, i.e. submission order,
// so the output equals the reference path's byte for byte. The submission
// goes in batches; each batch is rasterized while the next is set up
// (docs/tiling.md, "Scheduling").
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include <tbb/task_arena.h>

#include "core/frame.h"
#include "core/framebuffer.h"
#include "core/raster.h"
#include "core/scene.h"
#include "tiler/binning.h"
#include "tiler/packed_triangle.h"
#include "tiler/vertices.h"

namespace raster {

// Triangles per batch. Two batches are in flight (one rasterized while the
// next is set up); packed, a batch of sphere-grid:32 takes 140 bytes a
// triangle, 2.2 MB at 16384 and 0.54 MB at 4096 (docs/tiling.md). Smaller
// batches miss the caches less but pay a join (a TBB wake-up and a serial
// settle) per phase, and with two threads a batch's triangles go from the
// core that set them up to the one that rasterizes them, through L3 at any
// size. So: one thread keeps both batches in its 2 MB L2 (4096: L2 misses
// per frame 1.3 M against 4.8 M at 16384 on sphere-grid:32 at 1920x1080,
// callgrind's cache model), two or more take the larger batches that keep
// them from waiting (16384: waiting 4-5 % of the frame against 14-21 % at
// 4096 on sphere-grid:32 on the quiet machine).
inline constexpr size_t kBatchTriangles = 16384;
inline constexpr size_t kBatchTrianglesOneThread = 4096;

// Deferred shading's pass 1 (docs/tiling.md) draws a triangle depth only
// when its bounds cover at least this many pixels of the tile: below, its
// row setup costs more than the textured pixels it can save from shading
// (callgrind, 1920x1080: see the docs' table).
inline constexpr int64_t kPrepassArea = 256;
// A tile stays deferred while pass 1's overdraw is at least 1 / this of its
// depth-test passes (below, pass 1 costs more than the shading it saves:
// docs/tiling.md's table), and every tile tries again every kRetryFrames.
inline constexpr uint64_t kOverdrawShare = 5;
inline constexpr uint64_t kRetryFrames = 8;

struct TiledOptions {
    int threads = 0;  // 0: the cores this process may run on
    int tile = 128;   // tile side in pixels, >= 8 (docs/tiling.md: how it was chosen)
    // Most (primitive, tile) pairs a batch bins before its tiles are
    // rasterized (tiler/binning.h); set lower only to test the flushes.
    uint64_t max_binned_pairs = kMaxBinnedPairs;
    // Largest batch; 0: by thread count (kBatchTrianglesOneThread at one
    // thread, else kBatchTriangles). Set only to test many overlapped
    // batches or to measure.
    size_t batch_triangles = 0;
    // The scheduling (docs/tiling.md); off only to measure what each buys:
    // set up the next batch while this one is rasterized, and rasterize the
    // tiles with the most pairs first.
    bool overlap = true, largest_first = true;
    // Diagnostic: time each job by its thread's CPU clock (a system call, ~1 us
    // a job) instead of the wall clock, so that on a machine shared with other
    // work, time a thread spent preempted does not count as work; tile_ns,
    // thread_busy_ns and bound_ns are then CPU times.
    bool cpu_clock_jobs = false;
    // Shade only the visible pixels of textured batches (two passes,
    // docs/tiling.md "Deferred shading"); off only to measure or compare.
    bool defer_textured = true;
    // Pass 1 of those draws the triangles that cover at least this many
    // pixels of a tile's bounds (any value gives the same bytes; 0: all,
    // and every visible pixel is shaded exactly once).
    int64_t prepass_area = kPrepassArea;
};

// What one frame did and where its time went (docs/tiling.md). Timing is a
// clock read per chunk and per tile, counting is per span: neither changes
// an output byte.
struct TiledFrameStats : FrameStats {
    int threads_used = 0;  // distinct threads that rasterized tiles this frame
    int tiles = 0;
    uint64_t binned = 0;       // (primitive, tile) pairs
    uint64_t flushes = 0;      // times binning hit its bound and flushed early
    uint64_t most_binned = 0;  // most pairs one batch held
    uint64_t most_packed_bytes = 0;  // most bytes of packed screen triangles one batch held
    // Time per stage this frame, summed over the threads that ran it (ns).
    uint64_t setup_ns = 0, binning_ns = 0, raster_ns = 0;
    uint64_t wall_ns = 0;      // the whole render() call
    double wait_fraction = 0;  // 1 - (setup+binning+raster ns) / (threads * wall_ns), in [0,1]
    // (pixels_shaded, pixels_written: FrameStats)
    // Deferred shading (docs/tiling.md): (tile, batch) pairs drawn in two
    // passes, and the pixels their second pass wrote (counted in
    // pixels_written too, which is then below the reference path's).
    uint64_t deferred_tiles = 0, deferred_writes = 0;
    std::vector<uint64_t> tile_ns;  // per tile, row-major (tiles_x * tiles_y): raster time of that tile
    int tiles_x = 0, tiles_y = 0;
    // Scheduling (docs/tiling.md): per arena slot, the time its thread spent
    // in stages (busy; wall_ns - busy is its wait). Each phase (the raster of
    // one batch beside the setup and binning of the next) ends at a join; its
    // shortest possible wall time is max(its longest task, its work / threads),
    // and bound_ns sums that over the frame's phases.
    std::vector<uint64_t> thread_busy_ns;
    uint64_t bound_ns = 0;
    int phases = 0;
};

class TiledRenderer {
public:
    explicit TiledRenderer(TiledOptions options = {});
    ~TiledRenderer();

    // Clears `fb` and draws the scene into it. The statistics are kept by the
    // renderer until the next frame (copying them into the same caller's
    // variable each frame reuses its tile_ns: no allocation per frame).
    const TiledFrameStats& render(const Scene& scene, const RenderSettings& settings, Framebuffer& fb);

    int threads() const { return threads_; }
    int tile_size() const { return tile_; }
    static int default_threads();

private:
    // One contiguous run of the submission: its screen primitives, which
    // submitted triangle made which (primitive_end: one past each one's
    // last), and its per-tile lists.
    struct Chunk {
        PackedTriangles triangles;  // bins hold their offsets
        std::vector<ScreenLine> lines;
        std::vector<ScreenPoint> points;
        std::vector<uint32_t> primitive_end;   // per submitted triangle
        TileBins bins;
        size_t begin = 0, submitted = 0;  // submitted triangles [begin, begin + submitted)
        size_t taken = 0;                 // of those, the prefix binned
        SetupStats stats;                 // of the taken ones
        uint8_t flags = 0;                // ShadeFlags of any triangle set up (raster_tile's deferral)
        uint64_t setup_ns = 0, binning_ns = 0;
    };
    // The chunks of one batch of the submission, and what a flush kept.
    struct Batch {
        std::vector<Chunk> chunks;
        size_t chunk_count = 0;    // chunks set up
        size_t raster_chunks = 0;  // of them, those whose bins are rasterized
        size_t begin = 0, end = 0;  // submitted triangles [begin, end) set up
        size_t next = 0;            // where the following batch starts
    };
    // Per arena slot, this frame; a cache line each (written per task).
    struct alignas(64) SlotWork {
        PixelCounts pixels;
        uint64_t deferred_tiles = 0, deferred_writes = 0;
        uint64_t busy_ns = 0;
        bool used = false;
    };
    // One task of a phase: set up chunk `index` of the batch being set up,
    // or rasterize tile `index` of the batch being rasterized.
    struct Job {
        bool setup;
        int index;
    };

    void setup_chunk(Chunk& chunk, const Scene& scene, size_t begin, size_t end, const FrameSetup& fs);
    void bin_chunk(Chunk& chunk, Mode mode, uint64_t budget, bool take_first);
    void discount_untaken(Chunk& chunk, const Scene& scene, const FrameSetup& fs);
    template <class F>
    static void with_primitives(Chunk& chunk, Mode mode, F f);
    void start_setup(Batch& batch, size_t begin, size_t end);
    void setup_and_bin(Batch& batch, size_t c, const Scene& scene, const FrameSetup& fs);
    void settle(Batch& batch);
    void queue_raster(const Batch& batch, bool clear);
    void run_phase(const Batch* raster, Batch* setup, const Scene& scene, const FrameSetup& fs,
                   const ShadeContext& ctx, Framebuffer& fb);
    bool defers(const Batch& batch, Mode mode) const;
    bool depth_pass(const Batch& batch, int tile_index, const Rect& rect, RowSpan* rows, Framebuffer& fb,
                    float* saved, uint64_t& passed);
    void plan_deferral();
    void raster_tile(const Batch& batch, int tile_index, Mode mode, bool clear, const ShadeContext& ctx,
                     Framebuffer& fb);
    void note_phase();
    void run_vertex_pass(const Scene& scene, const FrameSetup& fs);
    void start_stats(size_t triangles);
    void finish_stats(uint64_t wall_ns);

    int threads_;
    int tile_;
    uint64_t max_binned_pairs_;
    size_t batch_triangles_;
    bool overlap_, largest_first_, cpu_clock_jobs_, defer_;
    int64_t prepass_area_;
    // Per tile: whether it is deferred this frame, and what its pass 1 did
    // (depth-test passes, pixels raised) this frame, summed over batches.
    struct TileDeferral {
        bool defer = true;
        uint64_t passed = 0, raised = 0;
    };
    std::vector<TileDeferral> tile_deferral_;  // written by each tile's jobs only
    uint64_t frame_ = 0;
    TileGrid grid_;
    std::unique_ptr<tbb::task_arena> arena_;
    VertexPass vertices_;  // this frame's camera-space vertices
    Batch batches_[2];  // one rasterized while the other is set up
    std::vector<Job> jobs_;           // this phase's tasks, in the order they are taken
    std::vector<uint64_t> job_ns_;    // and their times
    std::atomic<size_t> next_job_{0};
    std::vector<uint64_t> tile_pairs_;  // scratch: the batch's pairs per tile (its raster order)
    std::vector<std::vector<RowSpan>> rows_;  // scratch per arena slot
    std::vector<std::vector<float>> saved_depth_;  // per arena slot: a tile's depth before pass 1
    std::vector<PackCarry> carries_;          // per arena slot: a tile's small-triangle packs (raster_tile)
    std::vector<SlotWork> slots_;
    TiledFrameStats stats_;
};

}  // namespace raster
