// The navigation scheme: see navigation.hpp for the state machine.
#include "cropnav/core/navigation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "cropnav/core/camera_model.hpp"
#include "cropnav/core/row_fit.hpp"

namespace cropnav {

const char* to_string(NavState state) {
  switch (state) {
    case NavState::kEnterRow:
      return "enter_row";
    case NavState::kFollowRow:
      return "follow_row";
    case NavState::kExitRow:
      return "exit_row";
    case NavState::kDone:
      return "done";
  }
  return "unknown";
}

NavigationConfig NavigationConfig::from_params(const ParamSet& params) {
  return config_from<NavigationConfig>(params);
}

RowFeature row_feature_from_line(double a_px, double b, const CameraIntrinsics& K) {
  // In normalised coordinates the line is x = a_n + b_n·y.
  const double a_n = (a_px + b * K.cy_px - K.cx_px) / K.fx_px;
  const double b_n = b * K.fy_px / K.fx_px;
  const double x_lo = (0.0 - K.cx_px) / K.fx_px;
  const double x_hi = (K.width_px - 1.0 - K.cx_px) / K.fx_px;
  const double y_bottom = bottom_row_y(K);
  RowFeature s;
  // Going up the image (y decreasing by 1) the line moves by -b_n in x.
  s.theta_rad = std::atan2(-b_n, 1.0);
  const double x_at_bottom = a_n + b_n * y_bottom;
  if (x_at_bottom >= x_lo && x_at_bottom <= x_hi) {
    s.border = RowFeature::Border::kBottom;
    s.x = x_at_bottom;
    s.y = y_bottom;
  } else if (std::abs(b_n) > 1e-12) {
    // Leaves the image sideways on its way down: P is on that side border.
    const bool right = x_at_bottom > x_hi;
    s.border = right ? RowFeature::Border::kRight : RowFeature::Border::kLeft;
    s.x = right ? x_hi : x_lo;
    s.y = (s.x - a_n) / b_n;
  } else {  // vertical line outside the image: nothing better than the bottom point
    s.border = RowFeature::Border::kBottom;
    s.x = x_at_bottom;
    s.y = y_bottom;
  }
  return s;
}

namespace {
constexpr double kMinSlopeSpanM = 0.2;  // crops' extent along x_R needed to update the slope
constexpr double kMinRowFollowM = 1.5;  // shorter follow_row segments that lose the row re-enter
constexpr double kSettleM = 1.5;  // a row's first 1.5 m at the headland speed: still swinging on
// The row end counts as in view when the farthest crop is this share of the view short of its
// far edge (plants are 5-15 cm apart; a third of the Husky's 0.8 m view is a few of them).
constexpr double kRowEndInViewFraction = 0.35;
// Travel along a newly found row in which its fits move the window freely (wheel slip).
constexpr double kSettleOnRowM = 0.5;
constexpr double kCommandHistoryS = 2.0;  // commands kept to move what older frames saw
constexpr double kStampSlackS = 1e-6;     // a frame stamped this close to now is taken now
constexpr int kRowLeftMinCrops = 3;       // crops of the row left that place the shifted window
constexpr double kHeadingGainPerS = 3.0;  // s_curve: yaw rate per radian of heading error
// s_curve: the robot is on the next row (the controller takes over) within these of its line.
constexpr double kOnLineM = 0.03;
constexpr double kOnLineSlope = 0.05;
// Looking for the row after a gap in the camera we left: crops within this share of the row
// spacing of the dead-reckoned window, on a line within this slope of it, at least this many
// (and their ground area at least as many times row_min_area_m2).
constexpr double kGapSearchShare = 0.4;
constexpr double kGapSearchSlope = 0.3;
constexpr int kGapSearchMinCrops = 3;
// The row's end moved past a gap (extend_row_past_gap): a crop farther than this past the last
// plant (nearer ones are the row going on), seen on frames_to_enter frames (one frame's blobs
// are noise), detections of one plant within this of each other across frames.
constexpr double kGapMinPastM = 0.05;
constexpr double kGapMergeM = 0.04;
// ... and of at least this share of row_min_area_m2: a small crop at the far edge of the view
// (0.003 m², foreshortened) counts; weed seedlings (1.5 cm: 0.0007 m²) do not.
constexpr double kGapCropAreaShare = 0.5;
// A row lost within kMinRowFollowM of its start (a gap there): searched on for max_gap_m + this.
constexpr double kGapSearchOnM = 0.5;
// row_track_: kept within this of the robot; the row's line at its end is fitted on the crops
// within kTrackFitM before the last plant, at least kTrackMinCrops of them spread kTrackMinSpanM.
constexpr double kTrackKeepM = 3.0;
constexpr double kTrackFitM = 2.0;
constexpr int kTrackMinCrops = 4;
constexpr double kTrackMinSpanM = 0.5;
// The parabola's curvature is kept when its residual is below this share of the line's.
constexpr double kTrackCurveGain = 0.7;
constexpr double kTrackCurveMinM = 0.005;  // ... and by at least this much (exact rows: ~0)
// The scheme works in the rectified image (same K, no distortion): detections are undistorted
// on the way in, so rows are straight lines and the feature is a pinhole one.
// The paths of the rows driven (issue 12): a point every kDrivenPathStepM of follow_row;
// enter_row ignores crops within kDrivenRowShare of a spacing of it (the next row is one
// spacing off, the robot within a few cm of the row it follows).
constexpr double kDrivenPathStepM = 0.1;
constexpr double kDrivenRowShare = 0.35;
constexpr size_t kDrivenPathMaxPoints = 5000;  // ~500 m of rows

CameraSetup assumed(CameraSetup camera, const NavigationConfig& config) {
  if (config.tilt_rad) camera.mount.tilt_rad = *config.tilt_rad;
  if (config.height_m) camera.mount.z_m = *config.height_m;
  camera.intrinsics = camera.intrinsics.rectified();
  return camera;
}
double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}
/// Moves `line` onto crops at x_R `xs` with lateral residuals `rs` from it: least squares on
/// those near the median residual, the slope only from crops spread along the row.
bool correct_line(const std::vector<double>& xs, const std::vector<double>& rs, int min_crops,
                  double inlier_m, GroundWindow& line) {
  if (static_cast<int>(xs.size()) < min_crops) return false;
  const double mid = median(rs);
  double n = 0, sx = 0, sr = 0, sxx = 0, sxr = 0, x_lo = 1e9, x_hi = -1e9;
  for (size_t i = 0; i < xs.size(); ++i) {
    if (std::abs(rs[i] - mid) > inlier_m) continue;
    n += 1;
    sx += xs[i];
    sr += rs[i];
    sxx += xs[i] * xs[i];
    sxr += xs[i] * rs[i];
    x_lo = std::min(x_lo, xs[i]);
    x_hi = std::max(x_hi, xs[i]);
  }
  if (n < min_crops) return false;
  double a = sr / n, b = 0.0;
  const double var = sxx / n - (sx / n) * (sx / n);
  if (x_hi - x_lo >= kMinSlopeSpanM && var > 1e-6) {
    b = (sxr / n - (sx / n) * (sr / n)) / var;
    a = sr / n - b * sx / n;
  }
  line.offset_m += a;
  line.slope = std::clamp(line.slope + b, -1.0, 1.0);
  return true;
}
}  // namespace

Navigation::Navigation(const NavigationConfig& config, const CameraSetup& front,
                       const CameraSetup& back)
    : config_(config),
      front_(assumed(front, config)),
      back_(assumed(back, config)),
      front_lens_(front.intrinsics),
      back_lens_(back.intrinsics) {}

double Navigation::row_spacing_for_shift_m() const {
  // A few frames of neighbours are needed before the estimate is trusted.
  if (config_.estimate_row_spacing && spacing_frames_ >= 5) return spacing_sum_m_ / spacing_frames_;
  return config_.row_spacing_m;
}

Navigation::Selection Navigation::select(CameraId camera, const Detections& detections) const {
  const CameraSetup& setup = assumed_camera(camera);
  Selection sel;
  sel.plants = static_cast<int>(detections.plants.size());
  // A frame taken before now (image latency) saw the ground from where the robot was then.
  if (std::isfinite(detections.stamp_s) && detections.stamp_s < last_stamp_s_ - kStampSlackS)
    sel.since_frame = motion_since(detections.stamp_s);
  const CameraIntrinsics& lens = camera == CameraId::kFront ? front_lens_ : back_lens_;
  for (const PlantDetection& p : detections.plants) {
    double u_px = p.u_px, v_px = p.v_px;
    if (lens.distorted() && !undistort_pixel(lens, p.u_px, p.v_px, u_px, v_px)) continue;
    Vec3 g;
    if (!pixel_to_ground(setup, u_px, v_px, g)) continue;  // above the horizon
    sel.since_frame.to_now(g.x, g.y);
    const GroundCrop crop{u_px, v_px, g.x, g.y, p.area_px};
    const double lateral_m = std::abs(window_.lateral_of(g.x, g.y));
    if (lateral_m <= 0.5 * config_.window_width_m) {
      sel.inside.push_back(crop);
    } else {
      sel.outside.push_back(crop);
      if (lateral_m < between_outer_m()) ++sel.between;
    }
  }
  if (state_ == NavState::kEnterRow) set_aside_driven_row(sel);
  require_row_contrast(sel);
  require_row_area(camera, sel);
  return sel;
}

