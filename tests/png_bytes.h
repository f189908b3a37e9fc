// PNG bytes for the glTF tests' embedded images (needs stb's include dir,
// which the glTF test target has).
#pragma once

#include <cstdint>
#include <vector>

#include <stb_image_write.h>

namespace raster::test {

// A PNG of the given sRGB bytes (RGB, row-major, top row first).
inline std::vector<uint8_t> png(int w, int h, const std::vector<uint8_t>& rgb) {
    std::vector<uint8_t> out;
    stbi_write_png_to_func(
        [](void* ctx, void* data, int size) {
            auto* o = static_cast<std::vector<uint8_t>*>(ctx);
            o->insert(o->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
        },
        &out, w, h, 3, rgb.data(), w * 3);
    return out;
}

}  // namespace raster::test
