# The glTF loader under libFuzzer (clang only; included from tests/gltf.cmake),
# each scene that loads drawn by both renderers. The loader's sources are
# compiled again here with coverage instrumentation (the fuzz preset builds
# core/ and tiler/ under address and undefined sanitizers too);
# the ctest (label fuzz) runs a bounded time from the committed seed corpus,
# writing what it finds into the build tree, never the source tree.
set(RASTER_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
add_library(raster_gltf_fuzzed STATIC ${PROJECT_SOURCE_DIR}/scenes/gltf.cpp
            ${PROJECT_SOURCE_DIR}/scenes/gltf_accessor.cpp ${PROJECT_SOURCE_DIR}/scenes/gltf_image.cpp
            ${PROJECT_SOURCE_DIR}/scenes/gltf_io.cpp ${PROJECT_SOURCE_DIR}/scenes/gltf_validate.cpp
            ${PROJECT_SOURCE_DIR}/scenes/framing.cpp)
target_compile_options(raster_gltf_fuzzed PRIVATE ${RASTER_FUZZ_FLAGS})
target_link_libraries(raster_gltf_fuzzed PUBLIC raster_core TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json PkgConfig::STB)

add_executable(gltf_fuzz ${PROJECT_SOURCE_DIR}/fuzz/gltf_fuzz.cpp)
target_compile_options(gltf_fuzz PRIVATE ${RASTER_FUZZ_FLAGS})
target_link_options(gltf_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(gltf_fuzz PRIVATE raster_gltf_fuzzed raster_tiler)

set(RASTER_FUZZ_TIME 60 CACHE STRING "seconds the gltf_fuzz ctest runs")
set(fuzz_work ${CMAKE_CURRENT_BINARY_DIR}/gltf_fuzz_corpus)
add_test(NAME gltf_fuzz_workdir COMMAND ${CMAKE_COMMAND} -E make_directory ${fuzz_work})
set_tests_properties(gltf_fuzz_workdir PROPERTIES FIXTURES_SETUP gltf_fuzz_dir LABELS fuzz)
add_test(NAME gltf_fuzz
         COMMAND gltf_fuzz -max_total_time=${RASTER_FUZZ_TIME} -timeout=10 -rss_limit_mb=2560 -max_len=65536
                 -dict=${PROJECT_SOURCE_DIR}/fuzz/gltf.dict ${fuzz_work} ${PROJECT_SOURCE_DIR}/fuzz/corpus)
set_tests_properties(gltf_fuzz PROPERTIES FIXTURES_REQUIRED gltf_fuzz_dir LABELS fuzz
                     TIMEOUT 600)
