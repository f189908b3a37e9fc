// The glTF loader on files built here: every accessor feature, transforms,
// materials, textures, cameras and automatic framing, against values written
// out by hand.
#include <cmath>

#include <gtest/gtest.h>

#include "gltf_builder.h"
#include "png_bytes.h"
#include "scenes/gltf.h"
#include "test_util.h"

namespace raster {
namespace {

using test::GltfBuilder;
using nlohmann::json;

// Loads the builder's file written with an embedded buffer.
GltfLoad load(GltfBuilder& b, const std::string& name, SceneOptions options = {}) {
    auto dir = test::test_folder(name);
    b.write_embedded(dir / "scene.gltf");
    return read_gltf_file((dir / "scene.gltf").string(), options);
}

// glTF -> renderer world, written out for the tests: (x, y, z) -> (x, -y, -z).
glm::vec3 R(float x, float y, float z) { return {x, -y, -z}; }

void expect_vec(glm::vec3 actual, glm::vec3 expected, float tolerance = 0.0f) {
    EXPECT_NEAR(actual.x, expected.x, tolerance);
    EXPECT_NEAR(actual.y, expected.y, tolerance);
    EXPECT_NEAR(actual.z, expected.z, tolerance);
}

int triangle_positions(GltfBuilder& b) { return b.add_floats(test::kTrianglePositions, "VEC3", 3); }

TEST(GltfLoader, NonIndexedTriangleIsAxisMappedWithFaceNormal) {
    GltfBuilder b;
    b.add_mesh_node({{"attributes", {{"POSITION", triangle_positions(b)}}}});
    GltfLoad loaded = load(b, "non_indexed");
    ASSERT_EQ(loaded.scene.triangle_count(), 1u);
    const Triangle t = test::triangle_at(loaded.scene, 0);
    EXPECT_EQ(t.pos[0], R(0, 0, 0));
    EXPECT_EQ(t.pos[1], R(1, 0, 0));
    EXPECT_EQ(t.pos[2], R(0, 1, 0));
    // Counter-clockwise from +z: glTF face normal +z, renderer -z, in all three slots.
    for (const glm::vec3& n : t.normal) EXPECT_EQ(n, R(0, 0, 1));
    for (const glm::vec3& rho : t.rho) EXPECT_EQ(rho, glm::vec3(1.0f));  // default material
    EXPECT_EQ(t.texture, -1);
    EXPECT_TRUE(loaded.warnings.empty());
}

template <typename Index>
void check_indexed(int component_type, const char* name) {
    GltfBuilder b;
    // Four vertices, two triangles that use them in a scrambled order.
    int positions = b.add_floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}, "VEC3", 3);
    int indices = b.add_accessor(b.add_view(std::vector<Index>{3, 2, 1, 0, 1, 2}), 0, component_type, 6, "SCALAR");
    b.add_mesh_node({{"attributes", {{"POSITION", positions}}}, {"indices", indices}});
    GltfLoad loaded = load(b, name);
    ASSERT_EQ(loaded.scene.triangle_count(), 2u);
    EXPECT_EQ(test::triangle_at(loaded.scene, 0).pos[0], R(1, 1, 0));
    EXPECT_EQ(test::triangle_at(loaded.scene, 0).pos[1], R(0, 1, 0));
    EXPECT_EQ(test::triangle_at(loaded.scene, 0).pos[2], R(1, 0, 0));
    EXPECT_EQ(test::triangle_at(loaded.scene, 1).pos[0], R(0, 0, 0));
    EXPECT_EQ(test::triangle_at(loaded.scene, 1).pos[2], R(0, 1, 0));
}
TEST(GltfLoader, IndicesUint8) { check_indexed<uint8_t>(test::kUByte, "u8"); }
TEST(GltfLoader, IndicesUint16) { check_indexed<uint16_t>(test::kUShort, "u16"); }
TEST(GltfLoader, IndicesUint32) { check_indexed<uint32_t>(test::kUInt, "u32"); }

