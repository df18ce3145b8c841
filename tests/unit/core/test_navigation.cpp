// The navigation scheme driven by scripted detections, and by a kinematic robot on a small
// synthetic field (no rendering) through the real run loop: states, camera swaps, window
// shifts, hysteresis.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cropnav/core/camera_model.hpp"
#include "cropnav/core/config.hpp"
#include "cropnav/core/evaluator.hpp"
#include "cropnav/core/host.hpp"
#include "cropnav/core/navigation.hpp"
#include "cropnav/core/run_loop.hpp"
#include "kinematic_field.hpp"

using namespace cropnav;

namespace {

constexpr double kDeg = M_PI / 180.0;

CameraSetup camera(bool back) { return test::kinematic_camera(back); }

NavigationConfig test_config() {
  NavigationConfig c = NavigationConfig::from_params(defaults_of(navigation_parameters()));
  c.enter_max_distance_m = 1.0;
  return c;
}

/// Detections of a row of ground points y_R = lateral_m seen by camera `cam` (robot frame),
/// plus optional neighbouring rows.
Detections row_detections(const CameraSetup& cam, std::vector<double> laterals_m,
                          double max_distance_m = 1.2) {
  Detections d;
  const double sign = cam.mount.faces_backward ? -1.0 : 1.0;
  for (double lateral : laterals_m)
    for (double dist = 0.2; dist <= max_distance_m; dist += 0.1) {
      double u, v;
      if (!project_robot_point(cam, Vec3{sign * dist, lateral, 0.0}, u, v)) continue;
      if (u < 0 || u > 639 || v < 0 || v > 479) continue;
      // A 3 cm plant's pixel area at its depth (the navigation wants a plant's worth of area).
      const double px_per_m = lateral_shift_px(cam, 1.0, v);
      d.plants.push_back({u, v, M_PI * 0.03 * 0.03 * px_per_m * px_per_m});
    }
  return d;
}

/// A Navigation on scripted detections: a tick is update() with each camera seeing rows of
/// crops at the given laterals, then a straight command (dead reckoning says no slip).
struct ScriptedNav {
  CameraSetup front, back;
  Navigation nav;
  double back_view_m;  // how far behind the robot the back camera's crops reach
  double dt_s = 0.05;
  int tick = 0;
  ScriptedNav(const NavigationConfig& config, const CameraSetup& front_camera,
              const CameraSetup& back_camera, double back_view = 1.2)
      : front(front_camera),
        back(back_camera),
        nav(config, front_camera, back_camera),
        back_view_m(back_view) {}
  void step(std::vector<double> f, std::vector<double> b, double v_mps) {
    nav.update(tick++ * dt_s, [&](CameraId id, Detections& out) {
      out =
          id == CameraId::kFront ? row_detections(front, f) : row_detections(back, b, back_view_m);
      return true;
    });
    nav.on_command(VelocityCommand{v_mps, 0.0}, dt_s);
  }
  /// Follows row 1 for 2 m, lets the front camera run past its end (exit_row), then drives on
  /// empty frames to the planned halt, exit_overshoot_m past the last plant (an empty window
  /// earlier is no longer taken for the row end: it may be a gap), where the window shifts.
  void exit_to_next_row() {
    for (int i = 0; i < 40; ++i) step({0.0}, {0.0}, 0.5);
    for (int i = 0; i < 10; ++i) step({}, {0.0}, 0.5);
    REQUIRE(nav.state() == NavState::kExitRow);
    for (int i = 0; i < 100 && nav.state() == NavState::kExitRow; ++i) step({}, {}, 0.5);
    REQUIRE(nav.state() == NavState::kEnterRow);
  }
};

struct Script {
  // Per tick: the laterals of the rows each camera sees (empty: nothing).
  std::map<int, std::vector<double>> front, back;
};

/// A 4-row kinematic run whose every row was entered on its line: all visited, none missed,
/// close to the rows, three row changes within max_maneuver_m of headland.
void check_rows_entered_on_line(const RunMetrics& m, double max_maneuver_m) {
  CHECK(m.completed);
  CHECK(m.rows_visited == 4);
  for (const auto& row : m.rows) CHECK(row.missed == 0);
  CHECK(m.mean_dist_cm < 1.0);
  CHECK(m.maneuvers_m.size() == 3);
  CHECK(m.maneuver_space_m < max_maneuver_m);
}

}  // namespace

TEST_CASE("navigation: each camera is asked for at most one frame a tick", "[navigation]") {
  // A second grab of a camera in the same tick gets no new frame (the run loop counts it stale
  // and it read as an empty view), so the decisions of one tick share its frames. Through a
  // whole scripted field, the exit_row ticks (which ask the camera left) included; without the
  // one-frame cache in Navigation::update a camera is asked twice in a tick (2 == 1).
  const CameraSetup front = camera(false), back = camera(true);
  NavigationConfig config = test_config();
  config.max_gap_m = 1.0;  // its exit_row ask as well
  Navigation nav(config, front, back);
  int most_grabs = 0, exit_ticks = 0;
  for (int tick = 0; tick < 400 && nav.state() != NavState::kDone; ++tick) {
    std::vector<double> f, b;
    if (tick < 40) f = b = {0.0};
    if (tick >= 40 && tick < 60) b = {0.0};
    if (tick >= 80 && tick < 140) b = {0.5};
    if (tick >= 140 && tick < 160) f = {0.5};
    int grabs[2] = {0, 0};
    const NavigationOutput o = nav.update(tick * 0.05, [&](CameraId id, Detections& out) {
      ++grabs[id == CameraId::kFront ? 0 : 1];
      out = id == CameraId::kFront ? row_detections(front, f) : row_detections(back, b);
      return true;
    });
    // Dead reckoning on: the row-end and gap decisions of exit_row that ask the camera left.
    nav.on_command(VelocityCommand{o.v_ref_mps, 0.0}, 0.05, tick * 0.05);
    most_grabs = std::max({most_grabs, grabs[0], grabs[1]});
    exit_ticks += nav.state() == NavState::kExitRow;
  }
  CHECK(nav.finished_field());
  CHECK(exit_ticks > 0);
  CHECK(most_grabs == 1);
}

TEST_CASE("navigation: scripted detections go follow -> exit -> enter -> follow -> done",
          "[navigation]") {
  const CameraSetup front = camera(false), back = camera(true);
  Navigation nav(test_config(), front, back);
  std::vector<NavState> states;
  std::vector<NavigationOutput> outputs;
  const double dt = 0.05;
  for (int tick = 0; tick < 400 && nav.state() != NavState::kDone; ++tick) {
    std::vector<double> f, b;
    if (tick < 40) f = b = {0.0};              // in row 1
    if (tick == 20) f.clear();                 // one empty frame: no switch
    if (tick >= 40 && tick < 60) b = {0.0};    // front past the row end
    if (tick >= 80 && tick < 140) b = {0.5};   // next row (left) behind the robot
    if (tick >= 140 && tick < 160) f = {0.5};  // end of row 2, driving backwards
    const DetectionSource source = [&](CameraId id, Detections& out) {
      out = id == CameraId::kFront ? row_detections(front, f) : row_detections(back, b);
      return true;
    };
    const NavigationOutput o = nav.update(tick * dt, source);
    outputs.push_back(o);
    if (states.empty() || states.back() != o.state) states.push_back(o.state);
  }
  const std::vector<NavState> expected = {
      NavState::kEnterRow,  NavState::kFollowRow, NavState::kExitRow,  NavState::kEnterRow,
      NavState::kFollowRow, NavState::kExitRow,   NavState::kEnterRow, NavState::kDone};
  REQUIRE(states == expected);
  CHECK(nav.rows_followed() == 2);
  CHECK(nav.finished_field());
  CHECK(nav.done_reason() == "field done");

  // Hysteresis: the single empty frame at tick 20 kept the front camera following.
  CHECK(outputs[21].state == NavState::kFollowRow);
  CHECK(outputs[21].camera == CameraId::kFront);
  // Each phase: primary camera and direction of travel.
  auto phase = [&](int tick) { return outputs.at(tick); };
  CHECK(phase(30).camera == CameraId::kFront);
  CHECK(phase(30).v_ref_mps > 0);
  CHECK(phase(30).has_feature);
  CHECK(std::abs(phase(30).feature.x) < 1e-3);  // the row is straight ahead
  CHECK(phase(50).state == NavState::kExitRow);
  CHECK(phase(50).camera == CameraId::kBack);
  CHECK(phase(50).v_ref_mps > 0);  // exiting keeps the direction
  CHECK(phase(70).state == NavState::kEnterRow);
  CHECK(phase(70).v_ref_mps < 0);  // entering the next row reverses
  // No crops yet: the controller steers onto the shifted window, which lies to the robot's
  // left, i.e. right in the back camera's image.
  CHECK(phase(70).feature_from_window);
  CHECK(phase(70).lateral_error > 0.3);
  CHECK(phase(100).state == NavState::kFollowRow);
  CHECK(phase(100).camera == CameraId::kBack);
  CHECK(phase(100).v_ref_mps < 0);
  CHECK(phase(150).state == NavState::kExitRow);
  CHECK(phase(150).camera == CameraId::kFront);
  CHECK(phase(150).v_ref_mps < 0);
  CHECK(nav.events().size() == expected.size() - 1);
}

