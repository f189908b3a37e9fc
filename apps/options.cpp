#include "apps/options.h"

#include <charconv>
#include <cmath>
#include <cstdio>

#include "scenes/registry.h"

namespace raster::cli {

float parse_float(const std::string& flag, const std::string& text) {
    float v = 0.0f;
    const char* first = text.data();
    const char* last = text.data() + text.size();
    if (first != last && *first == '+') ++first;
    auto [end, ec] = std::from_chars(first, last, v);
    if (ec != std::errc() || end != last || !std::isfinite(v))
        throw UsageError(flag + ": '" + text + "' is not a finite number");
    return v;
}

int parse_int(const std::string& flag, const std::string& text, int lo, int hi) {
    long long v = 0;
    auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || end != text.data() + text.size())
        throw UsageError(flag + ": '" + text + "' is not an integer");
    if (v < lo || v > hi)
        throw UsageError(flag + ": " + text + " is out of range [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "]");
    return static_cast<int>(v);
}

glm::vec3 parse_vec3(const std::string& flag, const std::string& text) {
    glm::vec3 v;
    size_t start = 0;
    for (int i = 0; i < 3; ++i) {
        size_t comma = text.find(',', start);
        bool last = i == 2;
        if (last != (comma == std::string::npos))
            throw UsageError(flag + ": '" + text + "' is not three numbers x,y,z");
        v[i] = parse_float(flag, text.substr(start, last ? std::string::npos : comma - start));
        start = comma + 1;
    }
    return v;
}

glm::vec3 parse_rgb(const std::string& flag, const std::string& text) {
    if (text.find(',') == std::string::npos) return glm::vec3(parse_float(flag, text));
    return parse_vec3(flag, text);
}

void parse_size(const std::string& text, int& width, int& height) {
    size_t x = text.find_first_of("xX");
    if (x == std::string::npos) throw UsageError("--size: '" + text + "' is not WxH");
    width = parse_int("--size", text.substr(0, x), 1, 16384);
    height = parse_int("--size", text.substr(x + 1), 1, 16384);
}

void ViewFlags::add_to(CLI::App& app) {
    app.add_option("--scene", scene, "cornell | sphere-grid:N | textured-plane | PATH.gltf | PATH.glb")->capture_default_str();
    app.add_option("--size", size, "image size WxH, each 1..16384")->capture_default_str();
    app.add_option("--mode", mode, "points | wireframe | flat | vertex | pixel")->capture_default_str();
    app.add_option("--cam", cam, "camera position x,y,z");
    app.add_option("--yaw", yaw, "radians");
    app.add_option("--pitch", pitch, "radians");
    app.add_option("--roll", roll, "radians");
    app.add_option("--focal", focal, "focal length in pixels (default: the image height)");
    app.add_option("--light", light, "light position x,y,z");
    app.add_option("--light-power", light_power, "light power P (one value or r,g,b)");
    app.add_option("--indirect", indirect, "indirect light N (one value or r,g,b)");
    app.add_option("--near", near, "near clipping distance (default: the scene's, else 1e-3)");
    app.add_option("--gltf-scene", gltf_scene, "glTF: which scene of the file (default: its default)");
    app.add_option("--encoding", encoding, "output bytes: linear | srgb (default: the scene's; glTF srgb)");
    app.add_option("--camera", camera, "glTF: view through the file's K-th camera node");
    app.add_flag("--untextured", untextured, kUntexturedHelp);
}

Encoding parse_encoding(const std::string& text) {
    if (text == "linear") return Encoding::Linear;
    if (text == "srgb") return Encoding::Srgb;
    throw UsageError("--encoding: unknown encoding '" + text + "' (linear, srgb)");
}

ResolvedView resolve(const ViewFlags& f) {
    ResolvedView r;
    parse_size(f.size, r.width, r.height);
    auto mode = parse_mode(f.mode);
    if (!mode) throw UsageError("--mode: unknown mode '" + f.mode + "' (points, wireframe, flat, vertex, pixel)");
    SceneOptions so;
    if (!f.gltf_scene.empty()) so.gltf_scene = parse_int("--gltf-scene", f.gltf_scene, 0, 1 << 20);
    if (!f.camera.empty()) so.camera = parse_int("--camera", f.camera, 0, 1 << 20);
    so.textures = !f.untextured;
    r.scene = load_scene(f.scene, so);

    r.settings = settings_for_scene(r.scene, r.width, r.height);
    RenderSettings& s = r.settings;
    s.mode = *mode;
    if (!f.encoding.empty()) s.encoding = parse_encoding(f.encoding);
    if (!f.cam.empty()) s.camera.position = parse_vec3("--cam", f.cam);
    if (!f.yaw.empty() || !f.pitch.empty() || !f.roll.empty()) {
        float yaw = f.yaw.empty() ? 0.0f : parse_float("--yaw", f.yaw);
        float pitch = f.pitch.empty() ? 0.0f : parse_float("--pitch", f.pitch);
        float roll = f.roll.empty() ? 0.0f : parse_float("--roll", f.roll);
        s.camera.rotation = rotation_from_angles(yaw, pitch, roll);
    }
    if (!f.focal.empty()) {
        s.camera.focal = parse_float("--focal", f.focal);
        if (!(s.camera.focal > 0.0f)) throw UsageError("--focal: must be positive");
    }
    if (!f.light.empty()) s.light.position = parse_vec3("--light", f.light);
    if (!f.light_power.empty()) s.light.power = parse_rgb("--light-power", f.light_power);
    if (!f.indirect.empty()) s.light.indirect = parse_rgb("--indirect", f.indirect);
    if (!f.near.empty()) {
        s.near = parse_float("--near", f.near);
        if (!(s.near > 0.0f)) throw UsageError("--near: must be positive");
    }
    return r;
}

namespace {
// Shortest text that reads back as exactly the same float.
std::string exact(float v) {
    char buf[64];
    auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, end);
}
std::string exact(glm::vec3 v) { return exact(v.x) + "," + exact(v.y) + "," + exact(v.z); }
}  // namespace

std::string view_flags(const RenderSettings& s, glm::vec3 angles) {
    return "--cam " + exact(s.camera.position) + " --yaw " + exact(angles.x) + " --pitch " +
           exact(angles.y) + " --roll " + exact(angles.z) + " --focal " + exact(s.camera.focal) +
           " --light " + exact(s.light.position) + " --light-power " + exact(s.light.power) +
           " --indirect " + exact(s.light.indirect) + " --near " + exact(s.near) + " --mode " +
           mode_name(s.mode) + " --encoding " + encoding_name(s.encoding);
}

}  // namespace raster::cli
