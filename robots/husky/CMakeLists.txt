# Robot plugin 'husky': describe() + mix(), shared parameter code in robots/common.
cropnav_add_plugin(cropnav_robot_husky robot husky src/husky.cpp)
target_include_directories(cropnav_robot_husky PRIVATE ${CMAKE_SOURCE_DIR}/robots/common/include)
