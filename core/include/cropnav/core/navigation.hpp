// The row-by-row navigation scheme (Algorithm 1 of Ahmadi et al., ICRA 2020) as an explicit
// state machine fed by Detections. It decides which camera is primary, which crops belong to
// the tracked row (the sliding window), the feature the controller servos on and the signed
// speed; the controller itself and the backend are the caller's business. No OpenCV here.
//
//   enter_row ──(crops in the window for frames_to_enter frames)──▶ follow_row
//   follow_row ──(window empty for empty_frames_to_switch frames, secondary camera sees the
//                 row)──▶ exit_row: cameras swapped, same direction of travel
//   exit_row ──(window empty, secondary camera sees nothing either)──▶ enter_row: window
//                 shifted one row over, direction of travel reversed
//   enter_row ──(no crops in the shifted window within enter_max_distance_m)──▶ done
//   follow_row ──(window empty, secondary camera sees nothing)──▶ done ("lost the row"), or
//                 back to enter_row when that happens within 1.5 m of entering the row
//
// The window lives on the ground, in the robot frame R: the crops whose ground projection lies
// within window_width_m/2 of the line y_R = offset + slope·x_R. Being metric, it needs no
// pixel constants, and the same line carries over when the cameras swap (it is the same row).
// Its image footprint is the design's Δu = f_x·δ·(sin ρ + y cos ρ)/t_z.
#pragma once

#include <deque>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "cropnav/core/param_binding.hpp"
#include "cropnav/core/params.hpp"
#include "cropnav/core/row_fit.hpp"
#include "cropnav/core/types.hpp"

namespace cropnav {

enum class NavState : int { kEnterRow = 0, kFollowRow = 1, kExitRow = 2, kDone = 3 };
/// "enter_row", "follow_row", "exit_row", "done".
const char* to_string(NavState state);

/// The `navigation` section: each member's parameter is declared once, in visit() (see
/// param_binding.hpp); the defaults are the member initialisers.
struct NavigationConfig {
  // exit_row steering. The camera then looks away from the direction of travel, where servoing
  // the row point is unstable (the robot swerves off, seen in the simulator); `heading` only
  // keeps the robot parallel to the row the window sees, which is stable either way.
  enum class ExitSteering { kHeading, kServo, kStraight };

