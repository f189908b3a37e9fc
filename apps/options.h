// Command-line pieces shared by `raster render`, `raster view` and friends:
// strict number parsing and the scene / camera / light flags.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "core/frame.h"
#include "core/scene.h"

namespace raster::cli {

// Bad input on the command line; main() prints it on one line and exits 2.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Strict parsers: the whole string, finite values. Throw UsageError naming the flag.
float parse_float(const std::string& flag, const std::string& text);
int parse_int(const std::string& flag, const std::string& text, int lo, int hi);
glm::vec3 parse_vec3(const std::string& flag, const std::string& text);
// One number for all three channels, or r,g,b.
glm::vec3 parse_rgb(const std::string& flag, const std::string& text);
void parse_size(const std::string& text, int& width, int& height);  // WxH, 1..16384 each

// --scene, --size, --mode, --encoding, --untextured, --cam/--yaw/--pitch/--roll/--focal, --light/--light-power/--indirect, --near.
struct ViewFlags {
    std::string scene = "cornell";
    std::string size = "500x500";
    std::string mode = "pixel";
    std::string cam, yaw, pitch, roll, focal;
    std::string light, light_power, indirect, near;
    std::string gltf_scene, camera;
    std::string encoding;
    bool untextured = false;  // SceneOptions::textures

    void add_to(CLI::App& app);
};

// --untextured (render, view, info, export): the scene's untextured twin.
inline constexpr const char* kUntexturedHelp =
    "draw every material without its textures (factors only): what texturing's cost is measured against";

Encoding parse_encoding(const std::string& text);  // linear | srgb

struct ResolvedView {
    Scene scene;
    int width = 0, height = 0;
    RenderSettings settings;
};

// Loads the scene and turns the flags into settings: the scene's automatic
// view (settings_for_scene: its proposed view and light, else SPEC.md's
// defaults), then each flag given overrides its part. Throws UsageError or
// SceneError.
ResolvedView resolve(const ViewFlags& flags);

// The flags `raster render` takes to reproduce a view exactly; the rotation
// is given by the angles it was built from (yaw, pitch, roll).
std::string view_flags(const RenderSettings& s, glm::vec3 angles);

}  // namespace raster::cli
