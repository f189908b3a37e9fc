// Binning: the per-tile lists of one run of primitives, as a counting sort
// of (primitive, tile) pairs by tile that keeps submission order within
// every tile. A primitive goes to every tile its pixel bounds touch.
//
// The number of pairs is bounded: a bin takes whole groups (the screen
// primitives of one submitted triangle) in order while they fit in its
// budget and stops before the first that does not, so the caller can
// rasterize what was binned and go on from there (a flush, as llvmpipe does
// when its bins fill). Every count is taken in 64 bits before it is admitted,
// so no 32-bit offset or index can wrap.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/setup.h"
#include "tiler/packed_triangle.h"

namespace raster {

// Default cap on the (primitive, tile) pairs one batch bins before its tiles
// are rasterized: it bounds a batch's bins to 4 bytes a pair (64 MB) however
// large the frame, the primitives or the tile count. A single submitted
// triangle larger than a chunk's share is still binned alone (every batch
// makes progress); at 16384x16384 in tiles of 8 that is at most 8 lines of
// 4M tiles each, 32M pairs.
inline constexpr uint64_t kMaxBinnedPairs = uint64_t{1} << 24;

// Offsets and indices are 32-bit: no bin ever holds more pairs than this.
inline constexpr uint64_t kMaxPairsPerBin = std::numeric_limits<uint32_t>::max();

struct TileGrid {
    int tile = 0;  // side in pixels
    int tiles_x = 0, tiles_y = 0;
    int count() const { return tiles_x * tiles_y; }
};

// The tiles a primitive's pixel bounds touch (bounds are inside the image).
TileRange tiles_of(const ScreenTriangle& tri, int tile);
TileRange tiles_of(const ScreenLine& line, int tile);
TileRange tiles_of(const ScreenPoint& point, int tile);
TileRange tiles_of(const PackedHeader& tri, int tile);

// The per-tile lists of one chunk: tile t holds the primitives
// items[offsets[t] .. offsets[t + 1]) in increasing order: their indices in
// the array, or for packed triangles their offsets in the arena
// (PackedTriangles::offset). Storage is kept
// from frame to frame, so steady-state frames do not allocate.
class TileBins {
public:
    // Group g is primitives [group_end[g - 1], group_end[g]) (group -1 ending
    // at 0). Packed triangles must have been pushed for grid.tile
    // (std::invalid_argument otherwise). Bins groups 0, 1, ... while the pairs stay within `budget` and
    // kMaxPairsPerBin; returns how many groups it took. When `take_first`,
    // group 0 is taken even beyond `budget` (but never beyond
    // kMaxPairsPerBin: std::length_error then).
    size_t bin(const ScreenTriangle* prims, const uint32_t* group_end, size_t groups, const TileGrid& grid,
               uint64_t budget, bool take_first);
    size_t bin(const ScreenLine* prims, const uint32_t* group_end, size_t groups, const TileGrid& grid,
               uint64_t budget, bool take_first);
    size_t bin(const ScreenPoint* prims, const uint32_t* group_end, size_t groups, const TileGrid& grid,
               uint64_t budget, bool take_first);
    size_t bin(const PackedTriangles& prims, const uint32_t* group_end, size_t groups, const TileGrid& grid,
               uint64_t budget, bool take_first);

    // Only the counting half of bin(): the offsets, not the items. For
    // checking the bound on pair counts whose items would not fit in memory.
    size_t count(const ScreenTriangle* prims, const uint32_t* group_end, size_t groups, const TileGrid& grid,
                 uint64_t budget, bool take_first);

    const uint32_t* begin(int tile) const { return items_.data() + offsets_[tile]; }
    const uint32_t* end(int tile) const { return items_.data() + offsets_[tile + 1]; }
    uint64_t pairs() const { return offsets_.empty() ? 0 : offsets_.back(); }
    size_t primitives() const { return primitives_; }  // binned: [0, primitives())
    const std::vector<uint32_t>& offsets() const { return offsets_; }

private:
    // Prims: a pointer to an array of primitives, or PackedTriangles.
    template <class Prims>
    size_t count_groups(const Prims& prims, const uint32_t* group_end, size_t groups, const TileGrid& grid,
                        uint64_t budget, bool take_first);
    template <class Prims>
    void fill(const Prims& prims, const TileGrid& grid);
    template <class Prims>
    size_t bin_groups(const Prims& prims, const uint32_t* group_end, size_t groups, const TileGrid& grid,
                      uint64_t budget, bool take_first);

    std::vector<uint32_t> offsets_;  // tiles + 1
    std::vector<uint32_t> items_;
    size_t primitives_ = 0;
};

}  // namespace raster
