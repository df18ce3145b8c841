# The `cropnav` command-line program. Each command lives in its own file here and registers
# itself, so commands are added without touching a central list. Declared after the modules
# (see the top-level CMakeLists.txt): it links the optional parts that exist.
file(GLOB CROPNAV_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(cropnav ${CROPNAV_CLI_SOURCES})
target_include_directories(cropnav PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cropnav PRIVATE cropnav::core cropnav::tools Boost::program_options
  Boost::filesystem yaml-cpp ${OpenCV_LIBS} Threads::Threads)
# Bags (`run --record`, `replay`): plugins/ros1 builds them when ROS 1 is found.
if(TARGET cropnav_ros1_bag)
  target_link_libraries(cropnav PRIVATE cropnav_ros1_bag)
  target_compile_definitions(cropnav PRIVATE CROPNAV_HAVE_ROSBAG=1)
endif()
install(TARGETS cropnav RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
