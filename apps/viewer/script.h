// Scripted input for `raster view --script FILE` (docs/viewer.md):
//
//   # a comment; blank lines are fine
//   Up 0.5              hold a key for 0.5 s of simulated time
//   3                   a toggle key: one press (a number after it is allowed and ignored)
//   screenshot a.png    write the current view as PNG
//
// Time is simulated at a fixed frame time, so a script gives the same views
// on any machine. No SDL here.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/viewer/controller.h"

namespace raster::viewer {

// A malformed script; the message names the file and the line.
struct ScriptError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct ScriptLine {
    enum class Kind { Hold, Press, Screenshot };
    int line = 0;  // 1-based, in the file
    Kind kind = Kind::Hold;
    std::string key;      // Hold, Press
    double seconds = 0;   // Hold
    std::string file;     // Screenshot
};

// `name` is used in messages ("NAME line N: ...").
std::vector<ScriptLine> parse_script(const std::string& text, const std::string& name);
// Reads and parses a file; throws ScriptError when it cannot be read.
std::vector<ScriptLine> load_script(const std::string& path);

struct ScriptHooks {
    // After every simulated frame (may be empty); returning false stops the
    // script there (a closed window).
    std::function<bool()> frame;
    // The controller asked for a renderer change (T, [, ]).
    std::function<void()> renderer;
    // `screenshot FILE` (and P, with an empty file name: the caller picks one).
    std::function<void(const ScriptLine&)> screenshot;
    // After each script line (may be empty).
    std::function<void(const ScriptLine&)> line_done;
};

// Runs the lines on the controller: a hold of S seconds is floor(S / dt)
// steps of dt plus one step of the remainder. Stops early at Escape, or
// when hooks.frame returns false.
void run_script(const std::vector<ScriptLine>& lines, Controller& controller, float dt,
                const ScriptHooks& hooks);

}  // namespace raster::viewer
