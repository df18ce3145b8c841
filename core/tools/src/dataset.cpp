// See dataset.hpp.
#include "cropnav/tools/dataset.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "cropnav/core/camera_model.hpp"
#include "cropnav/tools/files.hpp"

namespace cropnav::tools {
namespace {

constexpr int kNeighbourRows = 6;  // rows on each side of the tracked one that count

// Deterministic 64-bit mixing (splitmix64's finaliser): the pose draws and the field seeds.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Uniform in [0, 1) from a counter-based stream: draw `k` of image `i`.
double uniform01(std::uint64_t seed, int i, int k) {
  const std::uint64_t h = mix(mix(seed ^ 0xDA7A5E7ull) + static_cast<std::uint64_t>(i) * 131 +
                              static_cast<std::uint64_t>(k));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

// One row's centre polyline in the image: per point its image position and its depth, for
// points in front of the camera within reach.
struct ProjectedRow {
  int row = 0;
  std::vector<double> u, v, depth;
};

ProjectedRow project_row(const CameraSetup& camera, const double T[16], const GroundTruthRow& row,
                         int index, double near_m, double max_distance_m) {
  // The robot's ground plane in W: through the robot origin, normal = the robot's z axis.
  const double n[3] = {T[2], T[6], T[10]};
  const double t[3] = {T[3], T[7], T[11]};
  ProjectedRow out;
  out.row = index;
  const CameraInRobot rc = camera_in_robot(camera.mount);
  for (std::size_t i = 0; i < row.x_m.size(); ++i) {
    const double dx = row.x_m[i] - t[0], dy = row.y_m[i] - t[1];
    if (std::fabs(n[2]) < 1e-6) break;
    const double dz = -(n[0] * dx + n[1] * dy) / n[2];
    // p_R = R^T (p_W - t)
    const Vec3 p_robot{T[0] * dx + T[4] * dy + T[8] * dz, T[1] * dx + T[5] * dy + T[9] * dz,
                       T[2] * dx + T[6] * dy + T[10] * dz};
    const double ex = p_robot.x - rc.t_robot_camera.x, ey = p_robot.y - rc.t_robot_camera.y,
                 ez = p_robot.z - rc.t_robot_camera.z;
    const double depth =
        rc.R_robot_camera[2] * ex + rc.R_robot_camera[5] * ey + rc.R_robot_camera[8] * ez;  // z_C
    const double range = std::sqrt(ex * ex + ey * ey + ez * ez);
    double u = 0.0, v = 0.0;
    if (depth > near_m && range <= max_distance_m && project_robot_point(camera, p_robot, u, v)) {
      out.u.push_back(u);
      out.v.push_back(v);
      out.depth.push_back(depth);
    } else {
      // A gap in the visible part: mark it so no segment bridges it.
      out.u.push_back(std::numeric_limits<double>::quiet_NaN());
      out.v.push_back(std::numeric_limits<double>::quiet_NaN());
      out.depth.push_back(std::numeric_limits<double>::quiet_NaN());
    }
  }
  return out;
}

// Where the projected row crosses image row v (camera pixels): the nearest crossing.
bool crossing(const ProjectedRow& row, double v, double& u) {
  double best_depth = std::numeric_limits<double>::infinity();
  bool found = false;
  for (std::size_t i = 0; i + 1 < row.v.size(); ++i) {
    const double v0 = row.v[i], v1 = row.v[i + 1];
    if (!std::isfinite(v0) || !std::isfinite(v1)) continue;
    if ((v0 - v) * (v1 - v) > 0.0 || v0 == v1) continue;
    const double s = (v - v0) / (v1 - v0);
    const double depth = row.depth[i] + s * (row.depth[i + 1] - row.depth[i]);
    if (depth < best_depth) {
      best_depth = depth;
      u = row.u[i] + s * (row.u[i + 1] - row.u[i]);
      found = true;
    }
  }
  return found;
}

std::string number_name(int index, int count) {
  const int digits = std::max(3, static_cast<int>(std::to_string(count).size()));
  std::string s = std::to_string(index);
  return "crop_row_" + std::string(static_cast<std::size_t>(digits) - s.size(), '0') + s;
}

cv::Mat to_bgr(const ImageView& view) {
  const int type = view.format == PixelFormat::kGray8 ? CV_8UC1 : CV_8UC3;
  const cv::Mat wrapped(view.height, view.width, type, const_cast<std::uint8_t*>(view.data),
                        static_cast<std::size_t>(view.stride_bytes));
  cv::Mat bgr;
  if (view.format == PixelFormat::kRgb8) {
    cv::cvtColor(wrapped, bgr, cv::COLOR_RGB2BGR);
  } else if (view.format == PixelFormat::kGray8) {
    cv::cvtColor(wrapped, bgr, cv::COLOR_GRAY2BGR);
  } else {
    bgr = wrapped.clone();
  }
  return bgr;
}

void draw_ground_truth(cv::Mat& image, const CrbdGroundTruth& gt) {
  for (int v = gt.v0; v < gt.height; ++v) {
    const double d = gt.spacing(v);
    const double centre = 0.5 * (gt.width - 1) + gt.c[static_cast<std::size_t>(v - gt.v0)];
    const int k_lo = static_cast<int>(std::floor(-centre / d)) - 1;
    const int k_hi = static_cast<int>(std::ceil((gt.width - 1 - centre) / d)) + 1;
    for (int k = k_lo; k <= k_hi; ++k) {
      const int u = static_cast<int>(std::lround(gt.u(k, v)));
      if (u < 0 || u >= gt.width) continue;
      const cv::Vec3b colour = k == 0 ? cv::Vec3b(0, 255, 255) : cv::Vec3b(255, 0, 255);
      image.at<cv::Vec3b>(v, u) = colour;
    }
  }
}

}  // namespace

bool crbd_ground_truth_for_view(const CameraSetup& camera, const double T_world_robot[16],
                                const std::vector<GroundTruthRow>& rows, int out_width_px,
                                int out_height_px, const DatasetOptions& options,
                                CrbdGroundTruth& gt, std::string& why) {
  const CameraIntrinsics& in = camera.intrinsics;
  const double sx = static_cast<double>(out_width_px) / in.width_px;
  const double sy = static_cast<double>(out_height_px) / in.height_px;
  std::vector<ProjectedRow> projected;
  projected.reserve(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    projected.push_back(project_row(camera, T_world_robot, rows[r], static_cast<int>(r), 0.05,
                                    options.max_distance_m));
  }
  // Camera pixel-centre coordinates of output pixel-centre coordinate x at scale s.
  const auto to_camera = [](double x, double s) { return (x + 0.5) / s - 0.5; };
  const auto to_output = [](double x, double s) { return (x + 0.5) * s - 0.5; };
  const double centre_out = 0.5 * (out_width_px - 1);

  // The tracked row: the one crossing the bottom edge nearest the bottom centre.
  const double v_bottom = to_camera(out_height_px - 1, sy);
  int tracked = -1;
  double best = std::numeric_limits<double>::infinity();
  for (const ProjectedRow& row : projected) {
    double u = 0.0;
    if (!crossing(row, v_bottom, u)) continue;
    const double off = std::fabs(to_output(u, sx) - centre_out);
    if (off < best) {
      best = off;
      tracked = row.row;
    }
  }
  if (tracked < 0) {
    why = "no row crosses the bottom edge of the image";
    return false;
  }
  gt = CrbdGroundTruth{};
  gt.width = out_width_px;
  gt.height = out_height_px;
  std::vector<double> c_bottom_up, d_bottom_up;
  for (int v_out = out_height_px - 1; v_out >= 0; --v_out) {
    const double v = to_camera(v_out, sy);
    double u_ref = 0.0;
    if (!crossing(projected[static_cast<std::size_t>(tracked)], v, u_ref)) break;
    const double u_ref_out = to_output(u_ref, sx);
    // Spacing: least squares of u_k - u_ref = k d over the neighbours that cross.
    double num = 0.0, den = 0.0;
    for (int k = -kNeighbourRows; k <= kNeighbourRows; ++k) {
      const int r = tracked + k;
      if (k == 0 || r < 0 || r >= static_cast<int>(projected.size())) continue;
      double u = 0.0;
      if (!crossing(projected[static_cast<std::size_t>(r)], v, u)) continue;
      num += k * (to_output(u, sx) - u_ref_out);
      den += static_cast<double>(k) * k;
    }
    if (den == 0.0) break;
    // The field's row index may grow leftwards in the image; the data set's k grows to the
    // right, and only the set of rows matters.
    const double d = std::fabs(num / den);
    if (!(d >= options.min_spacing_px) || !std::isfinite(d)) break;
    c_bottom_up.push_back(u_ref_out - centre_out);
    d_bottom_up.push_back(d);
  }
  if (c_bottom_up.empty()) {
    why = "fewer than two rows in view at the bottom edge";
    return false;
  }
  gt.c.assign(c_bottom_up.rbegin(), c_bottom_up.rend());
  gt.d.assign(d_bottom_up.rbegin(), d_bottom_up.rend());
  gt.v0 = out_height_px - static_cast<int>(gt.c.size());
  return true;
}

std::string crp_text(const CrbdGroundTruth& gt) {
  std::string text;
  char line[96];
  for (std::size_t i = 0; i < gt.c.size(); ++i) {
    std::snprintf(line, sizeof line, "%.6f\t%.6f\r\n", gt.c[i], gt.d[i]);
    text += line;
  }
  return text;
}

DatasetSummary write_dataset(const Scenario& scenario, const std::filesystem::path& dir,
                             const DatasetOptions& options, std::ostream* progress) {
  if (options.count < 1 || options.count > 1000000)
    throw ConfigError("--dataset: the image count must be in [1, 1000000], got " +
                      std::to_string(options.count));
  if ((options.out_width_px == 0) != (options.out_height_px == 0) || options.out_width_px < 0 ||
      options.out_height_px < 0 || options.out_width_px > 8192 || options.out_height_px > 8192)
    throw ConfigError("--image-size: width and height must both be given, in [16, 8192]");
  Backend& backend = *scenario.backend_plugin;
  if (!backend.simulated())
    throw ConfigError("--dataset needs a simulated backend (ground truth), not '" +
                      scenario.backend.plugin + "'");
  const auto t0 = std::chrono::steady_clock::now();
  DatasetSummary summary;
  summary.images_dir = dir / "images";
  summary.gt_dir = dir / "gt";
  std::filesystem::create_directories(summary.images_dir);
  std::filesystem::create_directories(summary.gt_dir);

  const int rows = static_cast<int>(scenario.world.get_int("field.rows"));
  const double length_m = scenario.world.get_double("field.row_length_m");
  const double spacing_m = scenario.world.get_double("field.row_spacing_m");
  // Rows with a neighbour on each side where the field has them (the data set's photographs
  // show rows on both sides of the tracked one).
  const int row_lo = rows >= 3 ? 1 : 0, row_hi = rows >= 3 ? rows - 2 : rows - 1;
  // Far enough into the row that the view ahead is rows, not headland, where the row allows.
  const double along_lo_m = std::min(0.3, 0.5 * length_m);
  const double along_hi_m = std::max(along_lo_m, length_m - 4.0);

  std::vector<cv::Mat> preview;
  std::ostringstream poses_csv;
  poses_csv << "image,field_seed,row,distance_into_row_m,lateral_offset_m,yaw_deg,attempts\n";
  ParamSet world = scenario.world;
  for (int i = 1; i <= options.count; ++i) {
    DatasetPose pose;
    pose.index = i;
    ImageView frame;
    TrueView view;
    CrbdGroundTruth gt;
    std::string why;
    bool ok = false;
    for (int attempt = 0; attempt < options.max_attempts_per_image && !ok; ++attempt) {
      const int base = attempt * 8;
      pose.attempts = attempt + 1;
      pose.field_seed = mix(options.seed * 1000003ull + static_cast<std::uint64_t>(i) * 7919ull +
                            static_cast<std::uint64_t>(attempt)) &
                        0xFFFFFFFFull;
      pose.row =
          row_lo + std::min(row_hi - row_lo, static_cast<int>(uniform01(options.seed, i, base) *
                                                              (row_hi - row_lo + 1)));
      pose.distance_into_row_m =
          along_lo_m + uniform01(options.seed, i, base + 1) * (along_hi_m - along_lo_m);
      pose.lateral_offset_m =
          options.lateral_max_frac * spacing_m * (2.0 * uniform01(options.seed, i, base + 2) - 1.0);
      pose.yaw_deg = options.yaw_max_deg * (2.0 * uniform01(options.seed, i, base + 3) - 1.0);
      world.set("start.row", ParamValue(static_cast<std::int64_t>(pose.row)));
      world.set("start.distance_m", ParamValue(-pose.distance_into_row_m));
      world.set("start.lateral_offset_m", ParamValue(pose.lateral_offset_m));
      world.set("start.yaw_deg", ParamValue(pose.yaw_deg));
      try {
        backend.start(*scenario.robot_plugin, world, pose.field_seed);
      } catch (const std::invalid_argument& e) {
        throw ConfigError(scenario.source_file + ": " + e.what());
      }
      if (!backend.grab(options.camera, frame))
        throw std::runtime_error(std::string("backend gave no ") + to_string(options.camera) +
                                 " frame: " + backend.why());
      if (!backend.true_view(frame, view) || !backend.ground_truth())
        throw ConfigError("backend '" + scenario.backend.plugin + "' has no ground truth");
      const int w = options.out_width_px ? options.out_width_px : frame.width;
      const int h = options.out_height_px ? options.out_height_px : frame.height;
      ok = crbd_ground_truth_for_view(view.camera, view.T_world_robot, backend.ground_truth()->rows,
                                      w, h, options, gt, why);
    }
    if (!ok) {
      backend.stop();
      throw std::runtime_error("image " + std::to_string(i) + ": no pose with ground truth in " +
                               std::to_string(options.max_attempts_per_image) +
                               " tries (last: " + why + ")");
    }
    cv::Mat image = to_bgr(frame);
    if (image.cols != gt.width || image.rows != gt.height) {
      cv::Mat scaled;
      cv::resize(image, scaled, cv::Size(gt.width, gt.height), 0, 0, cv::INTER_AREA);
      image = scaled;
    }
    const std::string name = number_name(i, options.count);
    write_image_file(summary.images_dir / (name + ".png"), image);
    write_text_file(summary.gt_dir / (name + ".crp"), crp_text(gt));
    if (preview.size() < 12) {
      cv::Mat marked = image.clone();
      draw_ground_truth(marked, gt);
      preview.push_back(marked);
    }
    char line[160];
    std::snprintf(line, sizeof line, "%d,%llu,%d,%.4f,%.4f,%.3f,%d\n", i,
                  static_cast<unsigned long long>(pose.field_seed), pose.row,
                  pose.distance_into_row_m, pose.lateral_offset_m, pose.yaw_deg, pose.attempts);
    poses_csv << line;
    summary.poses.push_back(pose);
    ++summary.written;
    if (progress && (i == options.count || i % 10 == 0)) {
      *progress << "dataset: " << i << "/" << options.count << " images\n" << std::flush;
    }
  }
  backend.stop();
  write_text_file(dir / "poses.csv", poses_csv.str());
  if (!preview.empty()) {
    // Up to 4 x 3 tiles of the same size.
    const int cols = std::min<int>(4, static_cast<int>(preview.size()));
    const int rows_n = (static_cast<int>(preview.size()) + cols - 1) / cols;
    const cv::Size tile = preview[0].size();
    cv::Mat sheet(tile.height * rows_n, tile.width * cols, CV_8UC3, cv::Scalar(255, 255, 255));
    for (std::size_t k = 0; k < preview.size(); ++k) {
      const int r = static_cast<int>(k) / cols, c = static_cast<int>(k) % cols;
      preview[k].copyTo(sheet(cv::Rect(c * tile.width, r * tile.height, tile.width, tile.height)));
    }
    write_image_file(dir / "preview.png", sheet);
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

}  // namespace cropnav::tools
