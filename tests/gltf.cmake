# glTF loading, export and bad input (scenes/gltf*.cpp), plus the loader's
# libFuzzer target when the compiler is clang (fuzz/fuzz.cmake).
add_executable(test_gltf gltf_loader_test.cpp gltf_errors_test.cpp gltf_samples_test.cpp gltf_export_test.cpp
                         gltf_security_test.cpp gltf_fields_test.cpp gltf_untextured_test.cpp)
target_link_libraries(test_gltf PRIVATE raster_scenes raster_tiler TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json
                                        PkgConfig::STB GTest::gtest_main)
target_compile_definitions(test_gltf PRIVATE RASTER_SHARED_DIR="${RASTER_SHARED_DIR}"
                                             RASTER_BIN="$<TARGET_FILE:raster>")
add_dependencies(test_gltf raster)
gtest_discover_tests(test_gltf PROPERTIES LABELS gltf DISCOVERY_MODE PRE_TEST)

if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  include(${PROJECT_SOURCE_DIR}/fuzz/fuzz.cmake)
endif()
