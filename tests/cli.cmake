# The raster command line, run as a program.
add_executable(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli PRIVATE RASTER_BIN="$<TARGET_FILE:raster>")
add_dependencies(test_cli raster)
gtest_discover_tests(test_cli PROPERTIES LABELS cli DISCOVERY_MODE PRE_TEST)
