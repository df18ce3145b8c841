// The simulator's fault models on their own: which frames are delivered when (latency, drop
// statistics, freezes, blackouts, a dead camera), command latency and the friction patches.
#include <catch2/catch.hpp>
#include <cmath>

#include "cropnav/simulator/field.hpp"
#include "cropnav/simulator/sensor_faults.hpp"

using namespace cropnav;
using namespace cropnav::sim;

namespace {

constexpr double kDtS = 0.05;  // 20 Hz: one exposure per backend step

/// Exposures at 0, dt, 2 dt, ... up to t_s with the pose x = t (to tell them apart).
void expose_until(FrameDelivery& d, long& next, double t_s) {
  for (; next * kDtS <= t_s + 1e-9; ++next) {
    double T[16] = {1, 0, 0, next * kDtS, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    d.expose(next, next * kDtS, T);
  }
}

}  // namespace

TEST_CASE("sensor faults: no fault configured leaves the delivery off", "[faults]") {
  const FrameDelivery d(FaultsConfig{}, 1);
  CHECK_FALSE(d.active());
  FaultsConfig c;
  c.command_latency_s = 0.1;  // an actuator fault: frames are still delivered at once
  CHECK_FALSE(FrameDelivery(c, 1).active());
}

TEST_CASE("sensor faults: latency delivers each frame latency_s after its exposure", "[faults]") {
  FaultsConfig c;
  c.frame_latency_s = 0.15;
  FrameDelivery d(c, 3);
  REQUIRE(d.active());
  long next = 0;
  expose_until(d, next, 0.1);
  CHECK(d.deliver(0, 0.1).kind == FrameDelivery::Kind::kNone);  // nothing old enough yet
  for (double t_s = 0.15; t_s < 5.0; t_s += kDtS) {
    expose_until(d, next, t_s);
    const FrameDelivery::Delivery f = d.deliver(0, t_s);
    REQUIRE(f.kind == FrameDelivery::Kind::kImage);
    CHECK(t_s - f.stamp_s == Approx(0.15).margin(1e-6));
    CHECK(f.T_world_robot[3] == Approx(f.stamp_s));  // the pose of the exposure
  }
}

TEST_CASE("sensor faults: drops are seeded, at the configured rate, per camera", "[faults]") {
  FaultsConfig c;
  c.frame_drop_probability = 0.2;
  const FrameDelivery a(c, 42), b(c, 42), other(c, 43);
  const int n = 20000;
  int dropped = 0, same = 0, differs = 0, both = 0, front = 0;
  for (long i = 0; i < n; ++i) {
    dropped += a.dropped(0, i);
    same += a.dropped(0, i) == b.dropped(0, i);
    differs += a.dropped(0, i) != other.dropped(0, i);
    front += a.dropped(0, i);
    both += a.dropped(0, i) && a.dropped(1, i);
  }
  CHECK(dropped / double(n) == Approx(0.2).margin(0.01));
  CHECK(same == n);                                         // same seed, same frames
  CHECK(differs / double(n) == Approx(0.32).margin(0.02));  // 2 p (1 - p): independent
  CHECK(both / double(front) == Approx(0.2).margin(0.02));  // the cameras independent
  CHECK_FALSE(FrameDelivery(FaultsConfig{}, 42).dropped(0, 5));
}

TEST_CASE("sensor faults: a dropped frame leaves the previous one as the newest", "[faults]") {
  FaultsConfig c;
  c.frame_drop_probability = 0.2;
  c.frame_latency_s = 0.1;
  FrameDelivery d(c, 9);
  long next = 0;
  double last_stamp_s = -1.0;
  int repeats = 0, deliveries = 0;
  for (double t_s = 0.2; t_s < 200.0; t_s += kDtS) {
    expose_until(d, next, t_s);
    const FrameDelivery::Delivery f = d.deliver(1, t_s);
    REQUIRE(f.kind == FrameDelivery::Kind::kImage);
    CHECK(f.stamp_s >= last_stamp_s);  // never an older frame after a newer one
    CHECK(t_s - f.stamp_s >= 0.1 - 1e-9);
    CHECK_FALSE(d.dropped(1, f.exposure));
    repeats += f.stamp_s == last_stamp_s;
    ++deliveries;
    last_stamp_s = f.stamp_s;
  }
  CHECK(repeats / double(deliveries) == Approx(0.2).margin(0.02));
}

TEST_CASE("sensor faults: a frozen camera hands out one frame, then recovers", "[faults]") {
  FaultsConfig c;
  c.freeze_from_s = 2.0;
  c.freeze_duration_s = 1.0;
  c.cameras = FaultsConfig::Cameras::kFront;
  FrameDelivery d(c, 1);
  long next = 0;
  for (int i = 0; i < 80; ++i) {
    const double t_s = i * kDtS;
    expose_until(d, next, t_s);
    const FrameDelivery::Delivery f = d.deliver(0, t_s);
    REQUIRE(f.kind == FrameDelivery::Kind::kImage);
    if (i >= 40 && i < 60) {
      CHECK(f.stamp_s == Approx(2.0));
    } else {
      CHECK(f.stamp_s == Approx(t_s));
    }
    CHECK(d.deliver(1, t_s).stamp_s == Approx(t_s));  // the back camera is not affected
  }
}

TEST_CASE("sensor faults: a blackout gives no frames or black ones, for its duration", "[faults]") {
  for (const auto mode : {FaultsConfig::Blackout::kNone, FaultsConfig::Blackout::kBlack}) {
    FaultsConfig c;
    c.blackout_from_s = 1.0;
    c.blackout_duration_s = 0.5;
    c.blackout = mode;
    FrameDelivery d(c, 1);
    long next = 0;
    for (int i = 0; i < 60; ++i) {
      const double t_s = i * kDtS;
      expose_until(d, next, t_s);
      const FrameDelivery::Delivery f = d.deliver(0, t_s);
      const bool dark = i >= 20 && i < 30;
      if (!dark) {
        CHECK(f.kind == FrameDelivery::Kind::kImage);
      } else if (mode == FaultsConfig::Blackout::kNone) {
        CHECK(f.kind == FrameDelivery::Kind::kNone);
      } else {
        CHECK(f.kind == FrameDelivery::Kind::kBlack);
        CHECK(f.stamp_s == Approx(t_s));
      }
    }
  }
}

TEST_CASE("sensor faults: a dead camera never delivers, the other one does", "[faults]") {
  FaultsConfig c;
  c.camera_dead = true;
  c.cameras = FaultsConfig::Cameras::kBack;
  FrameDelivery d(c, 1);
  long next = 0;
  for (double t_s = 0.0; t_s < 2.0; t_s += kDtS) {
    expose_until(d, next, t_s);
    CHECK(d.deliver(1, t_s).kind == FrameDelivery::Kind::kNone);
    CHECK(d.deliver(0, t_s).kind == FrameDelivery::Kind::kImage);
  }
}

TEST_CASE("sensor faults: commands reach the wheels latency_s after they were sent", "[faults]") {
  CommandDelay delay(0.1);
  delay.push(0.0, VelocityCommand{0.5, 0.1});
  delay.push(0.05, VelocityCommand{0.4, 0.0});
  const VelocityCommand idle{};
  CHECK(delay.at(0.05, idle).v_mps == 0.0);
  CHECK(delay.at(0.1, idle).v_mps == 0.5);
  CHECK(delay.at(0.12, VelocityCommand{0.5, 0.1}).v_mps == 0.5);  // kept until the next
  CHECK(delay.at(0.15, VelocityCommand{0.5, 0.1}).v_mps == 0.4);
}

TEST_CASE("sensor faults: friction patches are seeded and lie on the rows", "[faults]") {
  FieldConfig fc;
  fc.rows = 3;
  fc.row_length_m = 4.0;
  const Field field = generate_field(fc, 5);
  FaultsConfig c;
  c.low_friction_patches = 8;
  c.patch_radius_m = 0.4;
  c.patch_friction = 0.1;
  const auto a = place_friction_patches(c, field, 5), b = place_friction_patches(c, field, 5);
  const auto other = place_friction_patches(c, field, 6);
  REQUIRE(a.size() == 8);
  bool all_same = true, any_differs = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    all_same = all_same && a[i].x_m == b[i].x_m && a[i].y_m == b[i].y_m;
    any_differs = any_differs || a[i].x_m != other[i].x_m;
    CHECK(a[i].radius_m == 0.4);
    CHECK(a[i].friction == 0.1);
    CHECK(a[i].x_m >= field.min_x_m - 1e-9);
    CHECK(a[i].x_m <= field.max_x_m + 1e-9);
    CHECK(std::fabs(field.distance_to_nearest_row_m(a[i].x_m, a[i].y_m)) <=
          0.5 * fc.row_spacing_m + 1e-9);
  }
  CHECK(all_same);
  CHECK(any_differs);
  CHECK(place_friction_patches(FaultsConfig{}, field, 5).empty());
}
