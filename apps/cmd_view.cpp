// raster view: the interactive SDL2 viewer, or a scripted headless run of it
// (docs/viewer.md). The work is in apps/viewer/.
#include <memory>

#include "apps/commands.h"
#include "apps/options.h"
#include "apps/viewer/script.h"
#include "apps/viewer/session.h"
#include "apps/viewer/window.h"

namespace raster::cli {

Command add_view_command(CLI::App& app) {
    auto o = std::make_shared<viewer::ViewerOptions>();
    CLI::App* sub = app.add_subcommand("view", "interactive viewer (SDL2); --script runs it headless");
    o->view.add_to(*sub);
    sub->add_option("--path", o->path, "starting path: reference | tiled (T toggles)")->capture_default_str();
    sub->add_option("--threads", o->threads, "tiled: starting worker threads (default: the machine's cores; [ and ] change it)");
    sub->add_option("--tile", o->tile, "tiled: tile side in pixels, >= 8 (default 128)");
    sub->add_option("--script", o->script, "play keys from FILE at a fixed simulated 1/60 s frame, then quit");
    sub->add_flag("--print-camera", o->print_camera,
                  "at exit, print the `raster render` flags of the final view as the last stdout line");
    return [o] {
        try {
            return viewer::run_viewer(*o);
        } catch (const viewer::ScriptError& e) {
            throw UsageError(e.what());
        }
    };
}

}  // namespace raster::cli
