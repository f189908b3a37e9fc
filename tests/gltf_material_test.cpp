// glTF materials (SPEC.md "Textures, materials and output encoding"):
// KHR_texture_transform and texCoord override, specular-glossiness diffuse,
// and bad texture input, against values worked out by hand.
#include <cfloat>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "gltf_builder.h"
#include "core/frame.h"
#include "core/reference.h"
#include "png_bytes.h"
#include "scenes/gltf.h"
#include "scenes/gltf_image.h"
#include "test_util.h"

namespace raster {
namespace {

using test::GltfBuilder;
using nlohmann::json;

GltfLoad load(GltfBuilder& b, const std::string& name) {
    auto dir = test::test_folder(name);
    b.write_embedded(dir / "scene.gltf");
    return read_gltf_file((dir / "scene.gltf").string(), {});
}

// One triangle with TEXCOORD_0 = (0,0) (1,0) (0,1) and TEXCOORD_1 = (0.5,0.5)
// (0.25,0) (1,1), material 0 given by the caller.
void textured_triangle(GltfBuilder& b, json material) {
    int pos = b.add_floats(test::kTrianglePositions, "VEC3", 3);
    int uv0 = b.add_floats({0, 0, 1, 0, 0, 1}, "VEC2", 2);
    int uv1 = b.add_floats({0.5f, 0.5f, 0.25f, 0, 1, 1}, "VEC2", 2);
    b.json["images"] = {{{"bufferView", b.add_view(test::png(2, 1, {255, 0, 0, 0, 0, 255}))}, {"mimeType", "image/png"}}};
    b.json["textures"] = {{{"source", 0}}};
    b.json["materials"] = {material};
    b.add_mesh_node({{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv0}, {"TEXCOORD_1", uv1}}}, {"material", 0}});
}

// uv' = T R S (u, v, 1) with R = [[cos r, sin r], [-sin r, cos r]] (rows).
glm::dvec2 by_hand(glm::dvec2 uv, glm::dvec2 offset, double r, glm::dvec2 scale) {
    double x = uv.x * scale.x, y = uv.y * scale.y;
    return {std::cos(r) * x + std::sin(r) * y + offset.x, -std::sin(r) * x + std::cos(r) * y + offset.y};
}

TEST(GltfMaterial, TextureTransformAppliedToEveryCorner) {
    GltfBuilder b;
    const double r = std::numbers::pi / 2;  // a quarter turn: (1, 0) -> (0, -1) before the offset
    textured_triangle(b, {{"pbrMetallicRoughness",
                           {{"baseColorTexture",
                             {{"index", 0},
                              {"extensions",
                               {{"KHR_texture_transform",
                                 {{"offset", {0.25, 0.5}}, {"rotation", r}, {"scale", {2, 3}}}}}}}}}}});
    GltfLoad loaded = load(b, "texture_transform");
    ASSERT_EQ(loaded.scene.triangle_count(), 1u);
    const Triangle t = test::triangle_at(loaded.scene, 0);
    ASSERT_EQ(t.texture, 0);
    const glm::dvec2 uv0[3] = {{0, 0}, {1, 0}, {0, 1}};
    for (int k = 0; k < 3; ++k) {
        glm::dvec2 want = by_hand(uv0[k], {0.25, 0.5}, r, {2, 3});
        EXPECT_NEAR(t.uv[k].x, want.x, 1e-6) << k;
        EXPECT_NEAR(t.uv[k].y, want.y, 1e-6) << k;
    }
    // Corner 1 by hand: S (1, 0) = (2, 0); R turns it to (0, -2); T adds (0.25, 0.5).
    EXPECT_NEAR(t.uv[1].x, 0.25, 1e-6);
    EXPECT_NEAR(t.uv[1].y, -1.5, 1e-6);
}

TEST(GltfMaterial, TextureTransformTexCoordOverridesTheSet) {
    GltfBuilder b;
    textured_triangle(b, {{"pbrMetallicRoughness",
                           {{"baseColorTexture",
                             {{"index", 0}, {"texCoord", 0}, {"extensions", {{"KHR_texture_transform", {{"texCoord", 1}}}}}}}}}});
    GltfLoad loaded = load(b, "texture_transform_texcoord");
    const Triangle t = test::triangle_at(loaded.scene, 0);
    ASSERT_EQ(t.texture, 0);
    EXPECT_EQ(t.uv[0], glm::vec2(0.5f, 0.5f));
    EXPECT_EQ(t.uv[1], glm::vec2(0.25f, 0.0f));
    EXPECT_EQ(t.uv[2], glm::vec2(1.0f, 1.0f));
}

