add_library(raster_cli STATIC options.cpp output_file.cpp)
target_link_libraries(raster_cli PUBLIC raster_scenes CLI11::CLI11)

add_executable(raster main.cpp cmd_render.cpp cmd_stubs.cpp cmd_info.cpp cmd_export.cpp)
target_link_libraries(raster PRIVATE raster_cli raster_tiler)
# bench/CMakeLists.txt links raster_peer into raster (--path llvmpipe).
add_subdirectory(viewer)  # raster view: adds cmd_view.cpp and the viewer libraries to raster