TEST(GltfLoader, InterleavedStridedAttributes) {
    GltfBuilder b;
    // Per vertex: position (12 bytes), normal (12 bytes), 4 bytes of padding: stride 28.
    std::vector<float> data;
    const float normals[3][3] = {{0, 0, 1}, {0, 1, 0}, {1, 0, 0}};
    for (int v = 0; v < 3; ++v) {
        for (int k = 0; k < 3; ++k) data.push_back(test::kTrianglePositions[v * 3 + k]);
        for (int k = 0; k < 3; ++k) data.push_back(normals[v][k]);
        data.push_back(-99.0f);  // padding the accessors must skip
    }
    int view = b.add_view(data, 28);
    int pos = b.add_accessor(view, 0, test::kFloat, 3, "VEC3");
    int nrm = b.add_accessor(view, 12, test::kFloat, 3, "VEC3");
    b.add_mesh_node({{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}}});
    GltfLoad loaded = load(b, "interleaved");
    ASSERT_EQ(loaded.scene.triangle_count(), 1u);
    const Triangle t = test::triangle_at(loaded.scene, 0);
    EXPECT_EQ(t.pos[1], R(1, 0, 0));
    EXPECT_EQ(t.pos[2], R(0, 1, 0));
    EXPECT_EQ(t.normal[0], R(0, 0, 1));
    EXPECT_EQ(t.normal[1], R(0, 1, 0));
    EXPECT_EQ(t.normal[2], R(1, 0, 0));
}

TEST(GltfLoader, NormalizedIntegerColoursAndFactor) {
    GltfBuilder b;
    int pos = triangle_positions(b);
    // COLOR_0 as normalized unsigned bytes, VEC4 (alpha ignored).
    int colors = b.add_accessor(b.add_view(std::vector<uint8_t>{255, 0, 0, 255, 0, 51, 0, 255, 0, 0, 255, 0}), 0,
                                test::kUByte, 3, "VEC4", true);
    b.json["materials"] = {{{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 1.0, 0.25, 1.0}}}}}};
    b.add_mesh_node({{"attributes", {{"POSITION", pos}, {"COLOR_0", colors}}}, {"material", 0}});
    GltfLoad loaded = load(b, "colours_u8");
    ASSERT_EQ(loaded.scene.triangle_count(), 1u);
    const Triangle t = test::triangle_at(loaded.scene, 0);
    expect_vec(t.rho[0], {0.5f, 0.0f, 0.0f}, 1e-7f);
    expect_vec(t.rho[1], {0.0f, 0.2f, 0.0f}, 1e-7f);  // 51 / 255 = 0.2
    expect_vec(t.rho[2], {0.0f, 0.0f, 0.25f}, 1e-7f);
}