TEST_CASE("navigation: the controller starts afresh each frame it servos outside follow_row",
          "[navigation][controller]") {
  // The ibvs row-feature filter smooths the fitted row while following; servoing onto the
  // dead-reckoned window in enter_row it lagged (it predicts with the command before the
  // limiter clamps it) and the robot reached the next row later (τ = 0.1 s, small field seed 2: a
  // crop missed). So the navigation resets the controller on every such frame, and only there.
  const CameraSetup front = camera(false), back = camera(true);
  Navigation nav(test_config(), front, back);
  std::map<int, NavigationOutput> outputs;
  for (int tick = 0; tick < 130 && nav.state() != NavState::kDone; ++tick) {
    std::vector<double> f, b;
    if (tick < 40) f = b = {0.0};             // in row 1
    if (tick >= 40 && tick < 60) b = {0.0};   // front past the row end
    if (tick >= 80 && tick < 140) b = {0.5};  // next row (left) behind the robot
    const DetectionSource source = [&](CameraId id, Detections& out) {
      out = id == CameraId::kFront ? row_detections(front, f) : row_detections(back, b);
      return true;
    };
    outputs[tick] = nav.update(tick * 0.05, source);
  }
  int following = 0, servo_entering = 0;
  for (const auto& [tick, o] : outputs) {
    INFO("tick " << tick << " state " << to_string(o.state));
    if (o.state == NavState::kFollowRow && tick > 5 && tick != 40 && outputs.count(tick - 1) &&
        outputs.at(tick - 1).state == NavState::kFollowRow) {
      CHECK_FALSE(o.reset_controller);  // the filter keeps its state along the row
      ++following;
    }
    if (o.state == NavState::kEnterRow && o.servo) {
      CHECK(o.reset_controller);
      ++servo_entering;
    }
  }
  CHECK(following > 40);
  CHECK(servo_entering > 5);
  CHECK(outputs.at(70).feature_from_window);
}

TEST_CASE("navigation: the window shift is metric and follows row_spacing", "[navigation]") {
  for (const bool estimate : {false, true}) {
    NavigationConfig config = test_config();
    config.estimate_row_spacing = estimate;
    config.row_spacing_m = 0.5;
    config.next_row_side = -1.0;  // next row on the right
    const CameraSetup front = camera(false), back = camera(true);
    Navigation nav(config, front, back);
    // Follow a row whose right neighbour is really 0.45 m away, then exit and shift.
    for (int tick = 0; tick < 80; ++tick) {
      std::vector<double> f = tick < 40 ? std::vector<double>{0.0, -0.45} : std::vector<double>{};
      std::vector<double> b = tick < 60 ? std::vector<double>{0.0} : std::vector<double>{};
      nav.update(tick * 0.05, [&](CameraId id, Detections& out) {
        out = id == CameraId::kFront ? row_detections(front, f) : row_detections(back, b);
        return true;
      });
    }
    INFO("estimate " << estimate);
    REQUIRE(nav.state() == NavState::kEnterRow);
    CHECK(nav.window().offset_m == Approx(estimate ? -0.45 : -0.5).margin(0.01));
  }
}

TEST_CASE("navigation: estimate mode moves a mis-shifted window onto the row beside it",
          "[navigation]") {
  // The neighbour row (0.7 m away) was never in view while following, so the shift uses the
  // assumed 0.5 m; after the shift the back camera sees the real row 0.2 m beyond the window.
  for (const bool estimate : {false, true}) {
    NavigationConfig config = test_config();
    config.estimate_row_spacing = estimate;
    config.row_spacing_m = 0.5;
    config.next_row_side = 1.0;  // next row on the left
    // The paper's scheme: the controller entry (the geometric entry, the default, moves onto a
    // row beside the window as estimate mode does; its own test is further down).
    config.geometric_entry = false;
    // A wide lens, so the standing robot's back camera sees 0.7 m to the side (a driving robot
    // gets there by steering towards the shifted window).
    CameraSetup front = camera(false), back = camera(true);
    front.intrinsics = back.intrinsics = CameraIntrinsics::from_hfov(640, 480, 120.0 * kDeg);
    Navigation nav(config, front, back);
    bool followed_second_row = false;
    for (int tick = 0; tick < 120; ++tick) {
      std::vector<double> f = tick < 40 ? std::vector<double>{0.0} : std::vector<double>{};
      std::vector<double> b = tick < 60   ? std::vector<double>{0.0}
                              : tick < 70 ? std::vector<double>{}
                                          : std::vector<double>{0.0, 0.7};
      nav.update(tick * 0.05, [&](CameraId id, Detections& out) {
        // Out to 3 m: a row 0.7 m to the side enters the back camera's view farther away.
        out = id == CameraId::kFront ? row_detections(front, f) : row_detections(back, b, 3.0);
        return true;
      });
      if (tick > 70 && nav.state() == NavState::kFollowRow) followed_second_row = true;
    }
    INFO("estimate " << estimate);
    std::string log;
    for (const auto& e : nav.events()) log += std::to_string(e.stamp_s) + " " + e.detail + "\n";
    INFO(log);
    if (estimate) {
      CHECK(followed_second_row);
      CHECK(nav.window().offset_m == Approx(0.7).margin(0.02));
    } else {
      // The paper's scheme keeps the window where the assumed spacing put it.
      CHECK_FALSE(followed_second_row);
      CHECK(nav.window().offset_m == Approx(0.5).margin(0.01));
    }
  }
}

TEST_CASE("navigation: neither camera sees the row while following -> lost the row",
          "[navigation]") {
  const CameraSetup front = camera(false), back = camera(true);
  // Row seen for `seen_ticks` ticks at 0.5 m/s, then gone from both cameras.
  auto run = [&](int seen_ticks, std::vector<NavState>& states) {
    Navigation nav(test_config(), front, back);
    for (int tick = 0; tick < seen_ticks + 20; ++tick) {
      std::vector<double> f = tick < seen_ticks ? std::vector<double>{0.1} : std::vector<double>{};
      const NavigationOutput o = nav.update(tick * 0.05, [&](CameraId id, Detections& out) {
        out = id == CameraId::kFront ? row_detections(front, f) : Detections{};
        return true;
      });
      if (states.empty() || states.back() != o.state) states.push_back(o.state);
    }
    return nav.done_reason();
  };
  std::vector<NavState> states;
  // After 2 m of row: lost.
  CHECK(run(80, states) == "lost the row");
  CHECK(states.back() == NavState::kDone);
  // After 0.5 m (first crops at the image edge that came and went): entering again.
  states.clear();
  CHECK(run(20, states).empty());
  const std::vector<NavState> expected = {NavState::kEnterRow, NavState::kFollowRow,
                                          NavState::kEnterRow};
  CHECK(states == expected);
}

TEST_CASE("navigation: feature of an image line", "[navigation]") {
  const CameraIntrinsics K = CameraIntrinsics::from_hfov(640, 480, 70.0 * kDeg);
  // Vertical line through the centre: P at the bottom centre, Θ = 0.
  RowFeature s = row_feature_from_line(K.cx_px, 0.0, K);
  CHECK(s.border == RowFeature::Border::kBottom);
  CHECK(s.x == Approx(0.0).margin(1e-12));
  CHECK(s.theta_rad == Approx(0.0).margin(1e-12));
  // Leaning right going up (u grows as v shrinks): Θ > 0.
  s = row_feature_from_line(400.0, -0.2, K);
  CHECK(s.theta_rad > 0.0);
  // Leaves the image to the right before reaching the bottom: right border.
  s = row_feature_from_line(500.0, 1.0, K);
  CHECK(s.border == RowFeature::Border::kRight);
  CHECK(s.x == Approx((639.0 - K.cx_px) / K.fx_px));
}

TEST_CASE("navigation: kinematic robot covers a small field row by row", "[navigation]") {
  // Three straight 5 m rows 0.5 m apart at y = 0, 0.5, 1.0; the robot starts before row 0.
  // The real run loop (with the robot's limits) and the real `ibvs` plugin drive it.
  auto world = test::KinematicWorld::rows(3, 5.0, 0.5);
  PluginHost host(std::vector<std::string>{CROPNAV_PLUGIN_DIR});
  std::shared_ptr<Controller> controller = host.create_controller("ibvs");
  ParamSet controller_params = defaults_of(controller->parameters());
  // Tuning aid: CROPNAV_TEST_CONTROLLER="gain=2 angle_weight=0.2" overrides controller values.
  if (const char* env = std::getenv("CROPNAV_TEST_CONTROLLER")) {
    std::istringstream items(env);
    std::string item;
    while (items >> item) {
      const auto eq = item.find('=');
      if (eq != std::string::npos)
        controller_params.set(item.substr(0, eq), std::atof(item.c_str() + eq + 1));
    }
  }
  controller->configure(controller_params);
  Scenario sc = test::kinematic_scenario(world, controller);
  sc.navigation.set("enter_max_distance_m", 2.0);
  sc.run.set("max_sim_time_s", 200.0);

  const RunResult result = run_field(sc, {}, RunControl{});
  if (std::getenv("CROPNAV_TEST_DUMP")) {
    std::ofstream dump(std::getenv("CROPNAV_TEST_DUMP"));
    write_trajectory_csv(result.record, dump);
  }
  std::string log;
  int rows_followed = 0;
  for (const auto& e : result.record.events) {
    log += format_event(e) + "\n";
    if (e.from == NavState::kFollowRow && e.to == NavState::kExitRow) ++rows_followed;
  }
  INFO(log);
  INFO(result.stop.message);
  REQUIRE(result.record.samples.back().state == NavState::kDone);
  CHECK(result.stop.code == StopCode::kFieldDone);
  CHECK(result.finished_field);
  CHECK(result.metrics.completed);
  CHECK(rows_followed == 3);
  CHECK(result.counters.ticks_without_control == 0);
  const RunMetrics& m = result.metrics;
  INFO("missed per row " << m.rows[0].missed << " " << m.rows[1].missed << " " << m.rows[2].missed
                         << ", mean distance " << m.mean_dist_cm << " cm");
  CHECK(m.rows_visited == 3);
  CHECK(m.visited_pct == Approx(100.0));
  CHECK(m.mean_dist_cm < 5.0);
  CHECK(m.maneuvers_m.size() == 2);
  CHECK(m.maneuver_space_m > 0.3);
  CHECK(m.maneuver_space_m < 2.5);
}

