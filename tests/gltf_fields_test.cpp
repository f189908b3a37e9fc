// The raw-JSON checks (scenes/gltf_validate.*): every index and every byte
// offset / length / stride / count field is a non-negative JSON integer in
// range, or the load fails naming the JSON path and what it found. tinygltf
// alone reads -12, 6456.0, "6456" or 2^64 there as 0 or as "absent". Also the
// extensions a file requires or uses.
#include <sys/wait.h>

#include <fstream>
#include <iterator>

#include <gtest/gtest.h>

#include "gltf_builder.h"
#include "scenes/gltf.h"

namespace raster {
namespace {

using test::GltfBuilder;
using nlohmann::json;
namespace fs = std::filesystem;

// One file that uses every checked field, and loads: an indexed triangle
// with a sparse POSITION accessor, a textured material whose image lives in
// a buffer view (not a decodable one: a warning), a sampler, a child node
// with a camera, a skin.
GltfBuilder full_model() {
    GltfBuilder b;
    int positions = b.add_view(test::kTrianglePositions);
    int indices = b.add_view(std::vector<uint16_t>{0, 1, 2, 0});
    int uvs = b.add_view(std::vector<float>{0, 0, 1, 0, 0, 1});
    int sparse_indices = b.add_view(std::vector<uint32_t>{2});
    int sparse_values = b.add_view(std::vector<float>{0, 1, 0});
    int image = b.add_view(std::vector<uint8_t>{'n', 'o', 't', ' ', 'p', 'n', 'g', '!'});
    int pos = b.add_accessor(positions, 0, test::kFloat, 3, "VEC3");
    b.json["accessors"][pos]["sparse"] = {{"count", 1},
                                          {"indices", {{"bufferView", sparse_indices}, {"byteOffset", 0}, {"componentType", test::kUInt}}},
                                          {"values", {{"bufferView", sparse_values}, {"byteOffset", 0}}}};
    int idx = b.add_accessor(indices, 0, test::kUShort, 3, "SCALAR");
    int uv = b.add_accessor(uvs, 0, test::kFloat, 3, "VEC2");
    b.json["images"] = {{{"bufferView", image}, {"mimeType", "image/png"}}};
    b.json["samplers"] = {{{"magFilter", 9729}, {"wrapS", 10497}}};
    b.json["textures"] = {{{"source", 0}, {"sampler", 0}}};
    b.json["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}, {"texCoord", 0}}}}}}};
    b.json["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}}}};
    b.add_mesh_node({{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}}}, {"indices", idx}, {"material", 0}},
                    {{"children", {1}}, {"skin", 0}});
    b.add_node({{"camera", 0}}, false);
    b.json["skins"] = {{{"joints", {1}}}};
    return b;
}

// The text of `b` with the value at JSON pointer `pointer` replaced by the
// raw JSON token `token` (so that 18446744073709551616 or 6456.0 reach the
// loader exactly as written).
std::string text_with(GltfBuilder b, const std::string& pointer, const std::string& token) {
    const std::string placeholder = "@@token@@";
    b.embedded_text();  // writes buffers[0] (the data URI) into b.json
    b.json[json::json_pointer(pointer)] = placeholder;
    std::string text = b.json.dump();
    text.replace(text.find("\"" + placeholder + "\""), placeholder.size() + 2, token);
    return text;
}

std::string error_for_text(const std::string& text, const std::string& test) {
    fs::path path = test::test_folder(test) / "scene.gltf";
    test::write_text(path, text);
    try {
        read_gltf_file(path.string(), {});
    } catch (const SceneError& e) {
        return e.what();
    }
    return "(loaded)";
}

void expect_contains(const std::string& message, const std::string& phrase) {
    EXPECT_NE(message.find(phrase), std::string::npos) << "expected '" << phrase << "' in: " << message;
}

TEST(GltfFields, TheFullModelLoads) {
    GltfBuilder b = full_model();
    fs::path path = test::test_folder("full") / "scene.gltf";
    b.write_embedded(path);
    GltfLoad loaded = read_gltf_file(path.string(), {});
    ASSERT_EQ(loaded.scene.triangle_count(), 1u);
    EXPECT_EQ(loaded.camera_nodes, 1);
}

// Tokens that are not non-negative JSON integers, and how the message quotes them.
struct Bad {
    const char* token;
    const char* quoted;
};
const Bad kNotNaturals[] = {
    {"-12", "-12"},
    {"-1", "-1"},
    {"6456.0", "6456.0"},
    {"2.0", "2.0"},
    {"1e2", "100.0"},
    {"\"6456\"", "\"6456\""},
    {"18446744073709551616", "1.8446744073709552e+19"},  // 2^64: JSON parses it as a float
    {"-9223372036854775809", "-9.223372036854776e+18"},
    {"null", "null"},
    {"true", "true"},
    {"[0]", "an array"},
    {"{}", "an object"},
};

struct Field {
    const char* pointer;  // in full_model()
    const char* path;     // as the message names it
};
// Byte offsets, lengths, strides and counts.
const Field kSizeFields[] = {
    {"/bufferViews/0/byteOffset", "bufferViews[0].byteOffset"},
    {"/bufferViews/0/byteLength", "bufferViews[0].byteLength"},
    {"/bufferViews/0/byteStride", "bufferViews[0].byteStride"},
    {"/accessors/0/byteOffset", "accessors[0].byteOffset"},
    {"/accessors/1/byteOffset", "accessors[1].byteOffset"},
    {"/accessors/0/count", "accessors[0].count"},
    {"/accessors/0/sparse/count", "accessors[0].sparse.count"},
    {"/accessors/0/sparse/indices/byteOffset", "accessors[0].sparse.indices.byteOffset"},
    {"/accessors/0/sparse/values/byteOffset", "accessors[0].sparse.values.byteOffset"},
    {"/buffers/0/byteLength", "buffers[0].byteLength"},
    {"/materials/0/pbrMetallicRoughness/baseColorTexture/texCoord",
     "materials[0].pbrMetallicRoughness.baseColorTexture.texCoord"},
};
// Indices, with the array they point into.
struct IndexField {
    Field field;
    const char* target;
};
const IndexField kIndexFields[] = {
    {{"/scene", "scene"}, "scenes"},
    {{"/scenes/0/nodes/0", "scenes[0].nodes[0]"}, "nodes"},
    {{"/nodes/0/mesh", "nodes[0].mesh"}, "meshes"},
    {{"/nodes/0/children/0", "nodes[0].children[0]"}, "nodes"},
    {{"/nodes/0/skin", "nodes[0].skin"}, "skins"},
    {{"/nodes/1/camera", "nodes[1].camera"}, "cameras"},
    {{"/meshes/0/primitives/0/indices", "meshes[0].primitives[0].indices"}, "accessors"},
    {{"/meshes/0/primitives/0/material", "meshes[0].primitives[0].material"}, "materials"},
    {{"/meshes/0/primitives/0/attributes/POSITION", "meshes[0].primitives[0].attributes.POSITION"}, "accessors"},
    {{"/meshes/0/primitives/0/attributes/TEXCOORD_0", "meshes[0].primitives[0].attributes.TEXCOORD_0"}, "accessors"},
    {{"/accessors/0/bufferView", "accessors[0].bufferView"}, "bufferViews"},
    {{"/accessors/0/sparse/indices/bufferView", "accessors[0].sparse.indices.bufferView"}, "bufferViews"},
    {{"/accessors/0/sparse/values/bufferView", "accessors[0].sparse.values.bufferView"}, "bufferViews"},
    {{"/bufferViews/0/buffer", "bufferViews[0].buffer"}, "buffers"},
    {{"/images/0/bufferView", "images[0].bufferView"}, "bufferViews"},
    {{"/textures/0/source", "textures[0].source"}, "images"},
    {{"/textures/0/sampler", "textures[0].sampler"}, "samplers"},
    {{"/materials/0/pbrMetallicRoughness/baseColorTexture/index",
      "materials[0].pbrMetallicRoughness.baseColorTexture.index"}, "textures"},
    {{"/skins/0/joints/0", "skins[0].joints[0]"}, "nodes"},
};

void expect_rejected(const Field& field, const Bad& bad) {
    SCOPED_TRACE(std::string(field.pointer) + " = " + bad.token);
    std::string message = error_for_text(text_with(full_model(), field.pointer, bad.token), "field");
    expect_contains(message, std::string(field.path) + ": expected a non-negative integer, got " + bad.quoted);
    EXPECT_EQ(message.find('\n'), std::string::npos);
}

TEST(GltfFields, SizeFieldsMustBeNonNegativeIntegers) {
    for (const Field& field : kSizeFields)
        for (const Bad& bad : kNotNaturals) expect_rejected(field, bad);
}

TEST(GltfFields, IndicesMustBeNonNegativeIntegers) {
    for (const IndexField& index : kIndexFields)
        for (const Bad& bad : kNotNaturals) expect_rejected(index.field, bad);
}

TEST(GltfFields, IndicesMustNameAnExistingElement) {
    for (const IndexField& index : kIndexFields) {
        SCOPED_TRACE(index.field.pointer);
        std::string message = error_for_text(text_with(full_model(), index.field.pointer, "99"), "index_range");
        expect_contains(message, std::string(index.field.path) + ": " + index.target + "[99] does not exist");
    }
}

TEST(GltfFields, NegativeZeroIsZero) {
    // JSON's -0 is the integer 0: a valid offset.
    std::string message = error_for_text(text_with(full_model(), "/accessors/0/byteOffset", "-0"), "minus_zero");
    EXPECT_EQ(message, "(loaded)");
}

TEST(GltfFields, LargestIntegersAreRangeCheckedNotMisread) {
    // 2^64 - 1 is a JSON integer tinygltf keeps: the accessor check refuses it.
    std::string message = error_for_text(text_with(full_model(), "/accessors/0/byteOffset", "18446744073709551615"), "u64max");
    expect_contains(message, "run past buffer view");
    // Fields tinygltf holds in an int.
    message = error_for_text(text_with(full_model(), "/accessors/0/sparse/count", "2147483648"), "int_max");
    expect_contains(message, "accessors[0].sparse.count: 2147483648 is too large (at most 2147483647)");
    message = error_for_text(text_with(full_model(), "/nodes/0/mesh", "4294967296"), "index_max");
    expect_contains(message, "nodes[0].mesh: 4294967296 is too large");
}

// Float arrays tinygltf would drop without a word (a node's transform read as
// the identity, a colour factor as white) when they hold anything but
// numbers, and booleans it would read as false.
struct NumberArray {
    Field field;
    size_t size;
};
const NumberArray kNumberArrays[] = {
    {{"/nodes/0/translation", "nodes[0].translation"}, 3},
    {{"/nodes/0/rotation", "nodes[0].rotation"}, 4},
    {{"/nodes/0/scale", "nodes[0].scale"}, 3},
    {{"/nodes/1/matrix", "nodes[1].matrix"}, 16},
    {{"/materials/0/pbrMetallicRoughness/baseColorFactor", "materials[0].pbrMetallicRoughness.baseColorFactor"}, 4},
    {{"/materials/0/emissiveFactor", "materials[0].emissiveFactor"}, 3},
    {{"/materials/0/extensions/KHR_materials_pbrSpecularGlossiness/diffuseFactor",
      "materials[0].extensions.KHR_materials_pbrSpecularGlossiness.diffuseFactor"}, 4},
};

// `size` numbers (a valid rotation too), with `first` as the first.
std::string numbers(size_t size, const std::string& first) {
    std::string text = "[" + first;
    for (size_t i = 1; i < size; ++i) text += i + 1 == size ? ",1" : ",0";
    return text + "]";
}

TEST(GltfFields, NumberArraysMustHoldTheirNumbers) {
    for (const NumberArray& a : kNumberArrays) {
        SCOPED_TRACE(a.field.pointer);
        const std::string path = a.field.path;
        EXPECT_EQ(error_for_text(text_with(full_model(), a.field.pointer, numbers(a.size, "1")), "numbers"), "(loaded)");
        const std::string expected = "an array of " + std::to_string(a.size) + " numbers";
        for (const char* token : {"5", "\"x\"", "null", "{}"})
            expect_contains(error_for_text(text_with(full_model(), a.field.pointer, token), "numbers"),
                            path + ": expected " + expected + ", got ");
        expect_contains(error_for_text(text_with(full_model(), a.field.pointer, numbers(a.size + 1, "1")), "numbers"),
                        path + ": expected " + expected + ", got " + std::to_string(a.size + 1));
        for (const char* token : {"\"1\"", "null", "true", "[1]"})
            expect_contains(error_for_text(text_with(full_model(), a.field.pointer, numbers(a.size, token)), "numbers"),
                            path + "[0]: expected a number, got ");
    }
}

TEST(GltfFields, BaseColorFactorIsInZeroOne) {
    // A negative factor would draw the material black, with exit code 0.
    const char* pointer = "/materials/0/pbrMetallicRoughness/baseColorFactor";
    for (const char* token : {"-0.5", "1.5", "1e30"})
        expect_contains(error_for_text(text_with(full_model(), pointer, numbers(4, token)), "factor"),
                        "baseColorFactor[0]: expected a number in [0.0, 1.0], got ");
    EXPECT_EQ(error_for_text(text_with(full_model(), pointer, numbers(4, "0")), "factor"), "(loaded)");
}

TEST(GltfFields, EmissiveAndDiffuseFactorsAreInZeroOne) {
    // A negative emissiveFactor darkened the material, 1e39 became an
    // infinite float (NaN on a black texel), with exit code 0.
    const std::pair<const char*, size_t> factors[] = {
        {"/materials/0/emissiveFactor", 3}, {"/materials/0/extensions/KHR_materials_pbrSpecularGlossiness/diffuseFactor", 4}};
    for (const auto& [pointer, size] : factors) {
        SCOPED_TRACE(pointer);
        for (const char* token : {"-1", "1.0000001", "1e39"})
            expect_contains(error_for_text(text_with(full_model(), pointer, numbers(size, token)), "factor"),
                            "Factor[0]: expected a number in [0.0, 1.0], got ");
        EXPECT_EQ(error_for_text(text_with(full_model(), pointer, numbers(size, "0.5")), "factor"), "(loaded)");
    }
}

TEST(GltfFields, AlphaModeAndCutoffAreGltfsValues) {
    // tinygltf drew an unknown alphaMode ("mask", "FOO", 5) opaque and read a
    // string cutoff as 0.5, without a word.
    for (const char* token : {"\"mask\"", "\"FOO\"", "5", "null"})
        expect_contains(error_for_text(text_with(full_model(), "/materials/0/alphaMode", token), "alpha"),
                        "materials[0].alphaMode: expected \"OPAQUE\", \"MASK\" or \"BLEND\", got ");
    for (const char* token : {"\"OPAQUE\"", "\"MASK\"", "\"BLEND\""})
        EXPECT_EQ(error_for_text(text_with(full_model(), "/materials/0/alphaMode", token), "alpha"), "(loaded)");
    for (const char* token : {"-0.5", "\"0.3\"", "null", "[0.5]"})
        expect_contains(error_for_text(text_with(full_model(), "/materials/0/alphaCutoff", token), "alpha"),
                        "materials[0].alphaCutoff: expected a non-negative number, got ");
    for (const char* token : {"0", "0.3", "1e39"})
        EXPECT_EQ(error_for_text(text_with(full_model(), "/materials/0/alphaCutoff", token), "alpha"), "(loaded)");
}

TEST(GltfFields, SamplerEnumsAreGltfsValues) {
    // Any other value was read as the default (repeat, bilinear) without a word.
    for (const char* pointer : {"/samplers/0/magFilter", "/samplers/0/minFilter", "/samplers/0/wrapS", "/samplers/0/wrapT"}) {
        SCOPED_TRACE(pointer);
        expect_contains(error_for_text(text_with(full_model(), pointer, "12345"), "enum"),
                        "12345 is not one of glTF's values");
        expect_contains(error_for_text(text_with(full_model(), pointer, "9728.0"), "enum"), "expected a non-negative integer");
    }
    for (const char* wrap : {"33071", "33648", "10497"})
        EXPECT_EQ(error_for_text(text_with(full_model(), "/samplers/0/wrapT", wrap), "enum"), "(loaded)");
    EXPECT_EQ(error_for_text(text_with(full_model(), "/samplers/0/minFilter", "9987"), "enum"), "(loaded)");
}

TEST(GltfFields, NormalizedIsABoolean) {
    // tinygltf reads "true", 1 or null as false: 8-bit colours 255 times too bright.
    for (const char* token : {"\"true\"", "1", "null"})
        expect_contains(error_for_text(text_with(full_model(), "/accessors/2/normalized", token), "normalized"),
                        std::string("accessors[2].normalized: expected true or false, got ") + token);
    EXPECT_EQ(error_for_text(text_with(full_model(), "/accessors/2/normalized", "false"), "normalized"), "(loaded)");
}

TEST(GltfFields, ByteStrideFollowsGltf) {
    for (const char* stride : {"0", "2", "13", "256"}) {
        SCOPED_TRACE(stride);
        std::string message = error_for_text(text_with(full_model(), "/bufferViews/0/byteStride", stride), "stride");
        expect_contains(message, std::string("bufferViews[0].byteStride: ") + stride + " is not a multiple of 4 in [4, 252]");
    }
}

TEST(GltfFields, RequiredFieldsMustBeThere) {
    const Field required[] = {
        {"/accessors/0/count", "accessors[0].count"},
        {"/accessors/0/componentType", "accessors[0].componentType"},
        {"/bufferViews/0/buffer", "bufferViews[0].buffer"},
        {"/bufferViews/0/byteLength", "bufferViews[0].byteLength"},
        {"/accessors/0/sparse/indices/bufferView", "accessors[0].sparse.indices.bufferView"},
        {"/materials/0/pbrMetallicRoughness/baseColorTexture/index",
         "materials[0].pbrMetallicRoughness.baseColorTexture.index"},
        {"/meshes/0/primitives/0/attributes", "meshes[0].primitives[0].attributes"},
        {"/skins/0/joints", "skins[0].joints"},
    };
    for (const Field& field : required) {
        SCOPED_TRACE(field.pointer);
        GltfBuilder b = full_model();
        json::json_pointer pointer(field.pointer);
        b.json[pointer.parent_pointer()].erase(pointer.back());
        std::string message = error_for_text(b.embedded_text(), "required");
        expect_contains(message, std::string(field.path) + ": missing (required)");
    }
}

TEST(GltfFields, ContainersMustHaveTheirShape) {
    std::string message = error_for_text(text_with(full_model(), "/nodes/0/children", "1"), "children");
    expect_contains(message, "nodes[0].children: expected an array of indices, got 1");
    message = error_for_text(text_with(full_model(), "/accessors", "{}"), "accessors");
    expect_contains(message, "accessors: expected an array, got an object");
    message = error_for_text(text_with(full_model(), "/meshes/0/primitives/0", "7"), "primitive");
    expect_contains(message, "meshes[0].primitives[0]: expected an object, got 7");
    GltfBuilder b = full_model();
    b.json["images"][0]["uri"] = "tex.png";
    expect_contains(error_for_text(b.embedded_text(), "image_both"), "images[0]: has both a uri and a bufferView");
}

TEST(GltfFields, ExtrasAreNotChecked) {
    GltfBuilder b = full_model();
    b.json["materials"][0]["extras"] = {{"fakeTexture", {{"index", -1}}}};
    b.json["nodes"][0]["extras"] = {{"mesh", -1}};
    EXPECT_EQ(error_for_text(b.embedded_text(), "extras"), "(loaded)");
}

TEST(GltfFields, TinygltfsOwnRefusalsSaySoOnOneLine) {
    // Not one of our checks: tinygltf's message, with the loader's context.
    std::string message = error_for_text(text_with(full_model(), "/accessors/0/type", "\"VEC5\""), "tinygltf_own");
    expect_contains(message, "tinygltf could not read the file: ");
    expect_contains(message, "VEC5");
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

// ---------------------------------------------------------------------------
// Extensions.

TEST(GltfExtensions, RequiredButNotImplementedIsAnError) {
    for (const char* name : {"EXT_made_up_for_tests", "KHR_draco_mesh_compression", "EXT_meshopt_compression"}) {
        SCOPED_TRACE(name);
        GltfBuilder b = full_model();
        b.json["extensionsUsed"] = json::array({name});
        b.json["extensionsRequired"] = json::array({name});
        expect_contains(error_for_text(b.embedded_text(), "required_ext"),
                        std::string("requires extension ") + name + ", which this loader does not implement");
    }
}

TEST(GltfExtensions, UsedButIgnoredIsOneWarningEach) {
    GltfBuilder b = full_model();
    b.json["extensionsUsed"] = json::array({"EXT_made_up_for_tests", "EXT_other_for_tests", "EXT_made_up_for_tests"});
    fs::path path = test::test_folder("used_ext") / "scene.gltf";
    b.write_embedded(path);
    GltfLoad loaded = read_gltf_file(path.string(), {});
    EXPECT_EQ(loaded.scene.triangle_count(), 1u);
    int made_up = 0, other = 0;
    for (const std::string& w : loaded.warnings) {
        made_up += w.find("uses extension EXT_made_up_for_tests, which this loader ignores") != std::string::npos;
        other += w.find("uses extension EXT_other_for_tests, which this loader ignores") != std::string::npos;
    }
    EXPECT_EQ(made_up, 1);
    EXPECT_EQ(other, 1);
}

TEST(GltfExtensions, ListsMustBeArraysOfNames) {
    expect_contains(error_for_text(text_with(full_model(), "/extensionsUsed", "\"KHR_x\""), "used_string"),
                    "extensionsUsed: expected an array of extension names, got \"KHR_x\"");
    expect_contains(error_for_text(text_with(full_model(), "/extensionsRequired", "[3]"), "required_number"),
                    "extensionsRequired[0]: expected an extension name, got 3");
}

// ---------------------------------------------------------------------------
// `raster render`: exit 2 and that one line.

struct CliRun {
    int status = -1;
    std::string err;
};
CliRun render_text(const std::string& text, const std::string& test) {
    fs::path dir = test::test_folder(test);
    test::write_text(dir / "scene.gltf", text);
    std::string command = std::string(RASTER_BIN) + " render --scene '" + (dir / "scene.gltf").string() +
                          "' --out '" + (dir / "out.png").string() + "' 2> '" + (dir / "err.txt").string() + "' > /dev/null";
    int raw = std::system(command.c_str());
    CliRun run;
    run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    std::ifstream in(dir / "err.txt");
    run.err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return run;
}

TEST(GltfFieldsCli, MalformedFieldExits2WithItsPath) {
    CliRun run = render_text(text_with(full_model(), "/accessors/0/byteOffset", "6456.0"), "cli_field");
    EXPECT_EQ(run.status, 2);
    EXPECT_EQ(run.err.find('\n'), run.err.size() - 1) << "not one line: " << run.err;
    expect_contains(run.err, "scene.gltf: accessors[0].byteOffset: expected a non-negative integer, got 6456.0");
    run = render_text(text_with(full_model(), "/meshes/0/primitives/0/indices", "-1"), "cli_indices");
    EXPECT_EQ(run.status, 2);
    expect_contains(run.err, "meshes[0].primitives[0].indices: expected a non-negative integer, got -1");
}

TEST(GltfFieldsCli, RequiredExtensionExits2UsedOneWarns) {
    GltfBuilder b = full_model();
    b.json["extensionsRequired"] = json::array({"EXT_made_up_for_tests"});
    CliRun run = render_text(b.embedded_text(), "cli_required");
    EXPECT_EQ(run.status, 2);
    EXPECT_EQ(run.err.find('\n'), run.err.size() - 1) << "not one line: " << run.err;
    expect_contains(run.err, "requires extension EXT_made_up_for_tests");
    b.json.erase("extensionsRequired");
    b.json["extensionsUsed"] = json::array({"EXT_made_up_for_tests"});
    run = render_text(b.embedded_text(), "cli_used");
    EXPECT_EQ(run.status, 0);
    expect_contains(run.err, "raster: warning: ");
    expect_contains(run.err, "uses extension EXT_made_up_for_tests, which this loader ignores");
}

}  // namespace
}  // namespace raster