void Navigation::record_driven_path() {
  // Without commands nothing moves the points with the robot.
  if (!dead_reckoning_) return;
  if (!driving_path_.empty() &&
      std::hypot(driving_path_.back().x_m, driving_path_.back().y_m) < kDrivenPathStepM)
    return;
  driving_path_.push_back(PathPoint{0.0, 0.0});
}

double Navigation::distance_to_driven_row_m(double x_m, double y_m) const {
  double best_m = std::numeric_limits<double>::infinity();
  for (const std::vector<PathPoint>& path : driven_paths_)
    for (size_t i = 0; i < path.size(); ++i) {
      const PathPoint& a = path[i];
      const PathPoint& b = i + 1 < path.size() ? path[i + 1] : a;
      const double dx = b.x_m - a.x_m, dy = b.y_m - a.y_m;
      const double len2 = dx * dx + dy * dy;
      const double t =
          len2 > 0.0 ? std::clamp(((x_m - a.x_m) * dx + (y_m - a.y_m) * dy) / len2, 0.0, 1.0) : 0.0;
      best_m = std::min(best_m, std::hypot(x_m - a.x_m - t * dx, y_m - a.y_m - t * dy));
    }
  return best_m;
}

void Navigation::commit_driven_path() {
  if (driving_path_.empty()) return;
  driven_paths_.push_back(std::move(driving_path_));
  driving_path_.clear();
  // Bounded work per command and crop: the oldest rows go first.
  size_t points = 0;
  for (const std::vector<PathPoint>& path : driven_paths_) points += path.size();
  while (driven_paths_.size() > 1 && points > kDrivenPathMaxPoints) {
    points -= driven_paths_.front().size();
    driven_paths_.erase(driven_paths_.begin());
  }
}

void Navigation::set_aside_driven_row(Selection& sel) const {
  if (driven_paths_.empty()) return;
  const double near_m = kDrivenRowShare * config_.row_spacing_m;
  // Kept in `outside`: the row just left still places the window beside it (track_row_left).
  auto on_driven = [&](const GroundCrop& c) {
    return distance_to_driven_row_m(c.x_m, c.y_m) < near_m;
  };
  for (const GroundCrop& c : sel.inside)
    if (on_driven(c)) sel.outside.push_back(c);
  std::erase_if(sel.inside, on_driven);
}

double Navigation::between_outer_m() const {
  // Half a window beyond its edge, but short of the neighbour's crops: rows are rarely exactly
  // row_spacing_m apart.
  return std::min(config_.window_width_m, 0.75 * config_.row_spacing_m);
}

void Navigation::require_row_contrast(Selection& sel) const {
  if (config_.row_contrast_min <= 0.0 || sel.inside.empty()) return;
  // Soil on both sides, from the window's edge outwards by up to half a window width.
  const double between_width_m =
      2.0 * std::max(0.0, between_outer_m() - 0.5 * config_.window_width_m);
  if (between_width_m <= 0.0) return;
  const double inside_density = sel.inside.size() / config_.window_width_m;
  const double between_density = sel.between / between_width_m;
  if (inside_density >= config_.row_contrast_min * between_density) return;
  sel.outside.insert(sel.outside.end(), sel.inside.begin(), sel.inside.end());
  sel.inside.clear();
}

RowFit Navigation::fit_window(CameraId camera, const Selection& sel) const {
  const CameraSetup& setup = assumed_camera(camera);
  std::vector<RowPoint> points;
  double mean_v = 0.0;
  for (const GroundCrop& c : sel.inside) {
    // Weighted by the blob's ground area: weeds are small scattered blobs, and with unit
    // weights a line through a few of them and one crop beat the row (the robot swerved onto
    // weeds, stress/weeds_*.yaml).
    points.push_back(RowPoint{c.u_px, c.v_px, ground_area_m2(setup, c)});
    mean_v += c.v_px;
  }
  if (points.empty()) return RowFit{};
  mean_v /= sel.inside.size();
  RowFitOptions options;
  options.min_inliers = 2;
  // The inlier band is metric on the ground, turned into pixels at the crops' mean depth.
  options.inlier_threshold_px =
      std::max(1.0, lateral_shift_px(setup, config_.fit_inlier_m, mean_v));
  return fit_row_line(points, options);
}

double Navigation::ground_area_m2(const CameraSetup& setup, const GroundCrop& crop) {
  // Pixels over the squared lateral scale at the blob's image row: the ground area up to the
  // foreshortening along the view (the same for a crop and a weed at the same depth).
  const double px_per_m = std::max(1e-6, lateral_shift_px(setup, 1.0, crop.v_px));
  return std::max(1e-9, crop.area_px) / (px_per_m * px_per_m);
}

bool Navigation::window_line_holds_row(CameraId camera, const Selection& sel) const {
  const CameraSetup& setup = assumed_camera(camera);
  int crops = 0;
  double area_m2 = 0.0;
  for (const GroundCrop& c : sel.inside) {
    if (std::abs(window_.lateral_of(c.x_m, c.y_m)) > config_.fit_inlier_m) continue;
    ++crops;
    area_m2 += ground_area_m2(setup, c);
  }
  return crops >= std::max(2, config_.min_crops_for_fit) && area_m2 >= config_.row_min_area_m2;
}

void Navigation::require_row_area(CameraId camera, Selection& sel) const {
  if (config_.row_min_area_m2 <= 0.0 || sel.inside.empty()) return;
  // Crops on one line with the area of a couple of plants; scattered weeds (a few per 5 cm
  // band, each small) stay far below it.
  const RowFit fit = fit_window(camera, sel);
  // No line (a single crop): the largest crop alone must have the area.
  double evidence_m2 = fit.ok ? fit.inlier_weight : 0.0;
  if (!fit.ok)
    for (const GroundCrop& c : sel.inside)
      evidence_m2 = std::max(evidence_m2, ground_area_m2(assumed_camera(camera), c));
  if (evidence_m2 >= config_.row_min_area_m2) return;
  sel.outside.insert(sel.outside.end(), sel.inside.begin(), sel.inside.end());
  sel.inside.clear();
}

