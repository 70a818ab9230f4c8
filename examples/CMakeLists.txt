find_package(Boost 1.70 REQUIRED COMPONENTS program_options)
find_package(nlohmann_json 3 REQUIRED)

# The command-line tool: embed, detect, info.
add_executable(cgal_wm_cli cgal_wm.cpp)
set_target_properties(cgal_wm_cli PROPERTIES OUTPUT_NAME cgal_wm)
target_link_libraries(cgal_wm_cli PRIVATE cgal_wm::cgal_wm Boost::program_options nlohmann_json::nlohmann_json)
cgal_wm_enable_warnings(cgal_wm_cli)

# The multiresolution demo: pyramid, filtering, enhancement.
add_executable(pyramid_demo pyramid_demo.cpp)
target_link_libraries(pyramid_demo PRIVATE cgal_wm::cgal_wm)
target_compile_definitions(pyramid_demo PRIVATE CGAL_WM_DATA_DIR="${CGAL_WM_DATA_DIR}")
cgal_wm_enable_warnings(pyramid_demo)

install(TARGETS cgal_wm_cli pyramid_demo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
