find_package(Boost 1.70 REQUIRED COMPONENTS program_options)
find_package(nlohmann_json 3 REQUIRED)

# The command-line tool: embed, detect, info.
add_executable(cgal_wm_cli cgal_wm.cpp)
set_target_properties(cgal_wm_cli PROPERTIES OUTPUT_NAME cgal_wm)
target_link_libraries(cgal_wm_cli PRIVATE cgal_wm::cgal_wm Boost::program_options nlohmann_json::nlohmann_json)
target_compile_definitions(cgal_wm_cli PRIVATE CGAL_WM_VERSION="${PROJECT_VERSION}")
cgal_wm_enable_warnings(cgal_wm_cli)

# The multiresolution demo: pyramid, filtering, enhancement.
add_executable(pyramid_demo pyramid_demo.cpp)
target_link_libraries(pyramid_demo PRIVATE cgal_wm::cgal_wm)
target_compile_definitions(pyramid_demo PRIVATE CGAL_WM_DATA_DIR="${CGAL_WM_DATA_DIR}")
cgal_wm_enable_warnings(pyramid_demo)

# API examples: the library as a CGAL user calls it. Each takes an optional mesh path and
# exits 0 only when what it shows worked, so ctest runs them on the bundled model.
foreach(example embed_detect fingerprint)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE cgal_wm::cgal_wm)
  target_compile_definitions(${example} PRIVATE CGAL_WM_DATA_DIR="${CGAL_WM_DATA_DIR}")
  cgal_wm_enable_warnings(${example})
endforeach()

# enable_testing() is called by the top-level CMakeLists.txt when CGAL_WM_BUILD_TESTS is on.
if(CGAL_WM_BUILD_TESTS)
  add_test(NAME example_embed_detect COMMAND embed_detect)
  add_test(NAME example_fingerprint COMMAND fingerprint)
endif()

install(TARGETS cgal_wm_cli pyramid_demo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
