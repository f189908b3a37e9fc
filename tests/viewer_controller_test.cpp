// The viewer's controller and scripts against SPEC.md, computed here
// independently: R = Rz(roll) * Rx(pitch) * Ry(yaw) from the matrices as the
// SPEC writes them, forward = R's third row, right = its first row.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "apps/viewer/controller.h"
#include "apps/viewer/script.h"
#include "apps/viewer/session.h"

namespace {
using raster::Mode;
using raster::viewer::Action;
using raster::viewer::Controller;
using raster::viewer::Path;
using raster::viewer::ScriptError;
using raster::viewer::ScriptHooks;
using raster::viewer::ScriptLine;
using raster::viewer::ViewState;

using M3 = std::array<std::array<double, 3>, 3>;  // [row][col]

M3 mul(const M3& a, const M3& b) {
    M3 r{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) r[i][j] += a[i][k] * b[k][j];
    return r;
}

M3 spec_rotation(double yaw, double pitch, double roll) {
    double cy = std::cos(yaw), sy = std::sin(yaw), cp = std::cos(pitch), sp = std::sin(pitch);
    double cr = std::cos(roll), sr = std::sin(roll);
    M3 ry{{{cy, 0, sy}, {0, 1, 0}, {-sy, 0, cy}}};
    M3 rx{{{1, 0, 0}, {0, cp, -sp}, {0, sp, cp}}};
    M3 rz{{{cr, -sr, 0}, {sr, cr, 0}, {0, 0, 1}}};
    return mul(rz, mul(rx, ry));
}

glm::dvec3 row(const M3& m, int i) { return {m[i][0], m[i][1], m[i][2]}; }

void expect_near(glm::vec3 got, glm::dvec3 want, double tol, const char* what) {
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(got[i], want[i], tol) << what << " component " << i;
}

ViewState start(glm::vec3 angles = glm::vec3(0.0f)) {
    ViewState s;
    s.position = {0.0f, 0.0f, -3.001f};
    s.angles = angles;
    s.focal = 500.0f;
    s.threads = 4;
    return s;
}

// Holds `key` for `seconds` in steps of dt (plus the remainder).
void hold(Controller& c, std::vector<std::string> keys, double seconds, double dt = 1.0 / 60.0) {
    double t = 0.0;
    while (t < seconds - 1e-12) {
        double d = std::min(dt, seconds - t);
        c.step(keys, static_cast<float>(d));
        t += d;
    }
}

TEST(ViewerController, SettingsRotationIsSpecComposition) {
    const glm::vec3 a{0.7f, -0.4f, 1.1f};
    Controller c(start(a));
    const glm::mat3 r = c.settings().camera.rotation;  // glm: r[col][row]
    const M3 want = spec_rotation(a.x, a.y, a.z);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) EXPECT_NEAR(r[j][i], want[i][j], 1e-6) << "row " << i << " col " << j;
}

TEST(ViewerController, UpMovesAlongThirdRowOfR) {
    const glm::vec3 a{0.3f, -0.2f, 0.4f};
    Controller c(start(a));
    hold(c, {"Up"}, 0.5);
    const glm::dvec3 want = glm::dvec3(0, 0, -3.001) + 0.5 * row(spec_rotation(a.x, a.y, a.z), 2);
    expect_near(c.state().position, want, 1e-5, "Up");
    EXPECT_EQ(c.state().angles, a);  // moving does not turn
}

TEST(ViewerController, DownMovesBack) {
    const glm::vec3 a{-1.0f, 0.5f, 0.0f};
    Controller c(start(a));
    hold(c, {"Down"}, 0.75);
    const glm::dvec3 want = glm::dvec3(0, 0, -3.001) - 0.75 * row(spec_rotation(a.x, a.y, a.z), 2);
    expect_near(c.state().position, want, 1e-5, "Down");
}

