# Controller plugin tests: the ibvs law against finite differences, and both controllers in a
# kinematic closed loop (no rendering).
cropnav_add_test(test_ibvs_interaction SOURCES test_ibvs_interaction.cpp LIBS cropnav_ibvs_law)
cropnav_add_test(test_controller_closed_loop SOURCES test_controller_closed_loop.cpp
  LIBS cropnav_ibvs_law)
add_dependencies(test_controller_closed_loop cropnav_controller_ibvs cropnav_controller_pd)
cropnav_add_test(test_feature_filter SOURCES test_feature_filter.cpp LIBS cropnav_ibvs_law)
add_dependencies(test_feature_filter cropnav_controller_ibvs)

# plugins/ros1 (issue 7): its own folder, added when present.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ros1/CMakeLists.txt)
  add_subdirectory(ros1)
endif()
