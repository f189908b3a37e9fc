// raster info FILE: what a scene holds, and the `raster render` flags that
// reproduce its automatic view exactly.
#include <charconv>
#include <cstdio>
#include <memory>

#include "apps/commands.h"
#include "apps/options.h"
#include "scenes/framing.h"
#include "scenes/registry.h"

namespace raster::cli {

namespace {
struct InfoFlags {
    std::string scene;
    std::string gltf_scene;
    bool untextured = false;
};

// Shortest text that reads back as exactly the same float.
std::string exact(float v) {
    char buf[64];
    auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, end);
}
std::string exact(glm::vec3 v) { return exact(v.x) + "," + exact(v.y) + "," + exact(v.z); }

int run_info(const InfoFlags& f) {
    SceneOptions options;
    if (!f.gltf_scene.empty()) options.gltf_scene = parse_int("--gltf-scene", f.gltf_scene, 0, 1 << 20);
    options.textures = !f.untextured;
    Scene scene = load_scene(f.scene, options);
    SceneBounds bounds = scene_bounds(scene);
    std::printf("scene: %s\n", f.scene.c_str());
    size_t vertices = 0;
    for (const Mesh& mesh : scene.meshes()) vertices += mesh.vertex_count();
    std::printf("triangles: %zu\n", scene.triangle_count());
    std::printf("vertices: %zu in %zu meshes\n", vertices, scene.meshes().size());
    std::printf("textures: %zu\n", scene.textures.size());
    if (bounds.empty) {
        std::printf("bounds: empty\n");
    } else {
        std::printf("bounds: min %s max %s\n", exact(bounds.min).c_str(), exact(bounds.max).c_str());
        std::printf("bounding sphere: centre %s radius %s\n", exact(bounds.centre).c_str(),
                    exact(bounds.radius).c_str());
    }
    // Only glTF scenes are framed automatically; the focal length defaults
    // to the image height, which is what automatic framing assumes.
    if (scene.view && scene.light) {
        std::string flags = "--scene " + f.scene;
        if (!f.gltf_scene.empty()) flags += " --gltf-scene " + f.gltf_scene;
        if (f.untextured) flags += " --untextured";
        flags += " --cam " + exact(scene.view->position) + " --yaw 0 --pitch 0 --roll 0 --light " +
                 exact(scene.light->position) + " --light-power " + exact(scene.light->power) +
                 " --indirect " + exact(scene.light->indirect) + " --near " + exact(scene.view->near) +
                 " --encoding " + encoding_name(scene.view->encoding);
        std::printf("automatic view: raster render %s\n", flags.c_str());
    }
    return 0;
}
}  // namespace

Command add_info_command(CLI::App& app) {
    auto flags = std::make_shared<InfoFlags>();
    CLI::App* sub = app.add_subcommand("info", "describe a scene: triangles, bounds, automatic view");
    sub->add_option("scene", flags->scene, "cornell | sphere-grid:N | PATH.gltf | PATH.glb")->required();
    sub->add_option("--gltf-scene", flags->gltf_scene, "glTF: which scene of the file (default: its default)");
    sub->add_flag("--untextured", flags->untextured, kUntexturedHelp);
    return [flags] { return run_info(*flags); };
}

}  // namespace raster::cli
