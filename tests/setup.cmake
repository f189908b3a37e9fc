# Triangle setup: the tiled path's mesh-based setup against the Triangle-based one.
add_executable(test_setup test_setup.cpp)
target_link_libraries(test_setup PRIVATE raster_core GTest::gtest_main)
gtest_discover_tests(test_setup PROPERTIES LABELS unit DISCOVERY_MODE PRE_TEST)
