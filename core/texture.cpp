#include "core/texture.h"

#include <algorithm>
#include <utility>

namespace raster {

namespace {
double srgb_decode(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

std::array<float, 256> decode_table() {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) t[i] = static_cast<float>(srgb_decode(i / 255.0));
    return t;
}

uint8_t channel(uint32_t texel, int c) { return static_cast<uint8_t>(texel >> (8 * c)); }

// The mip chain's sRGB arithmetic without a pow per texel: every byte's exact
// decoding in double, and the 255 linear values where round(encode(c) * 255)
// steps up (decode((b + 0.5) / 255)), so that encoding a mean is counting the
// steps <= it, the same byte as a binary search (ties, of measure zero,
// round up). A bucket index over [0, 1] starts the count near the answer.
struct MipTables {
    // Buckets of width 1/4096: the densest steps (near 0, ~1/3300 apart)
    // put at most 2 in one, so the scan from a bucket's start is short.
    static constexpr int kBuckets = 4096;
    std::array<double, 256> decoded;
    std::array<double, 255> steps;
    std::array<uint8_t, kBuckets + 1> first;  // steps <= k / kBuckets
    MipTables() {
        for (int i = 0; i < 256; ++i) decoded[i] = srgb_decode(i / 255.0);
        for (int b = 0; b < 255; ++b) steps[b] = srgb_decode((b + 0.5) / 255.0);
        for (int k = 0; k <= kBuckets; ++k)
            first[k] = static_cast<uint8_t>(
                std::upper_bound(steps.begin(), steps.end(), static_cast<double>(k) / kBuckets) - steps.begin());
    }
    uint32_t encode(double linear) const {
        const int k = std::clamp(static_cast<int>(linear * kBuckets), 0, kBuckets);
        int b = first[k];
        // Exact whatever the bucket's rounding: step back over steps above
        // `linear`, then forward over those at or below it.
        while (b > 0 && steps[b - 1] > linear) --b;
        while (b < 255 && steps[b] <= linear) ++b;
        return static_cast<uint32_t>(b);
    }
};
const MipTables& mip_tables() {
    static const MipTables tables;
    return tables;
}

// A w x h level stored from `end` (the texels so far): a tiled level starts
// on a cache line (< 16 texels of padding, only after a row-major level).
MipLevel level_at(int w, int h, size_t end) {
    const MipLevel l = MipLevel::of(w, h, end);
    const size_t line = size_t{1} << (2 * l.tile_shift);
    return MipLevel::of(w, h, (end + line - 1) / line * line);
}

// Level k+1 from level k (SPEC.md): each texel the linear mean of the 2x2
// texels (2i + a, 2j + b), coordinates clamped, re-encoded to sRGB8 rounded
// to nearest; alpha averaged as is.
void add_half_level(Texture& t) {
    const MipLevel src = t.levels.back();
    const MipLevel dst = level_at(std::max(1, src.width / 2), std::max(1, src.height / 2), t.texels.size());
    t.texels.resize(dst.offset + static_cast<size_t>(dst.width) * dst.height);
    const uint32_t* from = t.texels.data() + src.offset;
    auto row = [&](int j) { return from + texel_row(src, std::min(j, src.height - 1)); };
    auto column = [&](int i) { return texel_column(src, std::min(i, src.width - 1)); };
    const MipTables& tables = mip_tables();
    for (int j = 0; j < dst.height; ++j) {
        const uint32_t *top = row(2 * j), *bottom = row(2 * j + 1);
        uint32_t* to = t.texels.data() + dst.offset + texel_row(dst, j);
        for (int i = 0; i < dst.width; ++i) {
            const int left = column(2 * i), right = column(2 * i + 1);
            const uint32_t q[4] = {top[left], top[right], bottom[left], bottom[right]};
            uint32_t out = 0;
            for (int c = 0; c < 3; ++c) {
                double sum = 0.0;
                for (uint32_t texel : q) sum += tables.decoded[channel(texel, c)];
                out |= tables.encode(sum / 4.0) << (8 * c);
            }
            uint32_t alpha_sum = 0;  // alpha as is: round(sum / 4), halves up
            for (uint32_t texel : q) alpha_sum += channel(texel, 3);
            out |= (alpha_sum + 2) / 4 << 24;
            to[texel_column(dst, i)] = out;
        }
    }
    t.levels.push_back(dst);
}

}  // namespace

const std::array<float, 256> kSrgbToLinear = decode_table();

double srgb_encode(double c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055; }

Texture Texture::from_rgba8(int w, int h, std::vector<uint32_t> image) {
    Texture t;
    if (w <= 0 || h <= 0 || image.size() != static_cast<size_t>(w) * h) return t;
    t.width = w, t.height = h;
    // The chain's 1/3 (and 1xN's 1), plus < 16 texels of alignment for each
    // of at most 32 levels (sides < 2^31).
    t.texels.reserve(image.size() * 4 / 3 + 64 + 16 * 32);
    t.levels.push_back(level_at(w, h, 0));
    t.texels.resize(image.size());
    for (int j = 0; j < h; ++j) {
        uint32_t* to = t.texels.data() + texel_row(t.levels[0], j);
        for (int i = 0; i < w; ++i) to[texel_column(t.levels[0], i)] = image[static_cast<size_t>(j) * w + i];
    }
    while (t.levels.back().width > 1 || t.levels.back().height > 1) add_half_level(t);
    return t;
}

std::vector<uint32_t> Texture::image() const {
    std::vector<uint32_t> out;
    if (empty()) return out;
    out.reserve(static_cast<size_t>(width) * height);
    for (int j = 0; j < height; ++j)
        for (int i = 0; i < width; ++i) out.push_back(texels[texel_index(levels[0], i, j)]);
    return out;
}

}  // namespace raster
