// A kinematic field for run-loop tests, without rendering, physics or plugin libraries:
// straight rows of point plants, a unicycle robot that follows its commands exactly, and a
// detector that projects the plants the camera grabbed last can see. The backend, robot and
// detector share one KinematicWorld, so a Scenario built here runs through the real
// run_field() with any controller.
#pragma once

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>

#include "cropnav/core/camera_model.hpp"
#include "cropnav/core/config.hpp"
#include "cropnav/core/plugin.hpp"

namespace cropnav::test {

/// A 640x480 camera with a 70° field of view, 0.4 m ahead of (or behind) the centre of
/// rotation, 0.7 m high, tilted down by 75°.
inline CameraSetup kinematic_camera(bool back) {
  CameraSetup c;
  c.intrinsics = CameraIntrinsics::from_hfov(640, 480, 70.0 * M_PI / 180.0);
  c.mount = CameraMount{back ? -0.4 : 0.4, 0.0, 0.7, 75.0 * M_PI / 180.0, back};
  return c;
}

struct KinematicWorld {
  GroundTruth truth;
  RobotDescription robot;
  Pose2 start{-0.6, 0.03, 3.0 * M_PI / 180.0};
  Pose2 pose;
  double t_s = 0.0;
  CameraId last_grab = CameraId::kFront;
  VelocityCommand command;  // the last one the backend got
  int commands_received = 0;
  int stops = 0;               // backend.stop() calls
  std::string start_error;     // start() throws this when not empty
  std::string describe_error;  // the robot's describe() throws this when not empty
  double stop_after_s = std::numeric_limits<double>::infinity();  // step() fails from then on
  /// Sensor noise: blobs at uniformly random pixels added to every frame (seeded: a run is
  /// reproducible), the way strong image noise with exposure flicker looks to the detector.
  int noise_blobs_per_frame = 0;
  std::mt19937 noise_rng{7};
  /// Called by step() before it integrates (tests use it to raise a stop request, say).
  std::function<void(double t_s)> on_step;

  /// `rows` straight rows of `length_m` along +x from x = 0, spacing_m apart toward +y, a
  /// plant every 0.15 m.
  static std::shared_ptr<KinematicWorld> rows(int rows, double length_m, double spacing_m) {
    auto world = std::make_shared<KinematicWorld>();
    for (int r = 0; r < rows; ++r) {
      GroundTruthRow row;
      row.x_m = {0.0, length_m};
      row.y_m = {spacing_m * r, spacing_m * r};
      world->truth.rows.push_back(row);
      for (double x = 0.0; x <= length_m + 1e-9; x += 0.15)
        world->truth.plants.push_back({x, spacing_m * r, 0.03, r});
    }
    world->truth.row_spacing_mean_m = spacing_m;
    world->robot.name = "kinematic";
    world->robot.front_camera = kinematic_camera(false);
    world->robot.back_camera = kinematic_camera(true);
    return world;
  }
};

class KinematicRobot final : public Robot {
 public:
  explicit KinematicRobot(std::shared_ptr<KinematicWorld> world) : world_(std::move(world)) {}
  ParamSpecs parameters() const override { return {}; }
  void configure(const ParamSet&) override {}
  RobotDescription describe() const override {
    if (!world_->describe_error.empty()) throw std::runtime_error(world_->describe_error);
    return world_->robot;
  }
  WheelCommand mix(const VelocityCommand& c) const override {
    return {c.v_mps - c.omega_radps, c.v_mps + c.omega_radps};
  }

