# Benchmarks as a program (issue 4), not timed tests: `keylight bench` (app/cmd_bench.cpp) runs
# this library. docs/benchmarks.md explains the parts and shows the latest figures.
add_library(keylight_bench STATIC
  bench.cpp
  bench_support.cpp
  plot.cpp
  table1.cpp
  latency.cpp
  popping.cpp
  error_sweep.cpp
  scaling.cpp
  ceiling.cpp
  storage.cpp
  peers.cpp)
target_include_directories(keylight_bench PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(keylight_bench
  PUBLIC keylight_host keylight_common nlohmann_json::nlohmann_json
  PRIVATE keylight_reference keylight_compare keylight_flags opencv_core opencv_imgproc
          opencv_imgcodecs Threads::Threads)
# The peers part runs this script (pvbatch or a Python with VTK); $KEYLIGHT_PEERS_SCRIPT overrides.
set_source_files_properties(peers.cpp PROPERTIES COMPILE_DEFINITIONS
  KEYLIGHT_PEERS_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/bench_peers.py")

# Smoke test: every part on tiny synthetic volumes, one repetition, in a few seconds. The
# top-level CMakeLists adds this folder before enable_testing(), so enable it here for the test.
if(KEYLIGHT_BUILD_TESTS)
  enable_testing()
  add_test(NAME bench_smoke
    COMMAND keylight bench --smoke --out ${PROJECT_BINARY_DIR}/bench_smoke)
  # RESOURCE_LOCK: the peers part runs VTK under xvfb-run -a, as the viewer's scripted tests do
  # (tests/viewer/CMakeLists.txt).
  set_tests_properties(bench_smoke PROPERTIES LABELS bench TIMEOUT 300 RESOURCE_LOCK xvfb_display)
endif()
