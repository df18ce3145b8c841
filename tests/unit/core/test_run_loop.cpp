// run_field() on the kinematic field: each stop reason, the counters, the observers, the stop
// token and the final zero command.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <iterator>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cropnav/core/host.hpp"
#include "cropnav/core/run_loop.hpp"
#include "kinematic_field.hpp"

using namespace cropnav;
using test::KinematicWorld;
using test::ScriptedController;

namespace {

/// Keeps to the row it is on with a proportional law on X (good enough on straight rows).
std::shared_ptr<Controller> proportional() {
  return std::make_shared<ScriptedController>([](const ControlInput& in) {
    return ControlOutput{{in.v_ref_mps, -1.0 * in.feature.x}, true, {}};
  });
}

/// The real `ibvs` plugin at its defaults, for runs that must follow whole rows.
std::shared_ptr<Controller> ibvs() {
  const PluginHost host(std::vector<std::string>{CROPNAV_PLUGIN_DIR});
  std::shared_ptr<Controller> controller = host.create_controller("ibvs");
  controller->configure(defaults_of(controller->parameters()));
  return controller;
}

struct CountingObserver : RunObserver {
  bool frames = false;
  int starts = 0, frames_seen = 0, ticks = 0, done_ticks = 0, stops = 0;
  StopReason last_stop;
  std::string throw_on_tick;
  bool wants_frames() const override { return frames; }
  void on_start(const Scenario&, Backend&) override { ++starts; }
  void on_frame(CameraId, const ImageView&, const Detections&) override { ++frames_seen; }
  void on_tick(const TickView& tick) override {
    ++ticks;
    if (tick.done) ++done_ticks;
    REQUIRE(tick.sample != nullptr);
    CHECK(tick.sample->t_s == tick.t_s);
    if (!throw_on_tick.empty() && tick.t_s >= 1.0) throw std::runtime_error(throw_on_tick);
  }
  void on_stop(const StopReason& reason) override {
    ++stops;
    last_stop = reason;
  }
};

RunResult run(const std::shared_ptr<KinematicWorld>& world, std::shared_ptr<Controller> c,
              std::vector<RunObserver*> observers = {}, const StopToken* token = nullptr,
              double max_time_s = 200.0) {
  Scenario sc = test::kinematic_scenario(world, std::move(c));
  sc.run.set("max_sim_time_s", max_time_s);
  RunControl control;
  control.stop = token;
  return run_field(sc, observers, control);
}

void check_halted(const KinematicWorld& world) {
  CHECK(world.command.v_mps == 0.0);
  CHECK(world.command.omega_radps == 0.0);
  CHECK(world.stops == 1);
}

}  // namespace

TEST_CASE("run loop: stop codes have their metrics.json names", "[run_loop]") {
  CHECK(std::string(to_string(StopCode::kFieldDone)) == "field_done");
  CHECK(std::string(to_string(StopCode::kNoFurtherRow)) == "no_further_row");
  CHECK(std::string(to_string(StopCode::kRowLost)) == "row_lost");
  CHECK(std::string(to_string(StopCode::kTimeLimit)) == "time_limit");
  CHECK(std::string(to_string(StopCode::kLeftField)) == "left_field");
  CHECK(std::string(to_string(StopCode::kBackendStopped)) == "backend_stopped");
  CHECK(std::string(to_string(StopCode::kInterrupted)) == "interrupted");
  CHECK(std::string(to_string(StopCode::kPluginError)) == "plugin_error");
}