  double row_spacing_m = 0.5;
  bool estimate_row_spacing = false;
  double forward_speed_mps = 0.5;
  double window_width_m = 0.25;
  int empty_frames_to_switch = 5;
  int frames_to_enter = 3;
  double enter_max_distance_m = 3.0;
  // Travel since the window last held a row, after which the robot stops (safe stop, typed
  // reason): it never drives further than this into the headland or the next field.
  double headland_max_m = 5.0;
  // Speed-aware row end: the last plant of the row is tracked by dead reckoning from the frame
  // that saw it (and by the other camera once it sees the row end), and the window is shifted
  // when the robot, braking at braking_decel_mps2 after frame_latency_s, will come to a halt
  // exit_overshoot_m past it. Waiting for the other camera's window to empty instead put the
  // halt one camera view plus the braking distance past the row end (2 m at 1 m/s).
  // 1.0 m: the geometric entry's S fits it (the controller entry, entry_steering controller,
  // needs 1.2 m for its sideways move).
  double exit_overshoot_m = 1.0;
  double braking_decel_mps2 = 1.0;
  double frame_latency_s = 0.1;
  // |v| while the row end is in view ahead, in exit_row, in enter_row and the first 1.5 m of a
  // row: a fast robot brakes before the row end, and swings onto the next row at this speed.
  double headland_speed_mps = 0.5;
  // exit_row past the last plant: turn this far away from the next row (heading steering), so
  // that backing out after the shift already moves sideways onto it (a three-point turn):
  // without it the whole sideways move waited for the reversal and took ~1.2 m of headland.
  double exit_turn_rad = 0.0;
  // Headland path: `s_curve` makes exit_shift_share of the sideways move on the way out (a
  // curvature-limited S onto a line beside the row, from exit_shift_lead_m before its last
  // plant), the rest after the reversal, both steered geometrically on the window line;
  // `reverse` (the paper's) waits for the reversal and servos on the window line. Doing the
  // whole 0.5 m after the reversal at 1.5/m needs ~1 m of travel: the robot reached the next
  // row with the move unfinished whenever the halt came less than ~1.2 m past the row end.
  // Opt-in (with exit_overshoot_m 1.0: 0.87 m of headland on the paper field against 1.12 m):
  // latency, slip and `cropnav drive` replay hold with it, but it starts the sideways move
  // before the row's last plant, so a gap or a weed line there sends it off the row: on
  // gap_runs.yaml (Husky, seeds 0-2) 1/4, 3/4, 1/4 rows against 4/4, 3/4, 3/4 with `reverse`,
  // on weeds_uniform.yaml 1/4 against 4/4 (core/NAVIGATION.md).
  bool s_curve_headland = false;
  double exit_shift_share = 0.5;
  double exit_shift_lead_m = 0.15;
  double headland_curvature_per_m = 1.2;  // the S's arcs; below max_curvature_per_m for margin
  // `reverse` path, `entry_steering: geometric` (issue 12, the default with exit_overshoot_m 1.0
  // and max_curvature_per_m 2.5, since a window left short by slip moves onto the row beside it:
  // faults_low_friction.yaml 3/3): after the reversal the S onto the
  // shifted window is steered geometrically (the s_curve's entry law, headland_omega, with the
  // entry_* parameters) instead of by the controller servoing on the window line, so a tighter
  // S fits a shorter halt. The controller is no S: allowed 2.5/m it turned the robot to 57°
  // across the rows (small field seed 1). The heading is bounded (a straight stretch between
  // the two arcs): steeper, the next row's crops are seen across the window.
  bool geometric_entry = true;  // the default since its low-friction failure was fixed
  double entry_curvature_per_m = 2.0;
  double entry_max_heading_rad = 0.6981317;  // 40°
  double entry_turn_lag_s = 0.4;  // the yaw rate ramps to 1 rad/s in 0.33 s: turn back earlier
  // The geometric entry's S, smoother (issue 12, helper `smooth`): its path is fixed by the
  // headland (0.5 m sideways within ~1 m), and it goes on in follow_row until the robot is on
  // the line: its yaw-rate ramps were 80 % of the default run's squared yaw-rate change while
  // following. dω/dt = v²·dκ/ds on the same path, so the S is driven at entry_speed_mps (|v|
  // cap after the reversal until the hand-over to the controller; 0: headland_speed_mps), and
  // it ramps its yaw rate at entry_yaw_accel_radps2 itself (0: the robot's 3 rad/s² through
  // the limiter, 0.15 rad/s a tick, onto arcs the law asks for at once; near the line the law
  // chattered a tick apart), its turns starting half the ramp earlier (lag + ½·κ·v/a).
  // Opt-in: 0.3 m/s with 0.8 rad/s² took the default run's jerk 0.55 -> 0.33 rad/s² (0.46 cm);
  // the ramp without the stop-heading term lost a row on paper field seeds 1 and 2, with it the
  // checks were only partly rerun (core/NAVIGATION.md, "A smoother S after the reversal").
  double entry_speed_mps = 0.0;
  double entry_yaw_accel_radps2 = 0.0;
  double turn_lag_s = 0.25;  // the S turns back this far ahead of its line
  // Row evidence must look like a row: the window's crops per metre of width at least this many
  // times those in the soil between the rows beside it. Noise is spread evenly; a row is not.
  // Off by default: on the default field together with the yaw-rate low-pass it lost a row
  // mid-field (not understood yet); on for noisy fields.
  double row_contrast_min = 0.0;
  // Persistence: in follow_row past its first 1.5 m, one frame's fit moves the dead-reckoned
  // window by at most row_max_step_m sideways (at the crops' mean x) and row_max_slope_step in
  // slope; a larger jump is weeds or a hidden row, not the row. 0: unbounded.
  double row_max_step_m = 0.02;
  // Row evidence: the window's area-weighted line fit must have inliers of at least this much
  // ground area (pixels / lateral scale², so foreshortened: a 5.5 cm crop ≈ 0.005 m²);
  // scattered weeds and specks do not add up to it. 0: any crop counts.
  double row_min_area_m2 = 0.004;
  double row_max_slope_step = 0.05;
  // The longest gap in a row (runs of missing plants) the row-end decision bridges: in exit_row
  // a plant-sized blob on the row's line at most this far past its last plant, seen by the
  // camera we left, means the row goes on (gap_runs.yaml: gaps up to 1 m); a row lost just past
  // its start is searched on for this + 0.5 m, also beside the window. On by default: on
  // straight rows with gaps it removes the early shifts; on the s_shape field's bends it holds
  // the window past a bridged gap and finds the next row beside it (core/NAVIGATION.md). 0: off.
  double max_gap_m = 1.0;
  // The same bounds per metre driven since the window's last fit (the smaller bound holds): a
  // row's direction and place in R change with the distance travelled along it (the S field
  // bends ≤ 0.14/m), not with the frame rate, and a weed patch beside the row must not turn
  // the window onto itself within a few frames. 0: the per-frame bounds alone.
  // Only while the dead-reckoned window line still holds crops of the row: wheel slip turns
  // the robot without a command, then the row is no longer where the window says and the
  // per-frame bounds alone hold (low-friction patches: the window, held 0.15 rad and 0.1 m
  // off the row for 2 s, entered the next row 1.5 s late).
  double row_max_turn_per_m = 0.2;
  double row_max_shift_per_m = 0.1;
  double next_row_side = 1.0;  // +1: next row on the robot's left (+y_R); -1: right
  int min_crops_for_fit = 2;
  double fit_inlier_m = 0.05;
  ExitSteering exit_steering = ExitSteering::kHeading;
  double heading_gain_per_s = 1.0;  // ω = gain · (row direction in R) for `heading`; fixed
  // enter_row before the shifted window sees crops: servo on the window line itself (moved by
  // dead reckoning of the commanded motion, see on_command), so the sideways move onto the next
  // row starts in the headland instead of when its first crops come into view.
  bool steer_blind_to_window = true;
  // Applied by the caller (see `cropnav run`): no spinning on the spot while the robot brakes
  // and reverses after a shift, which swung it off the next row. The geometric entry's 2.0/m
  // arcs want 2.5 (1.5 with the controller entry, which is no S: at 2.5 it turned to 57°).
  double max_curvature_per_m = 2.5;
  // The camera pose the scheme assumes (default: the robot's mount).
  std::optional<double> tilt_rad;
  std::optional<double> height_m;