bool Navigation::fit_and_track(CameraId camera, const Selection& sel, NavigationOutput& out) {
  out.crops_in_window = static_cast<int>(sel.inside.size());
  if (static_cast<int>(sel.inside.size()) < std::max(2, config_.min_crops_for_fit)) {
    if (sel.inside.size() == 1) {  // one crop: keep the slope, follow its position
      window_.offset_m = sel.inside[0].y_m - window_.slope * sel.inside[0].x_m;
      anchor_x_m_ = sel.inside[0].x_m;
    }
    return false;
  }
  const CameraSetup& setup = assumed_camera(camera);
  const RowFit fit = fit_window(camera, sel);
  if (!fit.ok) return false;

  out.feature = row_feature_from_line(fit.a_px, fit.b, setup.intrinsics);
  out.has_feature = true;
  out.lateral_error = bottom_crossing_x(out.feature, setup.intrinsics);

  // Move the window onto the row: slope from the fitted line on the ground, offset through
  // the inliers' mean ground position.
  // The slope is only trusted from crops spread along the row: a few crops at the far edge of
  // the view give a wild slope, and the offset (at x_R = 0) would swing with it.
  double x_lo = sel.inside[0].x_m, x_hi = x_lo;
  for (const GroundCrop& c : sel.inside) {
    x_lo = std::min(x_lo, c.x_m);
    x_hi = std::max(x_hi, c.x_m);
  }
  // Persistence: the window is dead-reckoned with the commands (and shifted by the row spacing
  // at a row end), so the row can only drift from it by odometry error and the spacing's
  // spread. A fit that moves it further in one frame (weeds lined up beside a few crops, the
  // near crops hidden in the robot's shadow) is followed only by row_max_step_m /
  // row_max_slope_step, and the controller gets the window. Not while looking for the first
  // row: the window starts straight ahead, wherever the row is.
  // Nor in the first 0.5 m of a row once found: wheel slip in the headland can leave the
  // dead-reckoned window 0.2 m beside the next row, and the robot must get onto the row it
  // sees (low-friction patches: the robot joined the row 1 m late and missed 8 crops). In
  // enter_row after a row it stays bounded: with 150 ms of latency the fits of the row
  // approached at an angle swung the robot across it.
  const bool settling = state_ == NavState::kFollowRow && follow_distance_m_ < kSettleOnRowM;
  const bool bounded = config_.row_max_step_m > 0.0 && !settling &&
                       (state_ != NavState::kEnterRow || rows_followed_ > 0);
  // Per metre driven since the last fit as well (row_max_turn_per_m, row_max_shift_per_m):
  // the row turns and drifts in R with the distance, so a slow robot gets tighter bounds.
  const double since_fit_s =
      last_fit_stamp_s_ >= 0.0 ? std::max(0.0, last_stamp_s_ - last_fit_stamp_s_) : 1e9;
  last_fit_stamp_s_ = last_stamp_s_;
  const double travel_m =
      (dead_reckoning_ ? speed_now_mps_ : config_.forward_speed_mps) * since_fit_s;
  // Only past a row's first kSettleM: in enter_row the robot turns onto the row (the commands'
  // yaw, not the distance, is what the dead-reckoned window gets wrong), and a row entered at
  // an angle leaves the window turned against it for a while (weeds_uniform, self-built robot,
  // S field, seed 2: bounded from 0.5 m on, it kept a diagonal through the weeds and lost row 4).
  // And only while the window's own line still holds the row (window_line_holds_row): the
  // bounds keep a persistent wrong fit (a weed patch beside the row) from taking the window
  // off a row that is still where dead reckoning put it. Wheel slip on a low-friction patch
  // turned the robot by 0.15 rad without a command, so the row left the dead-reckoned line
  // (no crop within fit_inlier_m of it for 1.5 s) and the fits, bounded to 0.1 m/m, were
  // clamped for 2 s: the row was left 0.1 m off and the next row found 1.5 s late (tiny
  // field, faults_low_friction.yaml: 2 of 3 rows). Then the per-frame bounds alone hold.
  const bool per_metre_on =
      (config_.row_max_turn_per_m > 0.0 || config_.row_max_shift_per_m > 0.0) && bounded;
  // The fit must be a row in its own right to be let go (three crops spread along the view: it
  // has a slope): at a row's end the last crops leave the view, the window line holds none,
  // and the fit through the two blobs left (weeds) moved the window 4 cm in two frames
  // (weeds_uniform, Husky, seed 2: the next row was missed).
  const bool fit_is_row = x_hi - x_lo >= kMinSlopeSpanM && fit.inlier_count >= 3;
  const bool on_row = per_metre_on && state_ == NavState::kFollowRow &&
                      follow_distance_m_ >= kSettleM &&
                      (!fit_is_row || window_line_holds_row(camera, sel));
  auto per_metre = [&](double per_frame, double per_m) {
    return per_m > 0.0 && on_row ? std::min(per_frame, per_m * travel_m) : per_frame;
  };
  const double max_slope_step = per_metre(config_.row_max_slope_step, config_.row_max_turn_per_m);
  const double max_step_m = per_metre(config_.row_max_step_m, config_.row_max_shift_per_m);
  const GroundWindow before = window_;
  bool clamped = false;
  Vec3 g0, g1;
  if (x_hi - x_lo >= kMinSlopeSpanM && fit.inlier_count >= 3 && fit.v_max_px - fit.v_min_px > 1.0 &&
      pixel_to_ground(setup, fit.u_at(fit.v_max_px), fit.v_max_px, g0) &&
      pixel_to_ground(setup, fit.u_at(fit.v_min_px), fit.v_min_px, g1)) {
    sel.since_frame.to_now(g0.x, g0.y);
    sel.since_frame.to_now(g1.x, g1.y);
    if (std::abs(g1.x - g0.x) > 1e-6) {
      double slope = std::clamp((g1.y - g0.y) / (g1.x - g0.x), -1.0, 1.0);
      if (bounded && std::abs(slope - before.slope) > max_slope_step) {
        slope = before.slope + std::copysign(max_slope_step, slope - before.slope);
        clamped = true;
      }
      window_.slope = slope;
    } else if (bounded) {
      clamped = true;
    }
  } else if (bounded) {
    clamped = true;  // too few or too close crops for a slope: the fit's line is no better
  }
  double mx = 0.0, my = 0.0;
  int n = 0;
  for (size_t i = 0; i < sel.inside.size(); ++i) {
    if (!fit.inlier[i]) continue;
    mx += sel.inside[i].x_m;
    my += sel.inside[i].y_m;
    ++n;
  }
  if (n > 0) {
    mx /= n;
    my /= n;
    const double predicted_y = before.offset_m + before.slope * mx;
    if (bounded && std::abs(my - predicted_y) > max_step_m) {
      my = predicted_y + std::copysign(max_step_m, my - predicted_y);
      clamped = true;
    }
    window_.offset_m = my - window_.slope * mx;
    anchor_x_m_ = mx;
  }
  if (clamped) window_feature(camera, out);
  return true;
}

bool Navigation::window_feature(CameraId camera, NavigationOutput& out) const {
  // Project the window line into the camera: two ground points spanning its view.
  const CameraSetup& setup = assumed_camera(camera);
  const CameraIntrinsics& K = setup.intrinsics;
  Vec3 near_g, far_g;
  if (!pixel_to_ground(setup, K.cx_px, K.height_px - 1.0, near_g) ||
      !pixel_to_ground(setup, K.cx_px, 0.3 * K.height_px, far_g))
    return false;
  double u0, v0, u1, v1;
  const Vec3 a{near_g.x, window_.offset_m + window_.slope * near_g.x, 0.0};
  const Vec3 b{far_g.x, window_.offset_m + window_.slope * far_g.x, 0.0};
  if (!project_robot_point(setup, a, u0, v0) || !project_robot_point(setup, b, u1, v1) ||
      std::abs(v1 - v0) < 1e-6)
    return false;
  const double slope_px = (u1 - u0) / (v1 - v0);
  out.feature = row_feature_from_line(u0 - slope_px * v0, slope_px, K);
  out.lateral_error = bottom_crossing_x(out.feature, K);
  out.has_feature = true;
  out.feature_from_window = true;
  return true;
}

void Navigation::Motion::to_now(double& x, double& y) const {
  if (x_m == 0.0 && y_m == 0.0 && yaw_rad == 0.0) return;
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  const double dx = x - x_m, dy = y - y_m;
  x = c * dx + s * dy;
  y = -s * dx + c * dy;
}

Navigation::Motion Navigation::motion_since(double since_s) const {
  // The commands sent between the frame's stamp and this update, integrated as arcs.
  Motion m;
  for (const SentCommand& c : sent_) {
    const double from_s = std::max(c.t_s, since_s);
    const double to_s = std::min(c.t_s + c.dt_s, last_stamp_s_);
    if (to_s <= from_s) continue;
    const double d_s = to_s - from_s;
    const double dyaw = c.omega_radps * d_s;
    m.x_m += c.v_mps * d_s * std::cos(m.yaw_rad + 0.5 * dyaw);
    m.y_m += c.v_mps * d_s * std::sin(m.yaw_rad + 0.5 * dyaw);
    m.yaw_rad += dyaw;
  }
  return m;
}

void Navigation::on_command(const VelocityCommand& command, double dt_s, double stamp_s) {
  dead_reckoning_ = true;
  if (std::isfinite(command.v_mps) && std::isfinite(command.omega_radps) && dt_s > 0.0) {
    const double t_s = std::isfinite(stamp_s) ? stamp_s : last_stamp_s_;
    sent_.push_back(SentCommand{t_s, dt_s, command.v_mps, command.omega_radps});
    // Frames older than a second are no observation anyway (run.frame_max_age_s).
    while (!sent_.empty() && sent_.front().t_s + sent_.front().dt_s < t_s - kCommandHistoryS)
      sent_.pop_front();
  }
  if (std::isfinite(command.v_mps)) {
    speed_now_mps_ = std::abs(command.v_mps);
    v_now_mps_ = command.v_mps;
  }
  if (std::isfinite(command.omega_radps)) omega_now_radps_ = command.omega_radps;
  if (dt_s > 0.0 && std::isfinite(dt_s)) command_dt_s_ = dt_s;
  if (std::isfinite(command.v_mps) && dt_s > 0.0)
    distance_without_row_m_ += std::abs(command.v_mps) * dt_s;
  if (state_ == NavState::kExitRow && std::isfinite(command.v_mps) && dt_s > 0.0)
    exit_travel_m_ += std::abs(command.v_mps) * dt_s;
  const double ds = command.v_mps * dt_s, dyaw = command.omega_radps * dt_s;
  if (!(std::abs(ds) > 0.0 || std::abs(dyaw) > 0.0) || !std::isfinite(ds + dyaw)) return;
  // Progress towards the next row along its axis (the window line), not path length: braking
  // away from it after the shift, or swinging sideways onto it, is no progress.
  if (state_ == NavState::kEnterRow)
    blind_distance_m_ += direction_ * ds / std::sqrt(1.0 + window_.slope * window_.slope);
  // A point fixed on the ground, seen from the moved robot: p' = R(-dyaw) (p - t).
  const double c = std::cos(dyaw), s = std::sin(dyaw);
  const double tx = ds * std::cos(0.5 * dyaw), ty = ds * std::sin(0.5 * dyaw);
  auto moved = [&](double x, double y, double& xo, double& yo) {
    xo = c * (x - tx) + s * (y - ty);
    yo = -s * (x - tx) + c * (y - ty);
  };
  double ax, ay, bx, by;
  for (GapCrop& g : gap_crops_) moved(g.x_m, g.y_m, g.x_m, g.y_m);
  for (GapCrop& g : row_track_) moved(g.x_m, g.y_m, g.x_m, g.y_m);
  for (PathPoint& p : driving_path_) moved(p.x_m, p.y_m, p.x_m, p.y_m);
  for (std::vector<PathPoint>& path : driven_paths_)
    for (PathPoint& p : path) moved(p.x_m, p.y_m, p.x_m, p.y_m);
  if (gap_bridged_) moved(gap_start_x_m_, gap_start_y_m_, gap_start_x_m_, gap_start_y_m_);
  if (row_end_known_) {
    moved(row_end_x_m_, window_.offset_m + window_.slope * row_end_x_m_, ax, ay);
    row_end_x_m_ = ax;
  }
  moved(anchor_x_m_, window_.offset_m + window_.slope * anchor_x_m_, ax, ay);
  moved(anchor_x_m_ + 1.0, window_.offset_m + window_.slope * (anchor_x_m_ + 1.0), bx, by);
  if (std::abs(bx - ax) < 1e-6) return;
  window_.slope = std::clamp((by - ay) / (bx - ax), -1.0, 1.0);
  window_.offset_m = ay - window_.slope * ax;
  anchor_x_m_ = ax;
}

