// Test helper: a sim backend and a robot created straight from the plugin libraries (no
// scenario file), configured from `--set`-style strings.
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "cropnav/core/config.hpp"
#include "cropnav/core/host.hpp"

namespace cropnav::test {

inline std::vector<Override> overrides(const std::vector<std::string>& sets) {
  std::vector<Override> out;
  for (const std::string& s : sets) out.push_back(parse_override(s));
  return out;
}

/// A small, fast world: 3 short rows, coarse terrain grid.
inline std::vector<std::string> tiny_world() {
  return {"field.rows=3", "field.row_length_m=4", "terrain.margin_m=2", "terrain.resolution_m=0.1"};
}

struct SimRig {
  PluginHost host{std::vector<std::string>{CROPNAV_PLUGIN_DIR}};
  std::shared_ptr<Robot> robot;
  std::shared_ptr<Backend> backend;

  SimRig(const std::string& robot_name, const std::vector<std::string>& world_sets,
         std::uint64_t seed, const std::vector<std::string>& robot_sets = {},
         const std::vector<std::string>& backend_sets = {}) {
    robot = host.create_robot(robot_name);
    robot->configure(params_from_overrides(robot->parameters(), overrides(robot_sets), "robot"));
    backend = host.create_backend("sim");
    backend->configure(
        params_from_overrides(backend->parameters(), overrides(backend_sets), "backend"));
    const ParamSet world =
        params_from_overrides(backend->world_parameters(), overrides(world_sets), "world");
    backend->start(*robot, world, seed);
  }
  ~SimRig() {
    if (backend) backend->stop();
    backend.reset();  // before the robot it refers to
  }
};

/// Pose3 -> row-major T_world_robot, R = Rz(yaw) Ry(pitch) Rx(roll).
inline void pose_matrix(const Pose3& p, double T[16]) {
  const double cr = std::cos(p.roll_rad), sr = std::sin(p.roll_rad);
  const double cp = std::cos(p.pitch_rad), sp = std::sin(p.pitch_rad);
  const double cy = std::cos(p.yaw_rad), sy = std::sin(p.yaw_rad);
  const double R[9] = {cy * cp,
                       cy * sp * sr - sy * cr,
                       cy * sp * cr + sy * sr,
                       sy * cp,
                       sy * sp * sr + cy * cr,
                       sy * sp * cr - cy * sr,
                       -sp,
                       cp * sr,
                       cp * cr};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T[r * 4 + c] = R[r * 3 + c];
  }
  T[3] = p.x_m;
  T[7] = p.y_m;
  T[11] = p.z_m;
  T[12] = T[13] = T[14] = 0.0;
  T[15] = 1.0;
}

}  // namespace cropnav::test
