#include "scenes/gltf_image.h"

#include <climits>
#include <cstring>
#include <memory>
#include <utility>

#include <stb_image.h>
#include <stb_image_write.h>

namespace raster::gltf {

namespace {
void append_bytes(void* context, void* data, int size) {
    auto* out = static_cast<std::vector<uint8_t>*>(context);
    const auto* bytes = static_cast<const uint8_t*>(data);
    out->insert(out->end(), bytes, bytes + size);
}
}  // namespace

float srgb_to_linear(uint8_t encoded) { return kSrgbToLinear[encoded]; }

namespace {
const uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};

uint32_t be32(const uint8_t* p) { return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3]; }
void append_be32(std::vector<uint8_t>& out, uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<uint8_t>(v >> shift));
}

// The PNG again with its PLTE padded to 256 entries of black, when it lists
// fewer. stb keeps the palette in an uninitialised 256-entry array and looks
// every pixel's index up without a bound, so an index past the PLTE (an
// invalid PNG that stb still decodes) copied stack bytes into the texture:
// a picture that changed from run to run. Empty when nothing needs padding
// (not a PNG, no short PLTE before the first IDAT, or chunks that do not
// parse, which stb then refuses itself). The new chunk's CRC is left zero:
// stb does not check CRCs, and these bytes go nowhere else.
std::vector<uint8_t> with_full_palette(const uint8_t* bytes, size_t size) {
    constexpr uint32_t kFullPalette = 256 * 3;
    if (size < 8 || std::memcmp(bytes, kPngSignature, 8) != 0) return {};
    for (size_t at = 8; size - at >= 12;) {
        const uint32_t length = be32(bytes + at);
        if (length > size - at - 12 || std::memcmp(bytes + at + 4, "IDAT", 4) == 0) return {};
        if (std::memcmp(bytes + at + 4, "PLTE", 4) == 0) {
            if (length >= kFullPalette || length % 3 != 0) return {};
            std::vector<uint8_t> out(bytes, bytes + at);
            append_be32(out, kFullPalette);
            out.insert(out.end(), bytes + at + 4, bytes + at + 8 + length);  // "PLTE" and its colours
            out.resize(out.size() + (kFullPalette - length) + 4, 0);          // black, then the CRC
            out.insert(out.end(), bytes + at + 12 + length, bytes + size);
            return out;
        }
        at += 12 + size_t(length);
    }
    return {};
}

// glTF 2.0's image formats: PNG and JPEG (by their first bytes, whatever
// the mimeType says). stb would also decode BMP, GIF, PSD, TGA, HDR, PIC and
// PNM; those decoders stay unreachable from a file.
bool png_or_jpeg(const uint8_t* bytes, size_t size) {
    static const uint8_t kJpeg[3] = {0xFF, 0xD8, 0xFF};
    return (size >= 8 && std::memcmp(bytes, kPngSignature, 8) == 0) || (size >= 3 && std::memcmp(bytes, kJpeg, 3) == 0);
}

std::string decode_failure() {
    const char* reason = stbi_failure_reason();
    return reason && *reason ? std::string("cannot decode the image (") + reason + ")" : "cannot decode the image";
}
}  // namespace

std::optional<Texture> decode_image(const uint8_t* bytes, size_t size, std::string& problem, uint64_t texels_left) {
    const std::vector<uint8_t> padded = with_full_palette(bytes, size);
    if (!padded.empty()) bytes = padded.data(), size = padded.size();
    if (size == 0 || size > static_cast<size_t>(INT_MAX)) {
        problem = size == 0 ? "the image is empty" : "the image is too large";
        return std::nullopt;
    }
    if (!png_or_jpeg(bytes, size)) {
        problem = "the image is not a PNG or a JPEG (glTF's two image formats)";
        return std::nullopt;
    }
    const int length = static_cast<int>(size);
    int width = 0, height = 0, channels = 0;
    if (!stbi_info_from_memory(bytes, length, &width, &height, &channels)) {
        problem = decode_failure();
        return std::nullopt;
    }
    if (width <= 0 || height <= 0 || static_cast<uint64_t>(width) * height > kMaxImagePixels) {
        problem = "the image is " + std::to_string(width) + "x" + std::to_string(height) +
                  " pixels, more than this loader accepts";
        return std::nullopt;
    }
    if (static_cast<uint64_t>(width) * height > texels_left) {
        problem = "the image is " + std::to_string(width) + "x" + std::to_string(height) +
                  " pixels, more than the " + std::to_string(texels_left) + " texels left of the scene's " +
                  std::to_string(kMaxSceneTexels) + " for all its textures";
        return std::nullopt;
    }
    std::unique_ptr<stbi_uc, void (*)(void*)> pixels(
        stbi_load_from_memory(bytes, length, &width, &height, &channels, 4), stbi_image_free);
    if (!pixels) {
        problem = decode_failure();
        return std::nullopt;
    }
    // Kept as stored: 8-bit sRGB colour, linear alpha, decoded when sampled.
    std::vector<uint32_t> image(static_cast<size_t>(width) * height);
    const stbi_uc* p = pixels.get();
    for (uint32_t& texel : image) {
        texel = uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
        p += 4;
    }
    return Texture::from_rgba8(width, height, std::move(image));
}

std::vector<uint8_t> encode_png(const Texture& texture) {
    std::vector<uint8_t> rgba;
    if (texture.empty()) return {};
    rgba.reserve(static_cast<size_t>(texture.width) * texture.height * 4);
    for (uint32_t texel : texture.image())
        for (int c = 0; c < 4; ++c) rgba.push_back(static_cast<uint8_t>(texel >> (8 * c)));
    std::vector<uint8_t> png;
    stbi_write_png_to_func(append_bytes, &png, texture.width, texture.height, 4, rgba.data(),
                           texture.width * 4);
    return png;
}

}  // namespace raster::gltf
