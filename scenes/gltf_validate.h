// Checks of a glTF file that tinygltf does not make, run before tinygltf
// reads it: the GLB container, the JSON's nesting depth, and, on the raw
// JSON (nlohmann-json, the parser tinygltf itself uses), every index and
// every byte offset / length / stride / count field. tinygltf reads -12,
// 6456.0, "6456" or 2^64 there as 0 or as "absent" without a word; here each
// is an error naming the JSON path and what it found. Also the table of
// extensions the loader implements. See docs/gltf.md ("Validation").
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "scenes/gltf_problem.h"

namespace raster::gltf {

// tinygltf's JSON-to-Value conversion (extras, extensions) recurses once per
// nesting level: deeper JSON is refused before it can exhaust the stack.
inline constexpr int kMaxJsonDepth = 256;

uint32_t le32(const uint8_t* p);
bool has_glb_magic(const uint8_t* bytes, size_t size);
// Checks the GLB header and chunk lengths; returns the GLB's own length
// (bytes past it are ignored, with a warning). Throws Problem.
size_t check_glb(const uint8_t* bytes, size_t size, std::vector<std::string>& warnings);
// Throws Problem if the JSON nests deeper than kMaxJsonDepth.
void check_json_depth(const char* text, size_t size);

// The JSON text parsed; throws Problem with the parser's message.
nlohmann::json parse_json(const char* text, size_t size);

// True for an extension the loader implements (kImplementedExtensions in gltf_validate.cpp).
bool is_implemented_extension(std::string_view name);

// Throws Problem for the first field that breaks a rule (an index that is
// not a non-negative integer naming an existing element, a size field that
// is not a non-negative 64-bit integer, a required field missing, a required
// extension not implemented); appends one warning per used extension the
// loader ignores.
void validate_json(const nlohmann::json& root, std::vector<std::string>& warnings);

// The URIs of buffers and images, for the file sandbox (gltf_io.h).
struct ExternalUri {
    std::string what;  // "buffers[0].uri"
    std::string uri;
    bool buffer = false;  // else an image
};
std::vector<ExternalUri> external_uris(const nlohmann::json& root);

}  // namespace raster::gltf