namespace {

struct KinematicWorldEdit {
  test::KinematicWorld& world;
  Scenario& scenario;
};

/// The kinematic field run through the real loop and `ibvs` at `speed_mps`; `edit` changes the
/// world (gaps) and the navigation section before the run.
RunResult kinematic_run(int rows, double length_m, double speed_mps,
                        const std::function<void(KinematicWorldEdit&)>& edit = {}) {
  auto world = test::KinematicWorld::rows(rows, length_m, 0.5);
  PluginHost host(std::vector<std::string>{CROPNAV_PLUGIN_DIR});
  std::shared_ptr<Controller> controller = host.create_controller("ibvs");
  controller->configure(defaults_of(controller->parameters()));
  Scenario sc = test::kinematic_scenario(world, controller);
  sc.navigation.set("forward_speed_mps", speed_mps);
  sc.run.set("max_sim_time_s", 300.0);
  KinematicWorldEdit e{*world, sc};
  if (edit) edit(e);
  return run_field(sc, {}, RunControl{});
}

std::string event_log(const RunResult& result) {
  std::string log;
  for (const auto& e : result.record.events) log += format_event(e) + "\n";
  log += result.stop.message + "\nmissed per row:";
  for (const auto& row : result.metrics.rows) log += " " + std::to_string(row.missed);
  log += "\nmaneuvers:";
  for (double m : result.metrics.maneuvers_m) log += " " + std::to_string(m);
  if (const char* path = std::getenv("CROPNAV_TEST_DUMP")) {
    std::ofstream dump(path);
    write_trajectory_csv(result.record, dump);
  }
  return log;
}

/// Largest travel of the robot past x = length_m (the rows' far end) and before x = 0.
double overshoot_m(const RunResult& result, double length_m) {
  double worst = 0.0;
  for (const TrajectorySample& s : result.record.samples)
    worst = std::max({worst, s.x_m - length_m, -s.x_m - 1.0});  // it starts 0.6 m before x = 0
  return worst;
}

}  // namespace

TEST_CASE("navigation: from 0.25 to 1.0 m/s every row, halting near the row end",
          "[navigation][speed]") {
  // At 1.0 m/s the shift used to come when the other camera's window emptied (its whole view
  // past the row end) plus the braking distance: ~2 m past the end, and the blind travel after
  // the shift, counted as path length while still braking away, gave up before the next row.
  for (const double speed : {0.25, 0.5, 0.7, 1.0}) {
    const RunResult result = kinematic_run(4, 4.0, speed);
    INFO("speed " << speed << "\n" << event_log(result));
    const RunMetrics& m = result.metrics;
    CHECK(result.stop.code == StopCode::kFieldDone);
    CHECK(m.completed);
    CHECK(m.rows_visited == 4);
    CHECK(m.mean_dist_cm < 3.0);
    // exit_overshoot_m less the braking the plan overestimates.
    const double planned_m = test_config().exit_overshoot_m;
    CHECK(m.maneuver_space_m < planned_m);
    CHECK(overshoot_m(result, 4.0) < planned_m);
  }
}

TEST_CASE("navigation: a long row at 1.0 m/s", "[navigation][speed]") {
  const RunResult result = kinematic_run(2, 12.0, 1.0);
  INFO(event_log(result));
  CHECK(result.metrics.completed);
  CHECK(result.metrics.rows_visited == 2);
  CHECK(result.metrics.maneuver_space_m < test_config().exit_overshoot_m);
}

TEST_CASE("navigation: a gap longer than the camera's view is not a row end",
          "[navigation][speed]") {
  // 0.9 m without plants in the middle of row 0: the front window empties (its view is 0.8 m
  // long), the back camera still sees the row; at the planned halt the front camera sees the
  // plants after the gap again, so the robot follows on instead of shifting.
  const RunResult result = kinematic_run(2, 5.0, 1.0, [](KinematicWorldEdit& e) {
    auto& plants = e.world.truth.plants;
    plants.erase(std::remove_if(plants.begin(), plants.end(),
                                [](const GroundTruthPlant& p) {
                                  return p.row == 0 && p.x_m > 2.0 && p.x_m < 2.9;
                                }),
                 plants.end());
  });
  const std::string log = event_log(result);
  INFO(log);
  CHECK(log.find("it was a gap") != std::string::npos);
  CHECK(result.metrics.completed);
  CHECK(result.metrics.rows_visited == 2);
}

TEST_CASE("navigation: the next-row search counts progress along the row axis",
          "[navigation][speed]") {
  // After the shift the robot first brakes away from the next row: that travel is no
  // progress. Only travel towards the row, along its axis, counts against enter_max_distance_m.
  const CameraSetup front = camera(false), back = camera(true);
  NavigationConfig config = test_config();  // enter_max_distance_m 1
  config.headland_max_m = 50.0;
  ScriptedNav run(config, front, back);
  Navigation& nav = run.nav;
  run.exit_to_next_row();
  // 1.5 m still forward (away from the next row, which lies behind): no progress.
  for (int i = 0; i < 60; ++i) run.step({}, {}, 0.5);
  // 2 m backwards, towards it: 0.5 m beyond the shift point, still searching.
  for (int i = 0; i < 80; ++i) run.step({}, {}, -0.5);
  CHECK(nav.state() == NavState::kEnterRow);
  // 0.6 m more: beyond enter_max_distance_m, the search gives up.
  for (int i = 0; i < 24 && nav.state() != NavState::kDone; ++i) run.step({}, {}, -0.5);
  CHECK(nav.state() == NavState::kDone);
  CHECK(nav.done_cause() == Navigation::DoneCause::kFieldDone);
}

TEST_CASE(
    "navigation: exit_row ends within exit_overshoot_m plus the view, whatever passes "
    "for plants",
    "[navigation][row_end]") {
  // The deterministic form of the run loop's noise case: blobs that pass for plants now and
  // then behind the robot (2 frames in 12, just behind it on the row's line) keep moving the
  // dead-reckoned last plant along, so the planned halt past it never comes. The exit is
  // bounded by its own travel, exit_overshoot_m plus the view, then the empty windows decide;
  // before that bound an empty window is not the row end (it may be a gap).
  const CameraSetup front = camera(false), back = camera(true);
  NavigationConfig config = test_config();
  config.s_curve_headland = false;
  config.row_min_area_m2 = 0.0;  // the blobs pass for plants (no gap resume on them either)
  config.exit_overshoot_m = 1.2;
  ScriptedNav run(config, front, back);
  Navigation& nav = run.nav;
  for (int i = 0; i < 40; ++i) run.step({0.0}, {0.0}, 0.5);
  int tick = 0;
  for (; tick < 20 && nav.state() != NavState::kExitRow; ++tick) run.step({}, {0.0}, 0.5);
  REQUIRE(nav.state() == NavState::kExitRow);
  double near_x, far_x;  // the back camera's view along the row (as Navigation measures it)
  {
    Vec3 g;
    REQUIRE(pixel_to_ground(back, back.intrinsics.cx_px, back.intrinsics.height_px - 1.0, g));
    near_x = g.x;
    REQUIRE((pixel_to_ground(back, back.intrinsics.cx_px, 0.0, g) ||
             pixel_to_ground(back, back.intrinsics.cx_px, 0.3 * back.intrinsics.height_px, g)));
    far_x = g.x;
  }
  const double bound_m = config.exit_overshoot_m + std::abs(far_x - near_x);
  double exit_travel_m = 0.0;
  for (int i = 0; i < 400 && nav.state() == NavState::kExitRow; ++i) {
    // A blob on the row's line 0.2-0.4 m behind the robot: farther along than the last plant.
    const bool blob = i % 12 < 2;
    run.back_view_m = 0.4;
    run.step({}, blob ? std::vector<double>{0.0} : std::vector<double>{}, 0.5);
    exit_travel_m += 0.5 * run.dt_s;
  }
  INFO("exit_row travel " << exit_travel_m << " m, bound " << bound_m << " m");
  REQUIRE(nav.state() == NavState::kEnterRow);
  // Not before the bound (the empty windows of the first metres are not the end), and soon
  // after it: the next run of empty_frames_to_switch empty frames.
  CHECK(exit_travel_m >= bound_m - 0.5 * run.dt_s);  // the tick that entered exit_row
  CHECK(exit_travel_m <= bound_m + 12 * 0.5 * run.dt_s);
}