void Navigation::s_curve_steering(const Selection& sel, bool fitted, NavigationOutput& out) {
  GroundWindow line = window_;
  if (state_ == NavState::kExitRow) {
    entry_on_line_ = false;
    if (!config_.s_curve_headland) return;  // reverse: straight out, the whole move after it
    // The sideways move on the way out starts just before the last plant: the robot's centre
    // passes it within a few centimetres, and the rest of the row is behind.
    if (row_end_known_ && distance_past_row_end_m() >= -config_.exit_shift_lead_m)
      exit_shift_started_ = true;
    if (!exit_shift_started_) return;
    // The row fit keeps the slope below three crops; wheels slipping on the turn (low friction)
    // then left the dead-reckoned slope 0.25 rad off and the S crossed its line turned. Two
    // crops spread along the row give the row's direction as the camera sees it.
    std::vector<double> xs, rs;
    for (const GroundCrop& c : sel.inside) {
      xs.push_back(c.x_m);
      rs.push_back(window_.lateral_of(c.x_m, c.y_m));
    }
    if (xs.size() < 3) correct_line(xs, rs, 2, config_.fit_inlier_m, window_);
    line = window_;
    line.offset_m += config_.next_row_side * config_.exit_shift_share * row_spacing_for_shift_m() *
                     std::sqrt(1.0 + line.slope * line.slope);
  } else if (entry_on_line_ && (state_ == NavState::kEnterRow || state_ == NavState::kFollowRow)) {
    // Before the next row is in view the row just left still is: the window is placed one
    // spacing beside it, as the camera sees it now, not where the commands say (wheels slip:
    // on low-friction patches dead reckoning put the window on the row just left).
    // Not on the reverse path's geometric entry: turned 40° across the rows the crops one
    // spacing back are as likely the next row's (gap_runs seed 2: the window turned 0.45 rad
    // onto row 4; keeping it only while the robot is within 0.2 rad of the rows did not help
    // with slip either: faults_low_friction 2/3 all the same).
    if (!fitted && state_ == NavState::kEnterRow && config_.s_curve_headland &&
        (!config_.estimate_row_spacing || spacing_frames_ >= 5))
      track_row_left(sel);
    line = window_;
    // Once the next row is fitted the window is that row as the camera sees it: the S goes on
    // onto it until the robot is on it, then the controller takes over. Handing over at the
    // first fit, with the move unfinished (slip, 150 ms of latency), the controller swung the
    // robot across the row (tiny field: 0.3 m off, overshoot to 0.17 m the other side).
    const double e_m = -line.offset_m / std::sqrt(1.0 + line.slope * line.slope);
    const bool on_line = fitted && std::abs(e_m) < kOnLineM && std::abs(line.slope) < kOnLineSlope;
    if (on_line || (state_ == NavState::kFollowRow && follow_distance_m_ > kSettleM)) {
      entry_on_line_ = false;
      out.reset_controller = true;
      return;
    }
  } else {
    return;  // following, or no row left yet: the controller servos
  }
  out.servo = false;
  // Still rolling the old way after the shift: hold the heading until the reversal (steering
  // for the new direction now would move the robot away from the line; going on with the S on
  // the way out instead made ω swing while the speed fell, 0.81 cm on the latency field).
  const bool braking = v_now_mps_ * direction_ < 0.0;
  out.omega_radps = braking ? 0.0 : headland_omega(line, direction_, speed_now_mps_);
  // The geometric entry's S ramps its yaw rate itself, continuous with the last command (the
  // S's start after the shift, and its hand-over from enter_row into follow_row).
  const double accel = config_.entry_yaw_accel_radps2;
  if (!config_.s_curve_headland && accel > 0.0 && command_dt_s_ > 0.0) {
    const double step = accel * command_dt_s_;
    out.omega_radps = std::clamp(out.omega_radps, omega_now_radps_ - step, omega_now_radps_ + step);
  }
}

bool Navigation::track_row_left(const Selection& sel) {
  // The row just left, one spacing back from the window on the far side from the next row.
  const double norm = std::sqrt(1.0 + window_.slope * window_.slope);
  const double spacing_m = row_spacing_for_shift_m();
  const double back_m = config_.next_row_side * spacing_m * norm;
  GroundWindow left = window_;
  left.offset_m -= back_m;
  std::vector<double> xs, rs;
  for (const GroundCrop& c : sel.outside) {
    const double r = left.lateral_of(c.x_m, c.y_m);
    if (std::abs(r) <= 0.5 * config_.window_width_m) {
      xs.push_back(c.x_m);
      rs.push_back(r);
    }
  }
  if (!correct_line(xs, rs, kRowLeftMinCrops, config_.fit_inlier_m, left)) return false;
  window_.slope = left.slope;
  window_.offset_m =
      left.offset_m + config_.next_row_side * spacing_m * std::sqrt(1.0 + left.slope * left.slope);
  return true;
}

bool Navigation::nearest_row_beside(const Selection& sel, double max_side_m, double& side_m) const {
  // Lateral distances of crops beyond the window on the next-row side; the nearest cluster
  // with at least three members is the neighbouring row.
  const double delta = config_.row_spacing_m;
  std::vector<double> d;
  for (const GroundCrop& c : sel.outside) {
    const double side = config_.next_row_side * window_.lateral_of(c.x_m, c.y_m);
    if (side > 0.5 * config_.window_width_m && side < max_side_m) d.push_back(side);
  }
  std::sort(d.begin(), d.end());
  for (size_t i = 0; i < d.size(); ++i) {
    std::vector<double> cluster;
    for (size_t j = i; j < d.size() && d[j] <= d[i] + 0.3 * delta; ++j) cluster.push_back(d[j]);
    if (cluster.size() >= 3) {
      side_m = median(cluster);
      return true;
    }
  }
  return false;
}

void Navigation::observe_neighbours(const Selection& sel) {
  double side_m = 0.0;
  if (nearest_row_beside(sel, 2.5 * config_.row_spacing_m, side_m)) {
    spacing_sum_m_ += side_m;
    ++spacing_frames_;
  }
}

void Navigation::view_extent(CameraId id, double& near_x_m, double& far_x_m) const {
  const CameraSetup& setup = assumed_camera(id);
  const CameraIntrinsics& K = setup.intrinsics;
  Vec3 g;
  near_x_m = far_x_m = setup.mount.x_m;
  if (pixel_to_ground(setup, K.cx_px, K.height_px - 1.0, g)) near_x_m = g.x;
  // The top row may lie above the horizon: then a row a third of the way down.
  if (pixel_to_ground(setup, K.cx_px, 0.0, g) ||
      pixel_to_ground(setup, K.cx_px, 0.3 * K.height_px, g))
    far_x_m = g.x;
}

void Navigation::note_row_end(const Selection& sel, bool only_if_farther) {
  if (sel.inside.empty()) return;
  double end_x_m = sel.inside[0].x_m;
  for (const GroundCrop& c : sel.inside)
    if (direction_ * c.x_m > direction_ * end_x_m) end_x_m = c.x_m;
  // The other camera behind the robot sees the last plants again: a plant there farther along
  // than dead reckoning put the end moves it (a plant the front camera missed, odometry drift).
  if (only_if_farther && row_end_known_ && direction_ * end_x_m <= direction_ * row_end_x_m_)
    return;
  row_end_x_m_ = end_x_m;
  row_end_known_ = true;
}

bool Navigation::drove_past_row_end() const {
  if (!dead_reckoning_ || !row_end_known_) return false;
  double near_x, far_x;
  view_extent(camera_, near_x, far_x);
  // The last plant left through the near edge (within a quarter of the view: plants at the
  // image border are cut and missed); one that vanished mid-view means the row was lost
  // (black frames, the robot swerving off).
  const double view_m = std::abs(far_x - near_x);
  // And the robot drove along the row: not turned against the dead-reckoned window, not
  // turning hard (a stuck wheel spins the robot off the row past the plants it saw).
  const bool along_row =
      std::abs(std::atan(window_.slope)) < 0.2 && std::abs(omega_now_radps_) < 0.3;
  return along_row && direction_ * row_end_x_m_ < direction_ * near_x + 0.25 * view_m;
}

