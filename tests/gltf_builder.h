// Builds glTF files in the tests: JSON through nlohmann-json, one binary
// buffer written as a data URI, a separate .bin, or a GLB's BIN chunk. The
// builder writes exactly what it is told, so tests can also write broken files.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <unistd.h>

namespace raster::test {

inline std::string base64(const std::vector<uint8_t>& bytes) {
    static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < bytes.size(); i += 3) {
        uint32_t v = uint32_t(bytes[i]) << 16;
        if (i + 1 < bytes.size()) v |= uint32_t(bytes[i + 1]) << 8;
        if (i + 2 < bytes.size()) v |= bytes[i + 2];
        out += digits[(v >> 18) & 63];
        out += digits[(v >> 12) & 63];
        out += i + 1 < bytes.size() ? digits[(v >> 6) & 63] : '=';
        out += i + 2 < bytes.size() ? digits[v & 63] : '=';
    }
    return out;
}

inline void write_bytes(const std::filesystem::path& path, const void* data, size_t size) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
}
inline void write_text(const std::filesystem::path& path, const std::string& text) {
    write_bytes(path, text.data(), text.size());
}

// glTF component types.
enum : int { kByte = 5120, kUByte = 5121, kShort = 5122, kUShort = 5123, kUInt = 5125, kFloat = 5126 };

struct GltfBuilder {
    nlohmann::json json = {{"asset", {{"version", "2.0"}}}};
    std::vector<uint8_t> bin;

    // Appends raw values (4-aligned) and returns their byte offset in the buffer.
    template <typename T>
    size_t append(const std::vector<T>& values) {
        while (bin.size() % 4) bin.push_back(0);
        size_t offset = bin.size();
        bin.resize(offset + values.size() * sizeof(T));
        if (!values.empty()) std::memcpy(bin.data() + offset, values.data(), values.size() * sizeof(T));
        return offset;
    }

    int add_view(size_t offset, size_t length, int stride = 0) {
        nlohmann::json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}};
        if (stride) v["byteStride"] = stride;
        json["bufferViews"].push_back(v);
        return static_cast<int>(json["bufferViews"].size()) - 1;
    }
    template <typename T>
    int add_view(const std::vector<T>& values, int stride = 0) {
        size_t offset = append(values);
        return add_view(offset, values.size() * sizeof(T), stride);
    }

    int add_accessor(int view, size_t offset, int component_type, size_t count, const char* type,
                     bool normalized = false) {
        nlohmann::json a = {{"byteOffset", offset}, {"componentType", component_type}, {"count", count}, {"type", type}};
        if (view >= 0) a["bufferView"] = view;
        if (normalized) a["normalized"] = true;
        json["accessors"].push_back(a);
        return static_cast<int>(json["accessors"].size()) - 1;
    }
    // A tightly packed float accessor over new data.
    int add_floats(const std::vector<float>& values, const char* type, int components) {
        return add_accessor(add_view(values), 0, kFloat, values.size() / components, type);
    }

    // A mesh with one primitive, in a node of scene 0; returns the node index.
    int add_mesh_node(nlohmann::json primitive, nlohmann::json node = nlohmann::json::object()) {
        json["meshes"].push_back({{"primitives", nlohmann::json::array({primitive})}});
        node["mesh"] = json["meshes"].size() - 1;
        return add_node(node, true);
    }
    int add_node(nlohmann::json node, bool root) {
        json["nodes"].push_back(node);
        int index = static_cast<int>(json["nodes"].size()) - 1;
        if (root) {
            if (!json.contains("scenes")) json["scenes"] = {{{"nodes", nlohmann::json::array()}}};
            json["scenes"][0]["nodes"].push_back(index);
            json["scene"] = 0;
        }
        return index;
    }

    void set_buffer_uri(const std::string& uri, size_t byte_length) {
        json["buffers"] = {{{"uri", uri}, {"byteLength", byte_length}}};
    }

    // The .gltf text with the buffer embedded as a data URI.
    std::string embedded_text() {
        if (!bin.empty())
            set_buffer_uri("data:application/octet-stream;base64," + base64(bin), bin.size());
        return json.dump();
    }
    // Writes path (a .gltf) with its buffer embedded.
    void write_embedded(const std::filesystem::path& path) { write_text(path, embedded_text()); }
    // Writes path (a .gltf) and its buffer beside it as `bin_name`.
    void write_with_bin(const std::filesystem::path& path, const std::string& bin_name) {
        set_buffer_uri(bin_name, bin.size());
        write_text(path, json.dump());
        write_bytes(path.parent_path() / bin_name, bin.data(), bin.size());
    }
    // A GLB: header, JSON chunk (space-padded), BIN chunk (zero-padded).
    std::vector<uint8_t> glb_bytes() {
        nlohmann::json j = json;
        if (!bin.empty()) j["buffers"] = {{{"byteLength", bin.size()}}};
        std::string text = j.dump();
        while (text.size() % 4) text += ' ';
        std::vector<uint8_t> body = bin;
        while (body.size() % 4) body.push_back(0);
        std::vector<uint8_t> out;
        auto u32 = [&](uint32_t v) {
            for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
        };
        for (char c : std::string("glTF")) out.push_back(static_cast<uint8_t>(c));
        u32(2);
        u32(static_cast<uint32_t>(12 + 8 + text.size() + (body.empty() ? 0 : 8 + body.size())));
        u32(static_cast<uint32_t>(text.size()));
        u32(0x4E4F534A);
        for (char c : text) out.push_back(static_cast<uint8_t>(c));
        if (!body.empty()) {
            u32(static_cast<uint32_t>(body.size()));
            u32(0x004E4942);
            for (uint8_t byte : body) out.push_back(byte);
        }
        return out;
    }
    void write_glb(const std::filesystem::path& path) {
        std::vector<uint8_t> bytes = glb_bytes();
        write_bytes(path, bytes.data(), bytes.size());
    }
};

// The triangle (0,0,0), (1,0,0), (0,1,0), counter-clockwise seen from +z.
inline const std::vector<float> kTrianglePositions = {0, 0, 0, 1, 0, 0, 0, 1, 0};

// A fresh folder per test under the system's temp dir.
inline std::filesystem::path test_folder(const std::string& name) {
    std::filesystem::path dir = std::filesystem::temp_directory_path() / ("raster_gltf_" + std::to_string(getpid()) + "_" + name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

}  // namespace raster::test