TEST(ViewerController, YawThenForwardTurnsThePath) {
    for (const char* key : {"Left", "Right"}) {
        Controller c(start());
        hold(c, {key}, 1.0);  // 1 rad/s
        const double yaw = std::string(key) == "Left" ? 1.0 : -1.0;
        EXPECT_NEAR(c.state().angles.x, yaw, 1e-5) << key;
        EXPECT_EQ(c.state().position, glm::vec3(0.0f, 0.0f, -3.001f)) << "turning does not move";
        hold(c, {"Up"}, 1.0);
        // SPEC: third row of Ry(yaw) = (-sin yaw, 0, cos yaw); Left turns towards -x.
        const glm::dvec3 want = glm::dvec3(0, 0, -3.001) + glm::dvec3(-std::sin(yaw), 0, std::cos(yaw));
        expect_near(c.state().position, want, 1e-5, key);
        if (yaw > 0) EXPECT_LT(c.state().position.x, -0.5f);
        else EXPECT_GT(c.state().position.x, 0.5f);
    }
}

TEST(ViewerController, PitchUpThenForwardRisesAlongMinusY) {
    Controller c(start());
    hold(c, {"W"}, 0.5);
    EXPECT_NEAR(c.state().angles.y, -0.5, 1e-5);
    hold(c, {"Up"}, 1.0);
    const glm::dvec3 want = glm::dvec3(0, 0, -3.001) + row(spec_rotation(0, -0.5, 0), 2);
    expect_near(c.state().position, want, 1e-5, "W then Up");
    EXPECT_LT(c.state().position.y, -0.4f);  // y points down: up is -y

    Controller d(start());
    hold(d, {"S"}, 0.5);
    EXPECT_NEAR(d.state().angles.y, 0.5, 1e-5);
}

TEST(ViewerController, RollKeepsForwardAndTurnsRight) {
    Controller c(start());
    hold(c, {"Q"}, 0.5);
    EXPECT_NEAR(c.state().angles.z, 0.5, 1e-5);
    hold(c, {"Up"}, 1.0);
    expect_near(c.state().position, glm::dvec3(0, 0, -2.001), 1e-5, "roll then Up");
    hold(c, {"D"}, 1.0);
    const glm::dvec3 right = row(spec_rotation(0, 0, 0.5), 0);
    expect_near(c.state().position, glm::dvec3(0, 0, -2.001) + right, 1e-5, "roll then D");

    Controller e(start());
    hold(e, {"E"}, 0.25);
    EXPECT_NEAR(e.state().angles.z, -0.25, 1e-5);
}

TEST(ViewerController, StrafeAlongFirstRow) {
    const glm::vec3 a{0.9f, 0.3f, -0.6f};
    const glm::dvec3 right = row(spec_rotation(a.x, a.y, a.z), 0);
    Controller c(start(a));
    hold(c, {"D"}, 0.4);
    expect_near(c.state().position, glm::dvec3(0, 0, -3.001) + 0.4 * right, 1e-5, "D");
    hold(c, {"A"}, 1.0);
    expect_near(c.state().position, glm::dvec3(0, 0, -3.001) - 0.6 * right, 1e-5, "A");
}

TEST(ViewerController, AnyAngleCombinationMovesAlongSpecForward) {
    const glm::vec3 combos[] = {{2.5f, 1.2f, -2.9f}, {-0.1f, -1.4f, 0.8f}, {3.0f, 0.01f, 3.0f}, {0.0f, 1.5f, 1.5f}};
    for (glm::vec3 a : combos) {
        Controller c(start(a));
        hold(c, {"Up"}, 0.3);
        hold(c, {"D"}, 0.2);
        const M3 r = spec_rotation(a.x, a.y, a.z);
        const glm::dvec3 want = glm::dvec3(0, 0, -3.001) + 0.3 * row(r, 2) + 0.2 * row(r, 0);
        expect_near(c.state().position, want, 1e-5, "combination");
    }
}

