#include "scenes/gltf_validate.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <set>

#include <nlohmann/json.hpp>

namespace raster::gltf {

namespace {

using json = nlohmann::json;

// ---------------------------------------------------------------------------
// The extensions the loader implements: the ONE table. A required extension
// missing here is an error; a used one missing here gets a warning that it
// is ignored. Add a line when an extension gets implemented (and its
// texture infos are then validated too, see check_material).
const std::set<std::string, std::less<>> kImplementedExtensions = {
    "KHR_materials_emissive_strength",      // emissiveStrength scales the emission (SPEC)
    "KHR_materials_pbrSpecularGlossiness",  // diffuse colour/texture as the base colour (SPEC)
    "KHR_texture_transform",                // offset, rotation, scale, texCoord override
};

// ---------------------------------------------------------------------------
// Messages.

std::string member(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }
std::string element(const std::string& path, size_t i) { return path + "[" + std::to_string(i) + "]"; }

// A JSON value as the message quotes it (ASCII only: the dump escapes the rest).
std::string describe(const json& value) {
    if (value.is_object()) return "an object";
    if (value.is_array()) return "an array";
    std::string text = value.dump(-1, ' ', true, json::error_handler_t::replace);
    if (text.size() > 40) text = text.substr(0, 37) + "...";
    return text;
}

[[noreturn]] void wrong(const std::string& path, const std::string& expected, const json& got) {
    fail(path + ": expected " + expected + ", got " + describe(got));
}

// ---------------------------------------------------------------------------
// Fields.

// The member `key` of `object`, or nullptr when absent (an error if required).
const json* find(const json& object, const char* key, const std::string& path, bool required) {
    auto it = object.find(key);
    if (it != object.end()) return &*it;
    if (required) fail(member(path, key) + ": missing (required)");
    return nullptr;
}

// A non-negative JSON integer no larger than `max`. JSON parses >= 2^64 as a
// float, so "fits 64 bits" is "parsed as an integer"; -0 is 0.
uint64_t natural(const json& value, const std::string& path, uint64_t max) {
    uint64_t n = 0;
    if (value.is_number_unsigned()) n = value.get<uint64_t>();
    else if (!value.is_number_integer() || value.get<int64_t>() != 0) wrong(path, "a non-negative integer", value);
    if (n > max) fail(path + ": " + std::to_string(n) + " is too large (at most " + std::to_string(max) + ")");
    return n;
}

// Byte offsets, lengths and counts (tinygltf holds them in size_t).
void size_field(const json& object, const char* key, const std::string& path, bool required = false) {
    if (const json* v = find(object, key, path, required)) natural(*v, member(path, key), UINT64_MAX);
}
// Fields tinygltf holds in an int (sparse counts and offsets, texCoord, enums).
void int_field(const json& object, const char* key, const std::string& path, bool required = false) {
    if (const json* v = find(object, key, path, required)) natural(*v, member(path, key), INT_MAX);
}

// tinygltf drops a float array holding anything but numbers (or of another
// type) without a word: a node's transform becomes the identity, a colour
// factor white. Here each is an error; `size` numbers, each in [lo, hi].
void number_array(const json& object, const char* key, const std::string& path, size_t size,
                  double lo = -HUGE_VAL, double hi = HUGE_VAL) {
    const json* v = find(object, key, path, false);
    if (!v) return;
    const std::string at = member(path, key);
    const std::string expected = "an array of " + std::to_string(size) + " numbers";
    if (!v->is_array()) wrong(at, expected, *v);
    if (v->size() != size) fail(at + ": expected " + expected + ", got " + std::to_string(v->size()));
    for (size_t i = 0; i < size; ++i) {
        const json& n = (*v)[i];
        if (!n.is_number()) wrong(element(at, i), "a number", n);
        if (!(n.get<double>() >= lo && n.get<double>() <= hi))
            wrong(element(at, i), "a number in [" + describe(lo) + ", " + describe(hi) + "]", n);
    }
}

// A number >= 0 (tinygltf keeps the default for a string, without a word).
void non_negative_number(const json& object, const char* key, const std::string& path) {
    const json* v = find(object, key, path, false);
    if (v && !(v->is_number() && v->get<double>() >= 0.0)) wrong(member(path, key), "a non-negative number", *v);
}

// One of glTF's values for an enum; the loader would read any other (a
// typo'd wrap mode, say) as the default without a word.
void enum_field(const json& object, const char* key, const std::string& path, std::initializer_list<int> allowed) {
    const json* v = find(object, key, path, false);
    if (!v) return;
    const uint64_t n = natural(*v, member(path, key), INT_MAX);
    if (std::find(allowed.begin(), allowed.end(), static_cast<int>(n)) != allowed.end()) return;
    std::string names;
    for (int a : allowed) names += (names.empty() ? "" : ", ") + std::to_string(a);
    fail(member(path, key) + ": " + std::to_string(n) + " is not one of glTF's values (" + names + ")");
}

// tinygltf reads anything but true/false as false (an unnormalized accessor).
void bool_field(const json& object, const char* key, const std::string& path) {
    if (const json* v = find(object, key, path, false); v && !v->is_boolean()) wrong(member(path, key), "true or false", *v);
}

class Checker {
public:
    explicit Checker(const json& root) : root_(root) {}
    void check();

private:
    // Elements of the top-level array `name` (0 if absent).
    size_t count(const char* name) const {
        auto it = root_.find(name);
        return it != root_.end() && it->is_array() ? it->size() : 0;
    }
    void index(const json& value, const std::string& path, const char* target, size_t size) const {
        uint64_t i = natural(value, path, INT_MAX);
        if (i >= size)
            fail(path + ": " + target + "[" + std::to_string(i) + "] does not exist (the file has " +
                 std::to_string(size) + ")");
    }
    void index_field(const json& object, const char* key, const std::string& path, const char* target,
                     bool required = false) const {
        if (const json* v = find(object, key, path, required)) index(*v, member(path, key), target, count(target));
    }
    void index_array(const json& object, const char* key, const std::string& path, const char* target,
                     bool required = false) const {
        const json* v = find(object, key, path, required);
        if (!v) return;
        if (!v->is_array()) wrong(member(path, key), "an array of indices", *v);
        for (size_t i = 0; i < v->size(); ++i) index((*v)[i], element(member(path, key), i), target, count(target));
    }
    // Calls check(element, path) for each object of the array `key`.
    template <typename Check>
    void each_object(const json& parent, const char* key, const std::string& path, Check check,
                     bool required = false) const {
        const json* v = find(parent, key, path, required);
        if (!v) return;
        const std::string at = member(path, key);
        if (!v->is_array()) wrong(at, "an array", *v);
        for (size_t i = 0; i < v->size(); ++i) {
            if (!(*v)[i].is_object()) wrong(element(at, i), "an object", (*v)[i]);
            check((*v)[i], element(at, i));
        }
    }
    const json& object_field(const json& parent, const char* key, const std::string& path) const {
        const json* v = find(parent, key, path, true);
        if (!v->is_object()) wrong(member(path, key), "an object", *v);
        return *v;
    }