TEST_CASE("run loop: a time limit stops the run, commands zero and stops the backend",
          "[run_loop]") {
  auto world = KinematicWorld::rows(3, 5.0, 0.5);
  CountingObserver observer;
  const RunResult r = run(world, proportional(), {&observer}, nullptr, 1.0);
  CHECK(r.stop.code == StopCode::kTimeLimit);
  CHECK(r.stop.message == "time limit");
  CHECK(r.metrics.stop_reason == "time limit");
  CHECK(r.metrics.stop_code == "time_limit");
  CHECK_FALSE(r.metrics.completed);
  CHECK(r.record.samples.size() == 20);  // t = 0 .. 0.95 s at 20 Hz
  CHECK(r.counters.ticks == 20);
  CHECK(r.metrics.rows_total == 3);
  CHECK(r.record.has_truth);
  check_halted(*world);
  CHECK(observer.starts == 1);
  CHECK(observer.ticks == 20);
  CHECK(observer.stops == 1);
  CHECK(observer.last_stop.code == StopCode::kTimeLimit);
  CHECK(observer.frames_seen == 0);  // it did not ask for frames
}

TEST_CASE("run loop: the stop token interrupts the run at the next tick", "[run_loop]") {
  auto world = KinematicWorld::rows(3, 5.0, 0.5);
  StopToken token;
  world->on_step = [&](double t_s) {
    if (t_s >= 1.0) token.request(2);
  };
  const RunResult r = run(world, proportional(), {}, &token);
  CHECK(r.stop.code == StopCode::kInterrupted);
  CHECK(r.metrics.stop_reason == "interrupted");
  CHECK(r.metrics.stop_code == "interrupted");
  CHECK_FALSE(r.metrics.completed);
  CHECK(r.record.samples.size() == 21);  // t = 0 .. 1.0 s
  CHECK(token.signal_number() == 2);
  check_halted(*world);
}

TEST_CASE("run loop: a backend that cannot go on stops the run with its reason", "[run_loop]") {
  auto world = KinematicWorld::rows(3, 5.0, 0.5);
  world->stop_after_s = 0.5;
  const RunResult r = run(world, proportional());
  CHECK(r.stop.code == StopCode::kBackendStopped);
  CHECK(r.stop.message == "backend stopped: end of the script");
  check_halted(*world);
}

TEST_CASE("run loop: leaving the field stops the run", "[run_loop]") {
  auto world = KinematicWorld::rows(3, 5.0, 0.5);
  world->start = Pose2{-6.0, 0.0, 0.0};  // 6 m before the rows, field_margin_m is 4
  const RunResult r = run(world, proportional());
  CHECK(r.stop.code == StopCode::kLeftField);
  CHECK(r.stop.message == "robot left the field");
  CHECK(r.record.samples.size() == 1);
  check_halted(*world);
}

TEST_CASE("run loop: a throwing controller is a plugin error; the record is kept", "[run_loop]") {
  auto world = KinematicWorld::rows(3, 5.0, 0.5);
  auto controller = std::make_shared<ScriptedController>([](const ControlInput& in) {
    if (in.stamp_s >= 2.0) throw std::runtime_error("servo exploded");
    return ControlOutput{{in.v_ref_mps, -in.feature.x}, true, {}};
  });
  const RunResult r = run(world, controller);
  CHECK(r.stop.code == StopCode::kPluginError);
  CHECK(r.metrics.stop_reason == "error: servo exploded");
  CHECK(r.metrics.stop_code == "plugin_error");
  CHECK(r.record.samples.size() >= 40);
  CHECK(r.record.samples.back().t_s < 2.0);
  check_halted(*world);
}

TEST_CASE("run loop: a throwing observer is a plugin error too", "[run_loop]") {
  auto world = KinematicWorld::rows(3, 5.0, 0.5);
  CountingObserver observer;
  observer.throw_on_tick = "disk full";
  const RunResult r = run(world, proportional(), {&observer});
  CHECK(r.stop.code == StopCode::kPluginError);
  CHECK(r.stop.message == "error: disk full");
  CHECK(observer.stops == 1);
  check_halted(*world);
}