TEST(GltfLoader, IntegerColoursAndUvsMustBeNormalized) {
    // Read raw, 8-bit colours were 255 times too bright (exit 0); glTF
    // requires "normalized": true for them and for integer TEXCOORD_n.
    for (const char* attribute : {"COLOR_0", "TEXCOORD_0"}) {
        SCOPED_TRACE(attribute);
        GltfBuilder b;
        int pos = triangle_positions(b);
        const bool colour = std::string(attribute) == "COLOR_0";
        int data = b.add_accessor(b.add_view(std::vector<uint8_t>{255, 0, 0, 0, 0, 255, 0, 0, 0, 0, 255, 0}), 0,
                                  test::kUByte, 3, colour ? "VEC3" : "VEC2");
        b.json["bufferViews"][1]["byteStride"] = 4;
        if (!colour) {
            // A 1x1 PNG: the texture must be usable for its TEXCOORD_0 to be read.
            b.json["images"] = {{{"uri", "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAIAAACQd1PeAAAADElEQVR4nGP4z8AAAAMBAQDJ/pLvAAAAAElFTkSuQmCC"}}};
            b.json["textures"] = {{{"source", 0}}};
            b.json["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
        }
        nlohmann::json primitive = {{"attributes", {{"POSITION", pos}, {attribute, data}}}};
        if (!colour) primitive["material"] = 0;
        b.add_mesh_node(primitive);
        try {
            load(b, std::string("unnormalized_") + attribute);
            ADD_FAILURE() << "loaded";
        } catch (const SceneError& e) {
            EXPECT_NE(std::string(e.what()).find(std::string(attribute) + " (accessor 1) holds integers without"),
                      std::string::npos) << e.what();
        }
    }
}

TEST(GltfLoader, NormalizedShortColoursAndSignedBytes) {
    GltfBuilder b;
    // Positions as normalized signed bytes: 127 -> 1, -128 -> -1 (clamped).
    int pos = b.add_accessor(b.add_view(std::vector<int8_t>{0, 0, 0, 0, 127, 0, -128, 0, 0, 127, 0, 0}), 0,
                             test::kByte, 3, "VEC3", true);
    // 3 bytes per element, 4-byte aligned as glTF demands: stride 4.
    b.json["bufferViews"][0]["byteStride"] = 4;
    int colors = b.add_accessor(b.add_view(std::vector<uint16_t>{65535, 0, 0, 0, 65535, 0, 0, 0, 65535}), 0,
                                test::kUShort, 3, "VEC3", true);
    b.add_mesh_node({{"attributes", {{"POSITION", pos}, {"COLOR_0", colors}}}});
    GltfLoad loaded = load(b, "colours_u16");
    ASSERT_EQ(loaded.scene.triangle_count(), 1u);
    const Triangle t = test::triangle_at(loaded.scene, 0);
    EXPECT_EQ(t.pos[1], R(1, 0, -1));
    EXPECT_EQ(t.rho[0], glm::vec3(1, 0, 0));
    EXPECT_EQ(t.rho[2], glm::vec3(0, 0, 1));
}

TEST(GltfLoader, SparseAccessorOverBufferView) {
    GltfBuilder b;
    int base = b.add_view(std::vector<float>{0, 0, 0, 9, 9, 9, 0, 1, 0});
    int sparse_indices = b.add_view(std::vector<uint16_t>{1, 0});  // 2 bytes of padding follow
    int sparse_values = b.add_view(std::vector<float>{1, 0, 0});
    int pos = b.add_accessor(base, 0, test::kFloat, 3, "VEC3");
    b.json["accessors"][pos]["sparse"] = {
        {"count", 1},
        {"indices", {{"bufferView", sparse_indices}, {"componentType", test::kUShort}}},
        {"values", {{"bufferView", sparse_values}}}};
    b.add_mesh_node({{"attributes", {{"POSITION", pos}}}});
    GltfLoad loaded = load(b, "sparse_view");
    ASSERT_EQ(loaded.scene.triangle_count(), 1u);
    EXPECT_EQ(test::triangle_at(loaded.scene, 0).pos[1], R(1, 0, 0));  // 9,9,9 replaced
}

TEST(GltfLoader, SparseAccessorWithoutBufferViewStartsFromZeros) {
    GltfBuilder b;
    int sparse_indices = b.add_view(std::vector<uint8_t>{2, 1, 0, 0});
    int sparse_values = b.add_view(std::vector<float>{0, 3, 0, 2, 0, 0});
    int pos = b.add_accessor(-1, 0, test::kFloat, 3, "VEC3");
    b.json["accessors"][pos]["sparse"] = {
        {"count", 2},
        {"indices", {{"bufferView", sparse_indices}, {"componentType", test::kUByte}}},
        {"values", {{"bufferView", sparse_values}}}};
    b.add_mesh_node({{"attributes", {{"POSITION", pos}}}});
    GltfLoad loaded = load(b, "sparse_zeros");
    ASSERT_EQ(loaded.scene.triangle_count(), 1u);
    const Triangle t = test::triangle_at(loaded.scene, 0);
    EXPECT_EQ(t.pos[0], R(0, 0, 0));
    EXPECT_EQ(t.pos[1], R(2, 0, 0));
    EXPECT_EQ(t.pos[2], R(0, 3, 0));
}

TEST(GltfLoader, StripAndFanExpansion) {
    for (int mode : {5, 6}) {
        GltfBuilder b;
        // Vertex i at x = i, so each corner tells which vertex it came from.
        int pos = b.add_floats({0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0, 4, 0, 0}, "VEC3", 3);
        b.add_mesh_node({{"attributes", {{"POSITION", pos}}}, {"mode", mode}});
        GltfLoad loaded = load(b, "mode" + std::to_string(mode));
        ASSERT_EQ(loaded.scene.triangle_count(), 3u);
        // glTF 2.0: strip p_i = {v_i, v_{i+1+i%2}, v_{i+2-i%2}}; fan p_i = {v_{i+1}, v_{i+2}, v_0}.
        const int strip[3][3] = {{0, 1, 2}, {1, 3, 2}, {2, 3, 4}};
        const int fan[3][3] = {{1, 2, 0}, {2, 3, 0}, {3, 4, 0}};
        for (int i = 0; i < 3; ++i)
            for (int k = 0; k < 3; ++k)
                EXPECT_EQ(test::triangle_at(loaded.scene, i).pos[k].x, mode == 5 ? strip[i][k] : fan[i][k])
                    << "mode " << mode << " triangle " << i << " corner " << k;
    }
}

TEST(GltfLoader, PointsAndLinesAreSkippedWithAWarning) {
    for (int mode : {0, 1, 2, 3}) {
        GltfBuilder b;
        b.add_mesh_node({{"attributes", {{"POSITION", triangle_positions(b)}}}, {"mode", mode}});
        GltfLoad loaded = load(b, "lines" + std::to_string(mode));
        EXPECT_TRUE((loaded.scene.triangle_count() == 0)) << mode;
        ASSERT_EQ(loaded.warnings.size(), 1u) << mode;
        EXPECT_NE(loaded.warnings[0].find("skipped"), std::string::npos) << loaded.warnings[0];
    }
}

TEST(GltfLoader, TrsAndMatrixComposeRootDown) {
    GltfBuilder b;
    int pos = triangle_positions(b);
    b.json["meshes"] = {{{"primitives", {{{"attributes", {{"POSITION", pos}}}}}}}};
    // Parent: translate (10, 0, 0) as a matrix. Child: rotate 90 degrees about
    // +z (x -> y, y -> -x), then scale (2, 3, 1) applied first.
    const double s = std::sqrt(0.5);
    b.add_node({{"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 10, 0, 0, 1}}, {"children", {1}}}, true);
    b.add_node({{"mesh", 0}, {"rotation", {0, 0, s, s}}, {"scale", {2, 3, 1}}, {"translation", {0, 0, 5}}}, false);
    GltfLoad loaded = load(b, "trs");
    ASSERT_EQ(loaded.scene.triangle_count(), 1u);
    const Triangle t = test::triangle_at(loaded.scene, 0);
    // (1,0,0) -> scale (2,0,0) -> rotate (0,2,0) -> +(0,0,5) -> +(10,0,0).
    expect_vec(t.pos[0], R(10, 0, 5), 1e-6f);
    expect_vec(t.pos[1], R(10, 2, 5), 1e-6f);
    // (0,1,0) -> (0,3,0) -> (-3,0,0) -> (7, 0, 5).
    expect_vec(t.pos[2], R(7, 0, 5), 1e-6f);
    for (const glm::vec3& n : t.normal) expect_vec(n, R(0, 0, 1), 1e-6f);
}

TEST(GltfLoader, HugeQuaternionsAreNormalisedNotDropped) {
    // (1e300, 0, 0, 1e300) is 90 degrees about +x once normalised; its plain
    // length overflows, which once made the rotation the identity.
    GltfBuilder b;
    b.add_mesh_node({{"attributes", {{"POSITION", triangle_positions(b)}}}}, {{"rotation", {1e300, 0, 0, 1e300}}});
    GltfLoad loaded = load(b, "huge_quaternion");
    ASSERT_EQ(loaded.scene.triangle_count(), 1u);
    // glTF (0,1,0) -> rotated about +x by 90 degrees: (0,0,1).
    expect_vec(test::triangle_at(loaded.scene, 0).pos[2], R(0, 0, 1), 1e-6f);
}

TEST(GltfLoader, NormalsUseInverseTransposeAndRenormalise) {
    GltfBuilder b;
    int pos = triangle_positions(b);
    const float h = std::sqrt(0.5f);
    int nrm = b.add_floats({h, h, 0, h, h, 0, h, h, 0}, "VEC3", 3);
    b.add_mesh_node({{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}}}, {{"scale", {2, 1, 1}}});
    GltfLoad loaded = load(b, "inverse_transpose");
    ASSERT_EQ(loaded.scene.triangle_count(), 1u);
    // Inverse transpose of diag(2,1,1) is diag(1/2,1,1): (h/2, h, 0) -> (1, 2, 0) / sqrt(5).
    const float r5 = 1.0f / std::sqrt(5.0f);
    expect_vec(test::triangle_at(loaded.scene, 0).normal[0], R(r5, 2 * r5, 0), 1e-6f);
}

TEST(GltfLoader, MirroringTransformFlipsFaceNormal) {
    GltfBuilder b;
    b.add_mesh_node({{"attributes", {{"POSITION", triangle_positions(b)}}}}, {{"scale", {-1, 1, 1}}});
    GltfLoad loaded = load(b, "mirror");
    ASSERT_EQ(loaded.scene.triangle_count(), 1u);
    const Triangle t = test::triangle_at(loaded.scene, 0);
    EXPECT_EQ(t.pos[1], R(-1, 0, 0));
    // cross(v1 - v0, v2 - v0) = (-1,0,0) x (0,1,0) = (0,0,-1), negated: still +z in glTF.
    for (const glm::vec3& n : t.normal) EXPECT_EQ(n, R(0, 0, 1));
}

double srgb_decode(int byte) {
    double c = byte / 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

void add_textured_triangle(GltfBuilder& b, nlohmann::json image, nlohmann::json sampler) {
    int pos = triangle_positions(b);
    int uv = b.add_floats({0, 0, 1, 0, 0, 1}, "VEC2", 2);
    b.json["images"] = {image};
    b.json["samplers"] = {sampler};
    b.json["textures"] = {{{"source", 0}, {"sampler", 0}}};
    b.json["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
    b.add_mesh_node({{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}}}, {"material", 0}});
}

TEST(GltfLoader, BaseColourTextureDecodedFromSrgbWithSampler) {
    GltfBuilder b;
    const std::vector<uint8_t> rgb = {255, 0, 0, 0, 128, 0, 0, 0, 10, 200, 100, 50};  // 2x2
    int view = b.add_view(test::png(2, 2, rgb));
    add_textured_triangle(b, {{"bufferView", view}, {"mimeType", "image/png"}},
                          {{"magFilter", 9728}, {"wrapS", 33071}, {"wrapT", 33648}});
    GltfLoad loaded = load(b, "texture");
    ASSERT_EQ(loaded.scene.textures.size(), 1u) << (loaded.warnings.empty() ? "" : loaded.warnings[0]);
    const Texture& tex = loaded.scene.textures[0];
    ASSERT_EQ(tex.width, 2);
    ASSERT_EQ(tex.height, 2);
    EXPECT_EQ(tex.mag, Filter::Nearest);  // magFilter NEAREST
    EXPECT_EQ(tex.min, Filter::Linear);   // no minFilter: LINEAR_MIPMAP_LINEAR
    EXPECT_EQ(tex.mip, MipMode::Linear);
    EXPECT_EQ(tex.wrap_s, Wrap::ClampToEdge);
    EXPECT_EQ(tex.wrap_t, Wrap::MirroredRepeat);
    for (size_t i = 0; i < 4; ++i)
        for (int c = 0; c < 3; ++c)
            EXPECT_EQ(tex.texel(0, int(i % 2), int(i / 2))[c], static_cast<float>(srgb_decode(rgb[i * 3 + c])))
                << i << "," << c;
    const Triangle t = test::triangle_at(loaded.scene, 0);
    EXPECT_EQ(t.texture, 0);
    EXPECT_EQ(t.uv[1], glm::vec2(1, 0));
    EXPECT_EQ(t.uv[2], glm::vec2(0, 1));
}

TEST(GltfLoader, MissingImageIsAWarningAndTheTextureIsDropped) {
    GltfBuilder b;
    add_textured_triangle(b, {{"uri", "missing.png"}}, json::object());
    GltfLoad loaded = load(b, "missing_image");
    ASSERT_EQ(loaded.scene.triangle_count(), 1u);
    EXPECT_EQ(test::triangle_at(loaded.scene, 0).texture, -1);
    EXPECT_TRUE(loaded.scene.textures.empty());
    ASSERT_FALSE(loaded.warnings.empty());
    EXPECT_NE(loaded.warnings[0].find("missing.png"), std::string::npos) << loaded.warnings[0];
}

TEST(GltfLoader, ExternalBinAndImageBesideTheFile) {
    GltfBuilder b;
    add_textured_triangle(b, {{"uri", "tex%20ture.png"}}, json::object());  // URIs are percent-decoded
    auto dir = test::test_folder("external");
    std::vector<uint8_t> image = test::png(1, 1, {0, 255, 0});
    test::write_bytes(dir / "tex ture.png", image.data(), image.size());
    b.write_with_bin(dir / "scene.gltf", "scene.bin");
    GltfLoad loaded = read_gltf_file((dir / "scene.gltf").string(), {});
    ASSERT_EQ(loaded.scene.textures.size(), 1u);
    EXPECT_EQ(loaded.scene.textures[0].mag, Filter::Linear);  // no magFilter: bilinear
    EXPECT_EQ(loaded.scene.textures[0].texel(0, 0, 0), glm::vec4(0, 1, 0, 1));
}

TEST(GltfLoader, GlbMatchesGltf) {
    GltfBuilder b;
    int pos = b.add_floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}, "VEC3", 3);
    int indices = b.add_accessor(b.add_view(std::vector<uint16_t>{0, 1, 2, 2, 1, 3}), 0, test::kUShort, 6, "SCALAR");
    b.add_mesh_node({{"attributes", {{"POSITION", pos}}}, {"indices", indices}});
    auto dir = test::test_folder("glb");
    b.write_glb(dir / "scene.glb");
    GltfLoad from_glb = read_gltf_file((dir / "scene.glb").string(), {});
    GltfLoad from_gltf = load(b, "glb_text");
    ASSERT_EQ(from_glb.scene.triangle_count(), 2u);
    ASSERT_EQ(from_gltf.scene.triangle_count(), 2u);
    for (int i = 0; i < 2; ++i)
        for (int k = 0; k < 3; ++k)
            EXPECT_EQ(test::triangle_at(from_glb.scene, i).pos[k], test::triangle_at(from_gltf.scene, i).pos[k]);
}

TEST(GltfLoader, SceneSelection) {
    GltfBuilder b;
    int pos = triangle_positions(b);
    b.json["meshes"] = {{{"primitives", {{{"attributes", {{"POSITION", pos}}}}}}}};
    b.json["nodes"] = {{{"mesh", 0}}, {{"mesh", 0}, {"translation", {5, 0, 0}}}, {{"mesh", 0}}};
    b.json["scenes"] = {{{"nodes", {0}}}, {{"nodes", {1, 2}}}};
    b.json["scene"] = 0;
    EXPECT_EQ(load(b, "scene_default").scene.triangle_count(), 1u);
    SceneOptions second;
    second.gltf_scene = 1;
    GltfLoad loaded = load(b, "scene_1", second);
    ASSERT_EQ(loaded.scene.triangle_count(), 2u);
    EXPECT_EQ(test::triangle_at(loaded.scene, 0).pos[0], R(5, 0, 0));
    SceneOptions third;
    third.gltf_scene = 2;
    EXPECT_THROW(load(b, "scene_2", third), SceneError);
}

TEST(GltfLoader, CameraNodeScaleNeverScalesTheView) {
    // The same camera as PerspectiveCameraNode's, under extreme uniform scales:
    // a 1e300 scale once overflowed the axes' lengths to a zero rotation
    // (a black picture), 1e-300 underflowed them to "degenerate".
    for (double scale : {1e300, 1e-300, 3.0}) {
        SCOPED_TRACE(scale);
        GltfBuilder b;
        b.add_mesh_node({{"attributes", {{"POSITION", triangle_positions(b)}}}});
        b.json["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}}}};
        const double s = std::sqrt(0.5);
        b.add_node({{"camera", 0}, {"translation", {1, 2, 3}}, {"rotation", {0, s, 0, s}}, {"scale", {scale, scale, scale}}}, true);
        SceneOptions options;
        options.camera = 0;
        GltfLoad loaded = load(b, "camera_scale", options);
        ASSERT_TRUE(loaded.scene.view);
        Camera cam;
        cam.rotation = loaded.scene.view->rotation;
        expect_vec(cam.forward(), {-1, 0, 0}, 1e-6f);
        expect_vec(cam.right(), {0, 0, 1}, 1e-6f);
        expect_vec(cam.down(), {0, 1, 0}, 1e-6f);
    }
}

TEST(GltfLoader, PerspectiveCameraNode) {
    GltfBuilder b;
    b.add_mesh_node({{"attributes", {{"POSITION", triangle_positions(b)}}}});
    b.json["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}}},
                         {{"type", "orthographic"}, {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"znear", 0.1}, {"zfar", 10}}}}};
    // Camera 0 at (1, 2, 3), turned 90 degrees about +y: it looks along glTF -x.
    const double s = std::sqrt(0.5);
    b.add_node({{"camera", 0}, {"translation", {1, 2, 3}}, {"rotation", {0, s, 0, s}}}, true);
    b.add_node({{"camera", 1}}, true);
    SceneOptions options;
    options.camera = 0;
    GltfLoad loaded = load(b, "camera", options);
    EXPECT_EQ(loaded.camera_nodes, 2);
    ASSERT_TRUE(loaded.scene.view);
    const Scene::View& v = *loaded.scene.view;
    expect_vec(v.position, R(1, 2, 3), 1e-6f);
    EXPECT_NEAR(v.focal_over_height, 1.0 / (2.0 * std::tan(0.4)), 1e-6);
    Camera cam;
    cam.rotation = v.rotation;
    // Forward = glTF -x = renderer (-1, 0, 0); right = glTF -z = renderer (0, 0, 1); down = renderer +y.
    expect_vec(cam.forward(), {-1, 0, 0}, 1e-6f);
    expect_vec(cam.right(), {0, 0, 1}, 1e-6f);
    expect_vec(cam.down(), {0, 1, 0}, 1e-6f);
    ASSERT_TRUE(loaded.scene.light);
    EXPECT_EQ(loaded.scene.light->position, v.position);  // light at the camera

    options.camera = 1;
    try {
        load(b, "camera_ortho", options);
        FAIL() << "orthographic camera accepted";
    } catch (const SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("orthographic cameras are not supported"), std::string::npos) << e.what();
    }
    options.camera = 2;
    EXPECT_THROW(load(b, "camera_2", options), SceneError);
}

