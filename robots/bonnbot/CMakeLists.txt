# Robot plugin 'bonnbot': describe() + mix(), shared parameter code in robots/common.
cropnav_add_plugin(cropnav_robot_bonnbot robot bonnbot src/bonnbot.cpp)
target_include_directories(cropnav_robot_bonnbot PRIVATE ${CMAKE_SOURCE_DIR}/robots/common/include)
