// Textures as SPEC.md "Textures, materials and output encoding" defines them:
// 8-bit sRGB RGBA texels with a full mip chain built at load time, wrapped
// per axis, filtered by the glTF sampler's magFilter / minFilter at a level
// of detail the caller computes from analytic derivatives.
//
// Memory: every level packs RGBA8 in one uint32_t (R in the low byte), and
// the chain adds at most 1/3 of level 0 (halving both sides; a 1xN image adds
// at most N texels), so at most ~4/3 x 4 = 5.33 bytes per level-0 texel.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace raster {

enum class Wrap : uint8_t { Repeat, ClampToEdge, MirroredRepeat };
enum class Filter : uint8_t { Nearest, Linear };
// How minification uses the mip chain: not at all (level 0), the nearest
// level, or a blend of the two around lambda.
enum class MipMode : uint8_t { None, Nearest, Linear };

// The exact IEC 61966-2-1 decoding of every byte (computed in double).
extern const std::array<float, 256> kSrgbToLinear;

// The sRGB encoding of a linear value in [0, 1], in double (SPEC.md's output
// curve); used to build the mip chain and by the srgb output table.
double srgb_encode(double linear);

struct MipLevel {
    int width, height;
    size_t offset;  // of texel (0, 0) in Texture::texels
};

struct Texture {
    int width = 0;   // level 0
    int height = 0;
    std::vector<uint32_t> texels;  // every level, row-major, top row first (v = 0 at the top)
    std::vector<MipLevel> levels;  // levels[0] is the image
    Wrap wrap_s = Wrap::Repeat;
    Wrap wrap_t = Wrap::Repeat;
    Filter mag = Filter::Linear;          // glTF default when magFilter is absent
    Filter min = Filter::Linear;          // with mip = Linear: LINEAR_MIPMAP_LINEAR, the
    MipMode mip = MipMode::Linear;        // glTF default when minFilter is absent

    // A texture from its image (RGBA8 sRGB, R in the low byte): builds the mip chain.
    static Texture from_rgba8(int w, int h, std::vector<uint32_t> image);
    bool empty() const { return levels.empty(); }
    // Texel (i, j) of a level, decoded (alpha linear in [0, 1]); no wrapping.
    glm::vec4 texel(int level, int i, int j) const;
    // The sample at lambda (SPEC.md's level of detail): magFilter when
    // lambda <= 0 (or NaN), else minFilter. White when the texture is empty.
    glm::vec4 sample(float u, float v, float lambda) const;
    // The magnified sample (lambda <= 0).
    glm::vec4 sample(float u, float v) const { return sample(u, v, 0.0f); }
    // One level with one filter.
    glm::vec4 sample_level(int level, Filter filter, float u, float v) const;
};

// SPEC.md's level of detail at a pixel: `du_dx` .. `dv_dy` are the
// perspective-correct coordinate's screen derivatives in level-0 texels.
inline float level_of_detail(float du_dx, float dv_dx, float du_dy, float dv_dy) {
    float lx = du_dx * du_dx + dv_dx * dv_dx, ly = du_dy * du_dy + dv_dy * dv_dy;
    float rho2 = lx > ly ? lx : ly;
    return 0.5f * std::log2(rho2);  // log2(sqrt(rho2)); -inf for 0
}

}  // namespace raster
