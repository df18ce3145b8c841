// Sensor and actuator faults of the simulated robot (the `faults.*` keys of the world): when a
// camera frame reaches the host (latency, drops, freezes, blackouts, a dead camera), when a
// velocity command reaches the wheels (command latency), and where the ground is slippery.
// Seeded from the run seed through named sub-streams; nothing here runs when the faults are off.
#pragma once

#include <cstdint>
#include <deque>
#include <vector>

#include "cropnav/core/types.hpp"
#include "cropnav/simulator/field.hpp"
#include "cropnav/simulator/physics.hpp"
#include "cropnav/simulator/world_params.hpp"

namespace cropnav::sim {

/// The frames a camera exposed (one per backend step, with the robot pose of the exposure) and
/// which of them grab() delivers when. The world does not move, so rendering an exposure when it
/// is delivered gives the picture it would have had at its exposure time: the queue holds the
/// exposures' poses, not their pixels.
class FrameDelivery {
 public:
  enum class Kind { kNone, kImage, kBlack };
  struct Delivery {
    Kind kind = Kind::kNone;
    long exposure = -1;             // index of the exposure (its backend step count)
    double stamp_s = 0.0;           // exposure time
    double T_world_robot[16] = {};  // robot pose at the exposure (kImage only)
  };

  FrameDelivery() = default;
  FrameDelivery(const FaultsConfig& config, std::uint64_t seed);
  /// False when no frame fault is configured: grab() then renders the present as before.
  bool active() const { return active_; }
  /// A camera exposure at t_s (the backend calls it at start and after every step).
  void expose(long exposure, double t_s, const double T_world_robot[16]);
  /// What camera `camera_index` (0 front, 1 back) delivers at now_s: the newest exposure whose
  /// delivery time has come and which was not dropped (or a frozen, black or no frame).
  Delivery deliver(int camera_index, double now_s);
  /// Whether exposure `exposure` of the camera is lost (a pure function of seed and indices).
  bool dropped(int camera_index, long exposure) const;

 private:
  struct Exposure {
    long index;
    double t_s;
    double T[16];
  };
  Delivery newest(int camera_index, double now_s) const;

  FaultsConfig config_;
  bool active_ = false;
  std::uint64_t drop_seed_ = 0;
  std::deque<Exposure> exposures_;
  bool frozen_valid_[2] = {false, false};
  Delivery frozen_[2];
};

/// Velocity commands reaching the wheels `latency_s` after they were sent.
class CommandDelay {
 public:
  explicit CommandDelay(double latency_s = 0.0) : latency_s_(latency_s) {}
  void clear() { queue_.clear(); }
  void push(double sent_s, const VelocityCommand& command);
  /// The command in force at t_s (the last one whose arrival time has come); `current` is kept
  /// while none has arrived.
  VelocityCommand at(double t_s, const VelocityCommand& current);

 private:
  struct Pending {
    double arrive_s;
    VelocityCommand command;
  };
  double latency_s_;
  std::deque<Pending> queue_;
};

/// `faults.low_friction_patches` patches, centres uniform over the rows' area (stream
/// "faults.patches" of the run seed).
std::vector<FrictionPatch> place_friction_patches(const FaultsConfig& config, const Field& field,
                                                  std::uint64_t seed);

}  // namespace cropnav::sim
