add_executable(pyramid_demo pyramid_demo.cpp)
target_link_libraries(pyramid_demo PRIVATE cgal_wm::cgal_wm)
target_compile_definitions(pyramid_demo PRIVATE CGAL_WM_DATA_DIR="${CGAL_WM_DATA_DIR}")
cgal_wm_enable_warnings(pyramid_demo)

install(TARGETS pyramid_demo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
