// raster: the command-line renderer. Bad input of any kind gets one line on
// stderr naming the problem and exit code 2.
#include <cstdio>
#include <cstring>
#include <exception>
#include <vector>

#include "apps/commands.h"
#include "apps/options.h"
#include "scenes/registry.h"

int main(int argc, char** argv) {
    using namespace raster::cli;
    CLI::App app{"raster: a tile-based CPU rasterizer (see README.md)"};
    app.require_subcommand(1);
    const std::vector<std::pair<const char*, Command>> commands = {
        {"render", add_render_command(app)},
        {"info", add_info_command(app)},
        {"export", add_export_command(app)},
        {"view", add_view_command(app)},
    };
    if (argc > 1 && argv[1][0] != '-') {
        bool known = false;
        for (auto& [name, run] : commands) known = known || std::strcmp(argv[1], name) == 0;
        if (!known) {
            std::fprintf(stderr, "raster: unknown command '%s' (render, info, export, view)\n", argv[1]);
            return 2;
        }
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "raster: %s\n", e.what());
        return 2;
    }
    try {
        for (auto& [name, run] : commands)
            if (app.got_subcommand(name)) return run();
    } catch (const UsageError& e) {
        std::fprintf(stderr, "raster: %s\n", e.what());
        return 2;
    } catch (const raster::SceneError& e) {
        std::fprintf(stderr, "raster: %s\n", e.what());
        return 2;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "raster: out of memory\n");
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "raster: %s\n", e.what());
        return 2;
    }
    return 2;
}
