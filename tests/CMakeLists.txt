find_package(Catch2 2 REQUIRED)
include(Catch)

# One Catch2 main shared by every test executable.
add_library(cropnav_test_main STATIC test_main.cpp)
target_link_libraries(cropnav_test_main PUBLIC Catch2::Catch2)
target_include_directories(cropnav_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(cropnav_test_main PUBLIC
  CROPNAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  CROPNAV_BINARY_DIR="${CMAKE_BINARY_DIR}"
  CROPNAV_BIN="${CMAKE_BINARY_DIR}/bin/cropnav"
  CROPNAV_PLUGIN_DIR="${CROPNAV_PLUGIN_OUTPUT_DIR}"
  CROPNAV_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/tests/plugins"
  CROPNAV_SHARED_DATA_DIR="${CMAKE_SOURCE_DIR}/../shared/data")

# cropnav_add_test(NAME SOURCES... [LIBS ...]): a Catch2 executable whose test cases CTest
# discovers one by one. Tests see only the build tree's plugins, and Mesa's software renderer
# uses one thread (CTest runs tests in parallel on few cores; more threads only contend).
function(cropnav_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE cropnav_test_main cropnav::core ${ARG_LIBS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  catch_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
                       PROPERTIES ENVIRONMENT "CROPNAV_PLUGIN_PATH=;LP_NUM_THREADS=1")
endfunction()

set(CROPNAV_TEST_DIRS "plugins;unit/core;unit/tools;unit/detectors;unit/simulator;unit/plugins;unit/robots;integration;bench"
    CACHE STRING "test folders to build (all by default)")
foreach(dir ${CROPNAV_TEST_DIRS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