TEST_CASE("run loop: no valid control is counted and holds the speed without turning",
          "[run_loop]") {
  auto world = KinematicWorld::rows(3, 5.0, 0.5);
  int calls = 0;
  auto controller = std::make_shared<ScriptedController>([&](const ControlInput& in) {
    ++calls;
    return ControlOutput{{in.v_ref_mps, 5.0}, false, "singular"};
  });
  const RunResult r = run(world, controller, {}, nullptr, 3.0);
  REQUIRE(calls > 10);
  CHECK(r.counters.ticks_without_control == calls);
  CHECK(r.metrics.ticks_without_control == calls);
  for (const TrajectorySample& s : r.record.samples) CHECK(s.omega_radps == 0.0);
  CHECK(r.record.samples.back().v_mps > 0.4);  // kept going
}

TEST_CASE("run loop: non-finite commands are sanitised, counted, and never sent", "[run_loop]") {
  auto world = KinematicWorld::rows(3, 5.0, 0.5);
  auto controller = std::make_shared<ScriptedController>([](const ControlInput&) {
    return ControlOutput{{std::numeric_limits<double>::quiet_NaN(), 0.0}, true, {}};
  });
  const RunResult r = run(world, controller, {}, nullptr, 3.0);
  CHECK(r.counters.commands_sanitized > 10);
  CHECK(r.metrics.commands_sanitized == r.counters.commands_sanitized);
  for (const TrajectorySample& s : r.record.samples) CHECK(std::isfinite(s.v_mps));
}

TEST_CASE("run loop: observers that want frames get every grabbed frame", "[run_loop]") {
  auto world = KinematicWorld::rows(3, 5.0, 0.5);
  CountingObserver observer;
  observer.frames = true;
  const RunResult r = run(world, proportional(), {&observer}, nullptr, 2.0);
  CHECK(observer.frames_seen >= static_cast<int>(r.record.samples.size()));
}

TEST_CASE("run loop: a field done with rows unvisited is 'no further row'", "[run_loop]") {
  // A fourth row 5 m beside the others: the scheme finds no row after the third and is done.
  auto world = KinematicWorld::rows(3, 5.0, 0.5);
  GroundTruthRow far;
  far.x_m = {0.0, 5.0};
  far.y_m = {5.0, 5.0};
  world->truth.rows.push_back(far);
  for (double x = 0.0; x <= 5.0; x += 0.15) world->truth.plants.push_back({x, 5.0, 0.03, 3});
  CountingObserver observer;
  Scenario sc = test::kinematic_scenario(world, ibvs());
  sc.navigation.set("enter_max_distance_m", 2.0);
  const RunResult r = run_field(sc, {&observer}, RunControl{});
  INFO(r.stop.message);
  CHECK(r.finished_field);
  CHECK(r.stop.code == StopCode::kNoFurtherRow);
  CHECK(r.metrics.stop_reason == "field done but 1 of 4 rows not visited");
  CHECK(r.metrics.stop_code == "no_further_row");
  CHECK_FALSE(r.metrics.completed);
  CHECK(observer.done_ticks == 1);
  CHECK(observer.last_stop.code == StopCode::kNoFurtherRow);
  CHECK(r.record.samples.back().state == NavState::kDone);
  check_halted(*world);
}

TEST_CASE("run loop: no row in sight is 'no further row' with the navigation's reason",
          "[run_loop]") {
  auto world = KinematicWorld::rows(3, 5.0, 0.5);
  world->start = Pose2{-0.6, 0.0, M_PI};  // facing away from the rows
  const RunResult r = run(world, proportional());
  CHECK(r.stop.code == StopCode::kNoFurtherRow);
  CHECK(r.stop.message == "no row found");
  CHECK_FALSE(r.finished_field);
  CHECK_FALSE(r.metrics.completed);
}

TEST_CASE("run loop: a backend that cannot start is a plugin error; nothing is commanded",
          "[run_loop]") {
  auto world = KinematicWorld::rows(3, 5.0, 0.5);
  world->start_error = "no GPU";
  const RunResult r = run(world, proportional());
  CHECK(r.stop.code == StopCode::kPluginError);
  CHECK(r.metrics.stop_reason == "error: no GPU");
  CHECK(r.record.samples.empty());
  CHECK(world->commands_received == 0);
  CHECK(world->stops == 1);
}

