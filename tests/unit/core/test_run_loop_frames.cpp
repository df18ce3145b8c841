// run_field() with a camera that misbehaves (a fake backend around the kinematic field): only
// fresh frames are observations, a missing camera holds and then stops the robot as
// camera_lost, a robot that cannot move stops as stalled, never "left the field".
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "cropnav/core/host.hpp"
#include "cropnav/core/run_loop.hpp"
#include "kinematic_field.hpp"

using namespace cropnav;
using test::KinematicWorld;

namespace {

/// What the faulty camera delivers at t_s: false for no frame; stamp_s comes preset to t_s.
using FrameScript = std::function<bool(CameraId camera, double t_s, double& stamp_s)>;

/// The kinematic backend behind a camera script; `stuck` keeps the robot where it is.
class FaultyBackend final : public Backend {
 public:
  FaultyBackend(std::shared_ptr<Backend> inner, std::shared_ptr<KinematicWorld> world,
                FrameScript script)
      : inner_(std::move(inner)), world_(std::move(world)), script_(std::move(script)) {}
  ParamSpecs parameters() const override { return {}; }
  void configure(const ParamSet&) override {}
  void start(const Robot& robot, const ParamSet& w, std::uint64_t seed) override {
    inner_->start(robot, w, seed);
  }
  double now_s() const override { return inner_->now_s(); }
  bool grab(CameraId camera, ImageView& frame) override {
    if (!inner_->grab(camera, frame)) return false;
    double stamp_s = frame.stamp_s;
    if (script_ && !script_(camera, inner_->now_s(), stamp_s)) return false;
    frame.stamp_s = stamp_s;
    return true;
  }
  void command(const VelocityCommand& c) override { inner_->command(c); }
  bool step(double dt_s) override {
    const Pose2 before = world_->pose;
    const bool ok = inner_->step(dt_s);
    if (stuck && world_->t_s >= stuck_from_s) world_->pose = before;
    return ok;
  }
  void stop() override { inner_->stop(); }
  const GroundTruth* ground_truth() const override { return inner_->ground_truth(); }
  bool true_pose(Pose3& pose) const override { return inner_->true_pose(pose); }

  bool stuck = false;
  double stuck_from_s = 0.0;

 private:
  std::shared_ptr<Backend> inner_;
  std::shared_ptr<KinematicWorld> world_;
  FrameScript script_;
};

/// Counts the detections per frame stamp: a frame detected twice was used twice.
class CountingDetector final : public Detector {
 public:
  explicit CountingDetector(std::shared_ptr<Detector> inner) : inner_(std::move(inner)) {}
  ParamSpecs parameters() const override { return {}; }
  void configure(const ParamSet&) override {}
  void detect(const ImageView& frame, const DetectOptions& o, Detections& out) override {
    const bool back = frame_camera ? *frame_camera == CameraId::kBack : false;
    if (!used[back ? 1 : 0].insert(frame.stamp_s).second) ++reused;
    inner_->detect(frame, o, out);
  }
  const CameraId* frame_camera = nullptr;
  std::set<double> used[2];
  int reused = 0;

 private:
  std::shared_ptr<Detector> inner_;
};

std::shared_ptr<Controller> ibvs() {
  const PluginHost host(std::vector<std::string>{CROPNAV_PLUGIN_DIR});
  std::shared_ptr<Controller> controller = host.create_controller("ibvs");
  controller->configure(defaults_of(controller->parameters()));
  return controller;
}

struct FaultyRun {
  std::shared_ptr<KinematicWorld> world = KinematicWorld::rows(3, 4.0, 0.5);
  Scenario sc;
  std::shared_ptr<FaultyBackend> backend;
  std::shared_ptr<CountingDetector> detector;

