// The tiler's compact store of screen triangles. A ScreenTriangle is 324
// bytes whatever it draws: 15 attribute slots per vertex and every
// recipe's per-triangle fields. Between setup and raster a batch holds tens
// of thousands of them, more than the L2, so the tiler stores each one as
// only what its recipe (ShadeFlags, core/varyings.h) reads: a 20-byte header
// and the vertices' x, y and first `attribs` slots, then the per-triangle
// fields of its flags. raster_tile unpacks one at a time into a local
// ScreenTriangle (in L1) and draws it through core/'s unchanged functions.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "core/setup.h"

namespace raster {

// The fixed part of a packed triangle: its pixel bounds (the rect clipping of
// the raster reads them; binning reads the tiles recorded at push instead)
// and the small fields, stored as 5 words (the last holds the bytes).
struct PackedHeader {
    int32_t x0, y0, x1, y1;
    uint8_t flags;     // ShadeFlags, plus kShortEdgesLeft
    uint8_t attribs;   // ScreenVertex::a slots stored per vertex, plus kWide
    uint8_t alpha_attr, emissive_uv_attr;
    // Spare high bits (ShadeFlags uses 7, attribs <= kMaxAttribs needs 4).
    static constexpr uint8_t kShortEdgesLeft = 0x80, kWide = 0x80;
};
static_assert(sizeof(PackedHeader) == 20);
// The header is stored as its own bytes (the one-byte fields in the fifth
// word's low to high bytes), so reading it is one copy that unpack inlines.
static_assert(std::endian::native == std::endian::little && offsetof(PackedHeader, flags) == 16 &&
              offsetof(PackedHeader, emissive_uv_attr) == 19);
static_assert((kVaryAlpha << 1) == PackedHeader::kShortEdgesLeft && kMaxAttribs < PackedHeader::kWide);

// Tiles [tx0, tx1] x [ty0, ty1], inclusive; empty when tx0 > tx1.
struct TileRange {
    int tx0, ty0, tx1, ty1;
    uint64_t tiles() const {
        if (tx0 > tx1 || ty0 > ty1) return 0;
        return uint64_t(tx1 - tx0 + 1) * uint64_t(ty1 - ty0 + 1);
    }
    bool one_tile() const { return tx0 == tx1 && ty0 == ty1; }
};

// The tiles pixel bounds [x0, x1) x [y0, y1) (inside the image) touch.
inline TileRange tiles_of_bounds(int32_t x0, int32_t y0, int32_t x1, int32_t y1, int tile) {
    if (x0 >= x1 || y0 >= y1) return {0, 0, -1, -1};  // covers no pixel
    return {x0 / tile, y0 / tile, (x1 - 1) / tile, (y1 - 1) / tile};
}

// The same in tiles of 1 << shift pixels: the bounds are not negative, so a
// shift is the division (without its latency: push's common case).
inline TileRange tiles_of_bounds_shift(int32_t x0, int32_t y0, int32_t x1, int32_t y1, int shift) {
    if (x0 >= x1 || y0 >= y1) return {0, 0, -1, -1};
    return {x0 >> shift, y0 >> shift, (x1 - 1) >> shift, (y1 - 1) >> shift};
}

// 32-bit words a packed triangle of this recipe takes.
size_t packed_words(unsigned flags, int attribs);

// One chunk's packed triangles, back to back in one arena of 32-bit words
// reused from frame to frame (it grows geometrically, never shrinks), and
// where each starts. The n-th triangle pushed is index n. Each one's tiles
// (in tiles of `tile` pixels) are recorded as it is pushed, in a dense array
// apart from the arena: binning reads those 16 bytes a triangle, not the
// triangle's header in the arena (a cache line a triangle), and divides
// once per triangle instead of once when counting and again when filling.
class PackedTriangles {
public:
    // Forgets every triangle; those pushed next are binned in tiles of `tile`.
    void clear(int tile) {
        tile_ = tile;
        tile_shift_ = std::has_single_bit(static_cast<unsigned>(tile)) ? std::countr_zero(static_cast<unsigned>(tile)) : -1;
        truncate(0);
    }
    void clear() { truncate(0); }
    int tile() const { return tile_; }
    // Forgets triangles [n, size()).
    void truncate(size_t n);
    void push(const ScreenTriangle& t);
    size_t size() const { return count_; }
    size_t words() const { return used_; }