TEST_CASE("run loop: a robot that cannot describe itself is a plugin error", "[run_loop]") {
  auto world = KinematicWorld::rows(3, 5.0, 0.5);
  world->describe_error = "no URDF";
  const RunResult r = run(world, proportional());
  CHECK(r.stop.code == StopCode::kPluginError);
  CHECK(r.metrics.stop_reason == "error: no URDF");
  CHECK(r.metrics.stop_code == "plugin_error");
  CHECK(world->commands_received == 0);
}

TEST_CASE("run loop: a scenario without plugins is a configuration error", "[run_loop]") {
  Scenario sc;
  CHECK_THROWS_AS(run_field(sc, {}, RunControl{}), ConfigError);
}

namespace {
/// How far the path went beyond the rows' bounding box (metres).
double furthest_outside_m(const KinematicWorld& world, const RunRecord& record) {
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const GroundTruthRow& row : world.truth.rows)
    for (size_t i = 0; i < row.x_m.size(); ++i) {
      x0 = std::min(x0, row.x_m[i]);
      x1 = std::max(x1, row.x_m[i]);
      y0 = std::min(y0, row.y_m[i]);
      y1 = std::max(y1, row.y_m[i]);
    }
  double worst = 0.0;
  for (const TrajectorySample& s : record.samples)
    worst = std::max(worst, std::hypot(std::max({x0 - s.x_m, 0.0, s.x_m - x1}),
                                       std::max({y0 - s.y_m, 0.0, s.y_m - y1})));
  return worst;
}
}  // namespace

TEST_CASE("run loop: with no row after a shift the robot stops within headland_max_m",
          "[run_loop][navigation]") {
  // One row: after it the shifted window finds nothing. enter_max_distance_m alone would let
  // the robot drive 50 m on; the headland bound stops it, as the field's end, with zero command.
  auto world = KinematicWorld::rows(1, 4.0, 0.5);
  Scenario sc = test::kinematic_scenario(world, ibvs());
  sc.navigation.set("enter_max_distance_m", 50.0);
  sc.navigation.set("headland_max_m", 2.5);
  sc.run.set("max_sim_time_s", 200.0);
  sc.run.set("field_margin_m", 20.0);
  const RunResult r = run_field(sc, {}, RunControl{});
  INFO(r.stop.message);
  CHECK(r.stop.code == StopCode::kFieldDone);
  CHECK(r.metrics.completed);
  REQUIRE_FALSE(r.record.events.empty());
  CHECK_THAT(r.record.events.back().detail, Catch::Contains("without a row"));
  // The camera sees about a metre beyond the row's end; the robot stays close to it.
  CHECK(furthest_outside_m(*world, r.record) < 2.5);
  check_halted(*world);
}

TEST_CASE("run loop: strong sensor noise never makes the robot follow it out of the field",
          "[run_loop][navigation]") {
  // Noise blobs all over every frame (as strong image noise with exposure flicker gives the
  // detector): without row evidence that must stand out from the soil between the rows, the
  // window always held "crops", the row end was never found and the run ended "robot left
  // the field".
  auto world = KinematicWorld::rows(3, 4.0, 0.5);
  world->noise_blobs_per_frame = 20;
  Scenario sc = test::kinematic_scenario(world, ibvs());
  sc.run.set("max_sim_time_s", 200.0);
  {
    // The row-area evidence (row_min_area_m2, on by default) rejects the noise: its blobs are
    // a tenth of a plant each and scattered. A safe stop or the whole field, never off it.
    const RunResult r = run_field(sc, {}, RunControl{});
    std::string log;
    for (const auto& e : r.record.events) log += format_event(e) + "\n";
    INFO(log << r.stop.message);
    CHECK(r.stop.code != StopCode::kLeftField);
    CHECK(r.stop.code != StopCode::kTimeLimit);
    CHECK(furthest_outside_m(*world, r.record) <= 5.0 + 1.0);  // headland_max_m + the view
    CHECK((r.stop.code == StopCode::kFieldDone || r.stop.code == StopCode::kNoFurtherRow ||
           r.stop.code == StopCode::kRowLost));
    CHECK(world->command.v_mps == 0.0);
    CHECK(world->command.omega_radps == 0.0);
  }
  world->noise_rng.seed(7);
  sc.navigation.set("row_min_area_m2", 0.0);
  {
    // The failure as it is without row evidence: any crop in the window counts as the row.
    // (The density contrast alone, row_contrast_min 2, kept the robot in the field before the
    // row end past the last plant (drove_past_row_end) landed; with it the robot follows
    // noise rows beyond the field: core/NAVIGATION.md.)
    const RunResult before = run_field(sc, {}, RunControl{});
    CHECK(before.stop.code == StopCode::kLeftField);
  }
  CHECK(world->stops == 2);  // once per run
}