TEST(ViewerController, FrameRateIndependent) {
    // Straight movement: any split of the same total time gives the same place.
    const glm::vec3 a{0.4f, 0.2f, 0.1f};
    Controller coarse(start(a)), fine(start(a)), uneven(start(a));
    hold(coarse, {"Up", "D", "I", "U"}, 1.5, 1.0 / 7.0);
    hold(fine, {"Up", "D", "I", "U"}, 1.5, 1.0 / 240.0);
    const double uneven_dt[] = {0.3, 0.01, 0.19, 0.5, 0.25, 0.25};
    for (double dt : uneven_dt) uneven.step({"Up", "D", "I", "U"}, static_cast<float>(dt));
    for (const Controller* c : {&fine, &uneven}) {
        for (int i = 0; i < 3; ++i) {
            // Only float rounding apart (hundreds of float additions).
            EXPECT_NEAR(c->state().position[i], coarse.state().position[i], 1e-4);
            EXPECT_NEAR(c->state().light.position[i], coarse.state().light.position[i], 1e-4);
        }
    }
    // Turning while moving (an arc): the same curve, converging as dt shrinks.
    Controller arc30(start()), arc240(start());
    hold(arc30, {"Up", "Left"}, 2.0, 1.0 / 30.0);
    hold(arc240, {"Up", "Left"}, 2.0, 1.0 / 240.0);
    EXPECT_NEAR(arc30.state().angles.x, 2.0, 1e-4);
    EXPECT_NEAR(arc240.state().angles.x, 2.0, 1e-4);
    EXPECT_LT(glm::distance(arc30.state().position, arc240.state().position), 0.03f);
    // The exact arc of radius 1 (1 unit/s, 1 rad/s): centre 1 unit to the left of the start.
    const glm::dvec3 exact(-(1.0 - std::cos(2.0)), 0.0, -3.001 + std::sin(2.0));
    expect_near(arc240.state().position, exact, 0.01, "arc");
}

TEST(ViewerController, LightKeysMoveAlongWorldAxes) {
    struct Case { const char* key; glm::dvec3 dir; };
    const Case cases[] = {{"L", {1, 0, 0}}, {"J", {-1, 0, 0}}, {"O", {0, 1, 0}},
                          {"U", {0, -1, 0}}, {"I", {0, 0, 1}}, {"K", {0, 0, -1}}};
    for (const Case& k : cases) {
        Controller c(start({0.5f, 0.5f, 0.5f}));  // the camera's orientation does not matter
        const glm::vec3 light0 = c.state().light.position;
        const glm::vec3 cam0 = c.state().position;
        hold(c, {k.key}, 0.5);
        expect_near(c.state().light.position, glm::dvec3(light0) + 0.5 * k.dir, 1e-5, k.key);
        EXPECT_EQ(c.state().position, cam0) << k.key;
        EXPECT_EQ(c.settings().light.position, c.state().light.position);
    }
}

// docs/viewer.md: the camera and the light move half the scene's bounding
// radius per second, turning stays 1 rad/s, at every scene size.
TEST(ViewerController, MoveAndLightSpeedsScaleWithTheSceneRadius) {
    const glm::vec3 a{0.3f, -0.2f, 0.4f};
    const glm::dvec3 forward = row(spec_rotation(a.x, a.y, a.z), 2);
    for (double r : {1e-6, 1.0, 1e6}) {
        SCOPED_TRACE(r);
        raster::SceneBounds bounds;
        bounds.empty = false;
        bounds.radius = static_cast<float>(r);
        ViewState s = start(a);
        s.position = glm::vec3(0.0f, 0.0f, static_cast<float>(-2.35 * r));  // an automatic view's distance
        s.light.position = s.position;
        Controller c(s, raster::viewer::speeds_for_scene(bounds));
        hold(c, {"Up"}, 2.0);
        expect_near(c.state().position, glm::dvec3(s.position) + 2.0 * 0.5 * r * forward, 1e-5 * r, "forward");
        hold(c, {"I"}, 1.0);
        expect_near(c.state().light.position, glm::dvec3(s.light.position) + glm::dvec3(0, 0, 0.5 * r), 1e-5 * r,
                    "light");
        hold(c, {"Left"}, 0.5);
        EXPECT_NEAR(c.state().angles.x, a.x + 0.5, 1e-6);
    }
}

TEST(ViewerController, SpeedsForTheCornellBoxAndAnEmptyScene) {
    // The box spans [-1, 1]^3: radius sqrt(3), so sqrt(3) / 2 units per
    // second in the viewer's session (SPEC's camera looks along +z).
    raster::viewer::ViewerOptions options;
    options.view.size = "16x16";
    options.threads = "1";
    raster::viewer::Session box(options);
    hold(box.controller(), {"Up"}, 1.0);
    expect_near(box.controller().state().position, glm::dvec3(0, 0, -3.001 + std::sqrt(3.0) / 2.0), 1e-5, "cornell");
    // Nothing to scale to: 1 unit per second.
    Controller empty(start(), raster::viewer::speeds_for_scene(raster::scene_bounds(raster::Scene{})));
    hold(empty, {"Up"}, 1.0);
    expect_near(empty.state().position, glm::dvec3(0, 0, -2.001), 1e-5, "empty");
}

