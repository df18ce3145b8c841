# Google Benchmark targets. Each target is one add_executable + cropnav_add_bench below; add
# new ones at the end of this file. Benchmarks are built with CROPNAV_BUILD_BENCH and run by
# hand (they are not CTest tests): build/tests/bench/<target>.
if(NOT CROPNAV_BUILD_BENCH)
  return()
endif()
find_package(benchmark REQUIRED)

# cropnav_add_bench(TARGET SOURCES... [LIBS ...]): a benchmark executable with the same
# compile definitions the tests get (plugin dir, shared data dir).
function(cropnav_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE benchmark::benchmark cropnav::core ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE
    CROPNAV_PLUGIN_DIR="${CROPNAV_PLUGIN_OUTPUT_DIR}"
    CROPNAV_SHARED_DATA_DIR="${CMAKE_SOURCE_DIR}/../shared/data")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bench)
endfunction()

# Detectors: per-frame latency of exg and hough on a CRBD photograph at 320x240, 640x480
# and 1280x720.
cropnav_add_bench(cropnav_bench_detectors SOURCES bench_detectors.cpp LIBS ${OpenCV_LIBS})
if(TARGET cropnav_detector_exg AND TARGET cropnav_detector_hough)
  add_dependencies(cropnav_bench_detectors cropnav_detector_exg cropnav_detector_hough)
endif()

# Simulator: real-time factor driving along a row with both cameras at 20 Hz (640x480),
# physics alone, and the frame render time for a 4-row and a 32-row field.
if(TARGET cropnav_sim)
  cropnav_add_bench(cropnav_bench_sim SOURCES bench_sim.cpp LIBS cropnav_sim)
  add_dependencies(cropnav_bench_sim cropnav_backend_sim cropnav_robot_husky cropnav_robot_bonnbot)
endif()

# Whole run (`cropnav run` on the default scenario, rendered and render-free: simulated seconds
# per wall second) and the stages of one tick (physics, render, readback, noise, detect).
if(TARGET cropnav_sim)
  cropnav_add_bench(cropnav_bench_run SOURCES bench_run.cpp LIBS cropnav_sim)
  target_compile_definitions(cropnav_bench_run PRIVATE
    CROPNAV_BIN="${CMAKE_BINARY_DIR}/bin/cropnav" CROPNAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(cropnav_bench_run cropnav cropnav_backend_sim cropnav_detector_truth
    cropnav_robot_husky)
  foreach(plugin cropnav_detector_exg cropnav_controller_ibvs)
    if(TARGET ${plugin})
      add_dependencies(cropnav_bench_run ${plugin})
    endif()
  endforeach()
endif()
