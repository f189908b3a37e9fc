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

// A PNG of the given RGBA bytes (sRGB colour, linear alpha, row-major).
inline std::vector<uint8_t> png_rgba(int w, int h, const std::vector<uint8_t>& rgba) {
    std::vector<uint8_t> out;
    stbi_write_png_to_func(
        [](void* ctx, void* data, int size) {
            auto* o = static_cast<std::vector<uint8_t>*>(ctx);
            o->insert(o->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
        },
        &out, w, h, 4, rgba.data(), w * 4);
    return out;
}

// An 8-bit palette PNG (colour type 3) written by hand: `palette` holds RGB
// triples, `indices` one byte per pixel (row-major), which may point past
// the palette (an invalid PNG that decoders still read). The image data is
// one stored (uncompressed) deflate block; CRCs and Adler-32 are computed.
inline std::vector<uint8_t> palette_png(int w, int h, const std::vector<uint8_t>& palette,
                                        const std::vector<uint8_t>& indices) {
    auto be32 = [](std::vector<uint8_t>& out, uint32_t v) {
        for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<uint8_t>(v >> shift));
    };
    auto crc32 = [](const uint8_t* p, size_t n) {
        uint32_t c = 0xFFFFFFFFu;
        for (size_t i = 0; i < n; ++i) {
            c ^= p[i];
            for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        }
        return ~c;
    };
    std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    auto chunk = [&](const char* type, const std::vector<uint8_t>& data) {
        be32(png, static_cast<uint32_t>(data.size()));
        const size_t start = png.size();
        png.insert(png.end(), type, type + 4);
        png.insert(png.end(), data.begin(), data.end());
        be32(png, crc32(png.data() + start, png.size() - start));
    };
    std::vector<uint8_t> header;
    be32(header, static_cast<uint32_t>(w));
    be32(header, static_cast<uint32_t>(h));
    header.insert(header.end(), {8, 3, 0, 0, 0});  // depth 8, palette, deflate, filter 0, no interlace
    std::vector<uint8_t> raw;  // each row: filter type 0, then its indices
    for (int y = 0; y < h; ++y) {
        raw.push_back(0);
        raw.insert(raw.end(), indices.begin() + y * w, indices.begin() + (y + 1) * w);
    }
    uint32_t a = 1, b = 0;  // Adler-32 of the raw bytes
    for (uint8_t v : raw) a = (a + v) % 65521, b = (b + a) % 65521;
    const uint16_t n = static_cast<uint16_t>(raw.size());
    std::vector<uint8_t> zlib = {0x78, 0x01, 0x01, uint8_t(n), uint8_t(n >> 8), uint8_t(~n), uint8_t(~n >> 8)};
    zlib.insert(zlib.end(), raw.begin(), raw.end());
    be32(zlib, b << 16 | a);
    chunk("IHDR", header);
    chunk("PLTE", palette);
    chunk("IDAT", zlib);
    chunk("IEND", {});
    return png;
}

}  // namespace raster::test
