// Automatic framing at every scene size the loader accepts: a scene scaled
// by s, framed automatically, renders the picture of the unscaled scene
// (SPEC's lighting is scale-invariant when P grows with d^2), and a scene
// outside the documented range is refused with its radius named.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/reference.h"
#include "gltf_builder.h"
#include "scenes/framing.h"
#include "scenes/gltf.h"

namespace raster {
namespace {

namespace fs = std::filesystem;

// The Cornell box as glTF, under a root node scaled by `s` (composed in
// double by the loader, like any node transform).
fs::path scaled_cornell(double s) {
    fs::path dir = test::test_folder("framing");
    fs::path plain = dir / "box.gltf";
    EXPECT_TRUE(write_gltf(load_scene("cornell"), plain.string()).empty());
    nlohmann::json j = nlohmann::json::parse(std::ifstream(plain));
    nlohmann::json& scene = j["scenes"][j.value("scene", 0)];
    j["nodes"].push_back({{"children", scene["nodes"]}, {"scale", {s, s, s}}});
    scene["nodes"] = {j["nodes"].size() - 1};
    fs::path out = dir / "scaled.gltf";
    std::ofstream(out) << j.dump();
    return out;
}

constexpr int kSize = 96;

Framebuffer render_scaled(double s, Mode mode) {
    Scene scene = read_gltf_file(scaled_cornell(s).string(), {}).scene;
    RenderSettings settings = settings_for_scene(scene, kSize, kSize);  // as `raster render` draws it
    settings.mode = mode;
    Framebuffer fb(kSize, kSize);
    ReferenceRenderer().render(scene, settings, fb);
    return fb;
}

// Pixels whose coverage differs, and covered pixels whose colour differs by
// more than one level in some channel.
struct Difference {
    int coverage = 0, colour = 0, covered = 0;
};
Difference compare(const Framebuffer& a, const Framebuffer& b) {
    Difference d;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            size_t i = static_cast<size_t>(y) * a.width + x;
            bool ca = a.depth[i] > 0.0f, cb = b.depth[i] > 0.0f;
            d.covered += ca;
            if (ca != cb) ++d.coverage;
            if (!ca || !cb) continue;
            glm::ivec3 pa(a.rgb(x, y)), pb(b.rgb(x, y));
            glm::ivec3 diff = glm::abs(pa - pb);
            if (std::max({diff.x, diff.y, diff.z}) > 1) ++d.colour;
        }
    return d;
}

TEST(Framing, EveryScaleInRangeRendersTheUnscaledPicture) {
    const double unit_radius = std::sqrt(3.0);  // the box spans [-1, 1]^3
    const double scales[] = {1e-6, 1e-3, 1e3, 1e9, kMinSceneRadius / unit_radius * 1.001,
                             kMaxSceneRadius / unit_radius * 0.999};
    for (Mode mode : {Mode::Pixel, Mode::Vertex, Mode::Flat}) {
        Framebuffer unit = render_scaled(1.0, mode);
        for (double s : scales) {
            char trace[64];
            std::snprintf(trace, sizeof trace, "%s at scale %g", mode_name(mode), s);
            SCOPED_TRACE(trace);
            Difference d = compare(unit, render_scaled(s, mode));
            // The box fills the picture; only pixel centres within float
            // rounding of an edge may change sides, and only rounding may
            // change a colour.
            EXPECT_GT(d.covered, kSize * kSize / 3);
            EXPECT_LE(d.coverage, kSize / 4) << "pixels whose coverage changed";
            EXPECT_LE(d.colour, kSize / 4) << "covered pixels more than one level off";
        }
    }
}

TEST(Framing, ScenesOutsideTheRangeAreRefusedNamingTheirRadius) {
    const double unit_radius = std::sqrt(3.0);
    for (double s : {kMinSceneRadius / unit_radius * 0.99, kMaxSceneRadius / unit_radius * 1.01, 1e-30, 1e30}) {
        SCOPED_TRACE(s);
        try {
            read_gltf_file(scaled_cornell(s).string(), {});
            ADD_FAILURE() << "accepted";
        } catch (const SceneError& e) {
            std::string what = e.what();
            char radius[32];
            std::snprintf(radius, sizeof radius, "%.3g", s * unit_radius);
            EXPECT_NE(what.find(std::string(radius).substr(0, 3)), std::string::npos) << what;
            EXPECT_NE(what.find("[1e-09, 1e+17]"), std::string::npos) << what;
        }
    }
}

// The automatic view of every in-range size sees the whole bounding sphere
// in front of its near plane, with a finite light (analytic: the camera
// looks along +z from centre - z * distance).
TEST(Framing, AutomaticViewFitsTheSphereAtEverySize) {
    for (double radius : {kMinSceneRadius, 1e-4, 1.0, 1e6, kMaxSceneRadius}) {
        SCOPED_TRACE(radius);
        SceneBounds b;
        b.empty = false;
        b.centre = {3.0f * static_cast<float>(radius), 0.0f, -1.0f * static_cast<float>(radius)};
        b.radius = static_cast<float>(radius);
        Scene::View v = automatic_view(b);
        double distance = double(b.centre.z) - double(v.position.z);
        EXPECT_NEAR(v.position.x, b.centre.x, 1e-6 * radius);
        // Tangent half-angle of the view (focal = H) is 1/2: sin = 1/sqrt(5).
        EXPECT_GT(distance * (1.0 / std::sqrt(5.0)), radius);
        EXPECT_GT(v.near, 0.0f);
        EXPECT_TRUE(std::isnormal(v.near));
        EXPECT_LT(double(v.near), distance - radius);
        Light light = light_at(v.position, b);
        EXPECT_TRUE(std::isnormal(light.power.x));
        EXPECT_NEAR(light.power.x / (M_PI * distance * distance), 1.0, 1e-6);
    }
}

// A glTF camera gets the scene's near plane and a light at its position; one
// so far away that the light's power overflows a float is refused.
TEST(Framing, CameraViewsGetTheScenesNearPlaneAndAFiniteLight) {
    for (double z : {5.0, 1e21}) {
        test::GltfBuilder b;
        int pos = b.add_floats(test::kTrianglePositions, "VEC3", 3);
        b.add_mesh_node({{"attributes", {{"POSITION", pos}}}});
        b.json["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}}}};
        b.add_node({{"camera", 0}, {"translation", {0.0, 0.0, z}}}, true);
        fs::path file = test::test_folder("framing_camera") / "camera.gltf";
        b.write_embedded(file);
        SceneOptions options;
        options.camera = 0;
        if (z > 1e20) {
            EXPECT_THROW(read_gltf_file(file.string(), options), SceneError);
            continue;
        }
        Scene scene = read_gltf_file(file.string(), options).scene;
        SceneBounds bounds = scene_bounds(scene);
        EXPECT_FLOAT_EQ(scene.view->near, static_cast<float>(1e-3 * bounds.radius));
        EXPECT_TRUE(std::isnormal(scene.light->power.x));
    }
}

}  // namespace
}  // namespace raster
