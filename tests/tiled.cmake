# Tiled path: byte equality with the reference, thread count.
add_executable(test_tiled test_tiled.cpp)
target_link_libraries(test_tiled PRIVATE raster_tiler raster_scenes GTest::gtest_main)
gtest_discover_tests(test_tiled PROPERTIES LABELS tiled DISCOVERY_MODE PRE_TEST)
