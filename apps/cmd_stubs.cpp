// Subcommands whose issues have not landed yet answer "not supported yet" (exit 2).
#include <cstdio>

#include "apps/commands.h"

namespace raster::cli {

namespace {
Command not_yet(CLI::App& app, const char* name, const char* what) {
    CLI::App* sub = app.add_subcommand(name, what);
    sub->allow_extras();
    return [name] {
        std::fprintf(stderr, "raster: %s is not supported yet\n", name);
        return 2;
    };
}
}  // namespace

Command add_info_command(CLI::App& app) { return not_yet(app, "info", "describe a scene file"); }
Command add_export_command(CLI::App& app) { return not_yet(app, "export", "write a scene as glTF"); }

}  // namespace raster::cli
