#include "tiler/binning.h"

#include <algorithm>
#include <stdexcept>

namespace raster {

TileRange tiles_of(const ScreenTriangle& s, int t) { return tiles_of_bounds(s.x0, s.y0, s.x1, s.y1, t); }

TileRange tiles_of(const ScreenLine& l, int t) { return {l.x_lo / t, l.y_lo / t, l.x_hi / t, l.y_hi / t}; }

TileRange tiles_of(const ScreenPoint& p, int t) { return {p.x / t, p.y / t, p.x / t, p.y / t}; }

TileRange tiles_of(const PackedHeader& h, int t) { return tiles_of_bounds(h.x0, h.y0, h.x1, h.y1, t); }

namespace {
// What a bin holds for primitive i: its index in an array, its offset in a
// packed arena.
template <class Prim>
uint32_t item_of(const Prim*, size_t i) {
    return static_cast<uint32_t>(i);
}
uint32_t item_of(const PackedTriangles& prims, size_t i) { return prims.offset(i); }

// Primitive i's tiles: from its bounds, or as the packed store recorded them.
template <class Prim>
TileRange tiles_at(const Prim* prims, size_t i, int tile) {
    return tiles_of(prims[i], tile);
}
const TileRange& tiles_at(const PackedTriangles& prims, size_t i, int) { return prims.tiles(i); }

template <class Prim>
void check_tile(const Prim*, int) {}
void check_tile(const PackedTriangles& prims, int tile) {
    if (prims.tile() != tile) throw std::invalid_argument("packed triangles binned in another tile size");
}

// Adds `delta` (+1, or -1 modulo 2^32) to the difference array for each tile
// row of r; returns r's tiles.
uint64_t add_rows(std::vector<uint32_t>& diff, const TileRange& r, int tiles_x, uint32_t delta) {
    if (r.one_tile()) {  // most small triangles: one row of one tile
        const int t = r.ty0 * tiles_x + r.tx0;
        diff[t] += delta;
        diff[t + 1] -= delta;
        return 1;
    }
    if (r.tx0 > r.tx1) return 0;
    for (int ty = r.ty0; ty <= r.ty1; ++ty) {
        diff[ty * tiles_x + r.tx0] += delta;
        diff[ty * tiles_x + r.tx1 + 1] -= delta;  // wraps modulo 2^32: the sums come out right
    }
    return r.tiles();
}
}  // namespace

// Counting: offsets_ first holds a difference array of the per-tile counts
// (+1 where a primitive's run of tiles in a row starts, -1 just after it
// ends; in row-major order each row's run is contiguous), so a primitive
// costs one step per tile row, not per tile. Its prefix sum gives the counts,
// and a second running sum turns them into each tile's first slot. A group
// is counted, then taken back if it does not fit (once per bin at most).
template <class Prims>
size_t TileBins::count_groups(const Prims& prims, const uint32_t* group_end, size_t groups,
                              const TileGrid& grid, uint64_t budget, bool take_first) {
    check_tile(prims, grid.tile);
    const int tiles = grid.count();
    offsets_.assign(static_cast<size_t>(tiles) + 1, 0);
    const uint64_t limit = std::min(budget, kMaxPairsPerBin);
    uint64_t pairs = 0;
    uint32_t first = 0;  // the next group's first primitive
    size_t g = 0;
    for (; g < groups; ++g) {
        uint64_t group_pairs = 0;
        for (uint32_t i = first; i < group_end[g]; ++i)
            group_pairs += add_rows(offsets_, tiles_at(prims, i, grid.tile), grid.tiles_x, 1);
        if (pairs + group_pairs > limit && !(take_first && g == 0)) {
            for (uint32_t i = first; i < group_end[g]; ++i)
                add_rows(offsets_, tiles_at(prims, i, grid.tile), grid.tiles_x, ~uint32_t{0});
            break;
        }
        if (pairs + group_pairs > kMaxPairsPerBin)
            throw std::length_error("one triangle covers more tiles than a bin can index");
        pairs += group_pairs;
        first = group_end[g];
    }
    primitives_ = first;
    uint32_t in_tile = 0, start = 0;
    for (int t = 0; t < tiles; ++t) {
        in_tile += offsets_[t];
        offsets_[t] = start;
        start += in_tile;
    }
    offsets_[tiles] = start;  // == pairs, below 2^32 by the checks above
    return g;
}

// Filling: offsets_[t] serves as tile t's cursor, ending at tile t + 1's
// start; one shift puts the starts back.
template <class Prims>
void TileBins::fill(const Prims& prims, const TileGrid& grid) {
    const int tiles = grid.count();
    if (items_.size() < offsets_[tiles]) items_.resize(offsets_[tiles]);
    for (size_t i = 0; i < primitives_; ++i) {
        const TileRange& r = tiles_at(prims, i, grid.tile);
        const uint32_t item = item_of(prims, i);
        if (r.one_tile()) {
            items_[offsets_[r.ty0 * grid.tiles_x + r.tx0]++] = item;
            continue;
        }
        for (int ty = r.ty0; ty <= r.ty1; ++ty)
            for (int tx = r.tx0; tx <= r.tx1; ++tx)
                items_[offsets_[ty * grid.tiles_x + tx]++] = item;
    }
    for (int t = tiles; t > 0; --t) offsets_[t] = offsets_[t - 1];
    offsets_[0] = 0;
}

template <class Prims>
size_t TileBins::bin_groups(const Prims& prims, const uint32_t* group_end, size_t groups, const TileGrid& grid,
                            uint64_t budget, bool take_first) {
    size_t taken = count_groups(prims, group_end, groups, grid, budget, take_first);
    fill(prims, grid);
    return taken;
}

size_t TileBins::bin(const ScreenTriangle* prims, const uint32_t* group_end, size_t groups, const TileGrid& grid,
                     uint64_t budget, bool take_first) {
    return bin_groups(prims, group_end, groups, grid, budget, take_first);
}

size_t TileBins::bin(const ScreenLine* prims, const uint32_t* group_end, size_t groups, const TileGrid& grid,
                     uint64_t budget, bool take_first) {
    return bin_groups(prims, group_end, groups, grid, budget, take_first);
}

size_t TileBins::bin(const ScreenPoint* prims, const uint32_t* group_end, size_t groups, const TileGrid& grid,
                     uint64_t budget, bool take_first) {
    return bin_groups(prims, group_end, groups, grid, budget, take_first);
}

size_t TileBins::bin(const PackedTriangles& prims, const uint32_t* group_end, size_t groups, const TileGrid& grid,
                     uint64_t budget, bool take_first) {
    return bin_groups(prims, group_end, groups, grid, budget, take_first);
}

size_t TileBins::count(const ScreenTriangle* prims, const uint32_t* group_end, size_t groups,
                       const TileGrid& grid, uint64_t budget, bool take_first) {
    return count_groups(prims, group_end, groups, grid, budget, take_first);
}

}  // namespace raster