  template <class V>
  void visit(V& v) {
    v.field("row_spacing_m", row_spacing_m, Unit{"m"}, Range{0.1, 3.0},
            "row distance δ the navigation assumes (window shift at a row end)");
    v.choice("row_spacing", estimate_row_spacing, {{"assumed", false}, {"estimate", true}},
             "assumed: shift by row_spacing_m; estimate: correct it from the rows seen");
    v.field("forward_speed_mps", forward_speed_mps, Unit{"m/s"}, Range{0.05, 2.0},
            "constant speed |v*| while following, exiting and entering rows");
    v.field("window_width_m", window_width_m, Unit{"m"}, Range{0.02, 2.0},
            "ground width of the sliding window around the tracked row");
    v.field("empty_frames_to_switch", empty_frames_to_switch, Unit{}, Range{1, 1000},
            "consecutive frames with no crops in the window before a camera switch");
    v.field("frames_to_enter", frames_to_enter, Unit{}, Range{1, 1000},
            "consecutive frames with crops in the shifted window to start a row");
    v.field("enter_max_distance_m", enter_max_distance_m, Unit{"m"}, Range{0.1, 100.0},
            "travel along the row axis after a window shift (dead reckoning) before the field "
            "counts as done");
    v.field("headland_max_m", headland_max_m, Unit{"m"}, Range{0.5, 100.0},
            "travel without a row (since the window last held one) before a safe stop");
    v.field("exit_overshoot_m", exit_overshoot_m, Unit{"m"}, Range{0.1, 5.0},
            "where the robot halts past the row's last plant before it shifts to the next row");
    v.field("braking_decel_mps2", braking_decel_mps2, Unit{"m/s^2"}, Range{0.1, 20.0},
            "deceleration assumed to plan the halt past the row end");
    v.field("frame_latency_s", frame_latency_s, Unit{"s"}, Range{0.0, 2.0},
            "image-to-command latency assumed to plan the halt past the row end");
    v.field("headland_speed_mps", headland_speed_mps, Unit{"m/s"}, Range{0.05, 2.0},
            "|v| cap while the row end is in view, in exit_row and enter_row");
    v.field("exit_turn_deg", exit_turn_rad, Unit{"deg"}, Range{0.0, 60.0},
            "exit_row past the row end: heading away from the next row before the reversal",
            kDegreesAsRadians);
    v.choice("headland_path", s_curve_headland, {{"s_curve", true}, {"reverse", false}},
             "s_curve: part of the sideways move on the way out, the rest after the reversal, "
             "steered on the dead-reckoned line; reverse: all of it after the reversal");
    v.field("exit_shift_share", exit_shift_share, Unit{}, Range{0.0, 1.0},
            "s_curve: share of the row spacing moved sideways before the reversal");
    v.field("exit_shift_lead_m", exit_shift_lead_m, Unit{"m"}, Range{0.0, 1.0},
            "s_curve: the sideways move starts this far before the row's last plant");
    v.field("headland_curvature_per_m", headland_curvature_per_m, Unit{"1/m"}, Range{0.1, 10.0},
            "s_curve: curvature of the planned arcs (keep it below max_curvature_per_m)");
    v.choice("entry_steering", geometric_entry, {{"geometric", true}, {"controller", false}},
             "reverse: the S after the reversal steered geometrically onto the shifted window "
             "(entry_curvature_per_m, entry_max_heading_deg) or by the controller");
    v.field("entry_curvature_per_m", entry_curvature_per_m, Unit{"1/m"}, Range{0.1, 10.0},
            "geometric entry: curvature of the S's arcs (keep it below max_curvature_per_m)");
    v.field("entry_max_heading_deg", entry_max_heading_rad, Unit{"deg"}, Range{5.0, 80.0},
            "geometric entry: largest heading of the S against the row", kDegreesAsRadians);
    v.field("entry_turn_lag_s", entry_turn_lag_s, Unit{"s"}, Range{0.0, 2.0},
            "geometric entry: the steering works on the lateral distance predicted this far "
            "ahead");
    v.field("entry_speed_mps", entry_speed_mps, Unit{"m/s"}, Range{0.0, 2.0},
            "geometric entry: |v| cap while the S steers onto the next row (0: "
            "headland_speed_mps); slower, the S changes its yaw rate less per second");
    v.field("entry_yaw_accel_radps2", entry_yaw_accel_radps2, Unit{"rad/s^2"}, Range{0.0, 20.0},
            "geometric entry: the S's yaw rate changes by at most this per second (0: the "
            "robot's limit); its turns start half the ramp earlier");
    v.field("turn_lag_s", turn_lag_s, Unit{"s"}, Range{0.0, 2.0},
            "s_curve: the headland steering works on the lateral distance predicted this far "
            "ahead (yaw-rate ramp and the body's response)");
    v.field("row_contrast_min", row_contrast_min, Unit{}, Range{0.0, 100.0},
            "window crop density over the density between the rows needed to count as a row "
            "(0: any crop counts)");
    v.field("row_max_step_m", row_max_step_m, Unit{"m"}, Range{0.0, 1.0},
            "follow_row: largest sideways move of the window by one frame's fit (0: unbounded)");
    v.field("row_min_area_m2", row_min_area_m2, Unit{"m^2"}, Range{0.0, 1.0},
            "ground area of the window fit's inliers needed to count as a row (0: any crop)");
    v.field("row_max_slope_step", row_max_slope_step, Unit{}, Range{0.001, 2.0},
            "follow_row: largest change of the window's slope by one frame's fit");
    v.field("max_gap_m", max_gap_m, Unit{"m"}, Range{0.0, 5.0},
            "longest gap in a row: plants on the row's line up to this far past its last plant "
            "move the row end (0: off)");
    v.field("row_max_turn_per_m", row_max_turn_per_m, Unit{"1/m"}, Range{0.0, 100.0},
            "follow_row: largest change of the window's slope by a fit per metre driven since "
            "the last fit (0: row_max_slope_step alone)");
    v.field("row_max_shift_per_m", row_max_shift_per_m, Unit{"m/m"}, Range{0.0, 100.0},
            "follow_row: largest sideways move of the window by a fit per metre driven since the "
            "last fit (0: row_max_step_m alone)");
    v.choice("next_row_side", next_row_side, {{"left", 1.0}, {"right", -1.0}},
             "side of the next row, in the robot frame at the start");
    v.field("min_crops_for_fit", min_crops_for_fit, Unit{}, Range{2, 1000},
            "crops in the window needed for a line fit (fewer: drive straight)");
    v.field("fit_inlier_m", fit_inlier_m, Unit{"m"}, Range{0.005, 1.0},
            "robust line fit inlier band, ground metres at the crops' depth");
    v.choice("exit_steering", exit_steering,
             {{"heading", ExitSteering::kHeading},
              {"servo", ExitSteering::kServo},
              {"straight", ExitSteering::kStraight}},
             "exit_row: hold the heading along the row behind, servo on it with the controller, "
             "or drive straight");
    v.choice("blind_steering", steer_blind_to_window, {{"window", true}, {"straight", false}},
             "enter_row before crops are seen: steer onto the shifted window (dead reckoning) or "
             "drive straight");
    v.field("max_curvature_per_m", max_curvature_per_m, Unit{"1/m"}, Range{0.0, 100.0},
            "yaw rate limit |ω| <= this·|v| (no spinning on the spot); 0: off");
    v.field("camera_tilt_deg", tilt_rad, Unit{"deg"}, Range{1.0, 90.0},
            "camera tilt the navigation (and controller) assume; default: the robot's mount",
            kDegreesAsRadians);
    v.field("camera_height_m", height_m, Unit{"m"}, Range{0.05, 5.0},
            "camera height the navigation (and controller) assume; default: the robot's mount");
  }

