// A synthetic crop-row benchmark in the CRBD layout: camera images of a simulated field from
// random poses, each with ground truth in the `.crp` format of the Crop Row Benchmark Dataset
// (see shared/data/real_rows/crbd/README.md), so `cropnav eval-rows --crbd DIR` scores a
// detector on simulated images exactly as on the real photographs.
//
// API in short:
//   DatasetOptions options;  options.count = 200;  options.out_width_px = 320; ...
//   DatasetSummary s = write_dataset(scenario, "out/ds", options, &std::cerr);
//   // out/ds/images/crop_row_001.png ..., out/ds/gt/crop_row_001.crp ..., out/ds/poses.csv
//
// Ground truth (per image row v, bottom up): each true row's centre polyline is placed on the
// robot's ground plane (exact on flat ground; on rough ground the plane under the robot, off by
// the terrain's height differences) and projected through the camera model; c(v) is the
// tracked row's crossing (the row nearest the bottom centre) relative to the image centre on
// the data set's pixel-edge scale, d(v) the least-squares spacing of its neighbours' crossings
// (the rows of a simulated field are not exactly evenly spaced: c is exact, the neighbours are
// as close as one spacing per row allows). Rows count up to `max_distance_m` from the camera;
// the ground truth starts at the highest image row where the tracked row and at least one
// neighbour still cross and the spacing is at least `min_spacing_px`.
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "cropnav/core/config.hpp"
#include "cropnav/tools/crbd.hpp"

namespace cropnav::tools {

struct DatasetOptions {
  int count = 0;          // images to write, >= 1
  int out_width_px = 0;   // 0: the camera's own size
  int out_height_px = 0;  //
  CameraId camera = CameraId::kFront;
  std::uint64_t seed = 0;           // pose and field draws; image i uses its own field seed
  double lateral_max_frac = 0.5;    // lateral offset U(-f, f) x the row spacing
  double yaw_max_deg = 10.0;        // heading U(-max, max) relative to the row
  double max_distance_m = 12.0;     // ground truth no further than this from the camera
  double min_spacing_px = 2.0;      // ground truth only where rows are this far apart
  int max_attempts_per_image = 20;  // poses tried before giving up on an image
};

/// The pose drawn for one image (world keys of the sim backend's `start.*` group).
struct DatasetPose {
  int index = 0;                 // 1-based image number
  std::uint64_t field_seed = 0;  // run seed the backend was started with
  int row = 0;
  double distance_into_row_m = 0.0;  // robot origin this far past the row start
  double lateral_offset_m = 0.0;     // to the left of the row centre
  double yaw_deg = 0.0;
  int attempts = 1;  // poses drawn before this one gave ground truth
};

struct DatasetSummary {
  int written = 0;
  std::vector<DatasetPose> poses;
  std::filesystem::path images_dir, gt_dir;
  double seconds = 0.0;
};

/// Ground truth of an image taken by `camera` from the true pose T_world_robot (row-major 4x4)
/// among the field rows `rows`, for an image scaled to out_width x out_height (the camera's
/// own size gives the camera's pixels). False with `why` when the view holds no usable ground
/// truth (no row crossing the bottom edge, fewer than two rows in view).
bool crbd_ground_truth_for_view(const CameraSetup& camera, const double T_world_robot[16],
                                const std::vector<GroundTruthRow>& rows, int out_width_px,
                                int out_height_px, const DatasetOptions& options,
                                CrbdGroundTruth& gt, std::string& why);

/// The `.crp` text of `gt` (CRLF lines "c<TAB>d", v0..H-1, as the data set writes them).
std::string crp_text(const CrbdGroundTruth& gt);

/// Writes DIR/images/crop_row_NNN.png, DIR/gt/crop_row_NNN.crp (NNN = 1..count, zero-padded to
/// at least three digits), DIR/poses.csv and DIR/preview.png (the first images with their
/// ground-truth rows drawn). The backend must be simulated (ground truth, true_view). Progress
/// lines go to `progress` when not null. Throws ConfigError on a backend without ground truth
/// or options out of range, std::runtime_error when a pose finds no ground truth after
/// `max_attempts_per_image` draws or a file cannot be written.
DatasetSummary write_dataset(const Scenario& scenario, const std::filesystem::path& dir,
                             const DatasetOptions& options, std::ostream* progress);

}  // namespace cropnav::tools
