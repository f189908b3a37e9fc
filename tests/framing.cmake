# Automatic framing (scenes/framing.*): every scene size in range renders the same picture.
add_executable(test_framing test_framing.cpp)
target_link_libraries(test_framing PRIVATE raster_scenes nlohmann_json::nlohmann_json GTest::gtest_main)
gtest_discover_tests(test_framing PROPERTIES LABELS unit DISCOVERY_MODE PRE_TEST)
