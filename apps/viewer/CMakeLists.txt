# raster view. raster_viewer_core has no SDL in it (the controller, scripts,
# the render session) so that tests link it without a display.
add_library(raster_viewer_core STATIC controller.cpp script.cpp session.cpp)
target_link_libraries(raster_viewer_core PUBLIC raster_cli raster_tiler)

if(RASTER_BUILD_VIEWER)
  add_library(raster_viewer STATIC window.cpp)
  target_link_libraries(raster_viewer PUBLIC raster_viewer_core PRIVATE SDL2::SDL2)
else()
  add_library(raster_viewer STATIC window_none.cpp)
  target_link_libraries(raster_viewer PUBLIC raster_viewer_core)
endif()

target_sources(raster PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../cmd_view.cpp)
target_link_libraries(raster PRIVATE raster_viewer)