TEST(ViewerController, OpposingKeysCancel) {
    Controller c(start());
    hold(c, {"Up", "Down", "Left", "Right", "A", "D", "I", "K"}, 1.0);
    EXPECT_EQ(c.state().position, start().position);
    EXPECT_EQ(c.state().angles, glm::vec3(0.0f));
}

TEST(ViewerController, ToggleKeys) {
    Controller c(start());
    const Mode modes[] = {Mode::Points, Mode::Wireframe, Mode::Flat, Mode::Vertex, Mode::Pixel};
    for (int i = 0; i < 5; ++i) {
        EXPECT_EQ(c.press(std::string(1, static_cast<char>('1' + i))), Action::Changed);
        EXPECT_EQ(c.state().mode, modes[i]);
        EXPECT_EQ(c.settings().mode, modes[i]);
    }
    EXPECT_EQ(c.state().path, Path::Tiled);
    EXPECT_EQ(c.press("T"), Action::Renderer);
    EXPECT_EQ(c.state().path, Path::Reference);
    EXPECT_EQ(c.press("T"), Action::Renderer);
    EXPECT_EQ(c.state().path, Path::Tiled);

    EXPECT_EQ(c.press("]"), Action::Renderer);
    EXPECT_EQ(c.state().threads, 5);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(c.press("["), Action::Renderer);
    EXPECT_EQ(c.state().threads, 1);
    EXPECT_EQ(c.press("["), Action::None);  // never below one
    EXPECT_EQ(c.state().threads, 1);

    EXPECT_EQ(c.press("P"), Action::Screenshot);
    EXPECT_EQ(c.press("Escape"), Action::Quit);
    EXPECT_EQ(c.press("F13"), Action::None);
    EXPECT_EQ(c.press("Up"), Action::None);  // hold keys act in step()

    Controller top(start());
    for (int i = 0; i < 300; ++i) top.press("]");
    EXPECT_EQ(top.state().threads, Controller::kMaxThreads);
}

TEST(ViewerController, ResetRestoresViewKeepsPathAndThreads) {
    ViewState s0 = start({0.1f, 0.2f, 0.3f});
    Controller c(s0);
    hold(c, {"Up", "Left", "W", "Q", "I", "J"}, 0.7);
    c.press("2");
    c.press("T");
    c.press("]");
    EXPECT_EQ(c.press("R"), Action::Changed);
    EXPECT_EQ(c.state().position, s0.position);
    EXPECT_EQ(c.state().angles, s0.angles);
    EXPECT_EQ(c.state().light.position, s0.light.position);
    EXPECT_EQ(c.state().mode, s0.mode);
    EXPECT_EQ(c.state().path, Path::Reference);
    EXPECT_EQ(c.state().threads, 5);
}

TEST(ViewerController, AnglesStayWrapped) {
    Controller c(start());
    hold(c, {"Left", "S", "Q"}, 10.0);  // 10 rad each
    const float pi = 3.14159274f;
    for (int i = 0; i < 3; ++i) {
        EXPECT_LE(std::abs(c.state().angles[i]), pi + 1e-5f);
    }
    // The wrapped angles give the same rotation as 10 rad.
    const M3 want = spec_rotation(10.0, 10.0, 10.0);
    const glm::mat3 r = c.settings().camera.rotation;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) EXPECT_NEAR(r[j][i], want[i][j], 1e-4);
}

TEST(ViewerController, AnglesFromRotationRoundTrip) {
    const glm::vec3 combos[] = {{0.0f, 0.0f, 0.0f}, {0.7f, -0.4f, 1.1f}, {-2.9f, 1.3f, -3.0f},
                                {3.1f, -1.2f, 0.2f}, {1.0f, 1.5707964f, 0.5f}, {1.0f, -1.5707964f, 0.5f}};
    for (glm::vec3 a : combos) {
        const glm::mat3 r = raster::rotation_from_angles(a.x, a.y, a.z);
        const glm::vec3 b = raster::viewer::angles_from_rotation(r);
        const glm::mat3 back = raster::rotation_from_angles(b.x, b.y, b.z);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) EXPECT_NEAR(back[i][j], r[i][j], 2e-3) << a.x << "," << a.y << "," << a.z;
    }
}

