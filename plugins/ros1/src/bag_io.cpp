// The ROS-free part of bag_io.hpp: the run clock of bag stamps and the replay comparison.
#include "cropnav/ros1/bag_io.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "cropnav/core/trajectory.hpp"

namespace cropnav::ros1 {

double run_time_of(double bag_time_s, double origin_s) {
  return std::round((bag_time_s - origin_s) * 1e6) / 1e6;
}

std::int64_t stamp_us(double run_time_s) { return std::llround(run_time_s * 1e6); }

std::string recorded_command_topic(const BagSummary& summary) {
  for (const char* wanted : {topic::kRecordedCmdVel, topic::kCmdVel}) {
    for (const BagSummary::Topic& t : summary.topics) {
      if (t.name == wanted && t.datatype == "geometry_msgs/Twist") return t.name;
    }
  }
  return {};
}

CommandComparison compare_commands(const RecordedCommands& recorded, const RunRecord& replayed) {
  CommandComparison cmp;
  cmp.topic = recorded.topic;
  for (const TrajectorySample& sample : replayed.samples) {
    if (sample.state == NavState::kDone) continue;
    const auto it = recorded.by_stamp_us.find(stamp_us(sample.t_s));
    if (it == recorded.by_stamp_us.end()) {
      ++cmp.unmatched;
      continue;
    }
    ++cmp.ticks;
    cmp.max_dv_mps = std::max(cmp.max_dv_mps, std::abs(sample.v_mps - it->second.v_mps));
    const double domega_radps = std::abs(sample.omega_radps - it->second.omega_radps);
    // A NaN difference (a non-finite command on either side) counts as the worst possible.
    if (!(domega_radps <= cmp.max_domega_radps)) {
      cmp.max_domega_radps = std::isnan(domega_radps) ? INFINITY : domega_radps;
      cmp.worst_domega_t_s = sample.t_s;
    }
  }
  return cmp;
}

}  // namespace cropnav::ros1