TEST_CASE("navigation: the shift comes at the planned halt past the last plant",
          "[navigation][speed]") {
  // Scripted: the back camera keeps seeing the row (its view is long); the dead-reckoned last
  // plant decides. At 1.0 m/s the stopping distance (0.1 s latency, 1 m/s² braking) is 0.6 m.
  const CameraSetup front = camera(false), back = camera(true);
  NavigationConfig config = test_config();
  config.forward_speed_mps = 1.0;
  config.headland_speed_mps = 1.0;
  config.exit_overshoot_m = 1.0;
  Navigation nav(config, front, back);
  const double dt = 0.05;
  int tick = 0;
  double shift_past_m = -1.0;
  for (; tick < 200 && !(nav.rows_followed() > 0 && nav.state() == NavState::kEnterRow); ++tick) {
    // Robot at x = tick·dt·1.0 m; the row ends at x = 3 m.
    const double x = tick * dt;
    const NavigationOutput o = nav.update(tick * dt, [&](CameraId id, Detections& out) {
      out.clear();
      // A plant every 0.1 m up to x = 3, seen where each camera looks.
      const CameraSetup& cam = id == CameraId::kFront ? front : back;
      for (double px = 0.0; px <= 3.0 + 1e-9; px += 0.1) {
        double u, v;
        if (project_robot_point(cam, Vec3{px - x, 0.0, 0.0}, u, v) && u >= 0 && u <= 639 &&
            v >= 0 && v <= 479) {
          const double px_per_m = lateral_shift_px(cam, 1.0, v);  // a 3 cm plant's area
          out.plants.push_back({u, v, M_PI * 0.03 * 0.03 * px_per_m * px_per_m});
        }
      }
      return true;
    });
    if (o.state == NavState::kEnterRow && nav.rows_followed() > 0) shift_past_m = x - 3.0;
    nav.on_command(VelocityCommand{1.0, 0.0}, dt);
  }
  REQUIRE(nav.state() == NavState::kEnterRow);
  // Shift at 1.0 - 0.6 = 0.4 m past the last plant (one tick of 5 cm resolution).
  CHECK(shift_past_m == Approx(0.4).margin(0.06));
}

TEST_CASE("navigation: the s_curve headland finishes the sideways move before the next row",
          "[navigation][speed]") {
  // Halting 0.9 m past the row end, the whole 0.5 m sideways move after the reversal (the
  // paper's path, curvature-limited) was unfinished when the robot reached the next row: it
  // followed its first decimetres off-centre and missed crops. The s_curve path makes half of
  // the move on the way out, so the same halt enters every row on its line.
  auto run = [](const std::string& path) {
    return kinematic_run(4, 4.0, 0.5, [&](KinematicWorldEdit& e) {
      e.scenario.navigation.set("headland_path", path);
      e.scenario.navigation.set("exit_overshoot_m", 0.9);
      // The paper's path is the controller entry (the geometric entry, the default, finishes
      // the move after this halt: its own test is "...bounds the S's heading").
      e.scenario.navigation.set("entry_steering", "controller");
      e.scenario.navigation.set("max_curvature_per_m", 1.5);
    });
  };
  const RunResult reverse = run("reverse");
  const RunResult s_curve = run("s_curve");
  INFO("reverse:\n" << event_log(reverse) << "\ns_curve:\n" << event_log(s_curve));
  int missed_reverse = 0;
  for (const auto& row : reverse.metrics.rows) missed_reverse += row.missed;
  CHECK(missed_reverse > 0);
  check_rows_entered_on_line(s_curve.metrics, 0.8);
}

TEST_CASE("navigation: the geometric entry after the reversal bounds the S's heading",
          "[navigation][speed]") {
  // Issue 12: with the paper's path (straight out, the whole 0.5 m sideways move after the
  // reversal) and a short halt the S needs a tighter curvature than 1.5/m. The controller
  // servoing on the shifted window is no S: allowed 2.5/m it turned the robot far across the
  // rows (57° on the small field, seed 1), and a fit of the next row's crops seen at that
  // angle took the window along. Steered geometrically (two arcs with a straight stretch at
  // the bounded heading between them) the same halt enters every row on its line.
  auto run = [](const std::string& entry) {
    return kinematic_run(4, 4.0, 0.5, [&](KinematicWorldEdit& e) {
      e.scenario.navigation.set("entry_steering", entry);
      e.scenario.navigation.set("exit_overshoot_m", 1.0);
      e.scenario.navigation.set("max_curvature_per_m", 2.5);
      e.scenario.navigation.set("entry_curvature_per_m", 2.0);
      e.scenario.navigation.set("entry_max_heading_deg", 40.0);
      e.scenario.navigation.set("entry_turn_lag_s", 0.4);
    });
  };
  // Largest heading against the rows (along ±x) outside follow_row.
  auto max_heading_deg = [](const RunResult& r) {
    double worst = 0.0;
    for (const TrajectorySample& s : r.record.samples)
      if (s.state != NavState::kFollowRow)
        worst = std::max(worst, std::asin(std::abs(std::sin(s.yaw_rad))) * 180.0 / M_PI);
    return worst;
  };
  const RunResult controller = run("controller");
  const RunResult geometric = run("geometric");
  INFO("controller: " << max_heading_deg(controller) << " deg\n"
                      << event_log(controller) << "\ngeometric: " << max_heading_deg(geometric)
                      << " deg\n"
                      << event_log(geometric));
  // On this exact kinematic field the controller turns to 44° (57° in the simulator), the S
  // stays within its 40° bound.
  CHECK(max_heading_deg(controller) > 42.0);
  CHECK(max_heading_deg(geometric) < 41.0);
  check_rows_entered_on_line(geometric.metrics, 1.0);
}

TEST_CASE("navigation: the geometric entry's S, slower and ramped (opt-in), turns more gently",
          "[navigation][speed][smooth]") {
  // Issue 12: the S after the reversal (0.5 m sideways within ~1 m of headland) goes on in
  // follow_row until the robot is on the line, and its yaw-rate ramps were most of the default
  // run's jerk while following: the law steps onto its arcs, the limiter ramps that at the
  // robot's 3 rad/s² (0.15 rad/s a tick), and near the line the law chattered a tick apart. Its
  // path is fixed by the headland, so dω/dt = v²·dκ/ds: driven slower (entry_speed_mps) and
  // ramped by itself (entry_yaw_accel_radps2) the S changes the yaw rate less per second and
  // still enters every row on its line. Both at 0 give the S as before.
  constexpr double kEntrySpeedMps = 0.3, kEntryYawAccelRadps2 = 0.8;  // the opt-in values
  auto run = [&](bool smooth) {
    return kinematic_run(4, 4.0, 0.5, [&](KinematicWorldEdit& e) {
      e.scenario.navigation.set("entry_speed_mps", smooth ? kEntrySpeedMps : 0.0);
      e.scenario.navigation.set("entry_yaw_accel_radps2", smooth ? kEntryYawAccelRadps2 : 0.0);
    });
  };
  const RunResult before = run(false);
  const RunResult slow = run(true);
  INFO("before: jerk " << before.metrics.omega_jerk_rms_radps2 << "\n"
                       << event_log(before) << "\nslow: jerk " << slow.metrics.omega_jerk_rms_radps2
                       << "\n"
                       << event_log(slow));
  // Off by default: the S as before.
  CHECK(test_config().entry_speed_mps == 0.0);
  CHECK(test_config().entry_yaw_accel_radps2 == 0.0);
  // Largest speed of the robot while the S steers it: enter_row after a row's reversal, once the
  // robot drives the new way (the first row is entered from the start, without an S).
  auto max_enter_speed = [](const RunResult& r) {
    double worst = 0.0, old_way = 0.0;
    for (const TrajectorySample& s : r.record.samples) {
      if (s.state == NavState::kExitRow) old_way = s.v_mps;
      if (s.state == NavState::kEnterRow && s.v_mps * old_way < 0.0)
        worst = std::max(worst, std::abs(s.v_mps));
    }
    return worst;
  };
  CHECK(max_enter_speed(before) > 0.45);
  CHECK(max_enter_speed(slow) < kEntrySpeedMps + 0.01);
  CHECK(slow.metrics.omega_jerk_rms_radps2 < 0.7 * before.metrics.omega_jerk_rms_radps2);
  // No step of the yaw rate beyond the S's ramp while following (the limiter's 0.15 rad/s a
  // tick before): the largest |Δω| a tick in follow_row.
  auto max_step = [](const RunResult& r) {
    double worst = 0.0;
    const auto& s = r.record.samples;
    for (size_t i = 1; i < s.size(); ++i)
      if (s[i].state == NavState::kFollowRow && s[i - 1].state == NavState::kFollowRow)
        worst = std::max(worst, std::abs(s[i].omega_radps - s[i - 1].omega_radps));
    return worst;
  };
  INFO("largest step a tick: before " << max_step(before) << ", slow " << max_step(slow));
  CHECK(max_step(before) > 0.12);
  CHECK(max_step(slow) < 0.1);
  // Every row entered on its line; the cost is accuracy (measured 0.39 -> 0.55 cm here, and
  // rows lost on the paper field's seeds 1 and 2 before the ψ_stop term): why it is opt-in.
  check_rows_entered_on_line(slow.metrics, 1.0);
}