  /// From the validated `navigation` section (see navigation_parameters()).
  static NavigationConfig from_params(const ParamSet& params);
};

/// The tracked row as a ground line in R: y_R = offset_m + slope * x_R.
struct GroundWindow {
  double offset_m = 0.0;
  double slope = 0.0;
  double lateral_of(double x_m, double y_m) const { return y_m - (offset_m + slope * x_m); }
};

struct NavigationEvent {
  double stamp_s = 0.0;
  NavState from = NavState::kEnterRow;
  NavState to = NavState::kEnterRow;
  CameraId camera = CameraId::kFront;  // primary camera after the event
  std::string detail;
};

/// What the scheme decided this tick.
struct NavigationOutput {
  NavState state = NavState::kEnterRow;
  CameraId camera = CameraId::kFront;  // primary camera
  double v_ref_mps = 0.0;              // signed: negative drives backwards
  bool has_feature = false;            // false: drive straight (ω = 0)
  bool feature_from_window = false;    // the feature is the window line, not fitted crops
  bool servo = false;                  // has_feature and the state wants the controller
  double omega_radps = 0.0;            // yaw rate to use when servo is false
  RowFeature feature;
  double lateral_error = 0.0;     // X extrapolated to the bottom image row (for logs)
  bool reset_controller = false;  // camera or row changed: forget controller state
  int crops_in_window = 0;
  int plants_seen = 0;
};

/// Returns the detections of one camera, captured now; false when no frame came.
using DetectionSource = std::function<bool(CameraId camera, Detections& out)>;

/// Row feature of the image line u = a_px + b·v_px: where it meets the image border on its way
/// down (bottom border, or a side border when it leaves the image sideways first) and its angle.
RowFeature row_feature_from_line(double a_px, double b, const CameraIntrinsics& intrinsics);

class Navigation {
 public:
  /// `front` / `back`: the robot's cameras; the config's tilt/height override their mounts.
  Navigation(const NavigationConfig& config, const CameraSetup& front, const CameraSetup& back);

