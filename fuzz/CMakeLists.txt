# The libFuzzer targets, and the sanitized cgal_wm command that shares its object file with
# fuzz_options. Added by test/CMakeLists.txt when CGAL_WM_BUILD_FUZZERS is ON, which
# scripts/sanitize.sh sets in a build with clang and
# CMAKE_CXX_FLAGS = -fsanitize=address,undefined,fuzzer-no-link ... (every object carries the
# coverage instrumentation; only the fuzz targets link libFuzzer). All targets are
# EXCLUDE_FROM_ALL.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "cgal_wm: the fuzz targets need clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}")
endif()
find_package(Boost 1.70 REQUIRED COMPONENTS program_options)
find_package(nlohmann_json 3 REQUIRED)

# The command compiled once, its main() renamed cgal_wm_main (see the end of cgal_wm.cpp).
add_library(cgal_wm_cli_object OBJECT EXCLUDE_FROM_ALL ${PROJECT_SOURCE_DIR}/examples/cgal_wm.cpp)
target_link_libraries(cgal_wm_cli_object PUBLIC cgal_wm::cgal_wm Boost::program_options nlohmann_json::nlohmann_json)
target_compile_definitions(cgal_wm_cli_object PRIVATE CGAL_WM_MAIN=cgal_wm_main CGAL_WM_VERSION="${PROJECT_VERSION}")

# The command itself, for the contract tests under the sanitizers.
add_executable(cgal_wm_sanitized EXCLUDE_FROM_ALL cli_main.cpp)
target_link_libraries(cgal_wm_sanitized PRIVATE cgal_wm_cli_object)
set_target_properties(cgal_wm_sanitized PROPERTIES OUTPUT_NAME cgal_wm)

foreach(t mesh record pyramid options)
  add_executable(fuzz_${t} EXCLUDE_FROM_ALL fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE cgal_wm::cgal_wm)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_options PRIVATE cgal_wm_cli_object)