namespace {

/// Blobs at ground points (x_R along the view, y_R) of camera `cam`, each with the pixel area of
/// `area_m2` of ground at its depth (the navigation's own area estimate).
Detections blobs_at(const CameraSetup& cam, const std::vector<std::pair<double, double>>& xy_m,
                    double area_m2) {
  Detections d;
  const double sign = cam.mount.faces_backward ? -1.0 : 1.0;
  for (const auto& [x, y] : xy_m) {
    double u, v;
    if (!project_robot_point(cam, Vec3{sign * x, y, 0.0}, u, v)) continue;
    if (u < 0 || u > 639 || v < 0 || v > 479) continue;
    const double px_per_m = lateral_shift_px(cam, 1.0, v);
    d.plants.push_back({u, v, area_m2 * px_per_m * px_per_m});
  }
  return d;
}

std::vector<std::pair<double, double>> row_points(double lateral_m) {
  std::vector<std::pair<double, double>> p;
  for (double x = 0.2; x <= 1.2; x += 0.1) p.push_back({x, lateral_m});
  return p;
}

}  // namespace

// worlds/stress/weeds_*.yaml: 40 weeds per m² kept windows beyond the field's last row "full"
// and the robot entered rows of weeds. Weeds are small and scattered; a row is crops on a line.
TEST_CASE("navigation: scattered weed-sized blobs are no row, crop-sized ones on a line are",
          "[navigation][weeds]") {
  const CameraSetup front = camera(false), back = camera(true);
  // Twelve weeds inside the window (|y| < 0.125 m), not on one line; or the same count of
  // weeds lined up on the window's centre line.
  std::vector<std::pair<double, double>> scattered;
  for (int i = 0; i < 12; ++i) scattered.push_back({0.25 + 0.08 * i, 0.11 * std::sin(2.3 * i)});
  auto states_for = [&](const Detections& d) {
    Navigation nav(test_config(), front, back);
    NavState last = NavState::kEnterRow;
    for (int tick = 0; tick < 10; ++tick) {
      last = nav.update(tick * 0.05,
                        [&](CameraId id, Detections& out) {
                          out = id == CameraId::kFront ? d : Detections{};
                          return true;
                        })
                 .state;
    }
    return last;
  };
  constexpr double kWeedM2 = 0.0003, kCropM2 = 0.003;
  CHECK(states_for(blobs_at(front, scattered, kWeedM2)) == NavState::kEnterRow);
  CHECK(states_for(blobs_at(front, row_points(0.0), kWeedM2)) == NavState::kEnterRow);
  CHECK(states_for(blobs_at(front, row_points(0.0), kCropM2)) == NavState::kFollowRow);
  // Off (row_min_area_m2 0): the weeds pass for a row, as before.
  NavigationConfig off = test_config();
  off.row_min_area_m2 = 0.0;
  Navigation nav(off, front, back);
  NavState last = NavState::kEnterRow;
  const Detections weeds = blobs_at(front, scattered, kWeedM2);
  for (int tick = 0; tick < 10; ++tick)
    last = nav.update(tick * 0.05,
                      [&](CameraId id, Detections& out) {
                        out = id == CameraId::kFront ? weeds : Detections{};
                        return true;
                      })
               .state;
  CHECK(last == NavState::kFollowRow);
}

// worlds/stress/weeds_uniform.yaml: a fit through weeds beside a few crops pulled the window
// (and the robot) 0.2 m off the row within a few frames.
TEST_CASE("navigation: one frame's fit moves a followed row's window by at most row_max_step_m",
          "[navigation][weeds]") {
  const CameraSetup front = camera(false), back = camera(true);
  NavigationConfig config = test_config();
  Navigation nav(config, front, back);
  double lateral_m = 0.0;
  auto tick = [&](int k) {
    return nav.update(k * 0.05, [&](CameraId id, Detections& out) {
      out = id == CameraId::kFront ? blobs_at(front, row_points(lateral_m), 0.003) : Detections{};
      return true;
    });
  };
  int k = 0;
  for (; k < 40; ++k) tick(k);  // 1 m of the row: past the entry, where steps are free
  REQUIRE(nav.state() == NavState::kFollowRow);
  CHECK(std::abs(nav.window().offset_m) < 0.005);
  lateral_m = 0.1;  // the "row" jumps 10 cm sideways in one frame
  const NavigationOutput out = tick(k++);
  CHECK(out.feature_from_window);
  CHECK(nav.window().offset_m == Approx(config.row_max_step_m).margin(0.003));
}

// worlds/stress/weeds_patchy.yaml (Husky, seed 0): a weed patch beside the row outweighed its
// crops frame after frame, and 0.05 of slope per frame (1 rad/s at 20 Hz) turned the window onto
// the patch within half a second. A row bends with the distance driven, not per frame.
TEST_CASE("navigation: a fit turns a followed row's window by at most row_max_turn_per_m per metre",
          "[navigation][weeds]") {
  const CameraSetup front = camera(false), back = camera(true);
  // The window after one frame in which the "row" (a line through a patch) turns by
  // `slope_jump` and moves `lateral_jump_m` aside, `into_row_m` into a followed row. With
  // `patch` the row's crops stay where they were and the jumped line is heavier blobs beside
  // them (the fit takes it); without, all of the row's crops jump.
  auto window_after = [&](double turn_per_m, double shift_per_m, double frame_s, double slope_jump,
                          double lateral_jump_m, double into_row_m = 2.0, bool patch = false) {
    NavigationConfig config = test_config();
    config.row_max_turn_per_m = turn_per_m;
    config.row_max_shift_per_m = shift_per_m;
    Navigation nav(config, front, back);
    double slope = 0.0, lateral_m = 0.0;
    int k = 0;
    bool jumped = false;
    auto tick = [&] {
      std::vector<std::pair<double, double>> xy;
      for (const auto& [x, y] : row_points(0.0)) xy.push_back({x, lateral_m + slope * x});
      return nav.update(k++ * frame_s, [&](CameraId id, Detections& out) {
        out.clear();
        if (id != CameraId::kFront) return true;
        out = blobs_at(front, patch && jumped ? row_points(0.0) : xy, 0.003);
        if (patch && jumped) {
          const Detections heavy = blobs_at(front, xy, 0.009);
          out.plants.insert(out.plants.end(), heavy.plants.begin(), heavy.plants.end());
        }
        return true;
      });
    };
    // At 0.5 m/s (no commands: the cruise speed), past the free entry.
    while (k * frame_s * config.forward_speed_mps < into_row_m - 1e-9) tick();
    REQUIRE(nav.state() == NavState::kFollowRow);
    REQUIRE(std::abs(nav.window().slope) < 0.005);
    REQUIRE(std::abs(nav.window().offset_m) < 0.005);
    slope = slope_jump;
    lateral_m = lateral_jump_m;
    jumped = true;
    const NavigationOutput out = tick();
    CHECK(out.feature_from_window);
    return nav.window();
  };
  const NavigationConfig defaults = test_config();
  const double v_mps = defaults.forward_speed_mps;
  // Off: the per-frame bounds (the fit turns by 0.08, its crops stay inside the window).
  CHECK(window_after(0.0, 0.0, 0.05, 0.08, 0.0).slope ==
        Approx(defaults.row_max_slope_step).margin(1e-6));
  CHECK(window_after(0.0, 0.0, 0.05, 0.0, 0.1).offset_m ==
        Approx(defaults.row_max_step_m).margin(0.003));
  // 0.4 per metre: 0.01 at 20 Hz, half of it at 40 Hz (the same turn per metre driven).
  CHECK(window_after(0.4, 0.0, 0.05, 0.08, 0.0).slope == Approx(0.4 * v_mps * 0.05).margin(1e-6));
  CHECK(window_after(0.4, 0.0, 0.025, 0.08, 0.0).slope == Approx(0.4 * v_mps * 0.025).margin(1e-6));
  // In the row's first 1.5 m (the entry may have left the window turned) per frame only.
  CHECK(window_after(0.4, 0.0, 0.05, 0.08, 0.0, 1.0).slope ==
        Approx(defaults.row_max_slope_step).margin(1e-6));
  // Sideways 0.1 m per metre: 2.5 mm at 20 Hz instead of row_max_step_m, a patch beside the
  // row's crops that outweighs them.
  CHECK(window_after(0.0, 0.1, 0.05, 0.0, 0.1, 2.0, true).offset_m ==
        Approx(0.1 * v_mps * 0.05).margin(0.001));
  CHECK(window_after(0.4, 0.0, 0.05, 0.08, 0.0, 2.0, true).slope ==
        Approx(0.4 * v_mps * 0.05).margin(1e-6));
  // The defaults (0.2 /m, 0.1 m/m) hold the window against the patch as well.
  CHECK(defaults.row_max_turn_per_m > 0.0);
  CHECK(defaults.row_max_shift_per_m > 0.0);
  CHECK(window_after(defaults.row_max_turn_per_m, defaults.row_max_shift_per_m, 0.05, 0.0, 0.1, 2.0,
                     true)
            .offset_m == Approx(defaults.row_max_shift_per_m * v_mps * 0.05).margin(0.001));
}