  /// One control tick at time stamp_s: grabs the primary camera through `detect` (and the
  /// secondary one only when the primary's window has been empty long enough).
  NavigationOutput update(double stamp_s, const DetectionSource& detect);

  /// The command sent at stamp_s (default: the last update's stamp) for the next dt_s: moves the
  /// window with the robot (dead reckoning), so a window with no crops in it keeps pointing at
  /// the same ground; and what a frame stamped before now saw is moved by the commands sent
  /// since its stamp (Detections::stamp_s). Optional: without it the window stays fixed in R
  /// between frames with crops.
  void on_command(const VelocityCommand& command, double dt_s,
                  double stamp_s = std::numeric_limits<double>::quiet_NaN());

  /// Travel (commanded, dead reckoning) since the window last held a row.
  double distance_without_row_m() const { return distance_without_row_m_; }
  /// Travel past the last plant of the row being left, along the direction of travel (negative
  /// before it); meaningful in follow_row and exit_row.
  double distance_past_row_end_m() const { return -direction_ * row_end_x_m_; }

  NavState state() const { return state_; }
  CameraId camera() const { return camera_; }
  const std::vector<NavigationEvent>& events() const { return events_; }
  int rows_followed() const { return rows_followed_; }  // follow_row segments finished
  /// Why the scheme reached done ("" before).
  const std::string& done_reason() const { return done_reason_; }
  /// True when done because no row was found after a shift (the field is finished).
  bool finished_field() const { return finished_field_; }
  /// Why the scheme reached done, typed (done_reason() is its text).
  enum class DoneCause : int { kNotDone = 0, kFieldDone, kNoRowFound, kRowLost };
  DoneCause done_cause() const { return done_cause_; }
  const GroundWindow& window() const { return window_; }
  /// Row spacing used for the next shift (the estimate in `estimate` mode once available).
  double row_spacing_for_shift_m() const;
  /// The camera model the scheme assumes for camera `id`: the rectified one (its pixels are
  /// the detections' after undistortion).
  const CameraSetup& assumed_camera(CameraId id) const {
    return id == CameraId::kFront ? front_ : back_;
  }