 private:
  std::shared_ptr<KinematicWorld> world_;
};

class KinematicBackend final : public Backend {
 public:
  explicit KinematicBackend(std::shared_ptr<KinematicWorld> world) : world_(std::move(world)) {
    frame_.width = frame_.height = 1;
    frame_.format = PixelFormat::kGray8;
    frame_.pixels.assign(1, 0);
  }
  ParamSpecs parameters() const override { return {}; }
  void configure(const ParamSet&) override {}
  void start(const Robot&, const ParamSet&, std::uint64_t) override {
    if (!world_->start_error.empty()) throw std::runtime_error(world_->start_error);
    world_->pose = world_->start;
    world_->t_s = 0.0;
  }
  double now_s() const override { return world_->t_s; }
  bool grab(CameraId camera, ImageView& frame) override {
    world_->last_grab = camera;
    frame = frame_.view();
    frame.stamp_s = world_->t_s;
    return true;
  }
  void command(const VelocityCommand& command) override {
    world_->command = command;
    ++world_->commands_received;
  }
  bool step(double dt_s) override {
    if (world_->on_step) world_->on_step(world_->t_s);
    if (world_->t_s >= world_->stop_after_s) return false;
    Pose2& p = world_->pose;
    p.x_m += world_->command.v_mps * std::cos(p.yaw_rad) * dt_s;
    p.y_m += world_->command.v_mps * std::sin(p.yaw_rad) * dt_s;
    p.yaw_rad += world_->command.omega_radps * dt_s;
    world_->t_s += dt_s;
    return true;
  }
  std::string why() const override { return "end of the script"; }
  void stop() override { ++world_->stops; }
  const GroundTruth* ground_truth() const override { return &world_->truth; }
  bool true_pose(Pose3& pose) const override {
    pose = Pose3{};
    pose.x_m = world_->pose.x_m;
    pose.y_m = world_->pose.y_m;
    pose.yaw_rad = world_->pose.yaw_rad;
    return true;
  }

 private:
  std::shared_ptr<KinematicWorld> world_;
  Image frame_;
};

/// The crops the camera grabbed last sees, in pixels (the frame itself is a placeholder).
class KinematicDetector final : public Detector {
 public:
  explicit KinematicDetector(std::shared_ptr<KinematicWorld> world) : world_(std::move(world)) {}
  ParamSpecs parameters() const override { return {}; }
  void configure(const ParamSet&) override {}
  void detect(const ImageView&, const DetectOptions&, Detections& out) override {
    out.clear();
    const CameraSetup& cam = world_->robot.camera(world_->last_grab);
    const Pose2& p = world_->pose;
    const double c = std::cos(p.yaw_rad), s = std::sin(p.yaw_rad);
    const double u_max = cam.intrinsics.width_px - 1.0, v_max = cam.intrinsics.height_px - 1.0;
    for (const GroundTruthPlant& plant : world_->truth.plants) {
      const double dx = plant.x_m - p.x_m, dy = plant.y_m - p.y_m;
      const Vec3 q{c * dx + s * dy, -s * dx + c * dy, 0.0};
      double u = 0.0, v = 0.0;
      if (project_robot_point(cam, q, u, v) && u >= 0 && u <= u_max && v >= 0 && v <= v_max) {
        // The plant's own ground area in pixels at its depth, as a detector sees it (the
        // navigation weighs crops by it and wants a plant's worth on the row).
        const double px_per_m = lateral_shift_px(cam, 1.0, v);
        out.plants.push_back({u, v, M_PI * plant.radius_m * plant.radius_m * px_per_m * px_per_m});
      }
    }
    std::uniform_real_distribution<double> u_px(0.0, u_max), v_px(0.0, v_max);
    for (int i = 0; i < world_->noise_blobs_per_frame; ++i) {
      const double u = u_px(world_->noise_rng);
      out.plants.push_back({u, v_px(world_->noise_rng), 40.0});
    }
  }

 private:
  std::shared_ptr<KinematicWorld> world_;
};

/// A validated-looking scenario on the kinematic world: every section at its defaults, the
/// given controller (already configured).
inline Scenario kinematic_scenario(const std::shared_ptr<KinematicWorld>& world,
                                   std::shared_ptr<Controller> controller) {
  Scenario sc;
  sc.source_file = "kinematic field";
  sc.navigation = defaults_of(navigation_parameters());
  sc.run = defaults_of(run_parameters());
  sc.backend.plugin = "kinematic";
  sc.robot.plugin = "kinematic";
  sc.detector.plugin = "kinematic";
  sc.backend_plugin = std::make_shared<KinematicBackend>(world);
  sc.robot_plugin = std::make_shared<KinematicRobot>(world);
  sc.detector_plugin = std::make_shared<KinematicDetector>(world);
  sc.controller_plugin = std::move(controller);
  return sc;
}

/// A controller that returns what a function says (for limiter and stop tests).
class ScriptedController final : public Controller {
 public:
  explicit ScriptedController(std::function<ControlOutput(const ControlInput&)> law)
      : law_(std::move(law)) {}
  ParamSpecs parameters() const override { return {}; }
  void configure(const ParamSet&) override {}
  void reset() override {}
  ControlOutput compute(const ControlInput& input) override { return law_(input); }

 private:
  std::function<ControlOutput(const ControlInput&)> law_;
};

}  // namespace cropnav::test