double Navigation::stopping_distance_m() const {
  const double v = speed_now_mps_;
  return v * config_.frame_latency_s + v * v / (2.0 * config_.braking_decel_mps2);
}

double Navigation::speed_mps(const Selection& sel) const {
  const double cruise = config_.forward_speed_mps;
  const double slow = std::min(cruise, config_.headland_speed_mps);
  // The geometric entry's S (after the reversal, until handed to the controller): slower, so
  // that its yaw rate changes less per second (dω/dt = v²·dκ/ds on the same path).
  if (config_.geometric_entry && !config_.s_curve_headland && entry_on_line_ &&
      config_.entry_speed_mps > 0.0 &&
      (state_ == NavState::kEnterRow || state_ == NavState::kFollowRow))
    return std::min(slow, config_.entry_speed_mps);
  if (state_ != NavState::kFollowRow) return slow;
  // Following: slow down once the row end is in view ahead (the window's farthest crop well
  // short of the camera's far edge) or the window came up empty.
  if (empty_frames_ > 0 || sel.inside.empty() || follow_distance_m_ < kSettleM) return slow;
  double near_x, far_x;
  view_extent(camera_, near_x, far_x);
  double ahead_m = 0.0;
  for (const GroundCrop& c : sel.inside) ahead_m = std::max(ahead_m, direction_ * c.x_m);
  const double view_m = direction_ * (far_x - near_x);
  return ahead_m < direction_ * far_x - kRowEndInViewFraction * view_m ? slow : cruise;
}

double Navigation::headland_omega(const GroundWindow& line, double direction,
                                  double speed_mps) const {
  const double norm = std::sqrt(1.0 + line.slope * line.slope);
  // Robot from the line (+ on the line's left) and its axis against the line's direction; the
  // lateral distance predicted turn_lag_s ahead (the yaw rate ramps at the robot's yaw
  // acceleration and the body follows late: the turn back onto the line must start early).
  // The s_curve path's own S, or the geometric entry after the reverse path's halt.
  const bool s_curve = config_.s_curve_headland;
  double lag_s = s_curve ? config_.turn_lag_s : config_.entry_turn_lag_s;
  // A slower ramp of its own (entry_yaw_accel_radps2): the arc's yaw rate κ·v is reached
  // κ·v/a after the law asks for it, so the turns start half of that earlier.
  if (!s_curve && config_.entry_yaw_accel_radps2 > 0.0)
    lag_s += 0.5 * config_.entry_curvature_per_m * speed_mps / config_.entry_yaw_accel_radps2;
  const double psi_rad = -std::atan(line.slope);
  const double e_m = -line.offset_m / norm +
                     v_now_mps_ * lag_s * std::sin(psi_rad + 0.5 * omega_now_radps_ * lag_s);
  // Switching curve of a curvature-limited S: at distance |e| the heading from which one arc of
  // radius R ends aligned on the line satisfies 1 - cos ψ = |e|/R. Farther out the robot turns
  // at the curvature limit until it meets this heading, then rides the arc in.
  const double curvature_per_m =
      s_curve ? config_.headland_curvature_per_m : config_.entry_curvature_per_m;
  const double radius_m = 1.0 / curvature_per_m;
  // Near the line the curve's slope is infinite: linear there, so dead-reckoning noise does not
  // flip the heading from side to side.
  constexpr double kLinearM = 0.02;
  const double max_heading_rad = s_curve ? 1.0 : config_.entry_max_heading_rad;
  // ė = v·sin ψ: towards the line is the heading's sign against e's, flipped when reversing.
  const auto target_rad = [&](double e) {
    const auto heading_for = [radius_m](double d_m) {
      return std::acos(1.0 - std::min(d_m, radius_m) / radius_m);
    };
    const double abs_e = std::abs(e);
    const double phi =
        std::min(max_heading_rad,
                 abs_e < kLinearM ? heading_for(kLinearM) * abs_e / kLinearM : heading_for(abs_e));
    return -direction * (e >= 0.0 ? 1.0 : -1.0) * phi;
  };
  const double psi_target_rad = target_rad(e_m);
  // The target heading moves as the robot closes in (on the curve: the arc's yaw rate, v/R):
  // fed forward, so a moderate gain on the heading error suffices. A high gain against the
  // heading predicted with the last command (the former law) fed each command back into the
  // next one: ω chattered between the limits, and the S depended on the loop's timing (a
  // recorded run played into `cropnav drive` departed by 0.5 rad/s).
  const double v_mps = direction * speed_mps;
  constexpr double kDe = 1e-3;
  const double dtarget_de = (target_rad(e_m + kDe) - target_rad(e_m - kDe)) / (2.0 * kDe);
  const double omega_ff = dtarget_de * v_mps * std::sin(psi_rad);
  const double kappa_max =
      config_.max_curvature_per_m > 0.0 ? config_.max_curvature_per_m : 2.0 * curvature_per_m;
  const double omega_max = kappa_max * speed_mps;
  // With the S's own slower ramp the heading still grows by ω·|ω|/(2a) while ω ramps to 0:
  // steered on the heading it would stop at, so as not to overshoot its heading bound (paper
  // field seed 1 with the ramp alone: 47° against 40°, then past the line).
  double psi_stop_rad = psi_rad;
  if (!s_curve && config_.entry_yaw_accel_radps2 > 0.0)
    psi_stop_rad +=
        omega_now_radps_ * std::abs(omega_now_radps_) / (2.0 * config_.entry_yaw_accel_radps2);
  return std::clamp(omega_ff + kHeadingGainPerS * (psi_target_rad - psi_stop_rad), -omega_max,
                    omega_max);
}

bool Navigation::find_row_near_window(CameraId camera, const Selection& sel) {
  // Candidates: every crop within kGapSearchShare of a spacing of the window line (the
  // neighbouring rows stay outside even with the window that far off).
  const CameraSetup& setup = assumed_camera(camera);
  const double band_m = kGapSearchShare * row_spacing_for_shift_m();
  std::vector<double> xs, rs, areas;
  for (const std::vector<GroundCrop>* crops : {&sel.inside, &sel.outside})
    for (const GroundCrop& c : *crops) {
      const double r = window_.lateral_of(c.x_m, c.y_m);
      if (std::abs(r) > band_m) continue;
      xs.push_back(c.x_m);
      rs.push_back(r);
      areas.push_back(ground_area_m2(setup, c));
    }
  // Every pair of crops spread along the row and near the window's direction proposes a line;
  // the one with the most inlier area wins (deterministic, a few dozen crops at most).
  const size_t n = xs.size();
  double best_area_m2 = 0.0;
  std::vector<size_t> best;
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      if (std::abs(xs[j] - xs[i]) < 0.5 * kMinSlopeSpanM) continue;
      const double slope = (rs[j] - rs[i]) / (xs[j] - xs[i]);
      if (std::abs(slope) > kGapSearchSlope) continue;
      double area_m2 = 0.0;
      std::vector<size_t> inliers;
      for (size_t k = 0; k < n; ++k)
        if (std::abs(rs[k] - (rs[i] + slope * (xs[k] - xs[i]))) <= config_.fit_inlier_m) {
          inliers.push_back(k);
          area_m2 += areas[k];
        }
      if (area_m2 > best_area_m2) {
        best_area_m2 = area_m2;
        best = std::move(inliers);
      }
    }
  // A row, not a few weeds lined up by chance: several crops spread along the view, with the
  // ground area of several plants (scattered weeds in a 5 cm band stay well below one).
  if (static_cast<int>(best.size()) < kGapSearchMinCrops) return false;
  if (best_area_m2 < kGapSearchMinCrops * config_.row_min_area_m2) return false;
  std::vector<double> in_x, in_r;
  for (size_t k : best) {
    in_x.push_back(xs[k]);
    in_r.push_back(rs[k]);
  }
  if (*std::max_element(in_x.begin(), in_x.end()) - *std::min_element(in_x.begin(), in_x.end()) <
      kMinSlopeSpanM)
    return false;
  return correct_line(in_x, in_r, kGapSearchMinCrops, config_.fit_inlier_m, window_);
}

void Navigation::remember_row_crops(CameraId camera, const Selection& sel) {
  const CameraSetup& setup = assumed_camera(camera);
  for (const GroundCrop& c : sel.inside) {
    auto same = std::find_if(row_track_.begin(), row_track_.end(), [&](const GapCrop& g) {
      return std::hypot(g.x_m - c.x_m, g.y_m - c.y_m) < kGapMergeM;
    });
    const double area_m2 = ground_area_m2(setup, c);
    if (same == row_track_.end()) {
      row_track_.push_back(GapCrop{c.x_m, c.y_m, area_m2, 1});
    } else {
      // Nearer sightings are sharper: average positions over the frames.
      same->x_m += (c.x_m - same->x_m) / (same->frames + 1);
      same->y_m += (c.y_m - same->y_m) / (same->frames + 1);
      same->area_m2 = std::max(same->area_m2, area_m2);
      ++same->frames;
    }
  }
  std::erase_if(row_track_,
                [](const GapCrop& g) { return std::hypot(g.x_m, g.y_m) > kTrackKeepM; });
}

