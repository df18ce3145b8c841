#include "cropnav/simulator/sensor_faults.hpp"

#include <algorithm>
#include <cmath>

#include "cropnav/simulator/rng.hpp"

namespace cropnav::sim {

namespace {
// Exposures older than this behind the delivery time are forgotten: the host treats frames a
// fraction of this old as stale already.
constexpr double kHistoryS = 5.0;
}  // namespace

FrameDelivery::FrameDelivery(const FaultsConfig& config, std::uint64_t seed)
    : config_(config),
      active_(config.frames_faulty()),
      drop_seed_(stream_seed(seed, "faults.frame_drops")) {}

void FrameDelivery::expose(long exposure, double t_s, const double T_world_robot[16]) {
  if (!active_) return;
  Exposure e;
  e.index = exposure;
  e.t_s = t_s;
  std::copy(T_world_robot, T_world_robot + 16, e.T);
  exposures_.push_back(e);
  const double keep_from_s = t_s - config_.frame_latency_s - kHistoryS;
  while (exposures_.size() > 1 && exposures_.front().t_s < keep_from_s) exposures_.pop_front();
}

bool FrameDelivery::dropped(int camera_index, long exposure) const {
  if (config_.frame_drop_probability <= 0.0) return false;
  // One draw per (camera, exposure), independent of how often and in which order the cameras
  // are grabbed.
  const std::uint64_t h =
      mix64(drop_seed_ ^ mix64(static_cast<std::uint64_t>(exposure) * 2 + camera_index));
  return static_cast<double>(h >> 11) * 0x1.0p-53 < config_.frame_drop_probability;
}

FrameDelivery::Delivery FrameDelivery::newest(int camera_index, double now_s) const {
  Delivery d;
  // The small slack keeps an exposure exactly latency_s old deliverable despite rounding.
  const double exposed_by_s = now_s - config_.frame_latency_s + 1e-9;
  for (auto it = exposures_.rbegin(); it != exposures_.rend(); ++it) {
    if (it->t_s > exposed_by_s || dropped(camera_index, it->index)) continue;
    d.kind = Kind::kImage;
    d.exposure = it->index;
    d.stamp_s = it->t_s;
    std::copy(it->T, it->T + 16, d.T_world_robot);
    break;
  }
  return d;
}

FrameDelivery::Delivery FrameDelivery::deliver(int camera_index, double now_s) {
  if (!active_ || !config_.acts_on(camera_index)) {
    // Not this camera's fault: the newest exposure, delivered at once.
    Delivery d;
    if (exposures_.empty()) return d;
    const Exposure& e = exposures_.back();
    d.kind = Kind::kImage;
    d.exposure = e.index;
    d.stamp_s = e.t_s;
    std::copy(e.T, e.T + 16, d.T_world_robot);
    return d;
  }
  if (config_.camera_dead) return Delivery{};
  const int k = camera_index == 0 ? 0 : 1;
  if (config_.freeze_from_s && now_s >= *config_.freeze_from_s &&
      (config_.freeze_duration_s <= 0.0 ||
       now_s < *config_.freeze_from_s + config_.freeze_duration_s)) {
    // The driver keeps handing out what it had when it stuck.
    if (!frozen_valid_[k]) {
      frozen_[k] = newest(camera_index, *config_.freeze_from_s);
      frozen_valid_[k] = true;
    }
    return frozen_[k];
  }
  Delivery d = newest(camera_index, now_s);
  if (config_.blackout_from_s && d.kind == Kind::kImage) {
    const double b0_s = *config_.blackout_from_s, b1_s = b0_s + config_.blackout_duration_s;
    if (d.stamp_s >= b0_s - 1e-9 && d.stamp_s < b1_s) {
      if (config_.blackout == FaultsConfig::Blackout::kNone) return Delivery{};
      d.kind = Kind::kBlack;
    }
  }
  return d;
}

void CommandDelay::push(double sent_s, const VelocityCommand& command) {
  queue_.push_back(Pending{sent_s + latency_s_, command});
}

VelocityCommand CommandDelay::at(double t_s, const VelocityCommand& current) {
  VelocityCommand in_force = current;
  while (!queue_.empty() && queue_.front().arrive_s <= t_s + 1e-9) {
    in_force = queue_.front().command;
    queue_.pop_front();
  }
  return in_force;
}

std::vector<FrictionPatch> place_friction_patches(const FaultsConfig& config, const Field& field,
                                                  std::uint64_t seed) {
  std::vector<FrictionPatch> patches;
  if (config.low_friction_patches <= 0 || field.rows.empty()) return patches;
  Rng rng(stream_seed(seed, "faults.patches"));
  const double spacing_m = field.config.row_spacing_m;
  for (int i = 0; i < config.low_friction_patches; ++i) {
    // On a row's centre curve (where the robot drives), a little to either side.
    const FieldRow& row = field.rows[rng.uniform_int(0, static_cast<int>(field.rows.size()) - 1)];
    const std::size_t n = std::min(row.x_m.size(), row.y_m.size());
    if (n == 0) continue;
    const std::size_t j = std::min(n - 1, static_cast<std::size_t>(rng.uniform() * n));
    FrictionPatch p;
    p.x_m = row.x_m[j];
    p.y_m = row.y_m[j] + rng.uniform(-0.5, 0.5) * spacing_m;
    p.radius_m = config.patch_radius_m;
    p.friction = config.patch_friction;
    patches.push_back(p);
  }
  return patches;
}

}  // namespace cropnav::sim
