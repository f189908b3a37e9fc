// The viewer's state machine: keys (named as SDL names them) -> camera,
// light, mode, render path and thread count. No SDL here, so it is tested
// without a display (tests/viewer_controller_test.cpp).
//
// The camera keeps yaw, pitch and roll as its state and builds its rotation
// with rotation_from_angles (SPEC.md: R = Rz(roll) * Rx(pitch) * Ry(yaw)), so
// that `raster render --yaw … --pitch … --roll …` rebuilds the very same
// matrix and renders the very same bytes.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "core/frame.h"
#include "core/scene.h"
#include "scenes/framing.h"

namespace raster::viewer {

enum class Path { Reference, Tiled };
const char* path_name(Path path);

struct ViewState {
    glm::vec3 position{0.0f, 0.0f, -3.001f};
    glm::vec3 angles{0.0f};  // yaw, pitch, roll (radians)
    float focal = 500.0f;
    float near = 1e-3f;
    Light light;
    Mode mode = Mode::Pixel;
    Encoding encoding = Encoding::Linear;
    Path path = Path::Tiled;
    int threads = 1;
};

// Per second of (real or simulated) time, so movement does not depend on the frame rate.
struct Speeds {
    float move = 1.0f;   // scene units / s
    float turn = 1.0f;   // radians / s
    float light = 1.0f;  // scene units / s
};

// Camera and light move this many bounding-sphere radii per second: the
// Cornell box (radius sqrt 3) at 0.87 units/s, near the 1 unit/s it had
// before speeds scaled, and from an automatic view (2.35 radii from the
// centre) the centre is 4.7 s ahead at every scene size.
inline constexpr float kRadiiPerSecond = 0.5f;

// Speeds scaled to the scene (scenes/framing.h's bounding sphere); an empty
// scene keeps the unscaled ones. Turning does not depend on the size.
Speeds speeds_for_scene(const SceneBounds& bounds);

// What a key press asks of the program around the controller.
enum class Action {
    None,       // unknown key, or a hold key (those act in step())
    Changed,    // the state changed (mode, reset)
    Renderer,   // path or thread count changed: the renderer must be (re)made
    Screenshot, // P
    Quit,       // Escape
};

class Controller {
public:
    static constexpr int kMaxThreads = 256;  // as `raster render --threads`

    explicit Controller(const ViewState& initial, Speeds speeds = {});

    // Advances by dt seconds with these keys held. Rotation keys act first,
    // then movement along the new axes.
    void step(const std::vector<std::string>& held, float dt);
    // A key went down (not a repeat). Toggle keys act here: 1-5, T, [, ], R, P, Escape.
    Action press(std::string_view key);

    const ViewState& state() const { return state_; }
    // The settings a renderer takes for the current state.
    RenderSettings settings() const;

    // Key names the controller knows.
    static bool is_hold_key(std::string_view key);    // acts while held
    static bool is_toggle_key(std::string_view key);  // acts once per press
    static const std::vector<std::string>& hold_keys();

private:
    ViewState initial_;
    ViewState state_;
    Speeds speeds_;
};

// Turns a world->camera rotation back into the angles of SPEC.md's
// composition (yaw, pitch, roll), for a scene that proposes its own view.
// rotation_from_angles(result) equals `r` up to float rounding.
glm::vec3 angles_from_rotation(const glm::mat3& r);

}  // namespace raster::viewer