 private:
  struct GroundCrop {
    double u_px, v_px, x_m, y_m, area_px;
  };
  /// Pose of the robot now in its frame at an earlier time (dead reckoning of the commands).
  struct Motion {
    double x_m = 0.0, y_m = 0.0, yaw_rad = 0.0;
    /// A ground point in the earlier frame, seen from the robot now.
    void to_now(double& x_m_io, double& y_m_io) const;
  };
  struct Selection {
    Motion since_frame;  // the robot's motion since the frame was taken
    std::vector<GroundCrop> inside;
    std::vector<GroundCrop> outside;
    int plants = 0;
    int between = 0;  // crops in the soil between this row and its neighbours
  };
  Selection select(CameraId camera, const Detections& detections) const;
  /// The robot's motion from since_s up to the current update (commands sent in between).
  Motion motion_since(double since_s) const;
  /// Moves the window's crops to `outside` when they do not stand out from the soil beside.
  void require_row_contrast(Selection& selection) const;
  /// The window holds a row only when its area-weighted line fit has inliers of at least
  /// row_min_area_m2 of (estimated) ground area; otherwise it counts as empty.
  void require_row_area(CameraId camera, Selection& selection) const;
  /// Area-weighted robust line through the window's crops (RowFit::ok false when too few).
  RowFit fit_window(CameraId camera, const Selection& selection) const;
  static double ground_area_m2(const CameraSetup& setup, const GroundCrop& crop);
  /// The dead-reckoned window line itself still holds a row: at least two of the window's
  /// crops (min_crops_for_fit) within fit_inlier_m of it, with row_min_area_m2 of ground area.
  bool window_line_holds_row(CameraId camera, const Selection& selection) const;
  /// Outer lateral edge (from the window centre) of the soil band require_row_contrast() uses.
  double between_outer_m() const;
  bool fit_and_track(CameraId camera, const Selection& selection, NavigationOutput& out);
  bool window_feature(CameraId camera, NavigationOutput& out) const;
  void observe_neighbours(const Selection& selection);
  /// The nearest row (>= 3 crops) beyond the window on the next-row side, closer than
  /// max_side_m: its lateral distance from the window centre.
  bool nearest_row_beside(const Selection& selection, double max_side_m, double& side_m) const;
  void transition(double stamp_s, NavState to, const std::string& detail);
  /// Ground x_R of the bottom and top centre pixels of camera `id` (its view along the robot).
  void view_extent(CameraId id, double& near_x_m, double& far_x_m) const;
  /// Records the window's crop farthest along the direction of travel as the row's end.
  void note_row_end(const Selection& selection, bool only_if_farther);
  /// Speed for this tick: forward_speed_mps, capped near the row end and in the headland.
  double speed_mps(const Selection& selection) const;
  /// Following with both windows empty: the row's last plant (dead reckoning) left the
  /// primary camera's view through its near edge, so the robot drove past it.
  bool drove_past_row_end() const;
  /// Travel still needed to halt from the current speed (latency plus braking).
  double stopping_distance_m() const;
  /// s_curve headland: yaw rate that brings the robot onto `line` (in R) along a
  /// curvature-limited S, for travel in direction `direction` at speed `speed_mps`.
  double headland_omega(const GroundWindow& line, double direction, double speed_mps) const;
  /// s_curve headland: geometric steering past the row end (onto the line beside it) and in
  /// enter_row before the next row's crops are fitted (onto the window line).
  void s_curve_steering(const Selection& selection, bool fitted, NavigationOutput& out);
  /// s_curve headland, enter_row: crops of the row just left (one spacing back from the window)
  /// move the window to one spacing beside them; false when too few are seen.
  bool track_row_left(const Selection& selection);
  /// After a gap: a row of crops in camera `id` near the window line (the dead-reckoned window
  /// may have drifted off it); moves the window onto it. False when none looks like a row.
  bool find_row_near_window(CameraId id, const Selection& selection);
  /// The camera we left sees the row again: back to follow_row with it (it was a gap).
  /// row_like_only: only a line found by find_row_near_window() on frames_to_enter frames
  /// running counts, not any crops that fill the window.
  bool resume_after_gap(double stamp_s, const DetectionSource& detect, Selection& sel,
                        NavigationOutput& out, bool row_like_only = false);
  /// exit_row: plant-sized crops of camera `id` on the row (fitted on row_track_, as followed
  /// up to the row end) past its last plant, within max_gap_m of it, are remembered (dead
  /// reckoning) across frames; the row end moves onto the farthest of them. True when it moved.
  bool extend_row_past_gap(CameraId id, const Selection& selection);
  /// Adds the window's crops to row_track_ (merging repeated sightings of one plant).
  void remember_row_crops(CameraId id, const Selection& selection);
  /// The row in R near its end: y = a + b·t + c·t², t = x - x0_m (c = 0 unless it bends).
  struct RowCurve {
    double x0_m = 0.0, a = 0.0, b = 0.0, c = 0.0;
    double y_at(double x_m) const {
      const double t = x_m - x0_m;
      return a + b * t + c * t * t;
    }
    double slope_at(double x_m) const { return b + 2.0 * c * (x_m - x0_m); }
  };
  /// Robust fit of the last metres of row_track_ before the row end; false when too few.
  bool fit_row_track(RowCurve& curve) const;
  /// follow_row: adds the robot's position (the origin of R) to the path of the row being
  /// driven, every kDrivenPathStepM.
  void record_driven_path();
  /// leave_row: the path of the row just driven joins those of the rows driven before.
  void commit_driven_path();
  /// Distance in R from (x_m, y_m) to the paths of the rows driven to their end; +inf when
  /// none is known.
  double distance_to_driven_row_m(double x_m, double y_m) const;
  /// enter_row: the window's crops on a row driven (within kDrivenRowShare of a spacing of
  /// its path) are not the next row: they move to `outside`.
  void set_aside_driven_row(Selection& selection) const;
  /// The exit_row decision: shift to the next row, or resume following after a gap.
  void leave_row(double stamp_s, const DetectionSource& detect, const Detections& primary,
                 Selection& selection, NavigationOutput& out, const std::string& why);