TEST(GltfLoader, AutomaticFramingFitsTheBoundingSphere) {
    GltfBuilder b;
    // A unit-ish triangle far from the origin.
    int pos = b.add_floats({100, 50, 20, 104, 50, 20, 100, 53, 20}, "VEC3", 3);
    b.add_mesh_node({{"attributes", {{"POSITION", pos}}}});
    GltfLoad loaded = load(b, "framing");
    ASSERT_TRUE(loaded.scene.view && loaded.scene.light);
    const Scene::View& v = *loaded.scene.view;
    EXPECT_EQ(v.rotation, rotation_from_angles(0, 0, 0));
    EXPECT_EQ(v.focal_over_height, 1.0f);
    // Box centre (102, 51.5, 20) in glTF; radius 2.5 (half the 3-4-5 diagonal).
    SceneBounds bounds = scene_bounds(loaded.scene);
    expect_vec(bounds.centre, R(102, 51.5f, 20), 1e-5f);
    EXPECT_NEAR(bounds.radius, 2.5f, 1e-5f);
    const float distance = 2.5f * std::sqrt(5.0f) * 1.05f;
    expect_vec(v.position, R(102, 51.5f, 20) - glm::vec3(0, 0, distance), 1e-4f);
    EXPECT_EQ(loaded.scene.light->position, v.position);
    // Every vertex projects inside a square image with focal = H.
    const float H = 100;
    for (const glm::vec3& p : test::triangle_at(loaded.scene, 0).pos) {
        glm::vec3 q = v.rotation * (p - v.position);
        ASSERT_GT(q.z, 0.0f);
        EXPECT_LT(std::abs(H * q.x / q.z), H / 2);
        EXPECT_LT(std::abs(H * q.y / q.z), H / 2);
    }
}

