// Base-colour images: decoding (stb, from libstb) into sRGB8 textures, and
// the way back for export.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/scene.h"

namespace raster::gltf {

// Larger images are refused (a warning, not an allocation of gigabytes).
inline constexpr uint64_t kMaxImagePixels = uint64_t(1) << 24;
// The level-0 texels of all a scene's textures together (8 images of
// 4096^2, ~715 MB of chains): each texture is decoded once per sampler, so
// without it one 50 KB PNG named by 24 samplers took 2.2 GB to load.
inline constexpr uint64_t kMaxSceneTexels = uint64_t(1) << 27;

// The exact sRGB decoding of one 8-bit value (IEC 61966-2-1), as a float.
float srgb_to_linear(uint8_t encoded);

// Decodes a PNG / JPEG / ... into an 8-bit sRGB RGBA texture with its mip
// chain (core/texture.h). On failure returns nothing and says why in
// `problem`; an image of more than `texels_left` pixels (what the scene's
// budget leaves) is refused before it is decoded.
std::optional<Texture> decode_image(const uint8_t* bytes, size_t size, std::string& problem,
                                    uint64_t texels_left = kMaxSceneTexels);

// PNG bytes (RGBA) of the texture's level 0: loading them gives the texture
// back texel for texel.
std::vector<uint8_t> encode_png(const Texture& texture);

}  // namespace raster::gltf
