cmake_minimum_required(VERSION 3.16)

project(cgal_wm VERSION 0.1.0 LANGUAGES CXX)

# Are we the top-level project, or pulled in with add_subdirectory()?
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(CGAL_WM_IS_TOP_LEVEL ON)
else()
  set(CGAL_WM_IS_TOP_LEVEL OFF)
endif()

option(CGAL_WM_BUILD_TESTS "Build the unit tests" ${CGAL_WM_IS_TOP_LEVEL})
option(CGAL_WM_BUILD_EXAMPLES "Build the example programs" ${CGAL_WM_IS_TOP_LEVEL})
option(CGAL_WM_BUILD_BENCHMARKS "Build the benchmarks" ${CGAL_WM_IS_TOP_LEVEL})
# ccache speeds up the project's own builds; a parent project decides for itself.
option(CGAL_WM_USE_CCACHE "Use ccache as compiler launcher when available" ${CGAL_WM_IS_TOP_LEVEL})

# Default to an optimised build for single-config generators. This has to
# happen before find_package(CGAL), which otherwise picks its own default.
get_property(_cgal_wm_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
if(CGAL_WM_IS_TOP_LEVEL AND NOT _cgal_wm_multi_config AND NOT CMAKE_BUILD_TYPE)
  message(STATUS "cgal_wm: no build type given, using Release")
  set(CMAKE_BUILD_TYPE Release CACHE STRING
      "Build type: Release, Debug, RelWithDebInfo or MinSizeRel" FORCE)
endif()

if(CGAL_WM_USE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(CGAL_WM_CCACHE_PROGRAM ccache)
  if(CGAL_WM_CCACHE_PROGRAM)
    message(STATUS "cgal_wm: using ccache (${CGAL_WM_CCACHE_PROGRAM})")
    set(CMAKE_CXX_COMPILER_LAUNCHER "${CGAL_WM_CCACHE_PROGRAM}")
  endif()
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# --- dependencies -----------------------------------------------------------

find_package(CGAL REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# the embedder's caches take locks and registration can search on several threads
find_package(Threads REQUIRED)
include(CGAL_Eigen3_support)
if(NOT TARGET CGAL::Eigen3_support)
  message(FATAL_ERROR
    "cgal_wm needs Eigen 3.3 or newer through CGAL (target CGAL::Eigen3_support "
    "was not created). On Debian/Ubuntu install libeigen3-dev.")
endif()

# --- the library ------------------------------------------------------------

add_library(cgal_wm INTERFACE)
add_library(cgal_wm::cgal_wm ALIAS cgal_wm)
target_include_directories(cgal_wm INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cgal_wm INTERFACE CGAL::CGAL CGAL::Eigen3_support Threads::Threads)
target_compile_features(cgal_wm INTERFACE cxx_std_17)

# Warning flags for the programs built here (tests, examples, benchmarks).
# They are deliberately not put on the interface target, so consumers keep
# their own settings, and they never include -Werror: CGAL itself warns.
function(cgal_wm_enable_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra)
    # GCC 12 reports -Wmaybe-uninitialized false positives on Eigen's fixed-size matrices once
    # CGAL's Garland-Heckbert policies and Eigen solvers are inlined into the library's
    # templates (Eigen's copy constructor of an uninitialised-by-design 4x4 quadric): screens
    # of them per translation unit, none about our code. Only that warning is silenced, and
    # only for GCC >= 12, so that every other warning stays visible.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12)
      target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
    endif()
  elseif(MSVC)
    target_compile_options(${target} PRIVATE /W3)
  endif()
endfunction()

# --- data locations ---------------------------------------------------------

get_filename_component(_cgal_wm_default_test_data
  "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data/meshes" ABSOLUTE)
set(CGAL_WM_TEST_DATA_DIR "${_cgal_wm_default_test_data}" CACHE PATH
    "Directory holding the shared test meshes")
set(CGAL_WM_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data" CACHE PATH
    "Directory holding the model bundled with cgal_wm")

# --- sub-projects -----------------------------------------------------------

if(CGAL_WM_BUILD_TESTS)
  if(NOT IS_DIRECTORY "${CGAL_WM_TEST_DATA_DIR}")
    message(WARNING "cgal_wm: test data directory not found: ${CGAL_WM_TEST_DATA_DIR} "
                    "(set CGAL_WM_TEST_DATA_DIR)")
  endif()
  enable_testing()
  add_subdirectory(test)
endif()

if(CGAL_WM_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(CGAL_WM_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# --- API reference (Doxygen) -------------------------------------------------

# `cmake --build build --target doc` writes the HTML reference to build/doc/html; the target
# exists when Doxygen is found and is never part of the default build.
find_package(Doxygen QUIET)
option(CGAL_WM_BUILD_DOC "Provide the 'doc' target (API reference) when Doxygen is found" ${CGAL_WM_IS_TOP_LEVEL})
if(CGAL_WM_BUILD_DOC AND DOXYGEN_FOUND)
  set(CGAL_WM_DOC_OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/doc")
  configure_file(docs/Doxyfile.in "${CMAKE_CURRENT_BINARY_DIR}/Doxyfile" @ONLY)
  add_custom_target(doc
    COMMAND ${CMAKE_COMMAND} -E make_directory "${CGAL_WM_DOC_OUTPUT}"
    COMMAND Doxygen::doxygen "${CMAKE_CURRENT_BINARY_DIR}/Doxyfile"
    WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
    COMMENT "cgal_wm: API reference in ${CGAL_WM_DOC_OUTPUT}/html"
    VERBATIM)
endif()

# --- installation -----------------------------------------------------------

set(CGAL_WM_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/cgal_wm")

install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS cgal_wm EXPORT cgal_wmTargets)
install(EXPORT cgal_wmTargets
  NAMESPACE cgal_wm::
  DESTINATION ${CGAL_WM_INSTALL_CMAKEDIR})

configure_package_config_file(
  "${CMAKE_CURRENT_SOURCE_DIR}/cmake/cgal_wmConfig.cmake.in"
  "${CMAKE_CURRENT_BINARY_DIR}/cgal_wmConfig.cmake"
  INSTALL_DESTINATION ${CGAL_WM_INSTALL_CMAKEDIR})
write_basic_package_version_file(
  "${CMAKE_CURRENT_BINARY_DIR}/cgal_wmConfigVersion.cmake"
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMinorVersion
  ARCH_INDEPENDENT)
install(FILES
  "${CMAKE_CURRENT_BINARY_DIR}/cgal_wmConfig.cmake"
  "${CMAKE_CURRENT_BINARY_DIR}/cgal_wmConfigVersion.cmake"
  DESTINATION ${CGAL_WM_INSTALL_CMAKEDIR})

install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/cgal_wm)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/cgal_wm OPTIONAL)
