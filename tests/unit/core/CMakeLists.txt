cropnav_add_test(cropnav_core_tests
  SOURCES test_params.cpp test_host.cpp test_config.cpp test_config_corpus.cpp
          test_camera_model.cpp test_cli.cpp test_config_limits.cpp
          test_backend_swap.cpp
  LIBS Boost::filesystem)
add_dependencies(cropnav_core_tests cropnav_test_plugins cropnav)
target_compile_definitions(cropnav_core_tests PRIVATE
  CROPNAV_CORE_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# The run loop (run_field) and its command limiter, on the kinematic field of tests/support.
cropnav_add_test(cropnav_run_loop_tests SOURCES test_command_limiter.cpp test_run_loop.cpp
  test_run_loop_frames.cpp)
add_dependencies(cropnav_run_loop_tests cropnav_controller_ibvs)

# The navigation engineer's tests (navigation scheme, evaluator) live in their own list.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists-nav.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists-nav.cmake)
endif()