bool Navigation::fit_row_track(RowCurve& curve) const {
  // The window at the row end was fitted on the last few plants, near the end of the view:
  // 0.13 rad off the row (gap_runs.yaml seed 0, row 1), 0.16 m beside it 1 m on. The row's last
  // two metres, remembered, give a long baseline; on a curved row (the s_shape field bends the
  // rows by 0.14/m) a straight line through them is 5-10 cm off 1 m on, a parabola is not.
  std::vector<const GapCrop*> pts;
  for (const GapCrop& g : row_track_) {
    const double before_end_m = direction_ * (row_end_x_m_ - g.x_m);
    if (before_end_m >= -kGapMinPastM && before_end_m <= kTrackFitM && g.frames >= 2)
      pts.push_back(&g);
  }
  if (static_cast<int>(pts.size()) < kTrackMinCrops) return false;
  // Area-weighted least squares in x relative to the row end (well conditioned), then again
  // on the crops near the fit, narrowing the band.
  const double x0 = row_end_x_m_;
  RowCurve fit;
  fit.x0_m = x0;
  bool have = false;
  for (const double band_m : {1e9, 0.15, 0.08, config_.fit_inlier_m}) {
    // Normal equations of y = a + b·t + c·t², t = x - x0.
    double m[3][4] = {};
    double x_lo = 1e9, x_hi = -1e9, w = 0.0;
    int n = 0;
    std::vector<const GapCrop*> used;
    for (const GapCrop* g : pts) {
      if (have && std::abs(g->y_m - fit.y_at(g->x_m)) > band_m) continue;
      const double t = g->x_m - x0, a = g->area_m2;
      const double f[3] = {1.0, t, t * t};
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) m[i][j] += a * f[i] * f[j];
        m[i][3] += a * f[i] * g->y_m;
      }
      w += a;
      x_lo = std::min(x_lo, g->x_m);
      x_hi = std::max(x_hi, g->x_m);
      used.push_back(g);
      ++n;
    }
    if (n < kTrackMinCrops || x_hi - x_lo < kTrackMinSpanM) return false;
    // The line first (2x2), then the parabola (3x3, Cramer): the curvature is kept only when
    // it explains the crops clearly better (straight rows: noise alone bends a parabola, and
    // extrapolated 1 m that is worse than the line).
    const double det2 = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    if (std::abs(det2) < 1e-12) return false;
    RowCurve line = fit;
    line.a = (m[0][3] * m[1][1] - m[0][1] * m[1][3]) / det2;
    line.b = (m[0][0] * m[1][3] - m[1][0] * m[0][3]) / det2;
    line.c = 0.0;
    RowCurve para = line;
    const auto det3 = [](double a[3][3]) {
      return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
             a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
             a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    };
    double base[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) base[i][j] = m[i][j];
    const double d = det3(base);
    if (x_hi - x_lo >= 2.0 * kTrackMinSpanM && std::abs(d) > 1e-15) {
      double coef[3];
      for (int k = 0; k < 3; ++k) {
        double a[3][3];
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) a[i][j] = j == k ? m[i][3] : m[i][j];
        coef[k] = det3(a) / d;
      }
      para.a = coef[0];
      para.b = coef[1];
      para.c = coef[2];
    }
    const auto rms = [&](const RowCurve& r) {
      double e = 0.0;
      for (const GapCrop* g : used) e += g->area_m2 * std::pow(g->y_m - r.y_at(g->x_m), 2);
      return std::sqrt(e / w);
    };
    const double rms_line_m = rms(line), rms_para_m = rms(para);
    fit = rms_para_m < kTrackCurveGain * rms_line_m && rms_line_m - rms_para_m > kTrackCurveMinM
              ? para
              : line;
    have = true;
  }
  if (std::abs(fit.b) > 1.0) return false;
  curve = fit;
  return true;
}

bool Navigation::extend_row_past_gap(CameraId camera, const Selection& sel) {
  if (config_.max_gap_m <= 0.0 || config_.row_min_area_m2 <= 0.0 || !row_end_known_) return false;
  // gap_runs.yaml (Husky): after a gap the row went on for a plant or two only, then ended, or
  // a plant or two stood between two ~1 m gaps. The camera we left never held the three crops
  // find_row_near_window() needs in one frame, so the last plant before the gap was taken for
  // the row end and the shift came 1-2 m early (the next row entered diagonally, 6 cm std).
  // Each of those plants is seen on many frames, though, on the line the row was followed on:
  // remembered across frames, one plant-sized crop on that line is the row going on. Weeds and
  // straw must be crop-sized, on the line within fit_inlier_m, and seen on several frames.
  RowCurve row;
  if (!fit_row_track(row)) return false;
  // Not on a bending row: bridging the gap keeps the robot in exit_row (heading steering on
  // the other camera's far, few crops) or following one or two crops for metres, and along
  // the s_shape field's bends that drove it 0.3-0.6 m off the row (gap_runs.yaml, s_shape:
  // 1/4 rows); there the gap is still taken for the row end, as before.
  if (row.c != 0.0) return false;
  const CameraSetup& setup = assumed_camera(camera);
  for (const std::vector<GroundCrop>* crops : {&sel.inside, &sel.outside})
    for (const GroundCrop& c : *crops) {
      const double past_m = direction_ * (c.x_m - row_end_x_m_);
      if (past_m < kGapMinPastM || past_m > config_.max_gap_m + config_.fit_inlier_m) continue;
      if (std::abs(c.y_m - row.y_at(c.x_m)) > config_.fit_inlier_m) continue;
      const double area_m2 = ground_area_m2(setup, c);
      if (area_m2 < kGapCropAreaShare * config_.row_min_area_m2) continue;
      auto same = std::find_if(gap_crops_.begin(), gap_crops_.end(), [&](const GapCrop& g) {
        return std::hypot(g.x_m - c.x_m, g.y_m - c.y_m) < kGapMergeM;
      });
      if (same == gap_crops_.end()) {
        gap_crops_.push_back(GapCrop{c.x_m, c.y_m, area_m2, 1});
      } else {  // the same plant again: where this frame sees it (dead reckoning drifts)
        same->x_m = c.x_m;
        same->y_m = c.y_m;
        same->area_m2 = std::max(same->area_m2, area_m2);
        ++same->frames;
      }
    }
  const GapCrop* farthest = nullptr;
  for (const GapCrop& g : gap_crops_) {
    const double past_m = direction_ * (g.x_m - row_end_x_m_);
    if (g.frames < std::max(1, config_.frames_to_enter) || past_m < kGapMinPastM ||
        past_m > config_.max_gap_m + config_.fit_inlier_m)
      continue;
    if (!farthest || direction_ * g.x_m > direction_ * farthest->x_m) farthest = &g;
  }
  if (!farthest) return false;
  gap_bridged_ = true;
  gap_start_x_m_ = row_end_x_m_;
  gap_start_y_m_ = row.y_at(row_end_x_m_);
  row_end_x_m_ = farthest->x_m;
  // The window back on the row through that plant: fitted in exit_row on the last plants at
  // the far edge of the other camera's view, it was off where the row goes on.
  // Along the row's tangent there (curved rows), through the plant.
  window_.slope = std::clamp(row.slope_at(farthest->x_m), -1.0, 1.0);
  window_.offset_m = farthest->y_m - window_.slope * farthest->x_m;
  anchor_x_m_ = farthest->x_m;
  return true;
}

bool Navigation::resume_after_gap(double stamp_s, const DetectionSource& detect, Selection& sel,
                                  NavigationOutput& out, bool row_like_only) {
  const CameraId secondary = other(camera_);
  Detections second;
  Selection sel2;
  const bool seen = detect(secondary, second);
  if (seen) sel2 = select(secondary, second);
  const int needed = std::max(1, config_.min_crops_for_fit);
  if (!seen) return false;
  if (row_like_only) {
    // The window was dead-reckoned, and last fitted on the far edge of the other camera's view
    // (the last plants before the gap, 1-2 m behind): its line is centimetres off there but
    // 0.1-0.15 m off and 0.1 turned where this camera looks, past the gap. A 0.9 m gap was
    // taken for the row end with the plants after it in view beside the window, and the
    // shifted window drifted onto the row after next (gap_runs.yaml, Husky: 2 of 4 rows).
    // Look for the row near the window instead, and move the window onto it; only when found
    // on frames_to_enter frames running (noise blobs line up by chance, in one frame: with
    // row_min_area_m2 off the robot turned back onto noise at the first frame of exit_row).
    const GroundWindow before = window_;
    const bool found = find_row_near_window(secondary, sel2);
    if (found) sel2 = select(secondary, second);
    if (!found || static_cast<int>(sel2.inside.size()) < needed) {
      window_ = before;
      gap_row_frames_ = 0;
      return false;
    }
    if (++gap_row_frames_ < std::max(1, config_.frames_to_enter)) {
      window_ = before;
      return false;
    }
  } else if (static_cast<int>(sel2.inside.size()) < needed) {
    return false;
  }
  camera_ = secondary;
  transition(stamp_s, NavState::kFollowRow,
             "row seen again by the " + std::string(to_string(camera_)) + " camera: it was a gap");
  --rows_followed_;
  exit_shift_started_ = false;
  entry_on_line_ = false;
  sel = std::move(sel2);
  empty_frames_ = 0;
  out.reset_controller = true;
  return true;
}