TEST(GltfLoader, UnitNormalsAreKeptBitForBit) {
    GltfBuilder b;
    int pos = triangle_positions(b);
    const glm::vec3 n = glm::normalize(glm::vec3(0.3f, -0.2f, 0.9f));
    int nrm = b.add_floats({n.x, n.y, n.z, n.x, n.y, n.z, n.x, n.y, n.z}, "VEC3", 3);
    b.add_mesh_node({{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}}});
    GltfLoad loaded = load(b, "unit_normals");
    EXPECT_EQ(test::triangle_at(loaded.scene, 0).normal[0], R(n.x, n.y, n.z));
}

// An indexed primitive keeps its index buffer: one mesh, each used vertex
// once (shared), the unused one left out, and a triangle with a zero normal
// (face normal) given vertices of its own. The triangles are written out by
// hand from the arrays below: translated by (10, 0, 0), axis-mapped.
TEST(GltfLoader, IndexedPrimitiveSharesItsVerticesInOneMesh) {
    GltfBuilder b;
    const std::vector<float> p = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 9, 9, 9};  // vertex 4 unused
    const float r = 1.0f / std::sqrt(2.0f);
    const std::vector<float> n = {0, 0, 1, r, 0, r, 0, r, r, 0, 0, 0, 0, 0, 1};  // vertex 3: zero normal
    const std::vector<float> c = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0.5f, 0.5f, 0.5f, 1, 1, 1};
    const std::vector<uint16_t> indices = {0, 1, 2, 2, 1, 0, 1, 3, 2};
    int ip = b.add_floats(p, "VEC3", 3), in = b.add_floats(n, "VEC3", 3), ic = b.add_floats(c, "VEC3", 3);
    int ii = b.add_accessor(b.add_view(indices), 0, test::kUShort, indices.size(), "SCALAR");
    b.add_mesh_node({{"attributes", {{"POSITION", ip}, {"NORMAL", in}, {"COLOR_0", ic}}}, {"indices", ii}},
                    {{"translation", {10, 0, 0}}});
    GltfLoad loaded = load(b, "indexed_shared");
    ASSERT_EQ(loaded.scene.meshes().size(), 1u);
    const Mesh& mesh = loaded.scene.meshes()[0];
    ASSERT_EQ(mesh.triangle_count(), 3u);
    EXPECT_EQ(mesh.vertex_count(), 3u + 3u);  // 0, 1, 2 shared by two smooth triangles; 3 for the flat one
    auto at = [&](size_t v) { return R(p[3 * v] + 10.0f, p[3 * v + 1], p[3 * v + 2]); };
    auto normal = [&](size_t v) { return R(n[3 * v], n[3 * v + 1], n[3 * v + 2]); };
    for (size_t k = 0; k < 3; ++k) {
        const Triangle t = mesh.triangle(k);
        for (int corner = 0; corner < 3; ++corner) {
            const size_t v = indices[3 * k + corner];
            EXPECT_EQ(t.pos[corner], at(v)) << k << " " << corner;
            EXPECT_EQ(t.rho[corner], glm::vec3(c[3 * v], c[3 * v + 1], c[3 * v + 2])) << k << " " << corner;
            if (k < 2) expect_vec(t.normal[corner], normal(v), 1e-6f);
        }
    }
    // The flat triangle (1, 3, 2): normalize(cross(p3 - p1, p2 - p1)) = glTF +z, renderer -z.
    for (const glm::vec3& fn : mesh.triangle(2).normal) EXPECT_EQ(fn, R(0, 0, 1));
}

}  // namespace
}  // namespace raster