    // Where triangle i starts in the arena (what the bins hold).
    uint32_t offset(size_t i) const { return offsets_[i]; }
    PackedHeader header_at(uint32_t offset) const {
        PackedHeader h;
        std::memcpy(&h, words_.data() + offset, sizeof h);
        return h;
    }
    PackedHeader operator[](size_t i) const { return header_at(offsets_[i]); }
    // Triangle i's tiles, as tiles_of_bounds of its header in tiles of tile().
    const TileRange& tiles(size_t i) const { return tiles_[i]; }
    // The triangle at `offset` into `out`: every field its recipe reads as
    // pushed, bit for bit; unused attribute slots up to the trip count
    // core/raster.cpp's loops read (the used count rounded up to 4, 8,
    // kBaseAttribs or kMaxAttribs) 0 as setup leaves them, slots past it
    // untouched, other unused fields 0.
    void unpack(uint32_t offset, ScreenTriangle& out) const;
    // The same into a ScreenTriangle reused from triangle to triangle (a
    // tile's), that only this unpack writes, through one instance per recipe
    // (its slot trip, fields and constant bytes fixed at compile time). `run`
    // holds the recipe whose unstored fields `out` holds as unpack leaves
    // them and that recipe's instance; both change, and those fields are
    // written, only when a triangle's recipe differs from the previous one's
    // (consecutive pairs of a tile mostly share it). The result is the same,
    // bit for bit (test_packed). `run` starts as Run{}.
    static constexpr int kNoRecipe = -1;
    using RecipeUnpack = void (*)(const uint32_t* packed, ScreenTriangle& out);
    struct Run {
        int recipe = kNoRecipe;
        RecipeUnpack unpack = nullptr;
    };
    void unpack(uint32_t offset, ScreenTriangle& out, Run& run) const {
        const uint32_t* packed = words_.data() + offset;
        const int f = static_cast<int>(packed[kFlagsWord] & kFlagsMask);
        if (f != run.recipe) [[unlikely]]
            start_run(f, out, run);
        run.unpack(packed, out);
    }
    // Loads the triangle at `offset` towards the L1 (its first 3 lines:
    // 192 bytes, more than the common recipes take), so that raster_tile
    // fetches the next pair's words while it draws this one.
    void prefetch(uint32_t offset) const {
        const char* at = reinterpret_cast<const char*>(words_.data() + offset);
        __builtin_prefetch(at), __builtin_prefetch(at + 64), __builtin_prefetch(at + 128);
    }

private:
    // push for one recipe (t.flags == kFlags): what it stores, its slot
    // count (without a tail) and its trip are then constants.
    template <unsigned kFlags>
    void push_recipe(const ScreenTriangle& t);
    // Resets the fields recipe f does not store in `out` and picks its unpack.
    static void start_run(int f, ScreenTriangle& out, Run& run);
    // Where the header keeps ShadeFlags: the low 7 bits of its fifth word.
    static constexpr size_t kFlagsWord = 4;
    static constexpr uint32_t kFlagsMask = 0x7F;
    // The arena is kept this many words longer than its triangles, so that
    // push and unpack copy a fixed number of slots per vertex (straight-line
    // vector code) whatever the triangle's own: push's extra words are
    // overwritten by what follows, unpack masks them off.
    static constexpr size_t kSlack = kMaxAttribs;
    std::vector<uint32_t> words_;
    std::vector<uint32_t> offsets_;
    std::vector<TileRange> tiles_;  // parallel to offsets_
    int tile_ = 8;
    int tile_shift_ = 3;  // tile_ == 1 << tile_shift_, or -1 when it is no power of two
    size_t used_ = 0, count_ = 0;
};

}  // namespace raster
