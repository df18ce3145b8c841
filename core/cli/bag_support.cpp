// See bag_support.hpp.
#include "bag_support.hpp"

#ifdef CROPNAV_HAVE_ROSBAG
#include "cropnav/ros1/bag_recorder.hpp"
#endif

namespace cropnav::cli {

std::string no_bag_support(const std::string& path) {
  return path +
         ": this cropnav was built without ROS 1, so it can not read or write bags (install the "
         "ROS 1 packages listed in scripts/install-deps and rebuild)";
}

std::unique_ptr<RunObserver> open_bag_recorder(const std::string& path, const Scenario& scenario) {
#ifdef CROPNAV_HAVE_ROSBAG
  return ros1::BagRecorder::open(path, scenario);
#else
  (void)scenario;
  throw ConfigError("--record " + no_bag_support(path));
#endif
}

}  // namespace cropnav::cli
