# Stand-alone project checking that an installed cgal_wm can be found and used.
cmake_minimum_required(VERSION 3.16)
project(cgal_wm_consumer LANGUAGES CXX)

get_property(_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
if(NOT _multi_config AND NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(cgal_wm 0.1 REQUIRED)

add_executable(app main.cpp)
target_link_libraries(app PRIVATE cgal_wm::cgal_wm)
