// SceneOptions::textures = false (`raster render --untextured`): a scene's
// untextured twin, which texturing's cost is measured against, must render
// like the same file written without its textures, images and samplers.
#include <gtest/gtest.h>

#include "core/reference.h"
#include "gltf_builder.h"
#include "png_bytes.h"
#include "scenes/gltf.h"
#include "scenes/registry.h"
#include "test_util.h"
#include "tiler/tiled_renderer.h"

namespace raster {
namespace {

using test::GltfBuilder;
using nlohmann::json;

// Two overlapping quads, base colour and emissive textured (MASK on the
// second), written with or without the textures: `textured` false drops
// images, samplers, textures and every reference to them, keeping the
// factors, as a user stripping the file by hand would.
std::string quads_file(bool textured, const std::string& name) {
    GltfBuilder b;
    const int pos = b.add_floats({-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0,  // front quad
                                  -0.5f, -0.5f, -0.5f, 1.5f, -0.5f, -0.5f, 1.5f, 1.5f, -0.5f, -0.5f, 1.5f, -0.5f},
                                 "VEC3", 3);
    const int uv = b.add_floats({0, 0, 1, 0, 1, 1, 0, 1, 0, 0, 2, 0, 2, 2, 0, 2}, "VEC2", 2);
    const int front = b.add_accessor(b.add_view(std::vector<uint16_t>{0, 1, 2, 0, 2, 3}), 0, test::kUShort, 6, "SCALAR");
    const int back = b.add_accessor(b.add_view(std::vector<uint16_t>{4, 5, 6, 4, 6, 7}), 0, test::kUShort, 6, "SCALAR");
    json opaque = {{"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.6, 0.4, 1}}}},
                   {"emissiveFactor", {0.2, 0.1, 0.05}}};
    json masked = {{"pbrMetallicRoughness", {{"baseColorFactor", {0.3, 0.7, 0.9, 0.9}}}},
                   {"alphaMode", "MASK"}, {"alphaCutoff", 0.4}};
    if (textured) {
        // 4x4 texels of strong colours; a 1x2 red-blue map for the emission and the MASK quad.
        std::vector<uint8_t> rgb;
        for (int i = 0; i < 16; ++i) rgb.insert(rgb.end(), {uint8_t(i * 16), uint8_t(255 - i * 12), uint8_t(i % 2 ? 255 : 0)});
        b.json["images"] = {{{"bufferView", b.add_view(test::png(4, 4, rgb))}, {"mimeType", "image/png"}},
                            {{"bufferView", b.add_view(test::png(1, 2, {255, 0, 0, 0, 0, 255}))}, {"mimeType", "image/png"}}};
        b.json["samplers"] = {{{"magFilter", 9728}, {"minFilter", 9728}}};
        b.json["textures"] = {{{"source", 0}, {"sampler", 0}}, {{"source", 1}}};
        opaque["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
        opaque["emissiveTexture"] = {{"index", 1}};
        masked["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 1}};
    }
    b.json["materials"] = {opaque, masked};
    b.add_mesh_node({{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}}}, {"indices", front}, {"material", 0}});
    b.add_mesh_node({{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}}}, {"indices", back}, {"material", 1}});
    const auto path = test::test_folder(name) / "scene.gltf";
    b.write_embedded(path);
    return path.string();
}

Framebuffer render(const Scene& scene, bool tiled, Mode mode) {
    RenderSettings s = settings_for_scene(scene, 96, 64);
    s.mode = mode;
    Framebuffer fb(96, 64);
    if (tiled) {
        TiledRenderer(TiledOptions{2, 16}).render(scene, s, fb);
    } else {
        ReferenceRenderer().render(scene, s, fb);
    }
    return fb;
}

TEST(Untextured, TwinRendersLikeTheFileWithoutTextures) {
    const std::string with = quads_file(true, "untextured_with"), without = quads_file(false, "untextured_without");
    SceneOptions off;
    off.textures = false;
    const Scene twin = load_scene(with, off), stripped = load_scene(without), textured = load_scene(with);
    ASSERT_EQ(textured.textures.size(), 2u);
    EXPECT_TRUE(twin.textures.empty());
    ASSERT_EQ(twin.meshes().size(), stripped.meshes().size());
    for (size_t m = 0; m < twin.meshes().size(); ++m) {
        const Mesh& mesh = twin.meshes()[m];
        EXPECT_EQ(mesh.material.texture, -1) << m;
        EXPECT_EQ(mesh.material.emissive_texture, -1) << m;
        EXPECT_TRUE(mesh.uvs.empty() && mesh.emissive_uvs.empty()) << m;  // no attribute left to interpolate
        EXPECT_TRUE(mesh.material.same_bits(stripped.meshes()[m].material)) << m;
    }
    for (Mode mode : {Mode::Pixel, Mode::Vertex, Mode::Flat}) {
        for (bool tiled : {false, true}) {
            const Framebuffer a = render(twin, tiled, mode), b = render(stripped, tiled, mode),
                              t = render(textured, tiled, mode);
            const std::string where = std::string(mode_name(mode)) + (tiled ? " tiled" : " reference");
            EXPECT_EQ(a.color, b.color) << where;
            EXPECT_EQ(a.depth, b.depth) << where;
            EXPECT_NE(t.color, b.color) << "the textures must show in this view, or the test proves nothing";
        }
    }
}

// A built-in scene goes through remove_textures itself: the geometry and
// colours kept, every texture reference and texture coordinate dropped, and
// both paths draw the result alike (and unlike the textured plane).
TEST(Untextured, BuiltInTexturedPlaneLosesOnlyItsTextures) {
    SceneOptions off;
    off.textures = false;
    const Scene textured = load_scene("textured-plane"), twin = load_scene("textured-plane", off);
    ASSERT_FALSE(textured.textures.empty());
    EXPECT_TRUE(twin.textures.empty());
    ASSERT_EQ(twin.meshes().size(), textured.meshes().size());
    for (size_t m = 0; m < twin.meshes().size(); ++m) {
        const Mesh &a = twin.meshes()[m], &b = textured.meshes()[m];
        EXPECT_EQ(a.positions, b.positions);
        EXPECT_EQ(a.normals, b.normals);
        EXPECT_EQ(a.colors, b.colors);
        EXPECT_EQ(a.indices, b.indices);
        EXPECT_EQ(a.material.texture, -1);
        EXPECT_EQ(a.material.emissive_texture, -1);
        EXPECT_TRUE(a.uvs.empty() && a.emissive_uvs.empty());
        EXPECT_EQ(a.material.alpha, b.material.alpha);
        EXPECT_EQ(a.material.emissive, b.material.emissive);
    }
    const Framebuffer ref = render(twin, false, Mode::Pixel), tiled = render(twin, true, Mode::Pixel);
    EXPECT_EQ(ref.color, tiled.color);
    EXPECT_NE(ref.color, render(textured, false, Mode::Pixel).color);
}

// Untextured, a glTF file's images are never read: an undecodable one gives
// the textured load its warning and the untextured load none.
TEST(Untextured, GltfImagesAreNotDecoded) {
    GltfBuilder b;
    const int pos = b.add_floats(test::kTrianglePositions, "VEC3", 3);
    const int uv = b.add_floats({0, 0, 1, 0, 0, 1}, "VEC2", 2);
    b.json["images"] = {{{"bufferView", b.add_view(std::vector<uint8_t>{0x89, 'P', 'N', 'G', 1, 2, 3})},
                         {"mimeType", "image/png"}}};
    b.json["textures"] = {{{"source", 0}}};
    b.json["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
    b.add_mesh_node({{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}}}, {"material", 0}});
    const auto path = (test::test_folder("untextured_broken_image") / "scene.gltf").string();
    b.write_embedded(path);
    SceneOptions off;
    off.textures = false;
    EXPECT_EQ(read_gltf_file(path, {}).warnings.size(), 1u);
    const GltfLoad untextured = read_gltf_file(path, off);
    EXPECT_TRUE(untextured.warnings.empty()) << untextured.warnings[0];
    EXPECT_EQ(untextured.scene.triangle_count(), 1u);
}

}  // namespace
}  // namespace raster
