# Texture storage, mip chain, wrap, filters and level of detail (core/texture.*),
# against hand-computed texels and a double-precision LOD.
add_executable(test_texture test_texture.cpp)
target_link_libraries(test_texture PRIVATE raster_scenes GTest::gtest_main)
gtest_discover_tests(test_texture PROPERTIES LABELS unit DISCOVERY_MODE PRE_TEST)