// faults_low_friction.yaml (tiny field): a wheel slipping on a low-friction patch turned the
// robot by 0.15 rad without a command, so the row left the dead-reckoned window line (no crop
// within fit_inlier_m of it for 1.5 s). Bounded per metre, the fits were clamped for 2 s, the
// row was left 0.1 m off and the next row found 1.5 s late (2 of 3 rows). When none of the
// window's crops is on its own line any more, the per-frame bounds alone hold.
TEST_CASE("navigation: the per-metre bounds hold only while the window line still holds the row",
          "[navigation][weeds][fault]") {
  const CameraSetup front = camera(false), back = camera(true);
  const NavigationConfig config = test_config();
  REQUIRE(config.row_max_shift_per_m > 0.0);
  REQUIRE(config.row_max_shift_per_m * config.forward_speed_mps * 0.05 < config.row_max_step_m);
  // The row's crops all 0.1 m beside the window after 2 m of the row (the robot slipped
  // sideways): followed by row_max_step_m at once, not 2.5 mm.
  auto offset_after_jump = [&](double lateral_jump_m) {
    Navigation nav(config, front, back);
    double lateral_m = 0.0;
    int k = 0;
    auto tick = [&] {
      return nav.update(k++ * 0.05, [&](CameraId id, Detections& out) {
        out = id == CameraId::kFront ? blobs_at(front, row_points(lateral_m), 0.003) : Detections{};
        return true;
      });
    };
    while (k * 0.05 * config.forward_speed_mps < 2.0 - 1e-9) tick();
    REQUIRE(nav.state() == NavState::kFollowRow);
    REQUIRE(std::abs(nav.window().offset_m) < 0.005);
    lateral_m = lateral_jump_m;
    const NavigationOutput out = tick();
    CHECK(out.feature_from_window);
    return nav.window().offset_m;
  };
  CHECK(offset_after_jump(0.1) == Approx(config.row_max_step_m).margin(0.003));
  // 4 cm: the crops are still within fit_inlier_m of the window line, the row is still there
  // and the per-metre bound holds.
  CHECK(offset_after_jump(0.04) ==
        Approx(config.row_max_shift_per_m * config.forward_speed_mps * 0.05).margin(0.001));
}

TEST_CASE("navigation: a frame 150 ms old is moved by the commands sent since it was taken",
          "[navigation][latency]") {
  // The s_curve headland steers on the window line: with 150 ms of image latency and the robot
  // turning at 0.4 rad/s, a window placed where the old frame saw the row was 0.06 rad and
  // ~2 cm off the row, and the S missed its line (tiny field, latency + drops: 2 of 3 rows).
  // Row: the world line y = 0; the robot starts 5 cm right of it and turns left.
  const CameraSetup front = camera(false), back = camera(true);
  const double dt = 0.05, latency_s = 0.15, v_mps = 0.5, omega_radps = 0.4;
  auto run = [&](bool stamped, double& slope_error, double& offset_error_m) {
    Navigation nav(test_config(), front, back);
    struct Pose {
      double x, y, yaw;
    };
    std::vector<Pose> poses{{0.0, -0.05, 0.0}};  // poses[k]: at t = k·dt
    const int frame_lag = static_cast<int>(std::lround(latency_s / dt));
    slope_error = offset_error_m = 0.0;
    for (int k = 0; k < 30; ++k) {
      const Pose seen = poses[std::max(0, k - frame_lag)];
      nav.update(k * dt, [&](CameraId id, Detections& out) {
        out.clear();
        const CameraSetup& cam = id == CameraId::kFront ? front : back;
        for (double xw = -2.0; xw <= 4.0; xw += 0.1) {
          // The plant in the robot frame of the pose the frame was taken at.
          const double c = std::cos(seen.yaw), s = std::sin(seen.yaw);
          const double xr = c * (xw - seen.x) + s * (0.0 - seen.y);
          const double yr = -s * (xw - seen.x) + c * (0.0 - seen.y);
          double u, v;
          if (project_robot_point(cam, Vec3{xr, yr, 0.0}, u, v) && u >= 0 && u <= 639 && v >= 0 &&
              v <= 479) {
            // A crop's pixel area at its depth (0.003 m², above row_min_area_m2 in pairs).
            const double px_per_m = lateral_shift_px(cam, 1.0, v);
            out.plants.push_back({u, v, 0.003 * px_per_m * px_per_m});
          }
        }
        if (stamped) out.stamp_s = std::max(0, k - frame_lag) * dt;
        return true;
      });
      const Pose now = poses.back();
      // Once the first frames have been moved by commands (the history covers the latency).
      if (k > frame_lag + 3) {
        slope_error = std::max(slope_error, std::abs(nav.window().slope + std::tan(now.yaw)));
        offset_error_m =
            std::max(offset_error_m, std::abs(nav.window().offset_m + now.y / std::cos(now.yaw)));
      }
      nav.on_command(VelocityCommand{v_mps, omega_radps}, dt, k * dt);
      const double dyaw = omega_radps * dt;
      poses.push_back({now.x + v_mps * dt * std::cos(now.yaw + 0.5 * dyaw),
                       now.y + v_mps * dt * std::sin(now.yaw + 0.5 * dyaw), now.yaw + dyaw});
    }
  };
  double slope_stamped, offset_stamped, slope_unstamped, offset_unstamped;
  run(true, slope_stamped, offset_stamped);
  run(false, slope_unstamped, offset_unstamped);
  INFO("stamped: slope " << slope_stamped << ", offset " << offset_stamped
                         << " m; unstamped: slope " << slope_unstamped << ", offset "
                         << offset_unstamped << " m");
  CHECK(slope_unstamped > 0.04);  // the old frame's view: ω·latency = 0.06 rad
  CHECK(slope_stamped < 0.01);
  CHECK(offset_stamped < 0.005);
  CHECK(offset_stamped < 0.5 * offset_unstamped);
}

TEST_CASE(
    "navigation: s_curve places the shifted window beside the row left, as the camera sees it",
    "[navigation][s_curve]") {
  // On low-friction patches the wheels slip: dead reckoning of the commands put the shifted
  // window onto the row just left and the robot followed that row again (tiny field, 2 of 3
  // rows). The camera still sees the row left after the shift: the window goes one spacing
  // beside it.
  const CameraSetup front = camera(false), back = camera(true);
  NavigationConfig config = test_config();
  config.s_curve_headland = true;
  config.headland_max_m = 50.0;
  ScriptedNav run(config, front, back);
  Navigation& nav = run.nav;
  run.exit_to_next_row();
  CHECK(nav.window().offset_m == Approx(0.5).margin(0.01));  // dead reckoning alone
  // The robot slipped 8 cm towards the next row: the back camera sees the row left at -0.08.
  run.step({}, {-0.08}, -0.5);
  CHECK(nav.window().offset_m == Approx(0.42).margin(0.01));
  CHECK(nav.window().slope == Approx(0.0).margin(0.01));
}

TEST_CASE("navigation: the reverse path's geometric entry keeps the dead-reckoned window",
          "[navigation][speed]") {
  // The s_curve's placement beside the row left is not used there: turned 40-46° across the
  // rows, the crops one spacing back from the window were the next rows' (gap_runs.yaml seed 2,
  // Husky, whose row 3 starts with a gap): the window turned 0.45 rad, the robot crossed row 3
  // and followed row 4 as row 3 (2 of 4 rows). The same scripted exit as the s_curve test above.
  const CameraSetup front = camera(false), back = camera(true);
  NavigationConfig config = test_config();
  REQUIRE_FALSE(config.s_curve_headland);
  config.geometric_entry = true;
  config.exit_overshoot_m = 1.0;
  config.max_curvature_per_m = 2.5;
  config.headland_max_m = 50.0;
  ScriptedNav run(config, front, back);
  Navigation& nav = run.nav;
  run.exit_to_next_row();
  CHECK(nav.window().offset_m == Approx(0.5).margin(0.01));
  run.step({}, {-0.08}, -0.5);  // crops one spacing back: not taken for the row left
  CHECK(nav.window().offset_m == Approx(0.5).margin(0.01));
  CHECK(nav.window().slope == Approx(0.0).margin(0.01));
}

TEST_CASE("navigation: the geometric entry moves a short window onto the row beside it",
          "[navigation][fault]") {
  // Wheel slip on a low-friction patch and a spacing wider than the 0.5 m shift left the
  // dead-reckoned window 0.25 m short of the next row, the row in view beside it: the S ended on
  // the window's line and the row was found only then, reached 1 m into it (tiny field,
  // faults_low_friction.yaml, 320x240: 2 of 3 rows). The controller entry keeps the paper's
  // window (its servo on the window finds the row as before).
  for (const bool geometric : {false, true}) {
    // A wide lens, so the standing robot's back camera sees 0.75 m to the side.
    CameraSetup front = camera(false), back = camera(true);
    front.intrinsics = back.intrinsics = CameraIntrinsics::from_hfov(640, 480, 120.0 * kDeg);
    NavigationConfig config = test_config();
    config.geometric_entry = geometric;
    config.exit_overshoot_m = 1.0;
    config.max_curvature_per_m = 2.5;
    config.headland_max_m = 50.0;
    ScriptedNav run(config, front, back, 3.0);
    Navigation& nav = run.nav;
    run.exit_to_next_row();
    REQUIRE(nav.window().offset_m == Approx(0.5).margin(0.01));
    // Driving the new way (backward), the back camera sees the next row 0.75 m to the left.
    run.step({}, {0.75}, -0.5);
    INFO("geometric " << geometric);
    CHECK(nav.window().offset_m == Approx(geometric ? 0.75 : 0.5).margin(0.02));
  }
}