    void check_node(const json& node, const std::string& path) const;
    void check_primitive(const json& primitive, const std::string& path) const;
    void check_accessor(const json& accessor, const std::string& path) const;
    void check_sparse(const json& sparse, const std::string& path) const;
    void check_buffer_view(const json& view, const std::string& path) const;
    void check_image(const json& image, const std::string& path) const;
    void check_material(const json& object, const std::string& path) const;
    void check_texture_info(const json& info, const std::string& path) const;
    void check_material_values(const json& material, const std::string& path) const;
    void check_animation(const json& animation, const std::string& path) const;

    const json& root_;
};

// The arrays of objects at the top level, shape-checked before any index
// into them is (an index into a malformed array would be misreported).
constexpr const char* kTopLevelArrays[] = {"accessors", "animations", "buffers", "bufferViews", "cameras",
                                           "images", "materials", "meshes", "nodes", "samplers",
                                           "scenes", "skins", "textures"};

void Checker::check() {
    for (const char* name : kTopLevelArrays) each_object(root_, name, "", [](const json&, const std::string&) {});
    index_field(root_, "scene", "", "scenes");
    each_object(root_, "scenes", "", [&](const json& s, const std::string& at) { index_array(s, "nodes", at, "nodes"); });
    each_object(root_, "nodes", "", [&](const json& n, const std::string& at) { check_node(n, at); });
    each_object(root_, "meshes", "", [&](const json& mesh, const std::string& at) {
        each_object(mesh, "primitives", at, [&](const json& p, const std::string& pat) { check_primitive(p, pat); }, true);
    });
    each_object(root_, "accessors", "", [&](const json& a, const std::string& at) { check_accessor(a, at); });
    each_object(root_, "bufferViews", "", [&](const json& v, const std::string& at) { check_buffer_view(v, at); });
    each_object(root_, "buffers", "", [&](const json& b, const std::string& at) { size_field(b, "byteLength", at, true); });
    each_object(root_, "images", "", [&](const json& i, const std::string& at) { check_image(i, at); });
    each_object(root_, "textures", "", [&](const json& t, const std::string& at) {
        index_field(t, "source", at, "images");
        index_field(t, "sampler", at, "samplers");
    });
    each_object(root_, "samplers", "", [&](const json& s, const std::string& at) {
        enum_field(s, "magFilter", at, {9728, 9729});
        enum_field(s, "minFilter", at, {9728, 9729, 9984, 9985, 9986, 9987});
        enum_field(s, "wrapS", at, {33071, 33648, 10497});
        enum_field(s, "wrapT", at, {33071, 33648, 10497});
    });
    each_object(root_, "materials", "", [&](const json& m, const std::string& at) {
        check_material_values(m, at);
        check_material(m, at);
    });
    each_object(root_, "skins", "", [&](const json& s, const std::string& at) {
        index_field(s, "inverseBindMatrices", at, "accessors");
        index_field(s, "skeleton", at, "nodes");
        index_array(s, "joints", at, "nodes", true);
    });
    each_object(root_, "animations", "", [&](const json& a, const std::string& at) { check_animation(a, at); });
}

void Checker::check_node(const json& node, const std::string& path) const {
    index_field(node, "mesh", path, "meshes");
    index_field(node, "camera", path, "cameras");
    index_field(node, "skin", path, "skins");
    index_array(node, "children", path, "nodes");
    number_array(node, "matrix", path, 16);
    number_array(node, "translation", path, 3);
    number_array(node, "rotation", path, 4);
    number_array(node, "scale", path, 3);
}

void Checker::check_primitive(const json& primitive, const std::string& path) const {
    const json& attributes = object_field(primitive, "attributes", path);
    for (auto it = attributes.begin(); it != attributes.end(); ++it)
        index(it.value(), member(member(path, "attributes"), it.key()), "accessors", count("accessors"));
    index_field(primitive, "indices", path, "accessors");
    index_field(primitive, "material", path, "materials");
    int_field(primitive, "mode", path);
    each_object(primitive, "targets", path, [&](const json& target, const std::string& at) {
        for (auto it = target.begin(); it != target.end(); ++it)
            index(it.value(), member(at, it.key()), "accessors", count("accessors"));
    });
}

void Checker::check_accessor(const json& accessor, const std::string& path) const {
    index_field(accessor, "bufferView", path, "bufferViews");
    size_field(accessor, "byteOffset", path);
    int_field(accessor, "componentType", path, true);
    bool_field(accessor, "normalized", path);
    size_field(accessor, "count", path, true);
    if (find(accessor, "sparse", path, false)) check_sparse(object_field(accessor, "sparse", path), member(path, "sparse"));
}

void Checker::check_sparse(const json& sparse, const std::string& path) const {
    int_field(sparse, "count", path, true);
    const json& indices = object_field(sparse, "indices", path);
    index_field(indices, "bufferView", member(path, "indices"), "bufferViews", true);
    int_field(indices, "byteOffset", member(path, "indices"));
    int_field(indices, "componentType", member(path, "indices"), true);
    const json& values = object_field(sparse, "values", path);
    index_field(values, "bufferView", member(path, "values"), "bufferViews", true);
    int_field(values, "byteOffset", member(path, "values"));
}

void Checker::check_buffer_view(const json& view, const std::string& path) const {
    index_field(view, "buffer", path, "buffers", true);
    size_field(view, "byteOffset", path);
    size_field(view, "byteLength", path, true);
    if (const json* stride = find(view, "byteStride", path, false)) {
        uint64_t s = natural(*stride, member(path, "byteStride"), INT_MAX);
        if (s < 4 || s > 252 || s % 4 != 0)  // glTF 2.0: 4..252, a multiple of 4
            fail(member(path, "byteStride") + ": " + std::to_string(s) + " is not a multiple of 4 in [4, 252]");
    }
    int_field(view, "target", path);
}

void Checker::check_image(const json& image, const std::string& path) const {
    index_field(image, "bufferView", path, "bufferViews");
    const json* uri = find(image, "uri", path, false);
    if (uri && !uri->is_string()) wrong(member(path, "uri"), "a string", *uri);
    if (uri && image.contains("bufferView")) fail(path + ": has both a uri and a bufferView (glTF allows one)");
}

// Materials: every texture info ("...Texture": {"index", "texCoord"}),
// including those of implemented extensions; extras are the author's own.
void Checker::check_material(const json& object, const std::string& path) const {
    auto pbr = object.find("pbrMetallicRoughness");
    if (pbr != object.end() && pbr->is_object())  // glTF: each in [0, 1] (negative would draw black)
        number_array(*pbr, "baseColorFactor", member(path, "pbrMetallicRoughness"), 4, 0.0, 1.0);
    for (auto it = object.begin(); it != object.end(); ++it) {
        const std::string& key = it.key();
        const json& value = it.value();
        if (!value.is_object() || key == "extras") continue;
        const std::string at = member(path, key);
        if (key == "extensions") {
            for (auto ext = value.begin(); ext != value.end(); ++ext)
                if (is_implemented_extension(ext.key()) && ext.value().is_object())
                    check_material(ext.value(), member(at, ext.key()));
        } else if (key.size() > 7 && key.compare(key.size() - 7, 7, "Texture") == 0) {
            check_texture_info(value, at);
        } else {
            check_material(value, at);  // pbrMetallicRoughness, an extension's nested object
        }
    }
}

// The material values glTF bounds that the renderer uses, which tinygltf
// would pass on as they are (a negative emissiveFactor darkens, 1e39 is an
// infinite float) or replace by the default without a word (alphaMode
// "mask" drawn opaque, alphaCutoff "0.3" read as 0.5).
void Checker::check_material_values(const json& material, const std::string& path) const {
    number_array(material, "emissiveFactor", path, 3, 0.0, 1.0);
    non_negative_number(material, "alphaCutoff", path);
    if (const json* mode = find(material, "alphaMode", path, false);
        mode && !(*mode == "OPAQUE" || *mode == "MASK" || *mode == "BLEND"))
        wrong(member(path, "alphaMode"), "\"OPAQUE\", \"MASK\" or \"BLEND\"", *mode);
    auto extensions = material.find("extensions");
    if (extensions == material.end() || !extensions->is_object()) return;
    auto sg = extensions->find("KHR_materials_pbrSpecularGlossiness");
    if (sg != extensions->end() && sg->is_object())
        number_array(*sg, "diffuseFactor", member(member(path, "extensions"), "KHR_materials_pbrSpecularGlossiness"), 4,
                     0.0, 1.0);
}

void Checker::check_texture_info(const json& info, const std::string& path) const {
    index_field(info, "index", path, "textures", true);
    int_field(info, "texCoord", path);
    auto extensions = info.find("extensions");
    if (extensions == info.end() || !extensions->is_object()) return;
    for (auto ext = extensions->begin(); ext != extensions->end(); ++ext)  // KHR_texture_transform's texCoord
        if (is_implemented_extension(ext.key()) && ext.value().is_object())
            int_field(ext.value(), "texCoord", member(member(path, "extensions"), ext.key()));
}

void Checker::check_animation(const json& animation, const std::string& path) const {
    size_t samplers = 0;
    each_object(animation, "samplers", path, [&](const json& s, const std::string& at) {
        index_field(s, "input", at, "accessors", true);
        index_field(s, "output", at, "accessors", true);
        ++samplers;
    }, true);
    each_object(animation, "channels", path, [&](const json& c, const std::string& at) {
        index(*find(c, "sampler", at, true), member(at, "sampler"), "samplers", samplers);
        index_field(object_field(c, "target", at), "node", member(at, "target"), "nodes");
    }, true);
}

// asset.version "2.x": a glTF 1.0 file would otherwise fail in odd ways.
void check_asset(const json& root) {
    auto asset = root.find("asset");
    if (asset == root.end()) fail("not a glTF file: the JSON has no \"asset\" (every glTF file has one)");
    if (!asset->is_object()) wrong("asset", "an object", *asset);
    auto version = asset->find("version");
    if (version == asset->end()) fail("asset.version: missing (required)");
    if (!version->is_string()) wrong("asset.version", "a string", *version);
    const std::string& v = version->get_ref<const std::string&>();
    const bool digits_after = v.size() > 2 && std::all_of(v.begin() + 2, v.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (v.rfind("2.", 0) != 0 || !digits_after)
        fail("asset.version: glTF " + describe(*version) + " is not supported (2.x only)");
}

std::vector<std::string> extension_names(const json& root, const char* key) {
    std::vector<std::string> names;
    auto list = root.find(key);
    if (list == root.end()) return names;
    if (!list->is_array()) wrong(key, "an array of extension names", *list);
    for (size_t i = 0; i < list->size(); ++i) {
        if (!(*list)[i].is_string()) wrong(element(key, i), "an extension name", (*list)[i]);
        names.push_back((*list)[i].get<std::string>());
    }
    return names;
}

void check_extensions(const json& root, std::vector<std::string>& warnings) {
    std::vector<std::string> required = extension_names(root, "extensionsRequired");
    for (const std::string& name : required)
        if (!is_implemented_extension(name)) fail("requires extension " + name + ", which this loader does not implement");
    std::set<std::string> warned;
    for (const std::string& name : extension_names(root, "extensionsUsed"))
        if (!is_implemented_extension(name) && warned.insert(name).second)
            warnings.push_back("uses extension " + name + ", which this loader ignores");
}

}  // namespace

bool is_implemented_extension(std::string_view name) {
    return kImplementedExtensions.find(name) != kImplementedExtensions.end();
}

uint32_t le32(const uint8_t* p) {
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

bool has_glb_magic(const uint8_t* bytes, size_t size) {
    return size >= 4 && std::memcmp(bytes, "glTF", 4) == 0;
}

// tinygltf 2.7 checks the BIN chunk against the length without its 8-byte
// header, so a lying chunk length could make it read past the file.
size_t check_glb(const uint8_t* bytes, size_t size, std::vector<std::string>& warnings) {
    if (size < 12) fail("truncated GLB header (" + std::to_string(size) + " bytes)");
    if (!has_glb_magic(bytes, size)) fail("not a GLB file (bad magic)");
    uint32_t version = le32(bytes + 4), length = le32(bytes + 8);
    if (version != 2) fail("GLB version " + std::to_string(version) + " (expected 2)");
    if (length > size)
        fail("truncated GLB: the header says " + std::to_string(length) + " bytes, the file has " +
             std::to_string(size));
    if (length < 20) fail("GLB length " + std::to_string(length) + " leaves no room for a JSON chunk");
    if (length < size)
        warnings.push_back(std::to_string(size - length) + " bytes after the GLB's end are ignored");
    uint64_t at = 12;
    for (int chunk = 0; at < length; ++chunk) {
        if (length - at < 8) fail("truncated GLB chunk header at byte " + std::to_string(at));
        uint32_t chunk_length = le32(bytes + at), type = le32(bytes + at + 4);
        if (chunk_length > length - at - 8)
            fail("GLB chunk " + std::to_string(chunk) + " length " + std::to_string(chunk_length) +
                 " runs past the file's end");
        if (chunk == 0 && type != 0x4E4F534Au) fail("the first GLB chunk is not JSON");
        if (chunk == 0 && chunk_length == 0) fail("the GLB's JSON chunk is empty");
        if (chunk == 1 && type != 0x004E4942u) fail("the second GLB chunk is not BIN");
        if (chunk <= 1 && chunk_length % 4 != 0)
            fail("GLB chunk " + std::to_string(chunk) + " length " + std::to_string(chunk_length) +
                 " is not a multiple of 4");
        at += 8 + uint64_t(chunk_length);
    }
    return length;
}

void check_json_depth(const char* text, size_t size) {
    int depth = 0;
    bool in_string = false;
    for (size_t i = 0; i < size; ++i) {
        char c = text[i];
        if (in_string) {
            if (c == '\\') ++i;
            else if (c == '"') in_string = false;
        } else if (c == '"') {
            in_string = true;
        } else if (c == '[' || c == '{') {
            if (++depth > kMaxJsonDepth) fail("JSON nested more than " + std::to_string(kMaxJsonDepth) + " levels deep");
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
}

json parse_json(const char* text, size_t size) {
    try {
        return json::parse(text, text + size);
    } catch (const json::exception& e) {
        std::string message = e.what();  // "[json.exception.parse_error.101] parse error at ..."
        if (size_t end = message.find("] "); message.rfind("[json.exception", 0) == 0 && end != std::string::npos)
            message.erase(0, end + 2);
        fail("invalid JSON: " + message);  // may quote the bad bytes: the caller escapes every message
    }
}

void validate_json(const json& root, std::vector<std::string>& warnings) {
    if (!root.is_object()) fail("not a glTF file: the JSON is " + describe(root) + ", not an object");
    check_asset(root);
    check_extensions(root, warnings);
    Checker(root).check();
}

std::vector<ExternalUri> external_uris(const json& root) {
    std::vector<ExternalUri> out;
    for (const char* kind : {"buffers", "images"}) {
        auto list = root.find(kind);
        if (list == root.end() || !list->is_array()) continue;
        for (size_t i = 0; i < list->size(); ++i) {
            const json& item = (*list)[i];
            auto uri = item.find("uri");  // end() for a non-object too
            if (uri == item.end()) continue;
            if (!uri->is_string()) wrong(member(element(kind, i), "uri"), "a string", *uri);
            out.push_back({member(element(kind, i), "uri"), uri->get<std::string>(), kind[0] == 'b'});
        }
    }
    return out;
}

}  // namespace raster::gltf
