#include "apps/viewer/controller.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace raster::viewer {

const char* path_name(Path path) { return path == Path::Tiled ? "tiled" : "reference"; }

namespace {
constexpr std::string_view kHold[] = {"Up", "Down", "Left", "Right", "W", "S", "Q", "E", "A",
                                      "D", "I", "K", "J", "L", "U", "O"};
constexpr std::string_view kToggle[] = {"1", "2", "3", "4", "5", "T", "[", "]", "R", "P", "Escape"};

// Keeps an angle in [-pi, pi] so the printed flags stay readable.
float wrap_angle(float a) {
    constexpr float pi = std::numbers::pi_v<float>;
    if (a > pi) a -= 2.0f * pi;
    if (a < -pi) a += 2.0f * pi;
    return a;
}
}  // namespace

Speeds speeds_for_scene(const SceneBounds& bounds) {
    Speeds s;
    if (bounds.empty) return s;
    s.move = s.light = kRadiiPerSecond * bounds.radius;
    return s;
}

Controller::Controller(const ViewState& initial, Speeds speeds)
    : initial_(initial), state_(initial), speeds_(speeds) {
    state_.threads = initial_.threads = std::clamp(initial.threads, 1, kMaxThreads);
}

bool Controller::is_hold_key(std::string_view key) {
    return std::find(std::begin(kHold), std::end(kHold), key) != std::end(kHold);
}
bool Controller::is_toggle_key(std::string_view key) {
    return std::find(std::begin(kToggle), std::end(kToggle), key) != std::end(kToggle);
}
const std::vector<std::string>& Controller::hold_keys() {
    static const std::vector<std::string> keys(std::begin(kHold), std::end(kHold));
    return keys;
}

void Controller::step(const std::vector<std::string>& held, float dt) {
    if (!(dt > 0.0f)) return;
    auto down = [&](std::string_view k) {
        return std::find(held.begin(), held.end(), k) != held.end() ? 1.0f : 0.0f;
    };
    // Rotation first. Left turns the view towards -x (yaw > 0 gives a forward
    // of (-sin yaw, 0, cos yaw)); W looks up (-y, as y points down); Q rolls
    // the camera to the left (the image turns clockwise).
    const float turn = speeds_.turn * dt;
    glm::vec3& a = state_.angles;
    a.x = wrap_angle(a.x + turn * (down("Left") - down("Right")));
    a.y = wrap_angle(a.y + turn * (down("S") - down("W")));
    a.z = wrap_angle(a.z + turn * (down("Q") - down("E")));

    // Then movement along the camera's axes: the rows of R.
    float fwd = down("Up") - down("Down");
    float side = down("D") - down("A");
    if (fwd != 0.0f || side != 0.0f) {
        Camera cam;
        cam.rotation = rotation_from_angles(a.x, a.y, a.z);
        const float move = speeds_.move * dt;
        state_.position += cam.forward() * (fwd * move) + cam.right() * (side * move);
    }

    // The light moves along the world axes: J/L x, U/O y (U is up, -y), I/K z (I is +z, into the box).
    const float lm = speeds_.light * dt;
    glm::vec3 dl{down("L") - down("J"), down("O") - down("U"), down("I") - down("K")};
    if (dl != glm::vec3(0.0f)) state_.light.position += dl * lm;
}

Action Controller::press(std::string_view key) {
    if (key.size() == 1 && key[0] >= '1' && key[0] <= '5') {
        state_.mode = kAllModes[key[0] - '1'];
        return Action::Changed;
    }
    if (key == "T") {
        state_.path = state_.path == Path::Tiled ? Path::Reference : Path::Tiled;
        return Action::Renderer;
    }
    if (key == "[" || key == "]") {
        int t = std::clamp(state_.threads + (key == "]" ? 1 : -1), 1, kMaxThreads);
        if (t == state_.threads) return Action::None;
        state_.threads = t;
        return Action::Renderer;
    }
    if (key == "R") {
        // Back to the starting view (camera, light, mode); the path and thread
        // count are performance settings and stay as they are.
        Path path = state_.path;
        int threads = state_.threads;
        state_ = initial_;
        state_.path = path;
        state_.threads = threads;
        return Action::Changed;
    }
    if (key == "P") return Action::Screenshot;
    if (key == "Escape") return Action::Quit;
    return Action::None;
}

RenderSettings Controller::settings() const {
    RenderSettings s;
    s.camera.position = state_.position;
    s.camera.rotation = rotation_from_angles(state_.angles.x, state_.angles.y, state_.angles.z);
    s.camera.focal = state_.focal;
    s.light = state_.light;
    s.mode = state_.mode;
    s.near = state_.near;
    s.encoding = state_.encoding;
    return s;
}

glm::vec3 angles_from_rotation(const glm::mat3& r) {
    // With M = Rx(pitch) * Ry(yaw), R = Rz(roll) * M:
    //   third row of R  = (-cos p sin y, sin p, cos p cos y)
    //   R[0][1] = -sin r cos p, R[1][1] = cos r cos p
    // (rows, columns as SPEC.md writes them; glm indexes r[col][row]).
    auto at = [&](int row, int col) { return r[col][row]; };
    float sp = std::clamp(at(2, 1), -1.0f, 1.0f);
    float pitch = std::asin(sp);
    float yaw, roll;
    if (std::abs(sp) < 0.99999f) {
        yaw = std::atan2(-at(2, 0), at(2, 2));
        roll = std::atan2(-at(0, 1), at(1, 1));
    } else {
        // Looking straight up or down: only yaw - roll (or yaw + roll) is
        // determined; put it all in yaw.
        roll = 0.0f;
        // R = Rx(p) Ry(y) with sp = +-1: first row (cos y, 0, sin y).
        yaw = std::atan2(at(0, 2), at(0, 0));
    }
    // + 0.0f turns -0 into 0, so the printed flags read "0".
    return {yaw + 0.0f, pitch + 0.0f, roll + 0.0f};
}

}  // namespace raster::viewer
