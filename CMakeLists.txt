cmake_minimum_required(VERSION 3.22)
project(cropnav VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(CROPNAV_BUILD_TESTS "Build the test suite" ON)
option(CROPNAV_BUILD_BENCH "Build the benchmarks" ON)
# Sanitizers (CROPNAV_SANITIZE) and libFuzzer targets (CROPNAV_FUZZ): before any target.
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/sanitizers.cmake)

include(GNUInstallDirs)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CROPNAV_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/lib/cropnav)
set(CROPNAV_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_FULL_LIBDIR}/cropnav)
# Installed binaries find the core library next to the plugins' parent directory.
set(CMAKE_INSTALL_RPATH "${CMAKE_INSTALL_FULL_LIBDIR}")

add_compile_options(-Wall -Wextra)

find_package(Boost 1.74 REQUIRED COMPONENTS program_options filesystem)
find_package(yaml-cpp REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
# No videoio: its ~240 shared libraries (ffmpeg, gstreamer) cost every process start ~0.2 s of
# symbol lookups. `--video` has its own AVI writer; tests that read videos link opencv_videoio.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Threads REQUIRED)

# Builds one plugin library libcropnav_<kind>_<name>.so into build/lib/cropnav with hidden
# visibility; only the two exports written by CROPNAV_EXPORT_PLUGIN are visible.
function(cropnav_add_plugin target kind name)
  add_library(${target} MODULE ${ARGN})
  set_target_properties(${target} PROPERTIES
    OUTPUT_NAME cropnav_${kind}_${name}
    PREFIX lib
    LIBRARY_OUTPUT_DIRECTORY ${CROPNAV_PLUGIN_OUTPUT_DIR}
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  target_link_libraries(${target} PRIVATE cropnav::core)
  install(TARGETS ${target} LIBRARY DESTINATION ${CROPNAV_PLUGIN_INSTALL_DIR})
endfunction()

add_subdirectory(core)
# Modules are added when present, so each can land on its own.
set(CROPNAV_MODULES "simulator;detectors/exg;detectors/hough;plugins/ibvs;plugins/pd;plugins/ros1;robots/husky;robots/bonnbot"
    CACHE STRING "modules to build (all by default)")
foreach(module ${CROPNAV_MODULES})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
# The `cropnav` executable comes after the modules: it links what they built, and no module
# touches its target.
add_subdirectory(core/cli)

if(CROPNAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CROPNAV_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
