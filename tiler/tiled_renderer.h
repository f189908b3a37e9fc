// The tiled parallel path, in llvmpipe's shape: setup and binning per
// triangle (once, in parallel over contiguous chunks of the submission),
// then rasterization per tile (in parallel over tiles, no shared mutable
// state). Each tile runs core/'s row and span filling restricted to its
// rectangle, over its bins read back in chunk order, i.e. submission order,
// so the output equals the reference path's byte for byte.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <tbb/task_arena.h>

#include "core/framebuffer.h"
#include "core/raster.h"
#include "core/reference.h"
#include "core/scene.h"

namespace raster {

struct TiledOptions {
    int threads = 0;  // 0: the cores this process may run on
    int tile = 128;   // tile side in pixels, >= 8 (docs/tiling.md: how it was chosen)
};

struct TiledFrameStats : FrameStats {
    int threads_used = 0;  // distinct threads that rasterized tiles this frame
    int tiles = 0;
    uint64_t binned = 0;   // (primitive, tile) pairs
    // Per-stage statistics (issue 12 §2, the interface agreed with the
    // binning work, which fills them; zero until then).
    uint64_t flushes = 0;  // times binning hit its bound and flushed early
    // Time per stage this frame, summed over the threads that ran it (ns).
    uint64_t setup_ns = 0, binning_ns = 0, raster_ns = 0;
    uint64_t wall_ns = 0;         // the whole render() call
    double wait_fraction = 0;     // 1 - (setup+binning+raster ns) / (threads * wall_ns), in [0,1]
    uint64_t pixels_shaded = 0;   // pixels whose span covered them (fragments generated)
    uint64_t pixels_written = 0;  // fragments that passed the depth test and were stored
    std::vector<uint64_t> tile_ns;  // per tile, row-major (tiles_x * tiles_y): raster time of that tile
    int tiles_x = 0, tiles_y = 0;
};

class TiledRenderer {
public:
    explicit TiledRenderer(TiledOptions options = {});
    ~TiledRenderer();

    // Clears `fb` and draws the scene into it.
    TiledFrameStats render(const Scene& scene, const RenderSettings& settings, Framebuffer& fb);

    int threads() const { return threads_; }
    int tile_size() const { return tile_; }
    static int default_threads();

private:
    // The primitives one contiguous run of the submission produced, and its
    // per-tile lists as a counting sort: tile t owns items[offsets[t] .. offsets[t + 1]).
    struct Chunk {
        std::vector<ScreenTriangle> triangles;
        std::vector<ScreenLine> lines;
        std::vector<ScreenPoint> points;
        size_t count = 0;  // primitives in use (of the mode's kind)
        std::vector<uint32_t> offsets;
        std::vector<uint32_t> items;
        SetupStats stats;
    };

    void setup_chunk(Chunk& chunk, const Scene& scene, size_t begin, size_t end, const FrameSetup& fs);
    void bin_chunk(Chunk& chunk, Mode mode);
    void raster_tile(int tile_index, Mode mode, bool clear, const ShadeContext& ctx, Framebuffer& fb);

    int threads_;
    int tile_;
    int tiles_x_ = 0, tiles_y_ = 0;
    std::unique_ptr<tbb::task_arena> arena_;
    std::vector<Chunk> chunks_;
    size_t chunk_count_ = 0;
    std::vector<std::vector<RowSpan>> rows_;  // scratch per arena slot
    std::vector<uint8_t> slot_used_;          // per arena slot, this frame
};

}  // namespace raster
