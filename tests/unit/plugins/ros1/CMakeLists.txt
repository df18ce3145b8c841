# Unit tests of plugins/ros1. The image conversion and the bag recording parts are ROS-free and
# always tested; the plugin checks need the ROS 1 build (no master: nothing here talks to ROS).
if(NOT TARGET cropnav_ros1_image)  # plugins/ros1 not among CROPNAV_MODULES
  return()
endif()
cropnav_add_test(cropnav_ros1_unit_tests SOURCES test_image_conversion.cpp
                 test_bag_recording.cpp LIBS cropnav_ros1_image cropnav_ros1_record)
if(TARGET cropnav_ros1_bag)
  cropnav_add_test(cropnav_ros1_plugin_tests SOURCES test_ros1_plugins.cpp LIBS cropnav_ros1_bag)
  add_dependencies(cropnav_ros1_plugin_tests cropnav_backend_ros1 cropnav_backend_bag)
endif()
