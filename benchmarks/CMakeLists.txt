add_executable(bench_pyramid bench_pyramid.cpp)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(bench_pyramid PRIVATE cgal_wm::cgal_wm nlohmann_json::nlohmann_json)
target_compile_definitions(bench_pyramid PRIVATE CGAL_WM_DATA_DIR="${CGAL_WM_DATA_DIR}")
cgal_wm_enable_warnings(bench_pyramid)

add_executable(correlation_null correlation_null.cpp)
target_link_libraries(correlation_null PRIVATE cgal_wm::cgal_wm nlohmann_json::nlohmann_json)
cgal_wm_enable_warnings(correlation_null)

add_executable(bench_robustness bench_robustness.cpp)
target_link_libraries(bench_robustness PRIVATE cgal_wm::cgal_wm nlohmann_json::nlohmann_json)
cgal_wm_enable_warnings(bench_robustness)

add_executable(bench_fingerprint bench_fingerprint.cpp)
target_link_libraries(bench_fingerprint PRIVATE cgal_wm::cgal_wm nlohmann_json::nlohmann_json)
cgal_wm_enable_warnings(bench_fingerprint)

add_executable(bench_extractors bench_extractors.cpp)
target_link_libraries(bench_extractors PRIVATE cgal_wm::cgal_wm nlohmann_json::nlohmann_json)
cgal_wm_enable_warnings(bench_extractors)

add_executable(bench_detection bench_detection.cpp)
target_link_libraries(bench_detection PRIVATE cgal_wm::cgal_wm nlohmann_json::nlohmann_json)
cgal_wm_enable_warnings(bench_detection)
