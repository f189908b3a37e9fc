#include "core/framebuffer.h"

#include <stdexcept>
#include <string>

#include <algorithm>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include <stb_image_write.h>

namespace raster {

namespace {
std::array<uint32_t, kSrgbSteps + 1> srgb_encode_table() {
    std::array<uint32_t, kSrgbSteps + 1> bytes{};
    for (int i = 0; i <= kSrgbSteps; ++i) {
        double c = static_cast<double>(i) / kSrgbSteps;
        double e = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
        bytes[i] = static_cast<uint32_t>(std::lround(std::clamp(e, 0.0, 1.0) * 255.0));
    }
    return bytes;
}
}  // namespace

// Filled during static initialisation, read-only after.
const std::array<uint32_t, kSrgbSteps + 1> kSrgbEncodeTable = srgb_encode_table();

const char* encoding_name(Encoding e) { return e == Encoding::Srgb ? "srgb" : "linear"; }

void Framebuffer::resize(int w, int h) {
    if (w < 0 || h < 0 || w > kMaxFramebufferSide || h > kMaxFramebufferSide)
        throw std::invalid_argument("framebuffer size " + std::to_string(w) + "x" + std::to_string(h) +
                                    " is outside 0.." + std::to_string(kMaxFramebufferSide) + " per side");
    width = w;
    height = h;
    color.assign(static_cast<size_t>(w) * h, 0xff000000u);
    depth.assign(static_cast<size_t>(w) * h, 0.0f);
}

void Framebuffer::clear() {
    std::fill(color.begin(), color.end(), 0xff000000u);
    std::fill(depth.begin(), depth.end(), 0.0f);
}

// Rows ahead of the one being cleared whose lines clear_rect prefetches
// for writing: a tile's rows are short runs (a 128-pixel tile: 512 bytes of
// each buffer per row, rows a whole image row apart), which the hardware
// prefetchers do not follow, so without it each row's lines come in from
// memory one miss at a time.
constexpr int kClearAhead = 4;

void Framebuffer::clear_rect(int x0, int y0, int x1, int y1) {
    constexpr int kLine = 64 / sizeof(float);  // pixels per cache line, in either buffer
    auto prefetch_row = [&](int y) {
        for (int x = x0; x < x1; x += kLine) {
            __builtin_prefetch(color_row(y) + x, 1);
            __builtin_prefetch(depth_row(y) + x, 1);
        }
    };
    for (int y = y0; y < std::min(y1, y0 + kClearAhead); ++y) prefetch_row(y);
    for (int y = y0; y < y1; ++y) {
        if (y + kClearAhead < y1) prefetch_row(y + kClearAhead);
        std::fill(color_row(y) + x0, color_row(y) + x1, 0xff000000u);
        std::fill(depth_row(y) + x0, depth_row(y) + x1, 0.0f);
    }
}

namespace {
std::string io_error(const std::string& path) {
    return "cannot write '" + path + "': " + std::strerror(errno);
}

void append_bytes(void* context, void* data, int size) {
    auto* out = static_cast<std::vector<uint8_t>*>(context);
    const auto* bytes = static_cast<const uint8_t*>(data);
    out->insert(out->end(), bytes, bytes + size);
}

std::string write_bytes(const void* data, size_t size, const std::string& path) {
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return io_error(path);
    bool ok = std::fwrite(data, 1, size, f) == size;
    ok = (std::fclose(f) == 0) && ok;
    return ok ? std::string() : io_error(path);
}
}  // namespace

std::vector<uint8_t> encode_png(const Framebuffer& fb) {
    std::vector<uint8_t> rgb(static_cast<size_t>(fb.width) * fb.height * 3);
    for (size_t i = 0; i < fb.color.size(); ++i) {
        rgb[3 * i + 0] = fb.color[i] & 0xff;
        rgb[3 * i + 1] = (fb.color[i] >> 8) & 0xff;
        rgb[3 * i + 2] = (fb.color[i] >> 16) & 0xff;
    }
    std::vector<uint8_t> png;
    stbi_write_png_to_func(append_bytes, &png, fb.width, fb.height, 3, rgb.data(), fb.width * 3);
    return png;
}

std::string write_png(const Framebuffer& fb, const std::string& path) {
    std::vector<uint8_t> png = encode_png(fb);
    if (png.empty()) return "cannot encode '" + path + "' as PNG";
    return write_bytes(png.data(), png.size(), path);
}

std::string write_depth(const Framebuffer& fb, const std::string& path) {
    return write_bytes(fb.depth.data(), fb.depth.size() * sizeof(float), path);
}

}  // namespace raster