namespace {

/// Replaces the kinematic world's rows by arcs of radius_m (row r translated by r·0.5 m in y,
/// as the simulator's arc field), a plant every 0.15 m along x, and starts the robot on row 0.
void bend_rows(test::KinematicWorld& world, double length_m, double radius_m) {
  const double half = 0.5 * length_m;
  auto offset = [&](double x) {
    return std::sqrt(radius_m * radius_m - half * half) -
           std::sqrt(radius_m * radius_m - (x - half) * (x - half));
  };
  const int rows = static_cast<int>(world.truth.rows.size());
  world.truth.rows.clear();
  world.truth.plants.clear();
  for (int r = 0; r < rows; ++r) {
    GroundTruthRow row;
    for (double x = 0.0; x <= length_m + 1e-9; x += 0.15) {
      row.x_m.push_back(x);
      row.y_m.push_back(offset(x) + 0.5 * r);
      world.truth.plants.push_back({x, offset(x) + 0.5 * r, 0.03, r});
    }
    world.truth.rows.push_back(row);
  }
  const double start_slope = (offset(1e-3) - offset(0.0)) / 1e-3;
  world.start = Pose2{-0.6, 0.03 - 0.6 * start_slope, std::atan(start_slope)};
}

}  // namespace

TEST_CASE("navigation: missing plants at the row end are the row end, not a lost row",
          "[navigation][row_end]") {
  // 40 % missing plants (worlds/stress/missing_plants.yaml, Husky): at the end of a row the
  // other camera's window held fewer than the 2 crops a fit needs, so the scheme stopped
  // "lost the row" with 3 rows to go. The last plant had left the view through its near edge:
  // the robot drove past it, which is a row end (or a gap), not a lost row.
  const RunResult result = kinematic_run(2, 4.0, 0.5, [](KinematicWorldEdit& e) {
    auto& plants = e.world.truth.plants;
    // Row 0 thins out to a plant every 0.9 m over its last 1.6 m: no camera sees two of them.
    plants.erase(std::remove_if(plants.begin(), plants.end(),
                                [](const GroundTruthPlant& p) {
                                  const long i = std::lround(p.x_m / 0.15);
                                  return p.row == 0 && p.x_m > 2.4 && i % 6 != 0;
                                }),
                 plants.end());
    // Plants big enough to count one by one (row_min_area_m2): what the windows lack is
    // the second crop for a fit, not evidence.
    for (GroundTruthPlant& p : plants)
      if (p.row == 0 && p.x_m > 2.4) p.radius_m = 0.045;
  });
  const std::string log = event_log(result);
  INFO(log);
  CHECK(log.find("both windows empty") != std::string::npos);
  CHECK(result.stop.code == StopCode::kFieldDone);
  CHECK(result.metrics.completed);
  CHECK(result.metrics.rows_visited == 2);
}

TEST_CASE("navigation: a window emptied mid-view is still a lost row", "[navigation][row_end]") {
  // The row-end rule above must not turn a row that vanishes from the middle of the view
  // (black frames, the robot swerving off) into a row end: with plants ahead and none seen,
  // the scheme stops "lost the row".
  const RunResult result = kinematic_run(2, 6.0, 0.5, [](KinematicWorldEdit& e) {
    e.world.on_step = [w = &e.world](double t_s) {
      if (t_s > 6.0) w->truth.plants.clear();  // the detector sees nothing from 6 s on
    };
  });
  INFO(event_log(result));
  CHECK(result.stop.code == StopCode::kRowLost);
}

TEST_CASE("navigation: rows on a 10 m arc, every row and a clean finish", "[navigation][row_end]") {
  // worlds/stress/arc.yaml: at the end of the second row the other camera's straight window
  // missed the bending row ("lost the row", 2 of 4 rows). Now both windows empty with the
  // last plant gone through the near edge of the view is a row end (drove_past_row_end). Still
  // open in the simulator (self-built robot): after the last row the straight shifted window
  // can meet the bending last row 2-3 m on and take it for a new one.
  const RunResult result =
      kinematic_run(3, 6.0, 0.5, [](KinematicWorldEdit& e) { bend_rows(e.world, 6.0, 10.0); });
  INFO(event_log(result));
  CHECK(result.stop.code == StopCode::kFieldDone);
  CHECK(result.metrics.completed);
  CHECK(result.metrics.rows_visited == 3);
  CHECK(result.metrics.mean_dist_cm < 1.5);
  // Two row changes, no row found beyond the last one.
  CHECK(result.metrics.maneuvers_m.size() == 2);
}

TEST_CASE("navigation: after the last row on an arc the row just driven is not entered again",
          "[navigation][row_end]") {
  // Issue 12 (worlds/stress/arc.yaml, self-built robot, 10 m radius): past the last row the
  // window, shifted one spacing along the exit's tangent, is straight; driving back it crossed
  // the bending row just driven in its middle, "row 4 found", and so on until the time limit.
  // The rows here are 8 m arcs of 10 m radius as there: the shifted window meets the last row
  // ~3 m back. Crops on the path of the row driven last are not a new row: the search ends.
  const RunResult result = kinematic_run(3, 8.0, 0.5, [](KinematicWorldEdit& e) {
    bend_rows(e.world, 8.0, 10.0);
    e.scenario.navigation.set("enter_max_distance_m", 8.0);
    e.scenario.navigation.set("headland_max_m", 10.0);
  });
  INFO(event_log(result));
  int rows_found = 0;
  for (const auto& ev : result.record.events)
    if (ev.from == NavState::kEnterRow && ev.to == NavState::kFollowRow) ++rows_found;
  CHECK(result.stop.code == StopCode::kFieldDone);
  CHECK(result.metrics.rows_visited == 3);
  CHECK(rows_found == 3);  // every row once: none entered again after the last one
  CHECK(result.metrics.maneuvers_m.size() == 2);
}

namespace {

/// Scripted row with a 1.1 m gap (plants every 0.1 m up to x = 2 m, again from 3.1 m), the
/// robot driving along it at 0.5 m/s from x = 0. In exit_row the back camera sees the plants
/// before the gap drifting to `back_drift_m` beside the robot (the window follows them); at
/// the halt the front camera sees `after_gap` (robot-frame detections). Returns the
/// navigation after the exit_row decision (reverse headland).
Navigation exit_past_gap(double back_drift_m,
                         const std::function<Detections(double robot_x_m)>& after_gap) {
  const CameraSetup front_cam = camera(false), back_cam = camera(true);
  // The reverse headland: it keeps to the row's line up to the halt, where the drifted window
  // and the row-like search matter (s_curve leaves the line before the last plant).
  NavigationConfig config = test_config();
  config.s_curve_headland = false;
  config.exit_overshoot_m = 1.2;
  Navigation nav(config, front_cam, back_cam);
  const double dt = 0.05;
  int exit_ticks = 0;
  for (int tick = 0; tick < 300; ++tick) {
    if (nav.state() == NavState::kExitRow) ++exit_ticks;
    if (exit_ticks > 0 && nav.state() != NavState::kExitRow) break;
    const double robot_x_m = 0.5 * dt * tick;
    const double drift_m = std::min(back_drift_m, 0.01 * exit_ticks);
    nav.update(tick * dt, [&](CameraId id, Detections& out) {
      const CameraSetup& cam = id == CameraId::kFront ? front_cam : back_cam;
      out.clear();
      if (id == CameraId::kFront && exit_ticks > 0) {
        out = after_gap(robot_x_m);
        return true;
      }
      const double lateral_m = id == CameraId::kBack ? drift_m : 0.0;
      for (double px = 0.0; px <= 2.0 + 1e-9; px += 0.1) {
        double u, v;
        if (project_robot_point(cam, Vec3{px - robot_x_m, lateral_m, 0.0}, u, v) && u >= 0 &&
            u <= 639 && v >= 0 && v <= 479) {
          const double px_per_m = lateral_shift_px(cam, 1.0, v);  // a 3 cm plant's area
          out.plants.push_back({u, v, M_PI * 0.03 * 0.03 * px_per_m * px_per_m});
        }
      }
      return true;
    });
    nav.on_command(VelocityCommand{0.5, 0.0}, dt);
  }
  return nav;
}

/// The row after the gap (x >= 3.1 m) as the front camera sees it from robot_x_m.
Detections row_after_gap(double robot_x_m) {
  const CameraSetup cam = camera(false);
  Detections d;
  for (double px = 3.1; px <= 6.0 + 1e-9; px += 0.1) {
    double u, v;
    if (project_robot_point(cam, Vec3{px - robot_x_m, 0.0, 0.0}, u, v) && u >= 0 && u <= 639 &&
        v >= 0 && v <= 479) {
      const double px_per_m = lateral_shift_px(cam, 1.0, v);
      d.plants.push_back({u, v, M_PI * 0.03 * 0.03 * px_per_m * px_per_m});
    }
  }
  return d;
}

}  // namespace

TEST_CASE("navigation: after a gap the row is found beside a drifted window",
          "[navigation][row_end]") {
  // gap_runs.yaml (Husky, seed 0): in exit_row the window was fitted on the last plants at the
  // far edge of the back camera's view and came out 0.1-0.15 m beside the row where the front
  // camera looks. At the halt the front camera saw the plants after a 0.9 m gap, all outside
  // the window: taken for the row end, the shifted window drifted onto the row after next
  // (2 of 4 rows). Here the window follows the back camera's row to 0.17 m beside the row the
  // front camera sees after the gap.
  Navigation nav = exit_past_gap(0.17, row_after_gap);
  std::string log;
  for (const auto& e : nav.events()) log += format_event(e) + "\n";
  INFO(log);
  CHECK(log.find("it was a gap") != std::string::npos);
  CHECK(nav.state() == NavState::kFollowRow);
  CHECK(nav.camera() == CameraId::kFront);
  // The window is back on the row the front camera sees.
  CHECK(std::abs(nav.window().offset_m) < 0.03);
  CHECK(std::abs(nav.window().slope) < 0.05);
}