void Navigation::leave_row(double stamp_s, const DetectionSource& detect, const Detections& primary,
                           Selection& sel, NavigationOutput& out, const std::string& why) {
  // The camera we left decides: it sees the row again after a gap, or nothing (the row end).
  if (resume_after_gap(stamp_s, detect, sel, out)) return;
  // Out of the row: shift the window one row over and drive the other way.
  commit_driven_path();
  const double spacing = row_spacing_for_shift_m();
  // Straighten the window where the row was last seen, then shift it sideways.
  if (config_.exit_turn_rad > 0.0 || exit_shift_started_) {
    // The robot is turned against the row on purpose (three-point turn, or the S of the
    // s_curve headland under way): keep the row's direction, and move the
    // line sideways by the spacing measured across the row.
    window_.offset_m +=
        config_.next_row_side * spacing * std::sqrt(1.0 + window_.slope * window_.slope);
  } else {
    window_.offset_m += window_.slope * anchor_x_m_ + config_.next_row_side * spacing;
    window_.slope = 0.0;
  }
  direction_ = -direction_;
  exit_shift_started_ = false;
  search_near_window_ = false;
  entry_on_line_ = config_.s_curve_headland || config_.geometric_entry;
  blind_distance_m_ = 0.0;
  enter_frames_ = 0;
  empty_frames_ = 0;
  std::ostringstream what;
  what << why << ": window shifted by " << spacing << " m to the "
       << (config_.next_row_side > 0 ? "left" : "right") << ", driving "
       << (direction_ > 0 ? "forward" : "backward");
  transition(stamp_s, NavState::kEnterRow, what.str());
  sel = select(camera_, primary);  // re-select with the shifted window
  out.reset_controller = true;
}

void Navigation::transition(double stamp_s, NavState to, const std::string& detail) {
  events_.push_back(NavigationEvent{stamp_s, state_, to, camera_, detail});
  if (to == NavState::kExitRow && state_ != NavState::kExitRow) {
    exit_travel_m_ = 0.0;
    gap_row_frames_ = 0;
  }
  if (to != state_) gap_crops_.clear();
  state_ = to;
}

