# libFuzzer targets (configure with clang and -DCROPNAV_FUZZ=ON; scripts/fuzz builds and runs
# them). Every library is already compiled with -fsanitize=fuzzer-no-link,address,undefined
# (cmake/sanitizers.cmake); the targets link libFuzzer's main.
function(cropnav_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  list(APPEND CROPNAV_FUZZERS ${name})
  set(CROPNAV_FUZZERS ${CROPNAV_FUZZERS} PARENT_SCOPE)
endfunction()

set(CROPNAV_FUZZERS "")
cropnav_add_fuzzer(fuzz_flat_json cropnav::tools)
cropnav_add_fuzzer(fuzz_crbd cropnav::tools ${OpenCV_LIBS})  # crbd.hpp draws with OpenCV
cropnav_add_fuzzer(fuzz_sweep cropnav::tools)
cropnav_add_fuzzer(fuzz_scenario cropnav::core)
target_compile_definitions(fuzz_scenario PRIVATE CROPNAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# The scenario loader creates the real plugins of the build tree.
foreach(plugin cropnav_backend_sim cropnav_detector_exg cropnav_detector_hough
               cropnav_controller_ibvs cropnav_controller_pd cropnav_robot_husky
               cropnav_robot_bonnbot)
  if(TARGET ${plugin})
    add_dependencies(fuzz_scenario ${plugin})
  endif()
endforeach()
if(TARGET cropnav_ros1_image)
  cropnav_add_fuzzer(fuzz_ros_image cropnav_ros1_image)
endif()
if(TARGET cropnav_ros1_bag)
  cropnav_add_fuzzer(fuzz_bag cropnav_ros1_bag)
  set_target_properties(fuzz_bag PROPERTIES CXX_STANDARD 17)
  # The bag seed: a tiny recording written by the reader's own writer.
  add_executable(make_bag_seed make_bag_seed.cpp)
  target_link_libraries(make_bag_seed PRIVATE cropnav_ros1_bag)
endif()
add_custom_target(fuzzers DEPENDS ${CROPNAV_FUZZERS})
