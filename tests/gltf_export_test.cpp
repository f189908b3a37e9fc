// raster export: the built-in scenes (and textured samples) written as glTF
// load back into the same triangles and render the same bytes; raster info's
// flags reproduce the automatic view exactly.
#include <fstream>
#include <sys/wait.h>

#include <gtest/gtest.h>

#include "core/frame.h"
#include "core/reference.h"
#include "gltf_builder.h"
#include "png_bytes.h"
#include "scenes/gltf.h"
#include "test_util.h"
#include "tiler/tiled_renderer.h"

namespace raster {
namespace {

namespace fs = std::filesystem;

void expect_same_triangles(const Scene& a, const Scene& b) {
    ASSERT_EQ(a.triangle_count(), b.triangle_count());
    for (size_t i = 0; i < a.triangle_count(); ++i) {
        const Triangle s = test::triangle_at(a, i), t = test::triangle_at(b, i);
        ASSERT_EQ(s.pos, t.pos) << i;
        ASSERT_EQ(s.normal, t.normal) << i;
        ASSERT_EQ(s.rho, t.rho) << i;
        ASSERT_EQ(s.texture, t.texture) << i;
        if (s.texture >= 0) {
            ASSERT_EQ(s.uv, t.uv) << i;
        }
        // The material: MASK, emission, COLOR_0's alpha.
        ASSERT_EQ(s.alpha, t.alpha) << i;
        ASSERT_EQ(s.alpha_cutoff, t.alpha_cutoff) << i;
        ASSERT_EQ(s.color_alpha, t.color_alpha) << i;
        ASSERT_EQ(s.emissive, t.emissive) << i;
        ASSERT_EQ(s.emissive_texture, t.emissive_texture) << i;
        if (s.emissive_texture >= 0) {
            ASSERT_EQ(s.emissive_uv, t.emissive_uv) << i;
        }
    }
    ASSERT_EQ(a.textures.size(), b.textures.size());
    for (size_t i = 0; i < a.textures.size(); ++i) {
        EXPECT_EQ(a.textures[i].width, b.textures[i].width);
        EXPECT_EQ(a.textures[i].texels, b.textures[i].texels);
        EXPECT_EQ(a.textures[i].wrap_s, b.textures[i].wrap_s);
        EXPECT_EQ(a.textures[i].wrap_t, b.textures[i].wrap_t);
        EXPECT_EQ(a.textures[i].mag, b.textures[i].mag);
        EXPECT_EQ(a.textures[i].min, b.textures[i].min);
        EXPECT_EQ(a.textures[i].mip, b.textures[i].mip);
    }
}

void expect_same_renders(const Scene& a, const Scene& b, RenderSettings s, int w, int h) {
    ReferenceRenderer reference;
    TiledRenderer tiled;
    for (Mode mode : kAllModes) {
        SCOPED_TRACE(mode_name(mode));
        s.mode = mode;
        Framebuffer fa(w, h), fb(w, h), ft(w, h);
        reference.render(a, s, fa);
        reference.render(b, s, fb);
        tiled.render(b, s, ft);
        EXPECT_EQ(fa.color, fb.color);
        EXPECT_EQ(fa.depth, fb.depth);
        EXPECT_EQ(fb.color, ft.color);
    }
}

void round_trip(const std::string& spec, const std::string& extension) {
    SCOPED_TRACE(spec + " as " + extension);
    Scene original = load_scene(spec);
    fs::path out = test::test_folder("export_" + std::to_string(std::hash<std::string>{}(spec + extension))) /
                   ("scene" + extension);
    EXPECT_TRUE(write_gltf(original, out.string()).empty());
    GltfLoad loaded = read_gltf_file(out.string(), {});
    EXPECT_TRUE(loaded.warnings.empty());
    expect_same_triangles(original, loaded.scene);
    RenderSettings s;  // SPEC's default camera and light
    s.camera.focal = 120;
    expect_same_renders(original, loaded.scene, s, 160, 120);
    // The exported camera node is SPEC's default camera.
    SceneOptions camera;
    camera.camera = 0;
    GltfLoad with_camera = read_gltf_file(out.string(), camera);
    ASSERT_TRUE(with_camera.scene.view);
    EXPECT_EQ(with_camera.scene.view->position, glm::vec3(0, 0, -3.001f));
    EXPECT_EQ(with_camera.scene.view->rotation, glm::mat3(1.0f));
    EXPECT_FLOAT_EQ(with_camera.scene.view->focal_over_height, 1.0f);
}

TEST(GltfExport, CornellBoxGlb) { round_trip("cornell", ".glb"); }
TEST(GltfExport, CornellBoxGltf) { round_trip("cornell", ".gltf"); }
TEST(GltfExport, SphereGridGlb) { round_trip("sphere-grid:2", ".glb"); }

TEST(GltfExport, TexturedSampleRoundTrips) {
    fs::path duck = fs::path(RASTER_SHARED_DIR) / "gltf-samples" / "Duck" / "glTF" / "Duck.gltf";
    if (!fs::exists(duck)) GTEST_SKIP() << "no glTF samples at " << duck.parent_path() << " (../shared absent)";
    Scene original = read_gltf_file(duck.string(), {}).scene;
    ASSERT_EQ(original.textures.size(), 1u);
    fs::path out = test::test_folder("export_duck") / "duck.glb";
    EXPECT_TRUE(write_gltf(original, out.string()).empty());  // 8-bit sRGB texels: exact
    Scene loaded = read_gltf_file(out.string(), {}).scene;
    expect_same_triangles(original, loaded);
    RenderSettings s;
    s.camera.position = original.view->position;
    s.camera.focal = 96;
    s.light = *original.light;
    expect_same_renders(original, loaded, s, 96, 96);
}

// Materials beyond a base colour texture survive the export: a textured MASK
// with the texture's alpha and COLOR_0's, an emission past 1 (written as a
// factor in [0, 1] times KHR_materials_emissive_strength) with its own
// texture on its own uv set, and an untextured emitter. Before, the export
// wrote a white opaque material per texture and dropped all of this.
TEST(GltfExport, MaskEmissionAndColorAlphaRoundTrip) {
    test::GltfBuilder b;
    int pos = b.add_floats({-1, -1, 0, 1, -1, 0, 0, 1, 0, 1, 1, 0.5f, 2, 1, 0.5f, 1.5f, 2, 0.5f}, "VEC3", 3);
    int uv0 = b.add_floats({0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}, "VEC2", 2);
    int uv1 = b.add_floats({0.5f, 0.5f, 0.25f, 0, 1, 1, 0, 0, 1, 1, 0, 1}, "VEC2", 2);
    int color = b.add_floats({1, 1, 1, 0.25f, 1, 0.5f, 1, 0.75f, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1}, "VEC4", 4);
    const std::vector<uint8_t> rgba = {255, 0, 0, 40, 0, 255, 0, 255, 0, 0, 255, 128, 255, 255, 255, 200};
    b.json["images"] = {{{"bufferView", b.add_view(test::png_rgba(2, 2, rgba))}, {"mimeType", "image/png"}},
                        {{"bufferView", b.add_view(test::png(2, 1, {10, 20, 30, 200, 100, 0}))}, {"mimeType", "image/png"}}};
    b.json["textures"] = {{{"source", 0}}, {{"source", 1}}};
    b.json["materials"] = {
        {{"alphaMode", "MASK"}, {"alphaCutoff", 0.3},
         {"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.75, 1, 0.9}}, {"baseColorTexture", {{"index", 0}}}}},
         {"emissiveFactor", {1, 0.5, 0.25}}, {"emissiveTexture", {{"index", 1}, {"texCoord", 1}}},
         {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 3.3}}}}}},
        {{"emissiveFactor", {0.125, 0.75, 0.5}}}};
    b.json["extensionsUsed"] = {"KHR_materials_emissive_strength"};
    nlohmann::json attributes = {{"POSITION", pos}, {"TEXCOORD_0", uv0}, {"TEXCOORD_1", uv1}, {"COLOR_0", color}};
    b.add_mesh_node({{"attributes", attributes}, {"material", 0}});
    b.add_mesh_node({{"attributes", attributes}, {"material", 1}});
    fs::path source = test::test_folder("export_materials") / "scene.gltf";
    b.write_embedded(source);
    GltfLoad original = read_gltf_file(source.string(), {});
    const Triangle t = test::triangle_at(original.scene, 0);
    ASSERT_EQ(t.alpha_cutoff, 0.3f);  // the scene does hold what the test means to carry over
    ASSERT_GT(t.emissive.x, 1.0f);
    ASSERT_GE(t.emissive_texture, 0);
    ASSERT_EQ(t.color_alpha[0], 0.25f);
    for (const char* extension : {".glb", ".gltf"}) {
        SCOPED_TRACE(extension);
        fs::path out = test::test_folder("export_materials") / (std::string("out") + extension);
        EXPECT_TRUE(write_gltf(original.scene, out.string()).empty());
        GltfLoad loaded = read_gltf_file(out.string(), {});
        EXPECT_TRUE(loaded.warnings.empty());
        expect_same_triangles(original.scene, loaded.scene);
        expect_same_renders(original.scene, loaded.scene, settings_for_scene(original.scene, 96, 72), 96, 72);
    }
}

