// Subcommands whose issues have not landed yet answer "not supported yet" (exit 2).
#include <cstdio>

#include "apps/commands.h"

namespace raster::cli {

namespace {
[[maybe_unused]] Command not_yet(CLI::App& app, const char* name, const char* what) {
    CLI::App* sub = app.add_subcommand(name, what);
    sub->allow_extras();
    return [name] {
        std::fprintf(stderr, "raster: %s is not supported yet\n", name);
        return 2;
    };
}
}  // namespace

// info and export live in cmd_info.cpp and cmd_export.cpp.

}  // namespace raster::cli
