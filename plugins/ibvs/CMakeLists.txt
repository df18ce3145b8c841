# `ibvs` controller plugin. The law itself is header-only (include/cropnav/ibvs/servo_law.hpp)
# so the unit tests exercise the same code; cropnav_ibvs_law exposes it to them.
add_library(cropnav_ibvs_law INTERFACE)
target_include_directories(cropnav_ibvs_law INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cropnav_ibvs_law INTERFACE Eigen3::Eigen cropnav::core)

cropnav_add_plugin(cropnav_controller_ibvs controller ibvs src/ibvs_controller.cpp)
target_link_libraries(cropnav_controller_ibvs PRIVATE cropnav_ibvs_law)
