// raster export: any scene as glTF (.glb or .gltf), for other renderers and
// for loading back (the same render, byte for byte).
#include <cstdio>
#include <memory>

#include "apps/commands.h"
#include "apps/options.h"
#include "apps/output_file.h"
#include "scenes/gltf.h"
#include "scenes/registry.h"

namespace raster::cli {

namespace {
struct ExportFlags {
    std::string scene = "cornell";
    std::string gltf_scene;
    std::string out;
    bool untextured = false;
};

int run_export(const ExportFlags& f) {
    if (!ends_with_ignoring_case(f.out, ".glb") && !ends_with_ignoring_case(f.out, ".gltf"))
        throw UsageError("--out: '" + f.out + "' must end in .glb or .gltf");
    SceneOptions options;
    if (!f.gltf_scene.empty()) options.gltf_scene = parse_int("--gltf-scene", f.gltf_scene, 0, 1 << 20);
    options.textures = !f.untextured;
    Scene scene = load_scene(f.scene, options);
    OutputFile out("--out", f.out);  // written whole, then renamed into place
    std::vector<std::string> warnings;
    try {
        warnings = write_gltf(scene, out.temporary());
    } catch (const SceneError&) {
        out.fail("the write failed");
    }
    out.commit();
    for (const std::string& w : warnings)
        std::fprintf(stderr, "raster: warning: %s: %s\n", f.out.c_str(), w.c_str());
    return 0;
}
}  // namespace

Command add_export_command(CLI::App& app) {
    auto flags = std::make_shared<ExportFlags>();
    CLI::App* sub = app.add_subcommand("export", "write a scene as glTF 2.0 (.glb or .gltf)");
    sub->add_option("--scene", flags->scene, "cornell | sphere-grid:N | PATH.gltf | PATH.glb")->capture_default_str();
    sub->add_option("--gltf-scene", flags->gltf_scene, "glTF: which scene of the file (default: its default)");
    sub->add_option("--out", flags->out, "output .glb or .gltf")->required();
    sub->add_flag("--untextured", flags->untextured, kUntexturedHelp);
    return [flags] { return run_export(*flags); };
}

}  // namespace raster::cli