NavigationOutput Navigation::update(double stamp_s, const DetectionSource& grab) {
  // One frame per camera and tick: asking a camera again in the same tick gets no fresh frame
  // (the run loop counts it stale, and it counted as an empty view), so the decisions below
  // share this tick's frames.
  Detections frames[2];
  int asked[2] = {-1, -1};  // -1: not yet; 0: no frame; 1: frame
  const DetectionSource detect = [&](CameraId id, Detections& out) {
    const int i = id == CameraId::kFront ? 0 : 1;
    if (asked[i] < 0) asked[i] = grab(id, frames[i]) ? 1 : 0;
    out = frames[i];
    return asked[i] == 1;
  };
  const double dt_s = started_ ? std::max(0.0, stamp_s - last_stamp_s_) : 0.0;
  started_ = true;
  last_stamp_s_ = stamp_s;

  NavigationOutput out;
  if (state_ == NavState::kDone) {
    out.state = state_;
    out.camera = camera_;
    return out;
  }

  Detections primary;
  if (!detect(camera_, primary)) primary.clear();  // no frame: same as an empty frame
  Selection sel = select(camera_, primary);
  const bool crops = !sel.inside.empty();
  const int switch_frames = std::max(1, config_.empty_frames_to_switch);
  empty_frames_ = crops ? 0 : empty_frames_ + 1;

  switch (state_) {
    case NavState::kEnterRow: {
      // estimate mode: a shift by a wrong spacing (the neighbour row was out of view while
      // following, so nothing corrected it) leaves the window beside the new row. A row seen
      // within one assumed spacing beyond the window is the one to enter: move onto it.
      // The geometric entry likewise: its S steers onto the dead-reckoned window, and wheel
      // slip on a low-friction patch plus a spacing wider than the shift left that window 0.25 m
      // short of the next row, the row in view beside it, found only when the S had ended on
      // the wrong line (tiny field, faults_low_friction.yaml, 320x240: the robot reached row 3
      // 1 m into it, 2 of 3 rows). Only crops beyond the window, nearer than one spacing.
      const bool move_onto_beside =
          config_.estimate_row_spacing || (config_.geometric_entry && entry_on_line_);
      double side_m = 0.0;
      if (!crops && move_onto_beside && rows_followed_ > 0 &&
          nearest_row_beside(sel, config_.row_spacing_m, side_m)) {
        window_.offset_m += config_.next_row_side * side_m;
        sel = select(camera_, primary);
      }
      // Re-entering a row lost just past its start (a gap there): the window, dead-reckoned
      // from the few plants before the gap, drifts off a bending row (gap_runs.yaml, s_shape,
      // seed 0, Husky: 0.12 m beside the row after a 1 m gap, and the search ran out with the
      // row in view). A row of plants near it moves the window onto it.
      const int needed = std::max(2, config_.min_crops_for_fit);
      if (search_near_window_ && config_.row_min_area_m2 > 0.0 &&
          static_cast<int>(sel.inside.size()) < needed) {
        const GroundWindow before = window_;
        if (!find_row_near_window(camera_, sel)) {
          near_window_frames_ = 0;
        } else if (++near_window_frames_ < std::max(1, config_.frames_to_enter)) {
          window_ = before;
        } else {
          sel = select(camera_, primary);
        }
      }
      // A row starts only with enough crops for a line fit, several frames running.
      const bool enough = static_cast<int>(sel.inside.size()) >= needed;
      enter_frames_ = enough ? enter_frames_ + 1 : 0;
      // Without commands (no dead reckoning) the blind travel is the speed's.
      if (!crops && !dead_reckoning_) blind_distance_m_ += speed_mps(sel) * dt_s;
      if (enter_frames_ >= std::max(1, config_.frames_to_enter)) {
        std::ostringstream what;
        what << "row " << rows_followed_ + 1 << " found, " << sel.inside.size()
             << " crops in the window";
        transition(stamp_s, NavState::kFollowRow, what.str());
        follow_distance_m_ = 0.0;
        row_end_known_ = false;
        gap_bridged_ = false;
        search_near_window_ = false;
        row_track_.clear();
        exit_shift_started_ = false;
        distance_without_row_m_ = 0.0;
        spacing_sum_m_ = 0.0;
        spacing_frames_ = 0;
        out.reset_controller = true;
      } else if (blind_distance_m_ > config_.enter_max_distance_m) {
        std::ostringstream what;
        what << "no crops in the window after " << blind_distance_m_ << " m: no further row";
        done_reason_ = rows_followed_ > 0 ? "field done" : "no row found";
        finished_field_ = rows_followed_ > 0;
        done_cause_ = finished_field_ ? DoneCause::kFieldDone : DoneCause::kNoRowFound;
        transition(stamp_s, NavState::kDone, what.str());
      }
      break;
    }
    case NavState::kFollowRow:
    case NavState::kExitRow: {
      remember_row_crops(camera_, sel);
      if (state_ == NavState::kFollowRow) {
        // The speed actually commanded (it may be capped or ramping), else the cruise speed.
        follow_distance_m_ += (dead_reckoning_ ? speed_now_mps_ : config_.forward_speed_mps) * dt_s;
        note_row_end(sel, false);
        record_driven_path();
      } else {
        note_row_end(sel, true);
        // Plants after a gap on the row's line, seen by the camera we left: the row goes on.
        // Back to following with that camera (as when it sees the row again, below); a plant
        // or two there and then the row end make it the row's last plant.
        if (dead_reckoning_ && !exit_shift_started_) {
          const CameraId left = other(camera_);
          Detections frame;
          if (detect(left, frame) && extend_row_past_gap(left, select(left, frame))) {
            camera_ = left;
            std::ostringstream what;
            what << "a plant on the row's line " << -distance_past_row_end_m()
                 << " m ahead, seen by the " << to_string(camera_) << " camera: it was a gap";
            transition(stamp_s, NavState::kFollowRow, what.str());
            --rows_followed_;
            entry_on_line_ = false;
            sel = select(camera_, frame);
            empty_frames_ = 0;
            out.reset_controller = true;
            break;
          }
        }
        // Shift as soon as the robot, braking from its speed, halts exit_overshoot_m past the
        // row's last plant.
        if (dead_reckoning_ && row_end_known_ &&
            distance_past_row_end_m() + stopping_distance_m() >= config_.exit_overshoot_m) {
          std::ostringstream why;
          why << "past the row end by " << distance_past_row_end_m() << " m, halting in "
              << stopping_distance_m() << " m";
          leave_row(stamp_s, detect, primary, sel, out, why.str());
          break;
        }
        // s_curve: the robot leaves the row's line from just before its last plant, so a gap
        // must be told from the row end then, not at the halt: the camera we left is asked on
        // every frame of the move (a 0.9 m gap was taken for the end and the robot came back
        // to the row 0.25 m off it).
        if (exit_shift_started_ && resume_after_gap(stamp_s, detect, sel, out)) break;
        // The reverse path asks on every frame too, but only a row-like line of crops counts
        // before the halt: after a gap a short, sparse stretch of the row (its last plants)
        // passed the camera we left on the way out, and at the halt it looked beyond the row's
        // real end (gap_runs.yaml seed 1, Husky: 0.9 m gap, then 4 plants: taken for the end,
        // the next two rows were entered 0.9 m late).
        // Only with the area evidence on: without it any three blobs in line are a "row"
        // (noise with row_min_area_m2 0 turned the robot back onto a row it had to leave).
        if (!exit_shift_started_ && dead_reckoning_ && row_end_known_ &&
            config_.row_min_area_m2 > 0.0 && resume_after_gap(stamp_s, detect, sel, out, true))
          break;
      }
      if (empty_frames_ < switch_frames) break;
      // With dead reckoning the planned halt decides (above): an empty window this early may
      // be missing plants or a gap, which the camera we left can only tell farther on. But
      // blobs that pass for plants now and then (noise with only the contrast test) keep
      // moving the row end and the halt away: after exit_overshoot_m plus the view's length of
      // exit_row the empty windows decide again (the robot followed noise off the field).
      if (state_ == NavState::kExitRow && dead_reckoning_ && row_end_known_) {
        double near_x, far_x;
        view_extent(camera_, near_x, far_x);
        if (exit_travel_m_ < config_.exit_overshoot_m + std::abs(far_x - near_x)) break;
      }
      if (state_ == NavState::kExitRow) {
        leave_row(stamp_s, detect, primary, sel, out, "both cameras empty");
        break;
      }
      // The primary camera lost the row: ask the secondary one.
      const CameraId secondary = other(camera_);
      Detections second;
      if (!detect(secondary, second)) second.clear();
      Selection sel2 = select(secondary, second);
      const bool crops2 =
          static_cast<int>(sel2.inside.size()) >= std::max(1, config_.min_crops_for_fit);
      if (crops2) {
        ++rows_followed_;
        camera_ = secondary;
        std::ostringstream what;
        what << "end of row " << rows_followed_ << ": " << to_string(other(camera_))
             << " camera empty, " << to_string(camera_) << " camera sees " << sel2.inside.size()
             << " crops";
        transition(stamp_s, NavState::kExitRow, what.str());
        sel = std::move(sel2);
        empty_frames_ = 0;
        out.reset_controller = true;
      } else if (follow_distance_m_ < kMinRowFollowM) {
        // Just after entering: the first crops at the image edge came and went (bumpy ground,
        // the robot swinging onto the row). Keep entering instead of giving up.
        std::ostringstream what;
        what << "window empty after " << follow_distance_m_ << " m of the row: entering again";
        transition(stamp_s, NavState::kEnterRow, what.str());
        blind_distance_m_ += follow_distance_m_;
        // A row seen for real (plants on several frames each), then a gap: the search goes on
        // along its line for at least a gap's length (gap_runs.yaml seed 0, row 2: a plant or
        // two at the row's start, then ~1 m without any, and the search, counted from the
        // shift, gave up on the row).
        int plants = 0;
        for (const GapCrop& g : row_track_)
          plants += g.frames >= std::max(1, config_.frames_to_enter) ? 1 : 0;
        if (config_.max_gap_m > 0.0 && plants >= kGapSearchMinCrops) {
          blind_distance_m_ = std::min(
              blind_distance_m_, config_.enter_max_distance_m - config_.max_gap_m - kGapSearchOnM);
          search_near_window_ = true;
          near_window_frames_ = 0;
        }
        enter_frames_ = 0;
        empty_frames_ = 0;
        out.reset_controller = true;
      } else if (drove_past_row_end()) {
        // Neither window holds a plant, but the last one left the view through its near edge:
        // the robot drove past it (missing plants at the row end, a gap longer than what the
        // other camera sees). The row end or a gap, not a lost row: exit_row decides at the
        // planned halt, asking the camera we left (it sees the row again after a gap).
        ++rows_followed_;
        camera_ = secondary;
        std::ostringstream what;
        what << "end of row " << rows_followed_ << " or a gap: both windows empty, the last plant "
             << distance_past_row_end_m() << " m behind";
        transition(stamp_s, NavState::kExitRow, what.str());
        sel = std::move(sel2);
        empty_frames_ = 0;
        out.reset_controller = true;
      } else {
        done_reason_ = "lost the row";
        done_cause_ = DoneCause::kRowLost;
        transition(stamp_s, NavState::kDone, "window empty in both cameras while following");
      }
      break;
    }
    case NavState::kDone:
      break;
  }

  const bool row_held =
      !sel.inside.empty() && (state_ == NavState::kFollowRow || state_ == NavState::kExitRow);
  if (row_held) distance_without_row_m_ = 0.0;
  if (state_ != NavState::kDone && distance_without_row_m_ > config_.headland_max_m) {
    std::ostringstream what;
    what << distance_without_row_m_ << " m without a row (headland_max_m " << config_.headland_max_m
         << ")";
    if (state_ == NavState::kEnterRow && rows_followed_ > 0) {
      // The same end as enter_max_distance_m, met earlier: no further row.
      done_reason_ = "field done";
      finished_field_ = true;
      done_cause_ = DoneCause::kFieldDone;
      what << ": no further row";
    } else if (state_ == NavState::kEnterRow) {
      done_reason_ = "no row found";
      done_cause_ = DoneCause::kNoRowFound;
    } else {
      done_reason_ = "lost the row";
      done_cause_ = DoneCause::kRowLost;
      what << ": lost the row";
    }
    transition(stamp_s, NavState::kDone, what.str());
  }

  out.state = state_;
  out.camera = camera_;
  if (state_ == NavState::kDone) return out;
  out.v_ref_mps = direction_ * speed_mps(sel);
  out.plants_seen = sel.plants;
  // Past a bridged gap the camera behind still sees the plants before it, 1-2 m back at the
  // far edge of its view: their fit turned the window 0.1-0.2 rad off a bending row, and the
  // robot drove that line blind through the gap and the overshoot, 0.3 m off the row at the
  // halt (gap_runs.yaml, s_shape, seed 0, Husky: 1 of 4 rows). The window the bridge laid
  // through the plant after the gap, along the remembered row, is kept; only crops past the
  // gap's start move it.
  Selection past_gap;
  if (state_ == NavState::kExitRow && gap_bridged_) {
    past_gap = sel;
    std::erase_if(past_gap.inside, [&](const GroundCrop& c) {
      return direction_ * (c.x_m - gap_start_x_m_) < kGapMinPastM;
    });
  }
  const bool fitted =
      fit_and_track(camera_, state_ == NavState::kExitRow && gap_bridged_ ? past_gap : sel, out);
  if (!fitted && state_ == NavState::kEnterRow && config_.steer_blind_to_window &&
      rows_followed_ > 0)
    window_feature(camera_, out);
  const bool exiting = state_ == NavState::kExitRow;
  using Steering = NavigationConfig::ExitSteering;
  out.servo = out.has_feature && (!exiting || config_.exit_steering == Steering::kServo);

  // Without crops the window is the dead-reckoned row line: holding the heading on it keeps
  // the robot on the row through a gap.
  if (exiting && config_.exit_steering == Steering::kHeading &&
      (out.crops_in_window >= 2 || dead_reckoning_)) {
    // The window's slope is the row's direction in R: turn to make it zero.
    // Past the last plant the robot may turn away from the next row (see exit_turn_rad).
    const double target_rad = distance_past_row_end_m() > 0.0 && row_end_known_
                                  ? -config_.next_row_side * direction_ * config_.exit_turn_rad
                                  : 0.0;
    out.omega_radps = config_.heading_gain_per_s * (std::atan(window_.slope) + target_rad);
  }
  if ((config_.s_curve_headland || config_.geometric_entry) && dead_reckoning_)
    s_curve_steering(sel, fitted, out);
  // The controller's filters (the ibvs row-feature filter) are for the fitted row while
  // following: servoing onto the dead-reckoned window or a row just found, smoothing lagged
  // (it predicts with the command before the limiter, which clamps there), so outside
  // follow_row the controller starts afresh each frame.
  if (out.servo && state_ != NavState::kFollowRow) out.reset_controller = true;
  if (config_.estimate_row_spacing && state_ == NavState::kFollowRow) observe_neighbours(sel);
  return out;
}

}  // namespace cropnav
