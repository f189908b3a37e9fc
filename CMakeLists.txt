cmake_minimum_required(VERSION 3.25)
project(raster LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# x86-64-v3 (AVX2, 8-wide float) rather than -march=native: the same code on
# every AVX2 machine, and valgrind (callgrind instruction counts, issue 5)
# cannot run the AVX-512 code -march=native emits on this machine.
set(RASTER_ARCH "x86-64-v3" CACHE STRING "value of -march (empty: compiler default)")
option(RASTER_BUILD_VIEWER "Build the SDL2 viewer into raster" ON)
option(RASTER_SLOW_SPANS "Test only: burn time in every span (proves the regression checks work)" OFF)

add_compile_options(-Wall -Wextra)
# Floating point is kept IEEE-exact and the same in every translation unit:
# -fno-math-errno lets sqrt vectorise; -fno-trapping-math lets the compiler
# turn the kernels' NaN-safe comparisons into selects (so the shading loops
# vectorise) without changing any result; -ffp-contract=off forbids fused
# multiply-adds, so a vector body, a scalar path, the reference and the tiled
# path all round each pixel's arithmetic identically.
add_compile_options(-fno-math-errno -fno-trapping-math -ffp-contract=off)
if(RASTER_ARCH)
  add_compile_options(-march=${RASTER_ARCH})
endif()
if(RASTER_SLOW_SPANS)
  add_compile_definitions(RASTER_SLOW_SPANS=1)
endif()

find_package(glm REQUIRED)
find_package(TBB REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(benchmark REQUIRED)
find_package(GTest REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
if(RASTER_BUILD_VIEWER)
  find_package(SDL2 REQUIRED)
endif()

include_directories(${PROJECT_SOURCE_DIR})

add_subdirectory(core)
add_subdirectory(tiler)
add_subdirectory(scenes)
add_subdirectory(apps)
add_subdirectory(bench)

enable_testing()
add_subdirectory(tests)