TEST_CASE("navigation: weed-sized blobs beside a drifted window after the row end are no row",
          "[navigation][row_end]") {
  // The same drifted window at a real row end: the search beside the window must not take a
  // line of weed-sized blobs (1.5 cm, eight of them where the row would go on) for the row.
  Navigation nav = exit_past_gap(0.17, [](double) {
    const CameraSetup cam = camera(false);
    Detections d;
    for (double x = 0.3; x <= 1.0 + 1e-9; x += 0.1) {
      double u, v;
      if (!project_robot_point(cam, Vec3{x, 0.0, 0.0}, u, v)) continue;
      if (u < 0 || u > 639 || v < 0 || v > 479) continue;
      const double px_per_m = lateral_shift_px(cam, 1.0, v);
      d.plants.push_back({u, v, M_PI * 0.015 * 0.015 * px_per_m * px_per_m});
    }
    return d;
  });
  std::string log;
  for (const auto& e : nav.events()) log += format_event(e) + "\n";
  INFO(log);
  CHECK(log.find("it was a gap") == std::string::npos);
  CHECK(nav.state() == NavState::kEnterRow);
}

TEST_CASE("navigation: a gap before a row's short last stretch is not its end",
          "[navigation][row_end]") {
  // gap_runs.yaml (Husky, seed 1): a 0.9 m gap, then the row's last 0.5 m. The camera we left
  // was asked only at the halt, 1 m past the last plant before the gap, when it looked beyond
  // the last stretch: taken for the row end, the shift came 1.2 m early and the next row was
  // entered 1.2 m into it (its first plants missed). Now that camera is asked on every frame
  // on the way out, for a row-like line of crops.
  const RunResult result = kinematic_run(2, 4.0, 0.5, [](KinematicWorldEdit& e) {
    auto& plants = e.world.truth.plants;
    plants.erase(std::remove_if(plants.begin(), plants.end(),
                                [](const GroundTruthPlant& p) {
                                  return p.row == 0 &&
                                         ((p.x_m > 2.0 && p.x_m < 2.9) || p.x_m > 3.5);
                                }),
                 plants.end());
    // The last stretch: four plants of 4 cm (the sim's crops; the test field's are 3 cm).
    for (GroundTruthPlant& p : plants)
      if (p.row == 0 && p.x_m > 2.9) p.radius_m = 0.04;
  });
  const std::string log = event_log(result);
  INFO(log);
  CHECK(log.find("it was a gap") != std::string::npos);
  CHECK(result.stop.code == StopCode::kFieldDone);
  CHECK(result.metrics.completed);
  CHECK(result.metrics.rows_visited == 2);
  REQUIRE(result.metrics.rows.size() == 2);
  // Before: 12 missed. The next row goes on 0.5 m past this row's last plant, and the halt
  // 1 m past that plant reaches it with the sideways move unfinished: its last 2 are missed.
  CHECK(result.metrics.rows[1].missed <= 2);
}

namespace {

/// Row 0 of a 2-row kinematic field with plants removed where `removed(x_m)` says, the rest of
/// row 0 4 cm plants (the sim's crops); `max_gap_m` set on the navigation.
RunResult gap_run(double length_m, const std::function<bool(double x_m)>& removed,
                  double max_gap_m) {
  return kinematic_run(2, length_m, 0.5, [&](KinematicWorldEdit& e) {
    auto& plants = e.world.truth.plants;
    plants.erase(
        std::remove_if(plants.begin(), plants.end(),
                       [&](const GroundTruthPlant& p) { return p.row == 0 && removed(p.x_m); }),
        plants.end());
    for (GroundTruthPlant& p : plants)
      if (p.row == 0) p.radius_m = 0.04;
    e.scenario.navigation.set("max_gap_m", max_gap_m);
  });
}

/// Both rows of gap_run's field driven, row 0 (with its gaps) without a missed plant.
void check_gap_bridged(const RunResult& result) {
  INFO(event_log(result));
  CHECK(result.stop.code == StopCode::kFieldDone);
  CHECK(result.metrics.rows_visited == 2);
  REQUIRE(result.metrics.rows.size() == 2);
  CHECK(result.metrics.rows[0].missed == 0);
  CHECK(result.metrics.rows[1].missed <= 1);
}

/// The same field with max_gap_m 0: the old failure, the row ends before a gap.
void check_gap_not_bridged(const RunResult& before) {
  INFO(event_log(before));
  REQUIRE(before.metrics.rows.size() == 2);
  CHECK(before.metrics.rows[0].missed + before.metrics.rows[1].missed >= 2);
}

}  // namespace

TEST_CASE("navigation: one or two plants after a gap at the row end are the row",
          "[navigation][row_end][gap]") {
  // gap_runs.yaml (Husky, seed 0, row 1): a ~1 m gap, then the row's last two plants. The
  // camera we left never held three crops of them at once, so the last plant before the gap
  // was taken for the row end: the shift came 1 m early, those two plants were missed and the
  // next row was entered diagonally. Now the plants on the row's line past the gap, remembered
  // across frames, move the row end.
  const auto removed = [](double x_m) { return (x_m > 2.75 && x_m < 3.7) || x_m > 3.95; };
  const RunResult result = gap_run(4.0, removed, 1.2);
  check_gap_bridged(result);
  INFO(event_log(result));
  // The halt is planned past the real last plant (x 3.9 m), not past the one before the gap.
  double turn_x_m = -1e9;
  for (const TrajectorySample& s : result.record.samples)
    if (s.state == NavState::kExitRow) turn_x_m = std::max(turn_x_m, s.x_m);
  CHECK(turn_x_m > 3.9 + 0.8);
  // Without it (max_gap_m 0) the old behaviour: the row ends before the gap.
  check_gap_not_bridged(gap_run(4.0, removed, 0.0));
}

TEST_CASE("navigation: one plant between two ~1 m gaps does not end the row",
          "[navigation][row_end][gap]") {
  // gap_runs.yaml (Husky, seed 1, row 4): a plant or two between two ~1 m gaps was too little
  // for the search in the camera we left: the shift came 2 m early. The plant between the gaps
  // moves the row end, and the row after the second gap is then seen in time.
  const auto removed = [](double x_m) {
    return (x_m > 1.55 && x_m < 2.5) || (x_m > 2.6 && x_m < 3.55);
  };
  check_gap_bridged(gap_run(5.0, removed, 1.2));
  check_gap_not_bridged(gap_run(5.0, removed, 0.0));
}

TEST_CASE("navigation: a row lost past a gap at its start is found beside the window",
          "[navigation][row_end][gap]") {
  // gap_runs.yaml (s_shape, seed 0, Husky): a row began with a few plants and a ~1 m gap. It
  // was lost within 1.5 m of its start (the camera behind saw one plant) and entered again, but
  // the window, dead-reckoned straight from those few plants, lay 0.12 m beside the bending
  // row after the gap, and the search ran out with the row in view (1 of 4 rows). Here row 1
  // (driven backward from x 5 m) starts with three plants, then a 1 m gap, and goes on 0.15 m
  // to the side (where the bend took it; row 2 with it, one spacing beyond).
  const auto field = [](double max_gap_m) {
    return kinematic_run(3, 5.0, 0.5, [max_gap_m](KinematicWorldEdit& e) {
      auto& plants = e.world.truth.plants;
      plants.erase(std::remove_if(plants.begin(), plants.end(),
                                  [](const GroundTruthPlant& p) {
                                    return p.row == 1 && p.x_m > 3.6 && p.x_m < 4.65;
                                  }),
                   plants.end());
      for (GroundTruthPlant& p : plants) {
        p.radius_m = 0.04;
        if ((p.row == 1 && p.x_m < 3.6) || p.row == 2) p.y_m += 0.15;
      }
      e.scenario.navigation.set("max_gap_m", max_gap_m);
      // The controller entry (the former default), on which the search was made: the geometric
      // entry, the default now, moves an empty window onto the row beside it and finds this row
      // without gap bridging too (max_gap_m 0 missed no crop), so the check below could not fail.
      e.scenario.navigation.set("entry_steering", "controller");
      e.scenario.navigation.set("exit_overshoot_m", 1.2);
      e.scenario.navigation.set("max_curvature_per_m", 1.5);
    });
  };
  const RunResult result = field(1.0);
  const std::string log = event_log(result);
  INFO(log);
  CHECK(log.find("entering again") != std::string::npos);  // the case: lost past its start
  CHECK(result.stop.code == StopCode::kFieldDone);
  REQUIRE(result.metrics.rows.size() == 3);
  CHECK(result.metrics.rows[1].missed <= 3);
  CHECK(result.metrics.rows_visited == 3);
  // Without gap bridging (max_gap_m 0) the search gives up on the row.
  const RunResult off = field(0.0);
  INFO(event_log(off));
  REQUIRE(off.metrics.rows.size() == 3);
  CHECK(off.metrics.rows[1].missed > 3);
}
