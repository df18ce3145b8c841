# ROS 1 hardware support: the `ros1` backend plugin, the `bag` backend plugin and the bag I/O
# (include/cropnav/ros1/bag_io.hpp) that `cropnav` links for `run --record` and `replay` when
# the target cropnav_ros1_bag exists. Built on Debian 12's ROS 1 packages (see README.md).
# Debian's catkin CMake configs need Python modules and fail hard for rosbag, so ROS is found
# through pkg-config (roscpp) and plain library/header lookups (rosbag_storage, messages).
# Without ROS only the ROS-free libraries below are built and the rest of cropnav still is.

find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d)

# ROS-free image conversion (encodings, camera_info -> scenario intrinsics): shared by the
# plugin and the bag reader, unit-tested without ROS.
add_library(cropnav_ros1_image STATIC src/image_conversion.cpp)
target_include_directories(cropnav_ros1_image PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cropnav_ros1_image PUBLIC cropnav::core ${OpenCV_LIBS})
set_target_properties(cropnav_ros1_image PROPERTIES CXX_VISIBILITY_PRESET hidden
                                                    VISIBILITY_INLINES_HIDDEN ON)

# ROS-free bag parts: topic names and epoch (bag_io.hpp), the run clock of bag stamps, the
# replay comparison and the recorder observer. Unit-tested without ROS.
add_library(cropnav_ros1_record STATIC src/bag_io.cpp src/bag_recorder.cpp)
target_include_directories(cropnav_ros1_record PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cropnav_ros1_record PUBLIC cropnav::core)
set_target_properties(cropnav_ros1_record PROPERTIES CXX_VISIBILITY_PRESET hidden
                                                     VISIBILITY_INLINES_HIDDEN ON)

find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(CROPNAV_ROSCPP QUIET IMPORTED_TARGET roscpp)
endif()
find_library(CROPNAV_ROSBAG_STORAGE_LIBRARY rosbag_storage)
find_library(CROPNAV_CONSOLE_BRIDGE_LIBRARY console_bridge)
# The bag check decompresses chunks as rosbag_storage does (its own dependencies).
find_library(CROPNAV_ROSLZ4_LIBRARY roslz4)
find_package(BZip2 QUIET)
find_path(CROPNAV_ROS_MSGS_INCLUDE_DIR NAMES sensor_msgs/Image.h)
set(CROPNAV_ROS1_HEADERS sensor_msgs/Image.h sensor_msgs/CameraInfo.h geometry_msgs/Twist.h
                         nav_msgs/Odometry.h std_msgs/Bool.h std_msgs/String.h rosbag/bag.h
                         roslz4/lz4s.h pluginlib/pluginlib/class_loader.hpp)
set(CROPNAV_ROS1_MISSING "")
if(NOT CROPNAV_ROSCPP_FOUND)
  list(APPEND CROPNAV_ROS1_MISSING "roscpp (pkg-config)")
endif()
if(NOT CROPNAV_ROSBAG_STORAGE_LIBRARY OR NOT CROPNAV_CONSOLE_BRIDGE_LIBRARY)
  list(APPEND CROPNAV_ROS1_MISSING "librosbag_storage/libconsole_bridge")
endif()
if(NOT CROPNAV_ROSLZ4_LIBRARY OR NOT BZip2_FOUND)
  list(APPEND CROPNAV_ROS1_MISSING "libroslz4/libbz2")
endif()
foreach(header ${CROPNAV_ROS1_HEADERS})
  if(NOT CROPNAV_ROS_MSGS_INCLUDE_DIR OR NOT EXISTS ${CROPNAV_ROS_MSGS_INCLUDE_DIR}/${header})
    list(APPEND CROPNAV_ROS1_MISSING ${header})
  endif()
endforeach()

if(CROPNAV_ROS1_MISSING)
  set(CROPNAV_HAVE_ROS1 OFF CACHE INTERNAL "ROS 1 found: ros1 backend, bags")
  message(STATUS "plugins/ros1: ROS 1 not found (missing: ${CROPNAV_ROS1_MISSING}): the ros1 "
                 "backend, `cropnav run --record` and `cropnav replay` are not built")
  return()
endif()
set(CROPNAV_HAVE_ROS1 ON CACHE INTERNAL "ROS 1 found: ros1 backend, bags")
message(STATUS "plugins/ros1: ROS 1 found: building the ros1 backend and bag support")

# Everything that includes ROS headers. Noetic's generated messages use
# std::allocator<void>::rebind, which C++20 removed: these targets compile as C++17.
# rosbag/bag.h pulls in Debian's pluginlib, whose headers sit one folder deeper.
add_library(cropnav_ros1_deps INTERFACE)
target_link_libraries(cropnav_ros1_deps INTERFACE PkgConfig::CROPNAV_ROSCPP)
foreach(dir pluginlib class_loader ament_index_cpp rcpputils rcutils)
  if(EXISTS ${CROPNAV_ROS_MSGS_INCLUDE_DIR}/${dir}/${dir})
    target_include_directories(cropnav_ros1_deps SYSTEM INTERFACE
                               ${CROPNAV_ROS_MSGS_INCLUDE_DIR}/${dir})
  endif()
endforeach()

cropnav_add_plugin(cropnav_backend_ros1 backend ros1 src/ros1_backend.cpp)
target_link_libraries(cropnav_backend_ros1 PRIVATE cropnav_ros1_image cropnav_ros1_deps)
set_target_properties(cropnav_backend_ros1 PROPERTIES CXX_STANDARD 17)
# roscpp keeps threads and singletons in its own libraries: never unload them mid-process.
target_link_options(cropnav_backend_ros1 PRIVATE -Wl,-z,nodelete)

# The structural check every bag passes before rosbag_storage opens it (src/bag_check.hpp).
add_library(cropnav_ros1_bag_check STATIC src/bag_check.cpp)
target_link_libraries(cropnav_ros1_bag_check PUBLIC cropnav_ros1_record
                      PRIVATE cropnav_ros1_deps ${CROPNAV_ROSLZ4_LIBRARY} BZip2::BZip2)
set_target_properties(cropnav_ros1_bag_check PROPERTIES CXX_STANDARD 17 CXX_VISIBILITY_PRESET
                      hidden VISIBILITY_INLINES_HIDDEN ON)

# Backend 'bag': a bag's images played into the run loop (`cropnav replay`).
cropnav_add_plugin(cropnav_backend_bag backend bag src/bag_backend.cpp)
target_link_libraries(cropnav_backend_bag PRIVATE cropnav_ros1_image cropnav_ros1_record
                      cropnav_ros1_bag_check cropnav_ros1_deps ${CROPNAV_ROSBAG_STORAGE_LIBRARY}
                      ${CROPNAV_CONSOLE_BRIDGE_LIBRARY})
set_target_properties(cropnav_backend_bag PROPERTIES CXX_STANDARD 17)
target_link_options(cropnav_backend_bag PRIVATE -Wl,-z,nodelete)

# The bag writer and reader of bag_io.hpp (rosbag_storage). The `cropnav` executable links it
# when it exists; the core library stays free of ROS.
add_library(cropnav_ros1_bag STATIC src/bag_file.cpp)
target_link_libraries(cropnav_ros1_bag PUBLIC cropnav_ros1_record cropnav_ros1_image
                      PRIVATE cropnav_ros1_bag_check cropnav_ros1_deps
                      ${CROPNAV_ROSBAG_STORAGE_LIBRARY}
                      ${CROPNAV_CONSOLE_BRIDGE_LIBRARY})
set_target_properties(cropnav_ros1_bag PROPERTIES CXX_STANDARD 17)
