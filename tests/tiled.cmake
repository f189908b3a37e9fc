# Tiled path: byte equality with the reference, thread count.
add_executable(test_tiled test_tiled.cpp)
target_link_libraries(test_tiled PRIVATE raster_tiler raster_scenes GTest::gtest_main)
gtest_discover_tests(test_tiled PROPERTIES LABELS tiled DISCOVERY_MODE PRE_TEST)

# Its own binary: it replaces the global operator new to count allocations.
add_executable(test_steady_state test_steady_state.cpp)
target_link_libraries(test_steady_state PRIVATE raster_tiler raster_scenes GTest::gtest_main)
# Two labels: gtest_discover_tests (CMake 3.25) splits a list-valued
# property, so the tests are listed from the source instead.
gtest_add_tests(TARGET test_steady_state TEST_LIST steady_state_tests)
set_tests_properties(${steady_state_tests} PROPERTIES LABELS "unit;tiled")

# Binning against brute force, its bound and flushes, the frame statistics.
add_executable(test_binning test_binning.cpp)
target_link_libraries(test_binning PRIVATE raster_tiler raster_scenes GTest::gtest_main)
gtest_add_tests(TARGET test_binning TEST_LIST binning_tests)
set_tests_properties(${binning_tests} PROPERTIES LABELS "unit;tiled")

# Tiny triangles (the packed span kernels) against double precision, and tiled = reference.
add_executable(test_small_triangles test_small_triangles.cpp)
target_link_libraries(test_small_triangles PRIVATE raster_tiler raster_scenes GTest::gtest_main)
gtest_discover_tests(test_small_triangles PROPERTIES LABELS tiled DISCOVERY_MODE PRE_TEST)

# The tiler's packed screen triangles: round trip of every recipe, sizes.
add_executable(test_packed test_packed.cpp)
target_link_libraries(test_packed PRIVATE raster_tiler GTest::gtest_main)
gtest_add_tests(TARGET test_packed TEST_LIST packed_tests)
set_tests_properties(${packed_tests} PROPERTIES LABELS "unit;tiled")

# Small textured triangles (blocks packed across rows) against each pixel's
# own coordinate, and every packing limit and the tiled path byte for byte.
add_executable(test_textured_packs test_textured_packs.cpp)
target_link_libraries(test_textured_packs PRIVATE raster_tiler raster_scenes GTest::gtest_main)
gtest_discover_tests(test_textured_packs PROPERTIES LABELS tiled DISCOVERY_MODE PRE_TEST)

# Deferred shading of textured tiles: bytes equal the reference's through
# ties, MASK fallbacks, batches and extreme zinv; each visible pixel shaded once.
add_executable(test_deferred test_deferred.cpp)
target_link_libraries(test_deferred PRIVATE raster_tiler raster_scenes GTest::gtest_main)
gtest_discover_tests(test_deferred PROPERTIES LABELS tiled DISCOVERY_MODE PRE_TEST)
