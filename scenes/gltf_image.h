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

// The exact sRGB decoding of one 8-bit value (IEC 61966-2-1), as a float.
float srgb_to_linear(uint8_t encoded);

// Decodes a PNG / JPEG / ... into an 8-bit sRGB RGBA texture with its mip
// chain (core/texture.h). On failure returns nothing and says why in `problem`.
std::optional<Texture> decode_image(const uint8_t* bytes, size_t size, std::string& problem);

// PNG bytes (RGBA) of the texture's level 0: loading them gives the texture
// back texel for texel.
std::vector<uint8_t> encode_png(const Texture& texture);

}  // namespace raster::gltf
