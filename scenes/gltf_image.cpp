#include "scenes/gltf_image.h"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <memory>

#include <stb_image.h>
#include <stb_image_write.h>

namespace raster::gltf {

namespace {
const std::array<float, 256>& srgb_table() {
    static const std::array<float, 256> table = [] {
        std::array<float, 256> t{};
        for (int i = 0; i < 256; ++i) {
            double c = i / 255.0;
            t[i] = static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
        }
        return t;
    }();
    return table;
}

// The byte whose decoding is nearest to `linear`; `exact` is cleared when it
// is not an exact match.
uint8_t srgb_encode(float linear, bool& exact) {
    const auto& table = srgb_table();
    auto it = std::lower_bound(table.begin(), table.end(), linear);  // first entry >= linear
    size_t i = static_cast<size_t>(it - table.begin());
    if (i == table.size()) i = table.size() - 1;
    else if (table[i] != linear && i > 0 && linear - table[i - 1] <= table[i] - linear) --i;
    if (table[i] != linear) exact = false;
    return static_cast<uint8_t>(i);
}

void append_bytes(void* context, void* data, int size) {
    auto* out = static_cast<std::vector<uint8_t>*>(context);
    const auto* bytes = static_cast<const uint8_t*>(data);
    out->insert(out->end(), bytes, bytes + size);
}
}  // namespace

float srgb_to_linear(uint8_t encoded) { return srgb_table()[encoded]; }

std::optional<Texture> decode_image(const uint8_t* bytes, size_t size, std::string& problem) {
    if (size == 0 || size > static_cast<size_t>(INT_MAX)) {
        problem = size == 0 ? "the image is empty" : "the image is too large";
        return std::nullopt;
    }
    const int length = static_cast<int>(size);
    int width = 0, height = 0, channels = 0;
    if (!stbi_info_from_memory(bytes, length, &width, &height, &channels)) {
        problem = std::string("cannot decode the image (") + stbi_failure_reason() + ")";
        return std::nullopt;
    }
    if (width <= 0 || height <= 0 || static_cast<uint64_t>(width) * height > kMaxImagePixels) {
        problem = "the image is " + std::to_string(width) + "x" + std::to_string(height) +
                  " pixels, more than this loader accepts";
        return std::nullopt;
    }
    std::unique_ptr<stbi_uc, void (*)(void*)> pixels(
        stbi_load_from_memory(bytes, length, &width, &height, &channels, 3), stbi_image_free);
    if (!pixels) {
        problem = std::string("cannot decode the image (") + stbi_failure_reason() + ")";
        return std::nullopt;
    }
    Texture texture;
    texture.width = width;
    texture.height = height;
    texture.texels.resize(static_cast<size_t>(width) * height);
    const stbi_uc* p = pixels.get();
    for (glm::vec3& texel : texture.texels) {
        texel = {srgb_to_linear(p[0]), srgb_to_linear(p[1]), srgb_to_linear(p[2])};
        p += 3;
    }
    return texture;
}

std::vector<uint8_t> encode_png(const Texture& texture, bool& exact) {
    exact = true;
    std::vector<uint8_t> rgb;
    rgb.reserve(texture.texels.size() * 3);
    for (const glm::vec3& texel : texture.texels)
        for (int c = 0; c < 3; ++c) rgb.push_back(srgb_encode(texel[c], exact));
    std::vector<uint8_t> png;
    stbi_write_png_to_func(append_bytes, &png, texture.width, texture.height, 3, rgb.data(),
                           texture.width * 3);
    return png;
}

}  // namespace raster::gltf
