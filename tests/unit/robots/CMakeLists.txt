# Robot plugins through the plugin host: descriptions, parameter overrides, drive mixing.
cropnav_add_test(test_robots SOURCES test_robots.cpp)
add_dependencies(test_robots cropnav_robot_husky cropnav_robot_bonnbot)