TEST_CASE(
    "run loop: exit_row ends within exit_overshoot_m plus the view, whatever passes for plants",
    "[run_loop][navigation]") {
  // Noise that passes the density contrast now and then (row_min_area_m2 off, row_contrast_min
  // 2) kept moving the dead-reckoned last plant past the robot, so the planned halt never came:
  // the robot stayed in exit_row from the first row end until it left the field. The exit move
  // is bounded by its own travel (exit_overshoot_m 1.2 + the back view's ~0.8 m, at 0.5 m/s
  // in the headland: about 4 s, then 5 empty frames). Which frames' noise passes is chaos (the
  // noise seed decides); the deterministic form, blobs 2 frames in 12, is the navigation test
  // of the same name.
  auto world = KinematicWorld::rows(3, 4.0, 0.5);
  world->noise_blobs_per_frame = 20;
  world->noise_rng.seed(7);
  Scenario sc = test::kinematic_scenario(world, ibvs());
  sc.run.set("max_sim_time_s", 200.0);
  sc.navigation.set("row_min_area_m2", 0.0);
  sc.navigation.set("row_contrast_min", 2.0);
  // Without the per-metre window bounds (on by default since issue 12): which frames' noise
  // passes the contrast is chaos, and the noise of seed 7 then happens to empty both windows
  // mid-row (the window on the row, 5 mm off), "lost the row" before the exit_row checked
  // here. Not the bounds' doing: over noise seeds 1-40 this sequence (exit_row, then
  // enter_row within 6 s) comes in 20 runs without them and 21 with them.
  sc.navigation.set("row_max_turn_per_m", 0.0);
  sc.navigation.set("row_max_shift_per_m", 0.0);
  // The bound is the reverse path's. The s_curve headland (the default) asks the camera it
  // left on every frame of its move out: this noise passes there for the row after a gap, and
  // the robot goes back to the row until "lost the row": a safe stop in the field, not the
  // bounded exit (not solved; with the default area evidence the noise does not pass).
  Scenario s_curve = sc;
  sc.navigation.set("headland_path", std::string("reverse"));
  sc.navigation.set("exit_overshoot_m", 1.2);
  const RunResult r = run_field(sc, {}, RunControl{});  // first: the noise as before (seed 7)
  const RunResult safe = run_field(s_curve, {}, RunControl{});
  CHECK(safe.stop.code != StopCode::kLeftField);
  std::string log;
  for (const auto& e : r.record.events) log += format_event(e) + "\n";
  INFO(log);
  const auto& events = r.record.events;
  auto exit = std::find_if(events.begin(), events.end(),
                           [](const auto& e) { return e.to == NavState::kExitRow; });
  REQUIRE(exit != events.end());
  REQUIRE(std::next(exit) != events.end());
  CHECK(std::next(exit)->from == NavState::kExitRow);
  CHECK(std::next(exit)->to == NavState::kEnterRow);
  CHECK(std::next(exit)->stamp_s - exit->stamp_s < 6.0);
}
