// The subcommands of `raster`. Each registers itself on the app and returns
// the function main() runs when it was chosen (exit code 0, or throws).
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace raster::cli {

using Command = std::function<int()>;

Command add_render_command(CLI::App& app);
Command add_info_command(CLI::App& app);
Command add_export_command(CLI::App& app);
Command add_view_command(CLI::App& app);

}  // namespace raster::cli
