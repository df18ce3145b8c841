# ROS 1 integration tests: a real rosmaster on a free loopback port per test, the
# test peer node below, and `cropnav drive` / `run --record` / `replay` as child processes.
# Only added when plugins/ros1 found ROS (CROPNAV_HAVE_ROS1) and rosmaster is installed.
find_program(CROPNAV_ROSMASTER rosmaster)
if(NOT CROPNAV_ROSMASTER)
  message(STATUS "tests/integration/ros1: rosmaster not found: ROS 1 integration tests skipped")
  return()
endif()

# The robot's side of the tests: publishes images, records Twists (C++17: ROS messages).
add_executable(cropnav_ros1_peer ros1_peer.cpp)
target_link_libraries(cropnav_ros1_peer PRIVATE cropnav_ros1_deps cropnav_ros1_record)
set_target_properties(cropnav_ros1_peer PROPERTIES CXX_STANDARD 17
                      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

add_executable(cropnav_ros1_integration_tests test_ros1_backend.cpp test_ros1_bag.cpp
                                              test_bag_inputs.cpp)
# cropnav_ros1_bag: test_bag_inputs.cpp reads and writes bags in the test process.
target_link_libraries(cropnav_ros1_integration_tests PRIVATE cropnav_test_main cropnav::core
                      cropnav_ros1_record cropnav_ros1_bag)
target_compile_definitions(cropnav_ros1_integration_tests PRIVATE
  CROPNAV_ROS1_PEER="$<TARGET_FILE:cropnav_ros1_peer>")
set_target_properties(cropnav_ros1_integration_tests PROPERTIES
                      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(cropnav_ros1_integration_tests cropnav cropnav_ros1_peer cropnav_backend_ros1
                 cropnav_backend_bag)
foreach(plugin cropnav_robot_husky cropnav_detector_exg cropnav_controller_ibvs
               cropnav_backend_sim)
  if(TARGET ${plugin})
    add_dependencies(cropnav_ros1_integration_tests ${plugin})
  endif()
endforeach()
# RUN_SERIAL: the watchdog test measures 0.3 s deadlines, which a CI machine busy with other
# tests on its two cores could miss.
catch_discover_tests(cropnav_ros1_integration_tests WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
                     PROPERTIES ENVIRONMENT "CROPNAV_PLUGIN_PATH=" RUN_SERIAL TRUE TIMEOUT 90)
