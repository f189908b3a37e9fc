# Google Benchmark driver (issue 5, docs/benchmarking.md) and the fixed-scene
# program scripts/check-icount runs under callgrind.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _raster_bt)
string(STRIP "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}, ${CMAKE_BUILD_TYPE}, flags: ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_raster_bt}}, -march=${RASTER_ARCH}, RASTER_SLOW_SPANS=${RASTER_SLOW_SPANS}" _raster_build_info)
string(REPLACE "\"" "'" _raster_build_info "${_raster_build_info}")
configure_file(build_info.h.in ${CMAKE_CURRENT_BINARY_DIR}/raster_bench_build_info.h @ONLY)

add_executable(raster_bench raster_bench.cpp)
target_link_libraries(raster_bench PRIVATE raster_tiler raster_scenes benchmark::benchmark)
target_include_directories(raster_bench PRIVATE ${CMAKE_CURRENT_BINARY_DIR})

add_executable(raster_icount icount_frame.cpp)
target_link_libraries(raster_icount PRIVATE raster_tiler raster_scenes)
