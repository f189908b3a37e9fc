# raster view: the controller and scripts (no SDL, no display), and the
# headless end-to-end run against `raster render`.
add_executable(viewer_controller_test viewer_controller_test.cpp)
target_link_libraries(viewer_controller_test PRIVATE raster_viewer_core GTest::gtest_main)
gtest_discover_tests(viewer_controller_test PROPERTIES LABELS viewer DISCOVERY_MODE PRE_TEST)

if(RASTER_BUILD_VIEWER)
  add_executable(viewer_e2e_test viewer_e2e_test.cpp)
  target_link_libraries(viewer_e2e_test PRIVATE GTest::gtest_main)
  target_compile_definitions(viewer_e2e_test PRIVATE
    RASTER_EXE="$<TARGET_FILE:raster>" RASTER_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}"
    RASTER_SHARED_DIR="${RASTER_SHARED_DIR}")
  add_dependencies(viewer_e2e_test raster)
  # SDL's offscreen driver loads EGL/Mesa, which leaks on exit from modules it
  # has unloaded by then: LeakSanitizer can neither attribute nor suppress
  # them, so leak checking is off for the viewer runs (address errors are
  # still caught; the CLI tests cover raster's own leaks).
  gtest_discover_tests(viewer_e2e_test PROPERTIES LABELS viewer ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0"
                       DISCOVERY_MODE PRE_TEST)
endif()
