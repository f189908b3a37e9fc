// Every class of bad glTF input gets one clean SceneError naming the file and
// the problem (and `raster` exits 2 with one line on stderr).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sys/wait.h>

#include <gtest/gtest.h>

#include "gltf_builder.h"
#include "png_bytes.h"
#include "scenes/gltf.h"

namespace raster {
namespace {

using test::GltfBuilder;
namespace fs = std::filesystem;

// The SceneError's message for loading `path`; fails the test if it loads.
std::string error_for(const fs::path& path) {
    try {
        read_gltf_file(path.string(), {});
    } catch (const SceneError& e) {
        return e.what();
    }
    ADD_FAILURE() << path << " loaded without an error";
    return {};
}

void expect_error(const fs::path& path, const std::string& phrase) {
    std::string message = error_for(path);
    EXPECT_EQ(message.rfind(path.string() + ": ", 0), 0u) << "does not start with the file: " << message;
    EXPECT_NE(message.find(phrase), std::string::npos) << "expected '" << phrase << "' in: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
}

GltfBuilder triangle() {
    GltfBuilder b;
    b.add_mesh_node({{"attributes", {{"POSITION", b.add_floats(test::kTrianglePositions, "VEC3", 3)}}}});
    return b;
}

fs::path write_embedded(GltfBuilder& b, const std::string& test) {
    fs::path path = test::test_folder(test) / "scene.gltf";
    b.write_embedded(path);
    return path;
}

TEST(GltfErrors, MissingFile) { expect_error(test::test_folder("missing") / "nope.gltf", "no such file"); }

TEST(GltfErrors, Directory) {
    fs::path dir = test::test_folder("directory") / "folder.gltf";
    fs::create_directories(dir);
    expect_error(dir, "is a directory");
}

TEST(GltfErrors, EmptyFile) {
    fs::path path = test::test_folder("empty") / "empty.glb";
    test::write_text(path, "");
    expect_error(path, "empty");
}

TEST(GltfErrors, TruncatedJson) {
    GltfBuilder b = triangle();
    std::string text = b.embedded_text();
    fs::path path = test::test_folder("truncated_json") / "scene.gltf";
    test::write_text(path, text.substr(0, text.size() / 2));
    expect_error(path, "");  // tinygltf's parse error, on one line
}

TEST(GltfErrors, InvalidJson) {
    fs::path path = test::test_folder("invalid_json") / "scene.gltf";
    test::write_text(path, "{\"asset\": {\"version\": \"2.0\"},, }");
    expect_error(path, "");
    test::write_text(path, "not json at all");
    expect_error(path, "");
}

TEST(GltfErrors, DeeplyNestedJson) {
    fs::path path = test::test_folder("nested") / "scene.gltf";
    std::string deep = std::string(100000, '[') + std::string(100000, ']');
    test::write_text(path, "{\"asset\": {\"version\": \"2.0\", \"extras\": " + deep + "}}");
    expect_error(path, "nested");
}

// GLB headers and chunks.
fs::path write_glb(std::vector<uint8_t> bytes, const std::string& test) {
    fs::path path = test::test_folder(test) / "scene.glb";
    test::write_bytes(path, bytes.data(), bytes.size());
    return path;
}
void put32(std::vector<uint8_t>& bytes, size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes[at + i] = static_cast<uint8_t>(v >> (8 * i));
}

TEST(GltfErrors, GlbBadMagic) {
    auto bytes = triangle().glb_bytes();
    bytes[3] = 'X';
    expect_error(write_glb(bytes, "glb_magic"), "bad magic");
}

TEST(GltfErrors, GlbBadVersion) {
    auto bytes = triangle().glb_bytes();
    put32(bytes, 4, 1);
    expect_error(write_glb(bytes, "glb_version"), "version 1");
}

TEST(GltfErrors, GlbTruncated) {
    auto bytes = triangle().glb_bytes();
    bytes.resize(bytes.size() - 10);
    expect_error(write_glb(bytes, "glb_truncated"), "truncated GLB");
    bytes.resize(7);
    expect_error(write_glb(bytes, "glb_header"), "truncated GLB header");
}

TEST(GltfErrors, GlbChunkLengthPastTheEnd) {
    auto bytes = triangle().glb_bytes();
    put32(bytes, 12, static_cast<uint32_t>(bytes.size()));  // the JSON chunk claims everything
    expect_error(write_glb(bytes, "glb_json_chunk"), "runs past the file's end");
}

TEST(GltfErrors, GlbBinChunkOvershootingByItsHeader) {
    // tinygltf 2.7 alone would accept a BIN length up to 8 bytes too long and
    // read past the file; the loader checks first.
    auto bytes = triangle().glb_bytes();
    uint32_t json_length = bytes[12] | bytes[13] << 8 | bytes[14] << 16 | uint32_t(bytes[15]) << 24;
    size_t bin_header = 20 + json_length;
    uint32_t bin_length = static_cast<uint32_t>(bytes.size() - bin_header - 8);
    put32(bytes, bin_header, bin_length + 8);
    expect_error(write_glb(bytes, "glb_bin_chunk"), "runs past the file's end");
}

TEST(GltfErrors, MissingBin) {
    GltfBuilder b = triangle();
    fs::path dir = test::test_folder("missing_bin");
    b.write_with_bin(dir / "scene.gltf", "scene.bin");
    fs::remove(dir / "scene.bin");
    expect_error(dir / "scene.gltf", "scene.bin");
}

TEST(GltfErrors, ShortBin) {
    GltfBuilder b = triangle();
    fs::path dir = test::test_folder("short_bin");
    b.write_with_bin(dir / "scene.gltf", "scene.bin");
    fs::resize_file(dir / "scene.bin", b.bin.size() - 4);
    expect_error(dir / "scene.gltf", "mismatch");
}

TEST(GltfErrors, BinEscapingTheFolder) {
    GltfBuilder b = triangle();
    fs::path root = test::test_folder("escape_bin");
    fs::create_directories(root / "inner");
    b.write_with_bin(root / "inner" / "scene.gltf", "../secret.bin");  // the file exists, outside
    ASSERT_TRUE(fs::exists(root / "secret.bin"));
    expect_error(root / "inner" / "scene.gltf", "escapes the scene file's folder");
}

TEST(GltfErrors, ImageEscapingTheFolder) {
    GltfBuilder b = triangle();
    b.json["images"] = {{{"uri", "%2E%2E/%2E%2E/etc/passwd"}}};  // percent-encoded ../../
    expect_error(write_embedded(b, "escape_image"), "escapes the scene file's folder");
}

TEST(GltfErrors, IndexOutOfRange) {
    GltfBuilder b;
    int pos = b.add_floats(test::kTrianglePositions, "VEC3", 3);
    int idx = b.add_accessor(b.add_view(std::vector<uint16_t>{0, 1, 3}), 0, test::kUShort, 3, "SCALAR");
    b.add_mesh_node({{"attributes", {{"POSITION", pos}}}, {"indices", idx}});
    expect_error(write_embedded(b, "index_range"), "index 3 out of range");
}

TEST(GltfErrors, AccessorPastItsBufferView) {
    GltfBuilder b = triangle();
    b.json["accessors"][0]["count"] = 4;  // 48 bytes from a 36-byte view
    expect_error(write_embedded(b, "accessor_past"), "run past buffer view");
    b.json["accessors"][0]["count"] = 3;
    b.json["accessors"][0]["byteOffset"] = 4;
    expect_error(write_embedded(b, "accessor_offset"), "run past buffer view");
}

TEST(GltfErrors, AccessorWithHugeCountOrOffset) {
    GltfBuilder b = triangle();
    b.json["accessors"][0]["count"] = 1ull << 40;  // as many triangles as that: refused up front
    expect_error(write_embedded(b, "accessor_huge_triangles"), "triangles");
    b.json["accessors"][0]["count"] = 3;
    // A colour accessor without a buffer view (zeros) claiming 2^40 elements.
    b.json["accessors"].push_back({{"componentType", test::kFloat}, {"count", 1ull << 40}, {"type", "VEC3"}});
    b.json["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = 1;
    expect_error(write_embedded(b, "accessor_huge"), "claims 1099511627776 elements");
    b.json["meshes"][0]["primitives"][0]["attributes"].erase("COLOR_0");
    b.json["accessors"][0]["count"] = 3;
    b.json["accessors"][0]["byteOffset"] = std::numeric_limits<uint64_t>::max() - 4;
    std::string message = error_for(write_embedded(b, "accessor_wrap"));
    EXPECT_FALSE(message.empty());
}

TEST(GltfErrors, BufferViewPastItsBuffer) {
    GltfBuilder b = triangle();
    b.json["bufferViews"][0]["byteOffset"] = 8;  // 8 + 36 > 36
    expect_error(write_embedded(b, "view_past"), "runs past its buffer");
}

TEST(GltfErrors, StrideSmallerThanElement) {
    GltfBuilder b = triangle();
    b.json["bufferViews"][0]["byteStride"] = 8;
    expect_error(write_embedded(b, "stride"), "smaller than an element");
}

TEST(GltfErrors, SparseIndexOutOfRange) {
    GltfBuilder b;
    int base = b.add_view(test::kTrianglePositions);
    int indices = b.add_view(std::vector<uint32_t>{7});
    int values = b.add_view(std::vector<float>{1, 2, 3});
    int pos = b.add_accessor(base, 0, test::kFloat, 3, "VEC3");
    b.json["accessors"][pos]["sparse"] = {{"count", 1},
                                          {"indices", {{"bufferView", indices}, {"componentType", test::kUInt}}},
                                          {"values", {{"bufferView", values}}}};
    b.add_mesh_node({{"attributes", {{"POSITION", pos}}}});
    expect_error(write_embedded(b, "sparse_range"), "sparse index 7");
}

TEST(GltfErrors, NodeCycle) {
    GltfBuilder b = triangle();
    b.json["nodes"][0]["children"] = {1};
    b.json["nodes"].push_back({{"children", {0}}});
    expect_error(write_embedded(b, "cycle"), "node cycle");
    b.json["nodes"][1]["children"] = {1};  // a node its own child
    expect_error(write_embedded(b, "self_cycle"), "node cycle");
}

TEST(GltfErrors, NodeWithTwoParents) {
    GltfBuilder b = triangle();
    b.json["nodes"].push_back({{"children", {0}}});
    b.json["nodes"].push_back({{"children", {0}}});
    b.json["scenes"][0]["nodes"] = {1, 2};
    expect_error(write_embedded(b, "two_parents"), "more than one parent");
}

TEST(GltfErrors, NaNAndInfinitePositions) {
    for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
        GltfBuilder b;
        std::vector<float> positions = test::kTrianglePositions;
        positions[4] = bad;
        b.add_mesh_node({{"attributes", {{"POSITION", b.add_floats(positions, "VEC3", 3)}}}});
        expect_error(write_embedded(b, "nan_position"), "NaN or infinite");
    }
    // Finite floats that a transform overflows.
    GltfBuilder b = triangle();
    b.json["nodes"][0]["scale"] = {1e300, 1, 1};
    expect_error(write_embedded(b, "overflow"), "NaN or infinite");
}

TEST(GltfErrors, MissingAccessorAndMesh) {
    GltfBuilder b = triangle();
    b.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 9;
    expect_error(write_embedded(b, "missing_accessor"), "attributes.POSITION: accessors[9] does not exist");
    GltfBuilder c = triangle();
    c.json["nodes"][0]["mesh"] = 4;
    expect_error(write_embedded(c, "missing_mesh"), "nodes[0].mesh: meshes[4] does not exist");
}

TEST(GltfErrors, MemoryLoadingRefusesExternalFiles) {
    GltfBuilder b = triangle();
    b.set_buffer_uri("scene.bin", b.bin.size());
    std::string text = b.json.dump();
    EXPECT_THROW(read_gltf_memory(reinterpret_cast<const uint8_t*>(text.data()), text.size(), "mem.gltf", {}),
                 SceneError);
}

// `raster render` on bad files: exit status 2 and exactly one line on stderr.
struct RunResult {
    int status = -1;
    std::string err;
};
RunResult run_raster(const std::string& args, const fs::path& dir) {
    fs::path err_file = dir / "stderr.txt";
    std::string command = std::string(RASTER_BIN) + " " + args + " 2> " + err_file.string() + " > /dev/null";
    int raw = std::system(command.c_str());
    RunResult run;
    run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    std::ifstream in(err_file);
    run.err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return run;
}

void expect_cli_error(const fs::path& scene, const std::string& phrase) {
    fs::path dir = scene.parent_path();
    RunResult run = run_raster("render --scene " + scene.string() + " --out " + (dir / "out.png").string(), dir);
    EXPECT_EQ(run.status, 2);
    ASSERT_FALSE(run.err.empty());
    EXPECT_EQ(run.err.find('\n'), run.err.size() - 1) << "not one line: " << run.err;
    EXPECT_NE(run.err.find(scene.string()), std::string::npos) << run.err;
    EXPECT_NE(run.err.find(phrase), std::string::npos) << run.err;
}

TEST(GltfErrorsCli, MissingFileExits2WithOneLine) {
    expect_cli_error(test::test_folder("cli_missing") / "nope.glb", "no such file");
}

TEST(GltfErrorsCli, NodeCycleExits2WithOneLine) {
    GltfBuilder b = triangle();
    b.json["nodes"][0]["children"] = {0};
    expect_cli_error(write_embedded(b, "cli_cycle"), "node cycle");
}

TEST(GltfErrorsCli, TruncatedGlbExits2WithOneLine) {
    auto bytes = triangle().glb_bytes();
    bytes.resize(bytes.size() / 2);
    expect_cli_error(write_glb(bytes, "cli_glb"), "truncated GLB");
}

TEST(GltfErrorsCli, MissingImageWarnsAndRenders) {
    GltfBuilder b = triangle();
    int uv = b.add_floats({0, 0, 1, 0, 0, 1}, "VEC2", 2);
    b.json["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = uv;
    b.json["meshes"][0]["primitives"][0]["material"] = 0;
    b.json["images"] = {{{"uri", "gone.png"}}};
    b.json["textures"] = {{{"source", 0}}};
    b.json["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
    fs::path scene = write_embedded(b, "cli_missing_image");
    RunResult run = run_raster("render --scene " + scene.string() + " --out " + (scene.parent_path() / "o.png").string(),
                         scene.parent_path());
    EXPECT_EQ(run.status, 0);
    EXPECT_NE(run.err.find("warning"), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("gone.png"), std::string::npos) << run.err;
}

std::string file_bytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A texture the loader ignores leaves the material without it: exit 0, one
// warning naming why, and the very bytes of the same file with no texture
// (never a black or garbage texture), in both paths.
TEST(GltfErrorsCli, IgnoredTextureDrawsTheMaterialWithoutIt) {
    auto scene = [](nlohmann::json texture_info, std::vector<uint8_t> image, const std::string& name) {
        GltfBuilder b = triangle();
        nlohmann::json& primitive = b.json["meshes"][0]["primitives"][0];
        primitive["attributes"]["TEXCOORD_0"] = b.add_floats({0, 0, 1, 0, 0, 1}, "VEC2", 2);
        primitive["material"] = 0;
        b.json["images"] = {{{"bufferView", b.add_view(image)}, {"mimeType", "image/png"}}};
        b.json["textures"] = {{{"source", 0}}};
        nlohmann::json pbr = {{"baseColorFactor", {0.8, 0.6, 0.4, 1}}};
        if (!texture_info.is_null()) pbr["baseColorTexture"] = texture_info;
        b.json["materials"] = {{{"pbrMetallicRoughness", pbr}}};
        return write_embedded(b, name);
    };
    const std::vector<uint8_t> png = test::png(2, 2, {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255});
    const nlohmann::json texture = {{"index", 0}};
    const std::vector<uint8_t> truncated(png.begin(), png.begin() + static_cast<long>(png.size() / 2));
    const std::vector<uint8_t> text = {'n', 'o', 't', ' ', 'a', 'n', ' ', 'i', 'm', 'a', 'g', 'e'};
    // A valid 1x1 24-bit BMP (which stb decodes): not one of glTF's formats.
    std::vector<uint8_t> bmp = {'B', 'M', 58, 0, 0, 0, 0, 0, 0, 0, 54, 0, 0, 0, 40, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 24, 0};
    bmp.resize(54, 0);
    bmp.insert(bmp.end(), {0, 0, 255, 0});  // one red pixel (BGR) and the row's padding
    struct Case {
        nlohmann::json info;
        std::vector<uint8_t> image;
        const char* why;
    };
    const Case cases[] = {
        {{{"index", 0}, {"extensions", {{"KHR_texture_transform", {{"offset", {1e39, 0}}}}}}}, png, "past float's range"},
        // 3e38 and 1e38 are floats, their sum at corner (1, 0) is not
        {{{"index", 0}, {"extensions", {{"KHR_texture_transform", {{"scale", {3e38, 3e38}}, {"offset", {1e38, 0}}}}}}}, png,
         "past float's range"},
        {{{"index", 0}, {"texCoord", 3}}, png, "TEXCOORD_3, which is missing"},
        {texture, truncated, "cannot decode the image"},
        {texture, text, "not a PNG or a JPEG"},
        {texture, bmp, "not a PNG or a JPEG"},
    };
    const fs::path plain = scene(nullptr, png, "cli_ignored_plain");
    const fs::path dir = plain.parent_path();
    const fs::path textured_render = dir / "textured.png", plain_render = dir / "plain.png";
    for (const char* path : {"reference", "tiled"}) {
        const std::string flags = std::string(" --size 48x32 --path ") + path + " --out ";
        ASSERT_EQ(run_raster("render --scene " + plain.string() + flags + plain_render.string(), dir).status, 0);
        // The control: the valid texture changes the picture.
        ASSERT_EQ(run_raster("render --scene " + scene(texture, png, "cli_ignored_ok").string() + flags +
                                 textured_render.string(), dir).status, 0);
        EXPECT_NE(file_bytes(textured_render), file_bytes(plain_render));
        for (const Case& c : cases) {
            SCOPED_TRACE(std::string(path) + ": " + c.why + " " + c.info.dump());
            RunResult run = run_raster("render --scene " + scene(c.info, c.image, "cli_ignored").string() + flags +
                                           textured_render.string(), dir);
            EXPECT_EQ(run.status, 0) << run.err;
            EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
            EXPECT_EQ(run.err.rfind("raster: warning: ", 0), 0u) << run.err;
            EXPECT_NE(run.err.find(c.why), std::string::npos) << run.err;
            EXPECT_EQ(file_bytes(textured_render), file_bytes(plain_render));
        }
    }
}

}  // namespace
}  // namespace raster