  explicit FaultyRun(FrameScript script) {
    sc = test::kinematic_scenario(world, ibvs());
    backend = std::make_shared<FaultyBackend>(sc.backend_plugin, world, std::move(script));
    sc.backend_plugin = backend;
    detector = std::make_shared<CountingDetector>(sc.detector_plugin);
    detector->frame_camera = &world->last_grab;
    sc.detector_plugin = detector;
    sc.run.set("max_sim_time_s", 200.0);
  }
  RunResult run() { return run_field(sc, {}, RunControl{}); }
};

void check_safe_stop(const KinematicWorld& world, const RunResult& r) {
  CHECK(r.stop.code != StopCode::kLeftField);
  CHECK(r.stop.code != StopCode::kTimeLimit);
  CHECK(world.command.v_mps == 0.0);
  CHECK(world.command.omega_radps == 0.0);
  CHECK(world.stops == 1);
}

}  // namespace

TEST_CASE("run loop frames: camera_lost and stalled have their metrics.json names",
          "[run_loop][faults]") {
  CHECK(std::string(to_string(StopCode::kCameraLost)) == "camera_lost");
  CHECK(std::string(to_string(StopCode::kStalled)) == "stalled");
}

TEST_CASE("run loop frames: fresh frames as the backend stamps them change nothing",
          "[run_loop][faults]") {
  FaultyRun plain(nullptr);
  const RunResult r = plain.run();
  INFO(r.stop.message);
  CHECK(r.metrics.completed);
  CHECK(r.metrics.stale_frames == 0);
  CHECK(r.metrics.missing_frames == 0);
  CHECK(r.metrics.ticks_without_frame == 0);
  CHECK(plain.detector->reused == 0);
}

TEST_CASE("run loop frames: dropped frames (the old one again) are never used twice",
          "[run_loop][faults]") {
  // 30 % of the frames of each camera are lost: grab hands out the previous one, stamp and
  // all. The navigation must not count it again (an empty window twice, a row end too early).
  std::mt19937 rng(11);
  double last_s[2] = {-1.0, -1.0};
  FaultyRun faulty([&](CameraId camera, double t_s, double& stamp_s) {
    const int k = camera == CameraId::kFront ? 0 : 1;
    if (last_s[k] >= 0.0 && std::uniform_real_distribution<double>(0, 1)(rng) < 0.3) {
      stamp_s = last_s[k];
    } else {
      last_s[k] = t_s;
    }
    return true;
  });
  const RunResult r = faulty.run();
  INFO(r.stop.message);
  CHECK(r.metrics.completed);
  CHECK(r.metrics.rows_visited == 3);
  CHECK(r.metrics.stale_frames > 50);
  CHECK(r.metrics.ticks_without_frame > 50);
  CHECK(r.metrics.ticks_without_frame <= r.metrics.stale_frames);
  CHECK(faulty.detector->reused == 0);
  check_safe_stop(*faulty.world, r);
}

TEST_CASE("run loop frames: a camera that goes silent holds, brakes, then stops camera_lost",
          "[run_loop][faults]") {
  FaultyRun faulty([](CameraId, double t_s, double&) { return t_s < 3.0; });
  const RunResult r = faulty.run();
  INFO(r.stop.message);
  CHECK(r.stop.code == StopCode::kCameraLost);
  CHECK(r.metrics.stop_code == "camera_lost");
  CHECK_THAT(r.stop.message, Catch::Contains("front camera"));
  CHECK_FALSE(r.metrics.completed);
  // run.camera_lost_s (2 s) after the last frame, not sooner and not much later.
  const double last_t_s = r.record.samples.back().t_s;
  CHECK(last_t_s >= 4.9);
  CHECK(last_t_s <= 5.1);
  CHECK(r.metrics.missing_frames >= 39);
  // frame_hold_s (0.3 s) on the last command, then braking: halted well before the stop.
  for (const TrajectorySample& s : r.record.samples) {
    if (s.t_s >= 3.0 && s.t_s < 3.3) CHECK(s.v_mps > 0.4);
    if (s.t_s > 4.0) CHECK(s.v_mps == 0.0);
    if (s.t_s >= 3.0) CHECK_FALSE(s.has_feature);
  }
  check_safe_stop(*faulty.world, r);
}

