// Colour (RGBA8, packed) and float zinv depth for one image.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace raster {

// SPEC.md: clamp to [0,1], times 255, round to nearest. Written with
// comparisons so that NaN maps to 0 and the loop stays vectorisable.
inline uint32_t to_byte(float c) {
    c = c > 0.0f ? c : 0.0f;
    c = c < 1.0f ? c : 1.0f;
    // Through int32: AVX2 has no vector float -> uint32 conversion, and the
    // value is in [0.5, 255.5] anyway.
    return static_cast<uint32_t>(static_cast<int32_t>(c * 255.0f + 0.5f));
}
inline uint32_t pack_rgb(float r, float g, float b) {
    return to_byte(r) | (to_byte(g) << 8) | (to_byte(b) << 16) | 0xff000000u;
}
inline uint32_t pack_rgb(glm::vec3 c) { return pack_rgb(c.r, c.g, c.b); }

// SPEC.md "Output encoding": linear (the lab's) or sRGB-encoded bytes.
enum class Encoding : uint8_t { Linear, Srgb };
const char* encoding_name(Encoding e);

// The sRGB byte of clamp(c, 0, 1) through a table of kSrgbSteps + 1 entries
// (round(encode(i / kSrgbSteps) * 255), exact formula in double). Bound: the
// index rounding moves c by at most 0.5 / kSrgbSteps, which the curve's
// steepest slope (12.92) turns into 0.4 of a byte, so every byte is within
// 1/255 of the formula, as SPEC.md allows.
inline constexpr int kSrgbSteps = 4095;
extern const std::array<uint32_t, kSrgbSteps + 1> kSrgbEncodeTable;
inline uint32_t to_srgb_byte(float c) {
    c = c > 0.0f ? c : 0.0f;
    c = c < 1.0f ? c : 1.0f;
    return kSrgbEncodeTable[static_cast<int32_t>(c * static_cast<float>(kSrgbSteps) + 0.5f)];
}
inline uint32_t pack_srgb(float r, float g, float b) {
    return to_srgb_byte(r) | (to_srgb_byte(g) << 8) | (to_srgb_byte(b) << 16) | 0xff000000u;
}
inline uint32_t pack_color(glm::vec3 c, Encoding e) {
    return e == Encoding::Srgb ? pack_srgb(c.r, c.g, c.b) : pack_rgb(c.r, c.g, c.b);
}

#if defined(__AVX2__)
// pack_rgb / pack_srgb on 8 lanes, for the span kernels: to_byte's clamps
// are exactly maxps and minps (each returns its second operand when its
// compare fails, NaN included), then the same multiply, add and truncation,
// so the same bytes (tests/test_encoding.cpp checks every special value).
template <Encoding E>
inline __m256i pack8(__m256 r, __m256 g, __m256 b) {
    auto index = [](__m256 c, float scale) {
        c = _mm256_min_ps(_mm256_max_ps(c, _mm256_setzero_ps()), _mm256_set1_ps(1.0f));
        return _mm256_cvttps_epi32(_mm256_add_ps(_mm256_mul_ps(c, _mm256_set1_ps(scale)), _mm256_set1_ps(0.5f)));
    };
    auto byte = [&](__m256 c) {
        if constexpr (E == Encoding::Srgb)
            return _mm256_i32gather_epi32(reinterpret_cast<const int*>(kSrgbEncodeTable.data()),
                                          index(c, static_cast<float>(kSrgbSteps)), 4);
        else
            return index(c, 255.0f);
    };
    const __m256i rg = _mm256_or_si256(byte(r), _mm256_slli_epi32(byte(g), 8));
    return _mm256_or_si256(_mm256_or_si256(rg, _mm256_slli_epi32(byte(b), 16)),
                           _mm256_set1_epi32(static_cast<int>(0xff000000u)));
}
#endif

// The largest side a framebuffer takes (the CLI's --size bound too): a
// whole image then holds at most 2^28 pixels, so a pixel's index fits an
// int32 (the pack path's gather indices rely on it).
inline constexpr int kMaxFramebufferSide = 16384;

struct Framebuffer {
    int width = 0;
    int height = 0;
    std::vector<uint32_t> color;  // row-major, top row first; R in the low byte
    std::vector<float> depth;     // zinv, 0 = nothing drawn

    Framebuffer() = default;
    Framebuffer(int w, int h) { resize(w, h); }
    void resize(int w, int h);  // sides in [0, kMaxFramebufferSide], else std::invalid_argument
    void clear();
    // Clears rows [y0, y1) and columns [x0, x1) only (a tile).
    void clear_rect(int x0, int y0, int x1, int y1);

    uint32_t* color_row(int y) { return color.data() + static_cast<size_t>(y) * width; }
    float* depth_row(int y) { return depth.data() + static_cast<size_t>(y) * width; }
    glm::u8vec3 rgb(int x, int y) const {
        uint32_t c = color[static_cast<size_t>(y) * width + x];
        return {c & 0xff, (c >> 8) & 0xff, (c >> 16) & 0xff};
    }
};

// The colour buffer as PNG file bytes (RGB, alpha dropped).
std::vector<uint8_t> encode_png(const Framebuffer& fb);

// Both return an empty string on success, else a message naming the problem
// (every write and the close are checked: a full disk is an error).
std::string write_png(const Framebuffer& fb, const std::string& path);
std::string write_depth(const Framebuffer& fb, const std::string& path);  // float32, row-major

}  // namespace raster
