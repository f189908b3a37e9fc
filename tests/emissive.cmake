# Emission (SPEC.md "Emissive") in both paths, against analytic values.
add_executable(test_emissive test_emissive.cpp)
target_link_libraries(test_emissive PRIVATE raster_tiler raster_scenes GTest::gtest_main)
# Two labels: listed from the source (see tiled.cmake for why).
gtest_add_tests(TARGET test_emissive TEST_LIST emissive_tests)
set_tests_properties(${emissive_tests} PROPERTIES LABELS "unit;tiled")
