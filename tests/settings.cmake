# Frame settings (core/frame.h): a scene's automatic view, and the CLI's flags over it.
add_executable(test_settings test_settings.cpp)
target_link_libraries(test_settings PRIVATE raster_cli nlohmann_json::nlohmann_json GTest::gtest_main)
gtest_discover_tests(test_settings PROPERTIES LABELS unit DISCOVERY_MODE PRE_TEST)
