// The SDL2 side of `raster view`: the window, the keyboard, the frame loop,
// and the scripted (headless) run. See docs/viewer.md.
#pragma once

#include "apps/viewer/session.h"

namespace raster::viewer {

// Runs the viewer; returns the exit code. Throws cli::UsageError,
// ScriptError or SceneError on bad input (main() prints them, exit 2).
int run_viewer(const ViewerOptions& options);

}  // namespace raster::viewer
