// run_viewer when the build has no SDL2 (RASTER_BUILD_VIEWER=OFF).
#include "apps/viewer/window.h"

namespace raster::viewer {

int run_viewer(const ViewerOptions&) {
    throw cli::UsageError("view: this raster was built without the SDL2 viewer (RASTER_BUILD_VIEWER=OFF)");
}

}  // namespace raster::viewer
