# Navigation scheme and evaluator tests (included by CMakeLists.txt in this folder).
cropnav_add_test(cropnav_navigation_tests
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_navigation.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/test_evaluator.cpp)
# The kinematic field test drives the real `ibvs` plugin.
if(TARGET cropnav_controller_ibvs)
  add_dependencies(cropnav_navigation_tests cropnav_controller_ibvs)
endif()
