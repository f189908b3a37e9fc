#include "scenes/registry.h"

#include <charconv>

#include "scenes/builtin.h"
#include "scenes/gltf.h"

namespace raster {

namespace {
bool ends_with(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() &&
           std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(),
                      [](char a, char b) { return std::tolower(a) == std::tolower(b); });
}

Scene load_named_scene(const std::string& spec, const SceneOptions& options) {
    if (spec == "cornell") return cornell_box();
    if (spec == "textured-plane") return textured_plane();
    const std::string grid = "sphere-grid:";
    if (spec.rfind(grid, 0) == 0) {
        const char* first = spec.data() + grid.size();
        const char* last = spec.data() + spec.size();
        int n = 0;
        auto [end, ec] = std::from_chars(first, last, n);
        if (ec != std::errc() || end != last || n < 1 || n > 256)
            throw SceneError("scene '" + spec + "': N must be an integer from 1 to 256");
        return sphere_grid(n);
    }
    if (ends_with(spec, ".gltf") || ends_with(spec, ".glb")) return load_gltf(spec, options);
    throw SceneError("unknown scene '" + spec +
                     "' (expected cornell, sphere-grid:N, textured-plane, or a .gltf / .glb file)");
}
}  // namespace

void remove_textures(Scene& scene) {
    for (size_t m = 0; m < scene.meshes().size(); ++m) {
        Mesh& mesh = scene.mesh(m);
        mesh.material.texture = mesh.material.emissive_texture = -1;
        mesh.uvs.clear();  // optional arrays: empty is every vertex at (0, 0)
        mesh.emissive_uvs.clear();
    }
    scene.textures.clear();
    scene.textures.shrink_to_fit();
}

Scene load_scene(const std::string& spec, const SceneOptions& options) {
    Scene scene = load_named_scene(spec, options);
    if (!options.textures) remove_textures(scene);
    return scene;
}

}  // namespace raster