TEST(GltfMaterial, NanTransformOrMissingSetIsAWarningAndNoTexture) {
    {
        GltfBuilder b;
        // JSON has no NaN: a value that is not a number stands for one.
        textured_triangle(b, {{"pbrMetallicRoughness",
                               {{"baseColorTexture",
                                 {{"index", 0}, {"extensions", {{"KHR_texture_transform", {{"rotation", "NaN"}}}}}}}}}});
        GltfLoad loaded = load(b, "texture_transform_inf");
        ASSERT_EQ(loaded.scene.triangle_count(), 1u);
        EXPECT_EQ(test::triangle_at(loaded.scene, 0).texture, -1);
        ASSERT_FALSE(loaded.warnings.empty());
        EXPECT_NE(loaded.warnings[0].find("KHR_texture_transform"), std::string::npos) << loaded.warnings[0];
    }
    {
        GltfBuilder b;
        textured_triangle(b, {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}, {"texCoord", 5}}}}}});
        GltfLoad loaded = load(b, "missing_texcoord");
        ASSERT_EQ(loaded.scene.triangle_count(), 1u);
        EXPECT_EQ(test::triangle_at(loaded.scene, 0).texture, -1);
        ASSERT_FALSE(loaded.warnings.empty());
        EXPECT_NE(loaded.warnings.back().find("TEXCOORD_5"), std::string::npos) << loaded.warnings.back();
    }
}

// An offset or scale that is finite as a double but takes a coordinate past
// float's range (1e39) made infinite uv, i.e. NaN once interpolated, and a
// texel picked by the sampler's NaN rule: now a warning and no texture.
TEST(GltfMaterial, TransformPastFloatRangeIsAWarningAndNoTexture) {
    const std::pair<json, int> cases[] = {
        {{{"offset", {1e39, 0}}}, -1}, {{{"scale", {1, 1e39}}}, -1}, {{{"scale", {1e38, 1}}}, 0}};
    for (const auto& [transform, texture] : cases) {
        SCOPED_TRACE(transform.dump());
        GltfBuilder b;
        textured_triangle(b, {{"pbrMetallicRoughness",
                               {{"baseColorTexture", {{"index", 0}, {"extensions", {{"KHR_texture_transform", transform}}}}}}}});
        GltfLoad loaded = load(b, "texture_transform_overflow");
        ASSERT_EQ(loaded.scene.triangle_count(), 1u);
        const Triangle t = test::triangle_at(loaded.scene, 0);
        EXPECT_EQ(t.texture, texture);
        if (texture < 0) {
            ASSERT_EQ(loaded.warnings.size(), 1u);
            EXPECT_NE(loaded.warnings[0].find("past float's range; texture ignored"), std::string::npos)
                << loaded.warnings[0];
        } else {
            EXPECT_TRUE(loaded.warnings.empty());
            EXPECT_EQ(t.uv[1], glm::vec2(1e38f, 0.0f));  // (1, 0) scaled: the largest uv that still fits
        }
    }
}

TEST(GltfMaterial, SpecularGlossinessDiffuseIsTheBaseColour) {
    GltfBuilder b;
    textured_triangle(b, {{"extensions",
                           {{"KHR_materials_pbrSpecularGlossiness",
                             {{"diffuseFactor", {0.5, 0.25, 0.125, 1}}, {"diffuseTexture", {{"index", 0}, {"texCoord", 1}}}}}}}});
    GltfLoad loaded = load(b, "spec_gloss");
    const Triangle t = test::triangle_at(loaded.scene, 0);
    for (const glm::vec3& rho : t.rho) EXPECT_EQ(rho, glm::vec3(0.5f, 0.25f, 0.125f));
    ASSERT_EQ(t.texture, 0);
    EXPECT_EQ(t.uv[0], glm::vec2(0.5f, 0.5f));  // TEXCOORD_1
}

// A metallic-roughness base colour wins over the extension's diffuse.
TEST(GltfMaterial, MetallicRoughnessBaseColourWinsOverDiffuse) {
    GltfBuilder b;
    textured_triangle(b, {{"pbrMetallicRoughness", {{"baseColorFactor", {0.75, 0.75, 0.75, 1}}}},
                          {"extensions", {{"KHR_materials_pbrSpecularGlossiness", {{"diffuseFactor", {0.5, 0.25, 0.125, 1}}}}}}});
    GltfLoad loaded = load(b, "spec_gloss_mr");
    for (const glm::vec3& rho : test::triangle_at(loaded.scene, 0).rho) EXPECT_EQ(rho, glm::vec3(0.75f));
    EXPECT_EQ(test::triangle_at(loaded.scene, 0).texture, -1);
}

