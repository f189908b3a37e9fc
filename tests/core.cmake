# Reference path: projection, coverage, lighting, depth, clipping.
add_executable(test_core test_camera.cpp test_coverage.cpp test_shading.cpp test_scene.cpp)
target_link_libraries(test_core PRIVATE raster_scenes GTest::gtest_main)
gtest_discover_tests(test_core PROPERTIES LABELS unit DISCOVERY_MODE PRE_TEST)
