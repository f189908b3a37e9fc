# Tiled path: byte equality with the reference, thread count.
add_executable(test_tiled test_tiled.cpp)
target_link_libraries(test_tiled PRIVATE raster_tiler raster_scenes GTest::gtest_main)
gtest_discover_tests(test_tiled PROPERTIES LABELS tiled DISCOVERY_MODE PRE_TEST)

# Its own binary: it replaces the global operator new to count allocations.
add_executable(test_steady_state test_steady_state.cpp)
target_link_libraries(test_steady_state PRIVATE raster_tiler raster_scenes GTest::gtest_main)
gtest_discover_tests(test_steady_state PROPERTIES LABELS "unit;tiled" DISCOVERY_MODE PRE_TEST)