TEST(GltfMaterial, AlphaModeMaskKeepsCutoffAndFactorAlpha) {
    GltfBuilder b;
    textured_triangle(b, {{"alphaMode", "MASK"}, {"alphaCutoff", 0.3},
                          {"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 0.75}}, {"baseColorTexture", {{"index", 0}}}}}});
    GltfLoad loaded = load(b, "alpha_mask");
    const Triangle t = test::triangle_at(loaded.scene, 0);
    EXPECT_EQ(t.alpha_cutoff, 0.3f);
    EXPECT_EQ(t.alpha, 0.75f);
    GltfBuilder d;  // default cutoff 0.5; without a texture a factor alpha below it discards everything
    textured_triangle(d, {{"alphaMode", "MASK"}, {"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 0.25}}}}});
    EXPECT_EQ(load(d, "alpha_mask_untextured").scene.triangle_count(), 0u);
}

TEST(GltfMaterial, AlphaModeBlendIsOpaqueWithOneWarning) {
    GltfBuilder b;
    textured_triangle(b, {{"alphaMode", "BLEND"}, {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    b.add_mesh_node(b.json["meshes"][0]["primitives"][0]);  // a second primitive, same material
    GltfLoad loaded = load(b, "alpha_blend");
    EXPECT_EQ(loaded.scene.triangle_count(), 2u);
    EXPECT_EQ(test::triangle_at(loaded.scene, 0).alpha_cutoff, -1.0f);
    ASSERT_EQ(loaded.warnings.size(), 1u);
    EXPECT_NE(loaded.warnings[0].find("BLEND"), std::string::npos) << loaded.warnings[0];
}

// SPEC.md "Emissive": E = emissiveFactor x strength, the emissive texture
// read through its own texCoord set and KHR_texture_transform.
TEST(GltfMaterial, EmissiveFactorTimesStrengthAndItsOwnUvSet) {
    GltfBuilder b;
    textured_triangle(b, {{"emissiveFactor", {0.5, 0.25, 1}},
                          {"emissiveTexture",
                           {{"index", 0}, {"texCoord", 1},
                            {"extensions", {{"KHR_texture_transform", {{"offset", {0.25, 0}}}}}}}},
                          {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4}}}}},
                          {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    GltfLoad loaded = load(b, "emissive");
    const Triangle t = test::triangle_at(loaded.scene, 0);
    EXPECT_EQ(t.emissive, glm::vec3(2.0f, 1.0f, 4.0f));
    EXPECT_EQ(t.texture, 0);
    EXPECT_EQ(t.emissive_texture, 0);
    EXPECT_EQ(t.uv[0], glm::vec2(0.0f, 0.0f));            // TEXCOORD_0
    EXPECT_EQ(t.emissive_uv[0], glm::vec2(0.75f, 0.5f));   // TEXCOORD_1 (0.5, 0.5) + offset
    EXPECT_EQ(t.emissive_uv[1], glm::vec2(0.5f, 0.0f));
    EXPECT_EQ(t.emissive_uv[2], glm::vec2(1.25f, 1.0f));
}

TEST(GltfMaterial, EmissiveDefaultsAndBadStrength) {
    {
        GltfBuilder b;  // no emissiveFactor: black, so the texture is not even used
        textured_triangle(b, {{"emissiveTexture", {{"index", 0}}}});
        const Triangle t = test::triangle_at(load(b, "emissive_default").scene, 0);  // a copy: the load is a temporary
        EXPECT_EQ(t.emissive, glm::vec3(0.0f));
        EXPECT_EQ(t.emissive_texture, -1);
    }
    {
        GltfBuilder b;  // no strength extension: 1
        textured_triangle(b, {{"emissiveFactor", {0.5, 0.25, 1}}});
        const Triangle t = test::triangle_at(load(b, "emissive_no_strength").scene, 0);  // a copy: the load is a temporary
        EXPECT_EQ(t.emissive, glm::vec3(0.5f, 0.25f, 1.0f));
        EXPECT_EQ(t.emissive_texture, -1);
    }
    {
        GltfBuilder b;
        textured_triangle(b, {{"emissiveFactor", {1, 1, 1}},
                              {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", -1}}}}}});
        EXPECT_THROW(load(b, "emissive_bad_strength"), SceneError);
    }
    {
        GltfBuilder b;  // the emissive texture's set is missing: a warning, the factor alone
        textured_triangle(b, {{"emissiveFactor", {1, 1, 1}}, {"emissiveTexture", {{"index", 0}, {"texCoord", 3}}}});
        GltfLoad loaded = load(b, "emissive_missing_set");
        EXPECT_EQ(test::triangle_at(loaded.scene, 0).emissive_texture, -1);
        ASSERT_FALSE(loaded.warnings.empty());
        EXPECT_NE(loaded.warnings.back().find("emissive texture needs TEXCOORD_3"), std::string::npos)
            << loaded.warnings.back();
    }
}

// The images' pixel budget for the whole scene: an image of more pixels
// than the scene has left is refused before it is decoded (one image named
// by many samplers is decoded once per sampler), with a message that says so.
TEST(GltfMaterial, ImagesPastTheScenesBudgetAreRefused) {
    const std::vector<uint8_t> png = test::png(4, 4, std::vector<uint8_t>(4 * 4 * 3, 90));
    std::string problem;
    ASSERT_TRUE(gltf::decode_image(png.data(), png.size(), problem, 16)) << problem;  // exactly what is left
    EXPECT_FALSE(gltf::decode_image(png.data(), png.size(), problem, 15));
    EXPECT_NE(problem.find("the image is 4x4 pixels, more than the 15 texels left"), std::string::npos) << problem;
    EXPECT_TRUE(gltf::decode_image(png.data(), png.size(), problem));  // the default: the whole budget
    // stb gives no reason for some truncations: no empty "()" then.
    EXPECT_FALSE(gltf::decode_image(png.data(), 30, problem));
    EXPECT_EQ(problem.find("()"), std::string::npos) << problem;
}

// A palette PNG with an index past its PLTE: stb looked it up in an
// uninitialised array (stack bytes in the texture, a different picture each
// run). The palette is padded with black, so such pixels decode as opaque
// black and the others keep their colours; loading twice gives one texture.
TEST(GltfMaterial, PaletteIndexPastThePaletteIsBlack) {
    const std::vector<uint8_t> png = test::palette_png(4, 1, {255, 0, 0, 0, 0, 255}, {0, 1, 2, 200});
    std::string problem;
    std::optional<Texture> t = gltf::decode_image(png.data(), png.size(), problem);
    ASSERT_TRUE(t) << problem;
    const std::vector<uint32_t> want = {0xFF0000FFu, 0xFFFF0000u, 0xFF000000u, 0xFF000000u};  // ABGR: red, blue, black, black
    EXPECT_EQ(t->image(), want);
    // A full 256-colour palette is used as it is.
    std::vector<uint8_t> full(256 * 3);
    for (size_t i = 0; i < full.size(); ++i) full[i] = static_cast<uint8_t>(i / 3);
    const std::vector<uint8_t> full_png = test::palette_png(2, 1, full, {7, 255});
    t = gltf::decode_image(full_png.data(), full_png.size(), problem);
    ASSERT_TRUE(t) << problem;
    EXPECT_EQ(t->image(), (std::vector<uint32_t>{0xFF070707u, 0xFFFFFFFFu}));
}

// SPEC "Emissive": E = emissiveFactor x strength. A strength of 1e39 made
// E infinite as a float, so a black emissive texel gave inf x 0 = NaN: a
// black pixel where the texture says "no emission". E is capped at the
// largest float, so a black emissive texture draws as no emission at all.
TEST(GltfMaterial, EmissionPastFloatIsCappedAndBlackTexelsEmitNothing) {
    auto scene_with = [](json emission, const char* name) {
        GltfBuilder b;
        json material = {{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.5, 0.5, 1}}}}};
        material.update(emission);
        textured_triangle(b, material);
        b.json["images"][0]["bufferView"] = b.add_view(test::png(2, 1, {0, 0, 0, 0, 0, 0}));  // black
        return load(b, name);
    };
    GltfLoad strong = scene_with({{"emissiveFactor", {1, 0.5, 0}},
                                  {"emissiveTexture", {{"index", 0}}},
                                  {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 1e39}}}}}},
                                 "emissive_huge");
    GltfLoad none = scene_with(json::object(), "emissive_none");
    const Triangle t = test::triangle_at(strong.scene, 0);
    EXPECT_EQ(t.emissive, glm::vec3(FLT_MAX, FLT_MAX, 0.0f));  // 1e39 and 5e38 past FLT_MAX, 0 x 1e39 = 0
    ASSERT_EQ(t.emissive_texture, 0);
    const int W = 32, H = 32;
    ReferenceRenderer reference;
    Framebuffer a(W, H), b(W, H);
    reference.render(strong.scene, settings_for_scene(strong.scene, W, H), a);
    reference.render(none.scene, settings_for_scene(none.scene, W, H), b);
    size_t lit = 0;
    for (size_t i = 0; i < b.color.size(); ++i) lit += b.depth[i] > 0.0f;
    ASSERT_GT(lit, 0u);
    EXPECT_EQ(a.color, b.color);
}

// COLOR_0.a is in MASK's product: read per corner, and an untextured MASK
// primitive with COLOR_0 is kept for core to test per fragment.
TEST(GltfMaterial, Color0AlphaIsReadForMask) {
    GltfBuilder b;
    int pos = b.add_floats(test::kTrianglePositions, "VEC3", 3);
    int color = b.add_floats({1, 1, 1, 0.25f, 1, 1, 1, 0.5f, 1, 1, 1, 1}, "VEC4", 4);
    b.json["materials"] = {{{"alphaMode", "MASK"}, {"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 0.25}}}}}};
    b.add_mesh_node({{"attributes", {{"POSITION", pos}, {"COLOR_0", color}}}, {"material", 0}});
    GltfLoad loaded = load(b, "color0_alpha");
    const Triangle t = test::triangle_at(loaded.scene, 0);
    EXPECT_EQ(t.color_alpha[0], 0.25f);
    EXPECT_EQ(t.color_alpha[1], 0.5f);
    EXPECT_EQ(t.color_alpha[2], 1.0f);
    EXPECT_EQ(t.alpha, 0.25f);
    EXPECT_EQ(t.alpha_cutoff, 0.5f);
}

// A non-power-of-two and a 1xN image load with their full chains.
TEST(GltfMaterial, NonPowerOfTwoAndOneWideImagesLoad) {
    for (auto [w, h] : {std::pair{3, 5}, std::pair{1, 7}}) {
        GltfBuilder b;
        int pos = b.add_floats(test::kTrianglePositions, "VEC3", 3);
        int uv0 = b.add_floats({0, 0, 1, 0, 0, 1}, "VEC2", 2);
        b.json["images"] = {{{"bufferView", b.add_view(test::png(w, h, std::vector<uint8_t>(w * h * 3, 77)))}, {"mimeType", "image/png"}}};
        b.json["textures"] = {{{"source", 0}}};
        b.json["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
        b.add_mesh_node({{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv0}}}, {"material", 0}});
        GltfLoad loaded = load(b, "npot");
        ASSERT_EQ(loaded.scene.textures.size(), 1u);
        const Texture& t = loaded.scene.textures[0];
        EXPECT_EQ(t.levels.back().width, 1);
        EXPECT_EQ(t.levels.back().height, 1);
        EXPECT_EQ(t.levels.size(), w == 3 ? 3u : 3u);  // 3x5 -> 1x2 -> 1x1; 1x7 -> 1x3 -> 1x1
        EXPECT_EQ(t.texels.back() & 0xff, 77u);  // a uniform image averages to itself
    }
}

// Textures that name one image with one sampler share a decoded chain
// (one Scene texture, the image decoded once); another sampler on the same
// image is a texture of its own, with that sampler's filters.
TEST(GltfMaterial, TexturesOfOneImageAndSamplerShareOneChain) {
    GltfBuilder b;
    int pos = b.add_floats(test::kTrianglePositions, "VEC3", 3);
    int uv0 = b.add_floats({0, 0, 1, 0, 0, 1}, "VEC2", 2);
    b.json["images"] = {{{"bufferView", b.add_view(test::png(4, 4, std::vector<uint8_t>(4 * 4 * 3, 90)))}, {"mimeType", "image/png"}}};
    b.json["samplers"] = {{{"magFilter", 9729}}, {{"magFilter", 9728}}};  // LINEAR, NEAREST
    b.json["textures"] = {{{"source", 0}, {"sampler", 0}}, {{"source", 0}, {"sampler", 0}}, {{"source", 0}, {"sampler", 1}}};
    b.json["materials"] = json::array();
    for (int t = 0; t < 3; ++t) {
        b.json["materials"].push_back({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", t}}}}}});
        b.add_mesh_node({{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv0}}}, {"material", t}});
    }
    GltfLoad loaded = load(b, "shared_image");
    ASSERT_EQ(loaded.scene.textures.size(), 2u);
    std::vector<int> slots;
    for (const Mesh& m : loaded.scene.meshes()) slots.push_back(m.material.texture);
    ASSERT_EQ(slots.size(), 3u);
    EXPECT_EQ(slots[0], slots[1]);
    EXPECT_NE(slots[0], slots[2]);
    EXPECT_EQ(loaded.scene.textures[static_cast<size_t>(slots[0])].mag, Filter::Linear);
    EXPECT_EQ(loaded.scene.textures[static_cast<size_t>(slots[2])].mag, Filter::Nearest);
}

}  // namespace
}  // namespace raster
