// Bag support of a `cropnav` built without ROS 1: every call is a clear error. With ROS 1 the
// implementation in plugins/ros1/bag is linked instead (it defines CROPNAV_HAVE_ROSBAG).
#ifndef CROPNAV_HAVE_ROSBAG
#include "bag_io.hpp"

namespace cropnav::cli {
namespace {
[[noreturn]] void unavailable(const std::string& path) {
  throw BagError(path +
                 ": this cropnav was built without ROS 1, so it can not read or write bags "
                 "(install the ROS 1 packages listed in scripts/install-deps and rebuild)");
}
}  // namespace

bool bag_support_available() { return false; }
std::unique_ptr<BagWriter> open_bag_writer(const std::string& path) { unavailable(path); }
BagSummary read_bag_summary(const std::string& path) { unavailable(path); }
void read_bag(const std::string& path, const std::vector<std::string>& /*topics*/,
              const std::function<bool(const BagMessage&)>& /*on_message*/) {
  unavailable(path);
}

}  // namespace cropnav::cli
#endif