TEST_CASE("run loop frames: frames older than frame_max_age_s are no observations",
          "[run_loop][faults]") {
  // Every frame arrives 0.6 s late (frame_max_age_s is 0.5): the robot never sets off.
  FaultyRun faulty([](CameraId, double t_s, double& stamp_s) {
    stamp_s = t_s - 0.6;
    return true;
  });
  const RunResult r = faulty.run();
  CHECK(r.stop.code == StopCode::kCameraLost);
  CHECK(r.metrics.stale_frames >= 40);
  for (const TrajectorySample& s : r.record.samples) CHECK(s.v_mps == 0.0);
  check_safe_stop(*faulty.world, r);
  // Within the limit the same latency is used.
  FaultyRun late([](CameraId, double t_s, double& stamp_s) {
    stamp_s = t_s - 0.1;
    return true;
  });
  late.sc.run.set("frame_max_age_s", 0.2);
  const RunResult ok = late.run();
  INFO(ok.stop.message);
  CHECK(ok.metrics.completed);
  CHECK(ok.metrics.stale_frames == 0);
}

TEST_CASE("run loop frames: a stuck driver (same frame from 3 s) stops camera_lost",
          "[run_loop][faults]") {
  FaultyRun faulty([](CameraId, double t_s, double& stamp_s) {
    stamp_s = std::min(t_s, 3.0);
    return true;
  });
  const RunResult r = faulty.run();
  CHECK(r.stop.code == StopCode::kCameraLost);
  CHECK(r.metrics.stale_frames >= 40);
  CHECK(faulty.detector->reused == 0);
  check_safe_stop(*faulty.world, r);
}

TEST_CASE("run loop frames: a short blackout mid-row is ridden out", "[run_loop][faults]") {
  // 1 s without frames (shorter than camera_lost_s): the robot brakes, waits, and goes on.
  FaultyRun faulty([](CameraId, double t_s, double&) { return t_s < 2.0 || t_s >= 3.0; });
  const RunResult r = faulty.run();
  INFO(r.stop.message);
  CHECK(r.metrics.completed);
  CHECK(r.metrics.rows_visited == 3);
  CHECK(r.metrics.ticks_without_frame >= 19);
  CHECK(r.metrics.ticks_without_frame <= 21);
}

TEST_CASE("run loop frames: a dead back camera stops at the row end, not in the headland",
          "[run_loop][faults]") {
  FaultyRun faulty([](CameraId camera, double, double&) { return camera == CameraId::kFront; });
  const RunResult r = faulty.run();
  INFO(r.stop.message);
  CHECK(r.stop.code == StopCode::kCameraLost);
  CHECK_THAT(r.stop.message, Catch::Contains("back camera"));
  // It stops within a couple of metres of the first row's end (x = 4 m).
  CHECK(r.record.samples.back().x_m < 4.0 + 2.0);
  check_safe_stop(*faulty.world, r);
}

TEST_CASE("run loop frames: commanded to drive but not moving stops as stalled",
          "[run_loop][faults]") {
  FaultyRun faulty(nullptr);
  faulty.backend->stuck = true;
  faulty.backend->stuck_from_s = 2.0;
  const RunResult r = faulty.run();
  INFO(r.stop.message);
  CHECK(r.stop.code == StopCode::kStalled);
  CHECK(r.metrics.stop_code == "stalled");
  // Within stall_time_s (3 s) of sticking at 2 s; sooner by the 20 % of progress allowed
  // (stall_progress_min), the last 0.6 s before sticking in the window.
  CHECK(r.record.samples.back().t_s >= 4.3);
  CHECK(r.record.samples.back().t_s <= 5.1);
  check_safe_stop(*faulty.world, r);
  // stall_progress_min 0 turns the check off: the navigation's own bounds stop it then.
  FaultyRun off(nullptr);
  off.backend->stuck = true;
  off.backend->stuck_from_s = 2.0;
  off.sc.run.set("stall_progress_min", 0.0);
  off.sc.run.set("max_sim_time_s", 20.0);
  CHECK(off.run().stop.code != StopCode::kStalled);
}
