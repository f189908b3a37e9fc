# Texture storage, mip chain, wrap, filters and level of detail (core/texture.*),
# against hand-computed texels and a double-precision LOD.
add_executable(test_texture test_texture.cpp)
target_link_libraries(test_texture PRIVATE raster_scenes GTest::gtest_main)
gtest_discover_tests(test_texture PROPERTIES LABELS unit DISCOVERY_MODE PRE_TEST)
# Output encoding (linear / srgb) in both paths.
add_executable(test_encoding test_encoding.cpp)
target_link_libraries(test_encoding PRIVATE raster_tiler raster_scenes GTest::gtest_main)
# Two labels: listed from the source (see tiled.cmake for why).
gtest_add_tests(TARGET test_encoding TEST_LIST encoding_tests)
set_tests_properties(${encoding_tests} PROPERTIES LABELS "unit;tiled")
# glTF materials: texture transform, specular-glossiness, bad texture input.
add_executable(test_gltf_material gltf_material_test.cpp)
target_link_libraries(test_gltf_material PRIVATE raster_scenes TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json
                                                 PkgConfig::STB GTest::gtest_main)
gtest_discover_tests(test_gltf_material PROPERTIES LABELS gltf DISCOVERY_MODE PRE_TEST)
