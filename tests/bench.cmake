# Benchmark smoke and the instruction-count check's comparison logic (issue 5).
# No wall-clock assertions: these only check that things run and decide right.
add_test(NAME bench_smoke
  COMMAND raster_bench --suite quick --benchmark_filter=cornell
          --benchmark_min_time=0.01 --benchmark_repetitions=1
          --images ${CMAKE_CURRENT_BINARY_DIR}/bench-smoke-images)
set_tests_properties(bench_smoke PROPERTIES LABELS bench TIMEOUT 120)

add_test(NAME bench_list_names
  COMMAND raster_bench --suite default --list-suite)
set_tests_properties(bench_list_names PROPERTIES LABELS bench TIMEOUT 60
  PASS_REGULAR_EXPRESSION "reference/cornell/1920x1080/pixel/real_time.*tiled/cornell/1920x1080/pixel/threads:1/tile:128/real_time")

find_program(RASTER_SYSTEM_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(RASTER_SYSTEM_PYTHON3)
  add_test(NAME icount_compare_logic
    COMMAND ${RASTER_SYSTEM_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/icount.py selftest)
  set_tests_properties(icount_compare_logic PROPERTIES LABELS bench TIMEOUT 60)
endif()

# compare-bench's verdict on synthetic runs (needs Debian's libbenchmark-tools and python3-scipy).
if(RASTER_SYSTEM_PYTHON3 AND EXISTS /usr/share/benchmark/compare.py)
  add_test(NAME compare_bench_logic
    COMMAND ${RASTER_SYSTEM_PYTHON3} ${PROJECT_SOURCE_DIR}/bench/test_compare_bench.py)
  set_tests_properties(compare_bench_logic PROPERTIES LABELS bench TIMEOUT 120)
endif()

# The llvmpipe peer: image comparison, our Cornell against llvmpipe's (skips
# without EGL/Mesa at run time), the missing-Mesa message.
add_executable(test_peer test_peer.cpp)
target_link_libraries(test_peer PRIVATE raster_peer raster_scenes GTest::gtest_main)
target_compile_definitions(test_peer PRIVATE RASTER_SHARED_DIR="${RASTER_SHARED_DIR}")
gtest_discover_tests(test_peer PROPERTIES LABELS bench DISCOVERY_MODE PRE_TEST)

# Without Mesa (simulated), --peer and --path llvmpipe exit 2 naming the package.
add_test(NAME bench_peer_missing_message
  COMMAND sh -c "out=$(RASTER_PEER_SIMULATE_MISSING=libgl1-mesa-dri \"$0\" --suite quick --peer llvmpipe 2>&1); rc=$?; echo \"$out\"; [ $rc -eq 2 ] && echo \"$out\" | grep -q 'install Debian package libgl1-mesa-dri'"
          $<TARGET_FILE:raster_bench>)
add_test(NAME render_llvmpipe_missing_message
  COMMAND sh -c "out=$(RASTER_PEER_SIMULATE_MISSING=libegl-mesa0 \"$0\" render --path llvmpipe --out \"$1\" 2>&1); rc=$?; echo \"$out\"; [ $rc -eq 2 ] && echo \"$out\" | grep -q 'install Debian package libegl-mesa0'"
          $<TARGET_FILE:raster> ${CMAKE_CURRENT_BINARY_DIR}/llvmpipe-missing.png)
set_tests_properties(bench_peer_missing_message render_llvmpipe_missing_message PROPERTIES LABELS bench TIMEOUT 60)

# compare-revs' paired verdict on synthetic rounds: noise alone passes, a 20 % step fails.
if(RASTER_SYSTEM_PYTHON3)
  add_test(NAME compare_revs_logic
    COMMAND ${RASTER_SYSTEM_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/compare_revs.py selftest)
  set_tests_properties(compare_revs_logic PROPERTIES LABELS bench TIMEOUT 60)
endif()

# History records and change-point detection on synthetic series (scripts/history.py).
if(RASTER_SYSTEM_PYTHON3)
  add_test(NAME bench_history_logic
    COMMAND ${RASTER_SYSTEM_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/history.py selftest)
  set_tests_properties(bench_history_logic PROPERTIES LABELS bench TIMEOUT 60)
endif()

# The peer in the suite: peer rows and the tiled rows' vs_peer and agreement
# counters; skipped (77) when Mesa is missing at run time.
add_test(NAME bench_peer_smoke
  COMMAND sh -c "out=$(\"$0\" --suite quick --peer llvmpipe --benchmark_filter=cornell --benchmark_min_time=0.01 --benchmark_repetitions=1 2>&1); rc=$?; echo \"$out\"; if [ $rc -eq 2 ] && echo \"$out\" | grep -q -e 'peer unavailable' -e 'peer not built'; then exit 77; fi; [ $rc -eq 0 ] && echo \"$out\" | grep -q '^peer/cornell/640x360/pixel/threads:1/real_time' && echo \"$out\" | grep '^tiled/cornell/640x360/pixel/threads:1/' | grep -q 'vs_peer=.*' && echo \"$out\" | grep '^tiled/cornell' | grep -q 'peer_frac_gt16='"
          $<TARGET_FILE:raster_bench>)
set_tests_properties(bench_peer_smoke PROPERTIES LABELS bench TIMEOUT 120 SKIP_RETURN_CODE 77)

# Stage counters on tiled rows: the Cornell box is 30 triangles (the lab's 5
# walls and 2 boxes of 5 faces, 2 triangles each), none culled or clipped
# from the default camera inside the room.
add_test(NAME bench_stage_counters
  COMMAND sh -c "out=$(\"$0\" --suite quick --benchmark_filter=tiled/cornell --benchmark_min_time=0.01 --benchmark_repetitions=1 2>&1); echo \"$out\"; echo \"$out\" | grep '^tiled/cornell' | grep -q 'tri_clipped=0 tri_culled=0 tri_in=30 ' && echo \"$out\" | grep '^tiled/cornell' | grep -q 'pairs='"
          $<TARGET_FILE:raster_bench>)
set_tests_properties(bench_stage_counters PROPERTIES LABELS bench TIMEOUT 60)

# What texturing costs: the default suite runs each textured scene's
# untextured twin (the built-in textured-plane always), and report.py sets
# each against its twin (synthetic run, ratios worked out in the test).
add_test(NAME bench_untextured_twins
  COMMAND raster_bench --suite default --list-suite)
set_tests_properties(bench_untextured_twins PROPERTIES LABELS bench TIMEOUT 60
  PASS_REGULAR_EXPRESSION "tiled/textured-plane/1920x1080/pixel/threads:1/tile:128/real_time.*tiled/textured-plane-untextured/1920x1080/pixel/threads:1/tile:128/real_time")
if(RASTER_SYSTEM_PYTHON3)
  add_test(NAME report_texturing
    COMMAND ${RASTER_SYSTEM_PYTHON3} ${PROJECT_SOURCE_DIR}/bench/test_report.py)
  set_tests_properties(report_texturing PROPERTIES LABELS bench TIMEOUT 60)
endif()