// Runs raster with `args`; returns the exit status, stdout in `out`.
int raster(const std::string& args, std::string* out = nullptr) {
    fs::path capture = fs::temp_directory_path() / ("raster_gltf_cli_" + std::to_string(getpid()) + ".txt");
    int raw = std::system((std::string(RASTER_BIN) + " " + args + " > " + capture.string()).c_str());
    if (out) {
        std::ifstream in(capture);
        out->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

std::string file_bytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(GltfExportCli, ExportedCornellRendersTheSameBytes) {
    fs::path dir = test::test_folder("cli_export");
    ASSERT_EQ(raster("export --scene cornell --out " + (dir / "box.glb").string()), 0);
    ASSERT_EQ(raster("render --scene cornell --size 120x90 --out " + (dir / "a.png").string()), 0);
    // The glb frames itself automatically (and encodes sRGB): give SPEC's defaults explicitly.
    ASSERT_EQ(raster("render --scene " + (dir / "box.glb").string() +
                     " --size 120x90 --cam 0,0,-3.001 --yaw 0 --light 0,-0.5,-0.7 --light-power 1.1 --indirect 0.5"
                     " --encoding linear --out " +
                     (dir / "b.png").string()),
              0);
    EXPECT_EQ(file_bytes(dir / "a.png"), file_bytes(dir / "b.png"));
    EXPECT_EQ(raster("export --scene cornell --out " + (dir / "box.obj").string()), 2);
}

TEST(GltfInfoCli, PrintedFlagsReproduceTheAutomaticView) {
    // An off-centre, tilted quad so that every number in the flags matters.
    test::GltfBuilder b;
    int pos = b.add_floats({1.25f, 0.5f, -3, 4.5f, 0.75f, -2, 1.5f, 2.5f, -1, 4, 3, 0.5f}, "VEC3", 3);
    int idx = b.add_accessor(b.add_view(std::vector<uint8_t>{0, 1, 2, 2, 1, 3}), 0, test::kUByte, 6, "SCALAR");
    b.add_mesh_node({{"attributes", {{"POSITION", pos}}}, {"indices", idx}});
    fs::path dir = test::test_folder("cli_info");
    fs::path scene = dir / "quad.gltf";
    b.write_embedded(scene);
    std::string info;
    ASSERT_EQ(raster("info " + scene.string(), &info), 0);
    EXPECT_NE(info.find("triangles: 2\n"), std::string::npos) << info;
    // No NORMAL: face normals, so each triangle has 3 vertices of its own.
    EXPECT_NE(info.find("vertices: 6 in 1 meshes\n"), std::string::npos) << info;
    const std::string marker = "automatic view: raster render ";
    size_t at = info.find(marker);
    ASSERT_NE(at, std::string::npos) << info;
    std::string flags = info.substr(at + marker.size());
    flags = flags.substr(0, flags.find('\n'));
    EXPECT_NE(flags.find("--yaw 0 --pitch 0 --roll 0"), std::string::npos) << flags;
    EXPECT_NE(flags.find("--encoding srgb"), std::string::npos) << flags;  // glTF's automatic view
    ASSERT_EQ(raster("render --scene " + scene.string() + " --size 97x61 --out " + (dir / "auto.png").string()), 0);
    // --encoding linear changes the picture (the quad is lit, not black or white).
    std::string linear = flags;
    linear.replace(linear.find("--encoding srgb"), 15, "--encoding linear");
    ASSERT_EQ(raster("render " + linear + " --size 97x61 --out " + (dir / "lin.png").string()), 0);
    EXPECT_NE(file_bytes(dir / "auto.png"), file_bytes(dir / "lin.png"));
    // The flags override the automatic view with the same numbers.
    ASSERT_EQ(raster("render " + flags + " --size 97x61 --out " + (dir / "flags.png").string()), 0);
    EXPECT_EQ(file_bytes(dir / "auto.png"), file_bytes(dir / "flags.png"));
    // And they are not a no-op: moving the camera changes the image.
    ASSERT_EQ(raster("render --scene " + scene.string() + " --cam 0,0,-20 --size 97x61 --out " +
                     (dir / "moved.png").string()),
              0);
    EXPECT_NE(file_bytes(dir / "auto.png"), file_bytes(dir / "moved.png"));
}

}  // namespace
}  // namespace raster