  NavigationConfig config_;
  CameraSetup front_, back_;
  CameraIntrinsics front_lens_, back_lens_;  // as the robot describes them, with distortion
  NavState state_ = NavState::kEnterRow;
  CameraId camera_ = CameraId::kFront;
  double direction_ = 1.0;  // sign of v
  GroundWindow window_;
  double anchor_x_m_ = 0.0;  // x_R where the window last saw its crops
  bool started_ = false;
  double last_stamp_s_ = 0.0;
  int empty_frames_ = 0;
  int enter_frames_ = 0;
  double blind_distance_m_ = 0.0;  // along the row axis, in the direction of travel
  double exit_travel_m_ = 0.0;     // |path| driven in exit_row (dead reckoning)
  int gap_row_frames_ = 0;         // exit_row: frames running the row was found after a gap
  // exit_row: the plants after a gap seen on the row's line (see extend_row_past_gap).
  struct GapCrop {
    double x_m, y_m, area_m2;
    int frames;  // frames that saw it
  };
  std::vector<GapCrop> gap_crops_;
  // The row's crops seen in the window while following and exiting (dead reckoning, one entry
  // per plant), the last metres of it: the row past its end is fitted on them.
  std::vector<GapCrop> row_track_;
  double row_end_x_m_ = 0.0;  // x_R of the row's last plant (dead reckoning)
  // The robot's follow_row positions in R (dead reckoning, moved by every command): of the row
  // being driven, and of each row driven to its end (leave_row). A bending row's next
  // neighbour is one spacing from those paths; a straight window shifted off the last row on an
  // arc is not, and crossed the row just driven, or the one before, again (issue 12).
  struct PathPoint {
    double x_m, y_m;
  };
  std::vector<PathPoint> driving_path_;
  std::vector<std::vector<PathPoint>> driven_paths_;
  // The row's last plant before the gap extend_row_past_gap() bridged last (dead reckoning):
  // in exit_row the crops up to it, a gap behind the row end, no longer place the window.
  bool gap_bridged_ = false;
  // enter_row again after a row lost within kMinRowFollowM of its start past a gap: the row is
  // looked for near the window too (find_row_near_window), on frames_to_enter frames running.
  bool search_near_window_ = false;
  int near_window_frames_ = 0;
  double gap_start_x_m_ = 0.0, gap_start_y_m_ = 0.0;
  bool row_end_known_ = false;
  double speed_now_mps_ = 0.0;       // |v| of the last command
  double v_now_mps_ = 0.0;           // signed v of the last command
  double omega_now_radps_ = 0.0;     // ω of the last command
  double command_dt_s_ = 0.0;        // the time the last command was sent for
  bool exit_shift_started_ = false;  // s_curve: the sideways move on the way out has begun
  bool entry_on_line_ = false;       // s_curve: steering onto the next row, not yet on it
  bool dead_reckoning_ = false;      // on_command() was called: distances come from the commands
  struct SentCommand {
    double t_s, dt_s, v_mps, omega_radps;
  };
  std::deque<SentCommand> sent_;    // the last second's commands, for frames older than now
  double follow_distance_m_ = 0.0;  // travelled in the current follow_row segment
  double last_fit_stamp_s_ = -1.0;  // when a fit last moved the window (< 0: never)
  double distance_without_row_m_ = 0.0;
  int rows_followed_ = 0;
  bool finished_field_ = false;
  DoneCause done_cause_ = DoneCause::kNotDone;
  std::string done_reason_;
  std::vector<NavigationEvent> events_;
  // Row spacing estimate of the current row (estimate mode): running sum of frame medians.
  double spacing_sum_m_ = 0.0;
  int spacing_frames_ = 0;
};

}  // namespace cropnav
