// Base-colour images: decoding (stb, from libstb) with sRGB -> linear, and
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

// Decodes a PNG / JPEG / ... into linear RGB texels (alpha dropped). On
// failure returns nothing and says why in `problem`.
std::optional<Texture> decode_image(const uint8_t* bytes, size_t size, std::string& problem);

// PNG bytes of the texture re-encoded to 8-bit sRGB. `exact` tells whether
// every texel was an sRGB decoding of a byte (then loading the PNG gives the
// texture back bit for bit).
std::vector<uint8_t> encode_png(const Texture& texture, bool& exact);

}  // namespace raster::gltf
