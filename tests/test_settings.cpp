// The frame settings (core/frame.h): settings_for_scene against values
// written out from SPEC.md by hand, and `raster render`'s flags applied on
// top of it (apps/options.cpp's resolve).
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "apps/options.h"
#include "core/frame.h"
#include "gltf_builder.h"
#include "scenes/registry.h"

namespace raster {
namespace {

using test::GltfBuilder;

void expect_same(const RenderSettings& a, const RenderSettings& b) {
    EXPECT_EQ(a.camera.position, b.camera.position);
    EXPECT_EQ(a.camera.rotation, b.camera.rotation);
    EXPECT_EQ(a.camera.focal, b.camera.focal);
    EXPECT_EQ(a.light.position, b.light.position);
    EXPECT_EQ(a.light.power, b.light.power);
    EXPECT_EQ(a.light.indirect, b.light.indirect);
    EXPECT_EQ(a.mode, b.mode);
    EXPECT_EQ(a.near, b.near);
    EXPECT_EQ(a.encoding, b.encoding);
}

// SPEC.md "Camera" and "Lighting", as the text gives them.
void expect_spec_defaults(const RenderSettings& s, int height) {
    EXPECT_EQ(s.camera.position, glm::vec3(0.0f, 0.0f, -3.001f));
    EXPECT_EQ(s.camera.rotation, glm::mat3(1.0f));
    EXPECT_EQ(s.camera.focal, static_cast<float>(height));
    EXPECT_EQ(s.light.position, glm::vec3(0.0f, -0.5f, -0.7f));
    EXPECT_EQ(s.light.power, glm::vec3(1.1f));
    EXPECT_EQ(s.light.indirect, glm::vec3(0.5f));
    EXPECT_EQ(s.near, 1e-3f);
    EXPECT_EQ(s.encoding, Encoding::Linear);
    EXPECT_EQ(s.mode, Mode::Pixel);
}

// The glTF triangle (0,0,0), (1,0,0), (0,1,0) and two perspective camera
// nodes, unrotated at glTF (1, 2, 3): yfov 0.8 and 1.5.
std::string camera_file() {
    GltfBuilder b;
    b.add_mesh_node({{"attributes", {{"POSITION", b.add_floats(test::kTrianglePositions, "VEC3", 3)}}}});
    b.json["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}}},
                         {{"type", "perspective"}, {"perspective", {{"yfov", 1.5}, {"znear", 0.1}}}}};
    b.add_node({{"camera", 0}, {"translation", {1, 2, 3}}}, true);
    b.add_node({{"camera", 1}, {"translation", {1, 2, 3}}}, true);
    auto path = test::test_folder("settings") / "camera.gltf";
    b.write_embedded(path);
    return path.string();
}

TEST(Settings, GltfCameraFocalComesFromItsYfov) {
    const std::string file = camera_file();
    const double yfovs[] = {0.8, 1.5};
    for (int camera : {0, 1}) {
        SceneOptions options;
        options.camera = camera;
        Scene scene = load_scene(file, options);
        for (auto [w, h] : {std::pair{640, 360}, {100, 1080}, {1, 1}}) {
            SCOPED_TRACE(testing::Message() << "camera " << camera << " at " << w << "x" << h);
            RenderSettings s = settings_for_scene(scene, w, h);
            // SPEC.md: f = H / (2 tan(yfov / 2)); float within a few ulps of it.
            const double f = h / (2.0 * std::tan(yfovs[camera] / 2.0));
            EXPECT_NEAR(s.camera.focal, f, 1e-6 * f);
            // glTF (x, y, z) -> (x, -y, -z); an unrotated glTF camera looks
            // along glTF -z, renderer +z, with glTF's up renderer -y: R = I.
            EXPECT_EQ(s.camera.position, glm::vec3(1.0f, -2.0f, -3.0f));
            EXPECT_EQ(s.camera.rotation, glm::mat3(1.0f));
            // Bounding sphere: box centre (0.5, -0.5, 0), radius sqrt(0.5);
            // near 1e-3 r, light at the camera with P = pi d^2, d^2 = 11.5.
            EXPECT_NEAR(s.near, 1e-3 * std::sqrt(0.5), 1e-9);
            EXPECT_EQ(s.light.position, s.camera.position);
            EXPECT_NEAR(s.light.power.x, std::numbers::pi * 11.5, 1e-5);
            EXPECT_EQ(s.light.power.x, s.light.power.y);
            EXPECT_EQ(s.light.power.x, s.light.power.z);
            EXPECT_EQ(s.light.indirect, glm::vec3(0.5f));
            EXPECT_EQ(s.encoding, Encoding::Srgb);  // SPEC.md: a glTF scene's automatic view
            EXPECT_EQ(s.mode, Mode::Pixel);
        }
    }
}

TEST(Settings, AutomaticFramingKeepsFocalAtTheHeight) {
    Scene scene = load_scene(camera_file());  // no --camera: framed automatically
    for (int h : {1, 360, 1081}) {
        RenderSettings s = settings_for_scene(scene, 640, h);
        EXPECT_EQ(s.camera.focal, static_cast<float>(h));
        EXPECT_EQ(s.camera.rotation, glm::mat3(1.0f));
        EXPECT_EQ(s.encoding, Encoding::Srgb);
    }
}

TEST(Settings, SceneWithoutAViewGetsSpecDefaults) {
    for (const char* spec : {"cornell", "sphere-grid:2", "textured-plane"}) {
        SCOPED_TRACE(spec);
        Scene scene = load_scene(spec);
        expect_spec_defaults(settings_for_scene(scene, 640, 360), 360);
        expect_spec_defaults(settings_for_scene(scene, 7, 1000), 1000);
    }
    expect_spec_defaults(settings_for_scene(Scene{}, 500, 500), 500);
}

TEST(Settings, ALightWithoutAViewKeepsTheDefaultCamera) {
    Scene scene;
    scene.light = Light{{5.0f, 6.0f, 7.0f}, {2.0f, 3.0f, 4.0f}, {0.1f, 0.2f, 0.3f}};
    RenderSettings s = settings_for_scene(scene, 64, 48);
    EXPECT_EQ(s.light.position, glm::vec3(5.0f, 6.0f, 7.0f));
    EXPECT_EQ(s.light.power, glm::vec3(2.0f, 3.0f, 4.0f));
    EXPECT_EQ(s.light.indirect, glm::vec3(0.1f, 0.2f, 0.3f));
    EXPECT_EQ(s.camera.position, glm::vec3(0.0f, 0.0f, -3.001f));
    EXPECT_EQ(s.camera.focal, 48.0f);
    EXPECT_EQ(s.encoding, Encoding::Linear);
}

// `raster render` without view flags draws settings_for_scene; each flag
// replaces its own part only.
TEST(Settings, RenderFlagsOverrideTheAutomaticView) {
    cli::ViewFlags flags;
    flags.scene = camera_file();
    flags.camera = "1";
    flags.size = "320x200";
    SceneOptions options;
    options.camera = 1;
    const RenderSettings automatic = settings_for_scene(load_scene(flags.scene, options), 320, 200);
    expect_same(cli::resolve(flags).settings, automatic);

    flags.mode = "flat";
    flags.focal = "77";
    flags.near = "0.25";
    flags.encoding = "linear";
    flags.cam = "4,5,6";
    flags.light = "7,8,9";
    RenderSettings expected = automatic;
    expected.mode = Mode::Flat;
    expected.camera.focal = 77.0f;
    expected.near = 0.25f;
    expected.encoding = Encoding::Linear;
    expected.camera.position = glm::vec3(4.0f, 5.0f, 6.0f);
    expected.light.position = glm::vec3(7.0f, 8.0f, 9.0f);
    expect_same(cli::resolve(flags).settings, expected);

    flags.light_power = "3";
    flags.indirect = "0.25,0.5,0.75";
    flags.yaw = "0.5";
    expected.light.power = glm::vec3(3.0f);
    expected.light.indirect = glm::vec3(0.25f, 0.5f, 0.75f);
    expected.camera.rotation = rotation_from_angles(0.5f, 0.0f, 0.0f);
    expect_same(cli::resolve(flags).settings, expected);
}

}  // namespace
}  // namespace raster
