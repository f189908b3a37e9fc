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

// Level k+1 from level k (SPEC.md): each texel the linear mean of the 2x2
// texels (2i + a, 2j + b), coordinates clamped, re-encoded to sRGB8 rounded
// to nearest; alpha averaged as is.
void add_half_level(Texture& t) {
    const MipLevel src = t.levels.back();
    MipLevel dst{std::max(1, src.width / 2), std::max(1, src.height / 2), t.texels.size()};
    t.texels.resize(dst.offset + static_cast<size_t>(dst.width) * dst.height);
    auto at = [&](int i, int j) {
        i = std::min(i, src.width - 1), j = std::min(j, src.height - 1);
        return t.texels[src.offset + static_cast<size_t>(j) * src.width + i];
    };
    for (int j = 0; j < dst.height; ++j)
        for (int i = 0; i < dst.width; ++i) {
            const uint32_t q[4] = {at(2 * i, 2 * j), at(2 * i + 1, 2 * j), at(2 * i, 2 * j + 1),
                                   at(2 * i + 1, 2 * j + 1)};
            uint32_t out = 0;
            for (int c = 0; c < 4; ++c) {
                double sum = 0.0;
                for (uint32_t texel : q) sum += c < 3 ? srgb_decode(channel(texel, c) / 255.0) : channel(texel, c);
                double mean = sum / 4.0;
                double byte = c < 3 ? srgb_encode(mean) * 255.0 : mean;
                out |= static_cast<uint32_t>(std::lround(std::clamp(byte, 0.0, 255.0))) << (8 * c);
            }
            t.texels[dst.offset + static_cast<size_t>(j) * dst.width + i] = out;
        }
    t.levels.push_back(dst);
}

// An integer texel coordinate into [0, n) by the wrap mode (SPEC.md). The
// coordinate has been tamed (see tame()) to [-n - 1, 2n], so a few
// comparisons replace the integer divisions; the final clamp only guards
// the bound (never reached for tamed input).
int wrap_index(int i, int n, Wrap mode) {
    if (mode == Wrap::ClampToEdge) return std::clamp(i, 0, n - 1);
    if (mode == Wrap::Repeat) {
        i = i < 0 ? i + n : i;
        i = i >= n ? i - n : i;
        i = i >= n ? i - n : i;
    } else {
        int period = 2 * n;
        i = i < 0 ? i + period : i;
        i = i >= period ? i - period : i;
        i = i < n ? i : period - 1 - i;
    }
    return std::clamp(i, 0, n - 1);
}

// Brings a texture coordinate into a small range with the same sample, so
// that float -> int cannot overflow and wrap_index needs no division:
// clamping saturates to [-1, 2]; repeat and mirrored repeat both have a
// period dividing 2, and t - 2 floor(t / 2) is exact, in [0, 2).
float tame(float t, Wrap mode) {
    if (!(t == t)) return 0.0f;  // NaN
    if (mode == Wrap::ClampToEdge) return t < -1.0f ? -1.0f : (t > 2.0f ? 2.0f : t);
    if (!std::isfinite(t)) return 0.0f;
    return t - std::floor(t * 0.5f) * 2.0f;
}
}  // namespace

const std::array<float, 256> kSrgbToLinear = decode_table();

double srgb_encode(double c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055; }

Texture Texture::from_rgba8(int w, int h, std::vector<uint32_t> image) {
    Texture t;
    if (w <= 0 || h <= 0 || image.size() != static_cast<size_t>(w) * h) return t;
    t.width = w, t.height = h;
    t.texels = std::move(image);
    t.texels.reserve(t.texels.size() * 4 / 3 + 64);
    t.levels.push_back({w, h, 0});
    while (t.levels.back().width > 1 || t.levels.back().height > 1) add_half_level(t);
    return t;
}

glm::vec4 Texture::texel(int level, int i, int j) const {
    const MipLevel& l = levels[static_cast<size_t>(level)];
    uint32_t c = texels[l.offset + static_cast<size_t>(j) * l.width + i];
    return {kSrgbToLinear[channel(c, 0)], kSrgbToLinear[channel(c, 1)], kSrgbToLinear[channel(c, 2)],
            static_cast<float>(channel(c, 3)) * (1.0f / 255.0f)};
}

glm::vec4 Texture::sample_level(int level, Filter filter, float u, float v) const {
    const MipLevel& l = levels[static_cast<size_t>(level)];
    float x = tame(u, wrap_s) * static_cast<float>(l.width);
    float y = tame(v, wrap_t) * static_cast<float>(l.height);
    auto at = [&](int i, int j) { return texel(level, wrap_index(i, l.width, wrap_s), wrap_index(j, l.height, wrap_t)); };
    if (filter == Filter::Nearest) return at(static_cast<int>(std::floor(x)), static_cast<int>(std::floor(y)));
    x -= 0.5f;
    y -= 0.5f;
    float fx = std::floor(x), fy = std::floor(y);
    int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
    float tx = x - fx, ty = y - fy;
    glm::vec4 top = at(ix, iy) * (1.0f - tx) + at(ix + 1, iy) * tx;
    glm::vec4 bottom = at(ix, iy + 1) * (1.0f - tx) + at(ix + 1, iy + 1) * tx;
    return top * (1.0f - ty) + bottom * ty;
}

glm::vec4 Texture::sample(float u, float v, float lambda) const {
    if (levels.empty()) return glm::vec4(1.0f);
    if (!(lambda > 0.0f)) return sample_level(0, mag, u, v);
    if (mip == MipMode::None) return sample_level(0, min, u, v);
    const int last = static_cast<int>(levels.size()) - 1;
    // lambda is finite or +inf here; levels past the last clamp to the last.
    const float capped = std::min(lambda, static_cast<float>(last) + 1.0f);
    if (mip == MipMode::Nearest) {
        int d = capped <= 0.5f ? 0 : static_cast<int>(std::ceil(capped + 0.5f)) - 1;
        return sample_level(std::min(d, last), min, u, v);
    }
    const float base = std::floor(capped);
    const float frac = capped - base;
    const int d0 = std::min(static_cast<int>(base), last), d1 = std::min(d0 + 1, last);
    glm::vec4 a = sample_level(d0, min, u, v);
    if (d1 == d0) return a;
    return a * (1.0f - frac) + sample_level(d1, min, u, v) * frac;
}

}  // namespace raster
