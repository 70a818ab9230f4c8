find_package(Catch2 2 REQUIRED)
include(Catch)

# Catch2's main() lives in its own library so it is compiled only once.
add_library(cgal_wm_catch_main STATIC catch_main.cpp)
target_link_libraries(cgal_wm_catch_main PUBLIC Catch2::Catch2)
target_compile_features(cgal_wm_catch_main PUBLIC cxx_std_17)

set(CGAL_WM_TEST_SOURCES
  test_relaxation.cpp
  test_pyramid.cpp
  test_pyramid_io.cpp
  test_pyramid_levels.cpp
  test_positions.cpp
  test_statistics.cpp
  test_payload.cpp
  test_watermark_golden.cpp
  test_defaults.cpp
  test_level_selection.cpp
  test_extraction.cpp
  test_decision.cpp
  test_embedding.cpp
  test_detection.cpp
  test_copy_alignment.cpp
  test_registration.cpp
  test_resampling.cpp
  test_metrics.cpp
  test_similarity.cpp
  test_attacks.cpp
  test_informed_detection.cpp
  test_suspect_io.cpp
  test_io.cpp
  test_record.cpp
  test_watermark_record.cpp
)

add_executable(cgal_wm_tests ${CGAL_WM_TEST_SOURCES})
target_link_libraries(cgal_wm_tests PRIVATE cgal_wm::cgal_wm cgal_wm_catch_main)
target_compile_definitions(cgal_wm_tests PRIVATE
  CGAL_WM_TEST_DATA_DIR="${CGAL_WM_TEST_DATA_DIR}"
  CGAL_WM_DATA_DIR="${CGAL_WM_DATA_DIR}")
cgal_wm_enable_warnings(cgal_wm_tests)

# One ctest entry per TEST_CASE. `-w NoTests` makes an entry whose name matches no test case
# fail instead of passing silently (Catch2 exits 0 on "No test cases matched"): a name that
# the discovery splits or mangles can no longer hide a test.
# The six-mesh sweeps ([sweep]) carry the ctest label `sweep`: `ctest -LE sweep` is the fast
# unit run, plain `ctest` (as CI runs it) includes them.
find_package(Threads REQUIRED)
target_link_libraries(cgal_wm_tests PRIVATE Threads::Threads)
catch_discover_tests(cgal_wm_tests TEST_SPEC "~[sweep]" EXTRA_ARGS -w NoTests)
catch_discover_tests(cgal_wm_tests TEST_SPEC "[sweep]" EXTRA_ARGS -w NoTests PROPERTIES LABELS sweep)
# The fast subset that scripts/sanitize.sh builds and runs with ASan + UBSan; not part of
# the default build.
add_executable(cgal_wm_tests_fast EXCLUDE_FROM_ALL
  test_relaxation.cpp test_pyramid.cpp test_pyramid_io.cpp test_pyramid_levels.cpp test_statistics.cpp test_payload.cpp test_io.cpp test_record.cpp)
target_link_libraries(cgal_wm_tests_fast PRIVATE cgal_wm::cgal_wm cgal_wm_catch_main Threads::Threads)
target_compile_definitions(cgal_wm_tests_fast PRIVATE
  CGAL_WM_TEST_DATA_DIR="${CGAL_WM_TEST_DATA_DIR}"
  CGAL_WM_DATA_DIR="${CGAL_WM_DATA_DIR}")

# The libFuzzer targets and the sanitized command (scripts/sanitize.sh, clang only).
if(CGAL_WM_BUILD_FUZZERS)
  add_subdirectory(${PROJECT_SOURCE_DIR}/fuzz ${PROJECT_BINARY_DIR}/fuzz)
endif()

# The contract of the cgal_wm command (exit statuses, refusals, JSON keys).
if(CGAL_WM_BUILD_EXAMPLES)
  add_test(NAME cli_contract
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:cgal_wm_cli>
                   ${CGAL_WM_DATA_DIR}/head.off)
  # Every attack by name, checked parameters, determinism.
  add_test(NAME attack_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/attack_test.sh $<TARGET_FILE:cgal_wm_cli>
                   ${CGAL_WM_DATA_DIR}/head.off)
  # Batch fingerprinting: names, summary, shards, resumption, threads, refusals.
  add_test(NAME fingerprint_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/fingerprint_test.sh $<TARGET_FILE:cgal_wm_cli>
                   ${CGAL_WM_DATA_DIR}/head.off)
endif()
