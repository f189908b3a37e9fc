# Google Benchmark driver (issue 5, docs/benchmarking.md) and the fixed-scene
# program scripts/check-icount runs under callgrind.
# The build, as recorded in every result: compiler, build type, flags
# (CMAKE_CXX_FLAGS* and the project's add_compile_options) and test switches.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _raster_bt)
get_directory_property(_raster_opts COMPILE_OPTIONS)
list(JOIN _raster_opts " " _raster_opts)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_raster_bt}} ${_raster_opts}" _raster_flags)
set(_raster_build_info "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}, ${CMAKE_BUILD_TYPE}, flags: ${_raster_flags}, RASTER_SLOW_SPANS=${RASTER_SLOW_SPANS}")
string(REPLACE "\"" "'" _raster_build_info "${_raster_build_info}")
configure_file(build_info.h.in ${CMAKE_CURRENT_BINARY_DIR}/raster_bench_build_info.h @ONLY)

add_executable(raster_bench raster_bench.cpp)
target_link_libraries(raster_bench PRIVATE raster_tiler raster_scenes benchmark::benchmark)
target_include_directories(raster_bench PRIVATE ${CMAKE_CURRENT_BINARY_DIR})

add_executable(raster_icount icount_frame.cpp)
target_link_libraries(raster_icount PRIVATE raster_tiler raster_scenes)

# The llvmpipe peer (peer_gl.h): its GL half only when EGL and GL are found
# (Debian's libegl-dev, libgl-dev); without them the library still builds and
# reports what is missing, so `raster_bench --peer` and `raster render --path
# llvmpipe` exit 2 with the package to install.
find_package(OpenGL COMPONENTS OpenGL EGL)
add_library(raster_peer STATIC peer_gl.cpp)
target_link_libraries(raster_peer PUBLIC raster_core)
if(OpenGL_OpenGL_FOUND AND OpenGL_EGL_FOUND)
  target_compile_definitions(raster_peer PRIVATE RASTER_HAVE_GL_PEER=1)
  target_link_libraries(raster_peer PRIVATE OpenGL::OpenGL OpenGL::EGL)
  message(STATUS "llvmpipe peer: built (EGL + GL found)")
else()
  message(STATUS "llvmpipe peer: not built (install libegl-dev libgl-dev for it)")
endif()
target_link_libraries(raster_bench PRIVATE raster_peer)
# raster render --path llvmpipe (apps/cmd_render.cpp) uses the same backend.
target_link_libraries(raster PRIVATE raster_peer)
