find_package(nlohmann_json 3 REQUIRED)

# One JSON-printing benchmark program per source file.
function(cgal_wm_add_benchmark name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE cgal_wm::cgal_wm nlohmann_json::nlohmann_json)
  cgal_wm_enable_warnings(${name})
endfunction()

foreach(b bench_pyramid correlation_null bench_robustness bench_fingerprint bench_extractors bench_detection bench_informed)
  cgal_wm_add_benchmark(${b})
endforeach()
target_compile_definitions(bench_pyramid PRIVATE CGAL_WM_DATA_DIR="${CGAL_WM_DATA_DIR}")