TEST(ViewerScript, ParsesKeysScreenshotsAndComments) {
    const auto lines = raster::viewer::parse_script(
        "# a comment\n"
        "\n"
        "Up 0.5\n"
        "  left 1   # trailing comment\n"
        "3\n"
        "T 0\n"
        "screenshot out dir/a b.png\n"
        "[ 0.1\n"
        "Escape\r\n",
        "s.txt");
    ASSERT_EQ(lines.size(), 7u);
    EXPECT_EQ(lines[0].kind, ScriptLine::Kind::Hold);
    EXPECT_EQ(lines[0].key, "Up");
    EXPECT_EQ(lines[0].seconds, 0.5);
    EXPECT_EQ(lines[0].line, 3);
    EXPECT_EQ(lines[1].key, "Left");  // SDL's spelling
    EXPECT_EQ(lines[1].seconds, 1.0);
    EXPECT_EQ(lines[2].kind, ScriptLine::Kind::Press);
    EXPECT_EQ(lines[2].key, "3");
    EXPECT_EQ(lines[3].kind, ScriptLine::Kind::Press);
    EXPECT_EQ(lines[4].kind, ScriptLine::Kind::Screenshot);
    EXPECT_EQ(lines[4].file, "out dir/a b.png");
    EXPECT_EQ(lines[5].key, "[");
    EXPECT_EQ(lines[6].key, "Escape");
    EXPECT_EQ(lines[6].line, 9);
}

TEST(ViewerScript, MalformedLinesNameTheirLine) {
    struct Case { const char* text; int line; };
    const Case cases[] = {
        {"Up 1\nFly 2\n", 2},          // unknown key
        {"\n\nUp\n", 3},               // hold key without seconds
        {"Up abc\n", 1},               // not a number
        {"Up 1\nUp -1\n", 2},          // negative
        {"Up 1s\n", 1},                // trailing junk
        {"Up nan\n", 1},
        {"Up 99999\n", 1},             // over an hour
        {"# ok\nscreenshot\n", 2},     // no file
        {"Up 1 2\n", 1},
    };
    for (const Case& k : cases) {
        try {
            raster::viewer::parse_script(k.text, "s.txt");
            ADD_FAILURE() << "accepted: " << k.text;
        } catch (const ScriptError& e) {
            EXPECT_NE(std::string(e.what()).find("s.txt line " + std::to_string(k.line) + ":"), std::string::npos)
                << e.what();
            EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
        }
    }
    EXPECT_THROW(raster::viewer::load_script("/nonexistent/script.txt"), ScriptError);
}

TEST(ViewerScript, RunsAtAFixedSimulatedFrameTime) {
    Controller c(start());
    int frames = 0, renderers = 0;
    std::vector<std::string> shots;
    ScriptHooks hooks;
    hooks.frame = [&] { ++frames; return true; };
    hooks.renderer = [&] { ++renderers; };
    hooks.screenshot = [&](const ScriptLine& l) { shots.push_back(l.file); };
    const auto lines = raster::viewer::parse_script(
        "Up 0.5\nUp 0.51\n]\nscreenshot x.png\nP\nT\nEscape\nUp 5\nscreenshot never.png\n", "s");
    raster::viewer::run_script(lines, c, 1.0f / 60.0f, hooks);
    // 30 frames, then 30 + a remainder frame, then one per press (], P, T).
    EXPECT_EQ(frames, 30 + 31 + 3);
    EXPECT_NEAR(c.state().position.z, -3.001 + 1.01, 1e-5);  // the lines' total time exactly
    EXPECT_EQ(renderers, 2);
    ASSERT_EQ(shots.size(), 2u);
    EXPECT_EQ(shots[0], "x.png");
    EXPECT_EQ(shots[1], "");  // P: the caller names it
    EXPECT_EQ(c.state().threads, 5);
    EXPECT_EQ(c.state().path, Path::Reference);
}

TEST(ViewerScript, FrameHookCanStopTheScript) {
    Controller c(start());
    int frames = 0;
    ScriptHooks hooks;
    hooks.frame = [&] { return ++frames < 10; };
    raster::viewer::run_script(raster::viewer::parse_script("Up 1\nUp 1\n", "s"), c, 1.0f / 60.0f, hooks);
    EXPECT_EQ(frames, 10);
    EXPECT_NEAR(c.state().position.z, -3.001 + 10.0 / 60.0, 1e-5);
}

}  // namespace
