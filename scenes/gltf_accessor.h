// Reading glTF accessors with every offset, count and stride checked against
// its buffer view and buffer before any byte is read, sparse accessors
// densified, normalized integers mapped to [0, 1] / [-1, 1].
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <tiny_gltf.h>

namespace raster::gltf {

// What went wrong, without the file name (the caller adds it).
struct AccessorError {
    std::string message;
};

// Elements larger than this are refused rather than allocated: an accessor
// with no buffer view (all zeros, maybe sparse) could otherwise claim any count.
inline constexpr uint64_t kMaxAccessorElements = uint64_t(1) << 26;

// An accessor's elements as floats, `components` per element, densified.
struct FloatData {
    int components = 0;
    size_t count = 0;
    std::vector<float> values;  // count * components
    float at(size_t element, int component) const {
        return values[element * static_cast<size_t>(components) + static_cast<size_t>(component)];
    }
};

// Reads accessor `index` as floats. `allowed_components` is a bit set of the
// element sizes the caller accepts (bit n: n components). Rejects non-finite
// float values. Throws AccessorError.
FloatData read_floats(const tinygltf::Model& model, int index, unsigned allowed_components,
                      const char* what);

// Reads an index accessor (SCALAR of UNSIGNED_BYTE / SHORT / INT). Throws AccessorError.
std::vector<uint32_t> read_indices(const tinygltf::Model& model, int index);

// The bytes of a whole buffer view (an embedded image), checked against its
// buffer. Throws AccessorError.
struct Bytes {
    const uint8_t* data = nullptr;
    size_t size = 0;
};
Bytes view_bytes(const tinygltf::Model& model, int view_index, const std::string& what);

}  // namespace raster::gltf
