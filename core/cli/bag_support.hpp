// What the CLI needs of plugins/ros1's bag I/O, in one place: the recorder for `run --record`,
// and the error every bag command gives in a cropnav built without ROS 1 (the executable then
// does not link cropnav_ros1_bag and CROPNAV_HAVE_ROSBAG is not defined).
#pragma once

#include <memory>
#include <string>

#include "cropnav/core/config.hpp"
#include "cropnav/core/run_loop.hpp"

namespace cropnav::cli {

/// "FILE: this cropnav was built without ROS 1, so it can not read or write bags (...)".
std::string no_bag_support(const std::string& path);

/// `--record FILE`: an observer that writes the run as a ROS bag (cropnav::ros1::BagRecorder).
/// Throws ConfigError (no_bag_support) without ROS 1, cropnav::ros1::BagError when the file
/// can not be created.
std::unique_ptr<RunObserver> open_bag_recorder(const std::string& path, const Scenario& scenario);

}  // namespace cropnav::cli
