find_package(nlohmann_json 3 REQUIRED)

# One JSON-printing benchmark program per source file.
function(cgal_wm_add_benchmark name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE cgal_wm::cgal_wm nlohmann_json::nlohmann_json)
  cgal_wm_enable_warnings(${name})
endfunction()

foreach(b bench_pyramid correlation_null bench_robustness bench_fingerprint bench_extractors bench_detection robustness_table bench_informed)
  cgal_wm_add_benchmark(${b})
endforeach()
target_compile_definitions(bench_pyramid PRIVATE CGAL_WM_DATA_DIR="${CGAL_WM_DATA_DIR}")
target_compile_definitions(robustness_table PRIVATE CGAL_WM_TEST_DATA_DIR="${CGAL_WM_TEST_DATA_DIR}")

# The regression guard of the robustness table: head and elephant, one key, the paper
# protocol, no unmarked originals; fails when an attack that the full table detects for every
# key is lost, or when a wrong key is ever detected. robustness_expected.txt is written by
# scripts/robustness_table.sh.
if(CGAL_WM_BUILD_TESTS)
  add_test(NAME robustness_guard
           COMMAND robustness_table ${CGAL_WM_TEST_DATA_DIR}/head.off ${CGAL_WM_TEST_DATA_DIR}/elephant.off
                   --keys table-key-1 --protocols paper --no-unmarked --out ${CMAKE_CURRENT_BINARY_DIR}/robustness_guard
                   --expect ${CMAKE_CURRENT_SOURCE_DIR}/robustness_expected.txt)
  set_tests_properties(robustness_guard PROPERTIES LABELS robustness TIMEOUT 600)
endif()
