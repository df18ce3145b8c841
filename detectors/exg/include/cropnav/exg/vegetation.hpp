// Vegetation segmentation shared by the `exg` and `hough` detector plugins: Excess Green
// index, Otsu (or fixed) threshold, morphological clean-up, connected components, plant
// centres. Internal to the detector plugins (links OpenCV); not part of the core SDK.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "cropnav/core/param_binding.hpp"
#include "cropnav/core/params.hpp"
#include "cropnav/core/types.hpp"
#include "cropnav/exg/canopy_split.hpp"

namespace cropnav::exg {

enum class ExgForm : int {
  kExcessGreen = 0,  // 2G - R - B on 8-bit levels
  kNormalized = 1,   // 255 * (2g - r - b) with chromatic coordinates r = R/(R+G+B), ...
};

struct VegetationParams {
  ExgForm form = ExgForm::kExcessGreen;
  // Threshold on the ExG value (both forms are on the scale -510..510). nullopt: Otsu.
  std::optional<double> fixed_threshold;
  // Otsu's threshold is raised to at least this, so a frame of bare soil is not split in two.
  double min_threshold = 12.0;
  // Sensor noise: the ExG noise is estimated per frame (a robust, edge-insensitive estimate);
  // above denoise_min_noise_exg the ExG image is box-filtered before thresholding, with the
  // smallest odd kernel that brings the noise down to denoise_target_noise_exg (at most
  // denoise_max_px), and the threshold is raised to noise_threshold_sigmas times the noise
  // that remains. Without it per-pixel noise of sigma 15 levels (ExG sigma ~37) left hundreds
  // of speck blobs per frame that the navigation followed as rows. Clean frames (noise below
  // the floor) are segmented exactly as without it.
  bool denoise = true;
  double denoise_min_noise_exg = 6.0;
  double denoise_target_noise_exg = 3.0;
  int denoise_max_px = 15;
  double noise_threshold_sigmas = 4.0;
  int open_px = 3;            // opening kernel (removes specks); 0 or 1 = off
  int close_px = 5;           // closing kernel (joins leaves of one plant); 0 or 1 = off
  double min_area_px = 12.0;  // blobs (and band pieces) smaller than this are dropped
  // Blobs taller than 2 * band_height_px that are elongated (height > 1.5 width: continuous
  // row strips in real photographs) or too wide for one plant (merged rows near the horizon)
  // give one centre per horizontal band of this height instead of one for the whole blob.
  // 0 = off.
  int band_height_px = 16;
  // Crop residue (straw: R > G > B) has a positive ExG (~ +36 when lit) and in plant-free
  // frames Otsu splits it from the soil; a living leaf is greener than it is red. A blob whose
  // mean R - G (8-bit levels) is above this is dropped as residue. Needs the channel order
  // (segment_vegetation's format); 255 = off.
  double residue_red_excess = 10.0;
  double max_blob_width_frac = 0.3;  // pieces wider than this fraction of the frame are dropped
  int max_process_width_px = 1280;   // wider frames are downscaled first (results scaled back)
  CanopyParams canopy;               // closed canopy (canopy_split.hpp)

  template <class V>
  void visit(V& v) {
    v.choice("form", form,
             Choices<ExgForm>{{"excess_green", ExgForm::kExcessGreen},
                              {"normalized", ExgForm::kNormalized}},
             "ExG on raw levels (2G-R-B) or on chromatic coordinates (2g-r-b)");
    v.field("threshold", fixed_threshold, Unit{"ExG"}, Range{-510.0, 510.0},
            "fixed ExG threshold (-510..510 scale); absent: Otsu");
    v.field("min_threshold", min_threshold, Unit{"ExG"}, Range{-510.0, 510.0},
            "lower bound on Otsu's threshold (keeps bare soil from being split)");
    v.choice("denoise", denoise, Choices<bool>{{"auto", true}, {"off", false}},
             "auto: box-filter ExG before thresholding when the frame's noise is above "
             "denoise_min_noise_exg; off: never");
    v.field("denoise_min_noise_exg", denoise_min_noise_exg, Unit{"ExG"}, Range{0.0, 510.0},
            "estimated ExG noise sigma above which the frame is denoised");
    v.field("denoise_target_noise_exg", denoise_target_noise_exg, Unit{"ExG"}, Range{0.5, 510.0},
            "noise sigma the box filter aims for (sets its size)");
    v.field("denoise_max_px", denoise_max_px, Unit{"px"}, Range{3, 63},
            "largest box filter (odd sizes; an even value acts as the odd one below)");
    v.field("noise_threshold_sigmas", noise_threshold_sigmas, Unit{""}, Range{0.0, 20.0},
            "when denoised, the threshold is at least this many remaining noise sigmas");
    v.field("open_px", open_px, Unit{"px"}, Range{0, 31},
            "opening kernel size (removes specks), 0 = off");
    v.field("close_px", close_px, Unit{"px"}, Range{0, 31},
            "closing kernel size (joins leaves of one plant), 0 = off");
    v.field("min_area_px", min_area_px, Unit{"px"}, Range{0.0, 1e7},
            "blobs and band pieces with fewer pixels are dropped");
    v.field("band_height_px", band_height_px, Unit{"px"}, Range{0, 4096},
            "blobs taller than twice this give one centre per band of this height, 0 = off");
    v.field("residue_red_excess", residue_red_excess, Unit{"levels"}, Range{-255.0, 255.0},
            "blobs whose mean R - G is above this are crop residue (straw) and dropped; 255 = off");
    v.field("max_blob_width_frac", max_blob_width_frac, Unit{""}, Range{0.01, 1.0},
            "pieces wider than this fraction of the frame width are dropped");
    v.field("max_process_width_px", max_process_width_px, Unit{"px"}, Range{16, 100000},
            "frames wider than this are downscaled before processing");
    canopy.visit(v);
  }
};

// The parameters above are declared once, in VegetationParams::visit, and shared by both
// plugins (same names): specs_of(defaults) and config_from<VegetationParams>(params).

/// One horizontal run of mask pixels [x0, x1) on row y, and the blob it belongs to.
struct Run {
  int y, x0, x1;
  int blob;   // index into VegetationScratch::blobs after the first labelling
  bool keep;  // takes part in the current labelling
};
/// A connected blob: area (pixels), pixel-coordinate sums, bounding box (inclusive).
struct Blob {
  double area, sum_x, sum_y;
  int x0, x1, y0, y1;
  bool split;                        // cut into bands
  double sum_red_minus_green = 0.0;  // over the blob's pixels (8-bit levels), for the residue test
};

/// Reusable buffers, so a detector allocates nothing per frame after the first.
struct VegetationScratch {
  cv::Mat resized, exg8, mask, tmp;
  std::vector<Run> runs;
  std::vector<int> row_first;  // index of the first run of each row (+ one past the end)
  std::vector<int> parent, root_blob;
  std::vector<Blob> blobs;
};

struct VegetationResult {
  std::vector<PlantDetection> plants;  // frame pixel coordinates
  double threshold = 0.0;              // ExG threshold used (Otsu or fixed)
  double noise_exg = 0.0;              // estimated ExG noise sigma of the frame
  int denoise_px = 0;                  // box filter applied before thresholding (0: none)
  double scale = 1.0;                  // frame pixels per processed pixel
  cv::Mat mask;                        // processed-resolution mask (0/255); shares scratch
};

/// Segments a 3-channel 8-bit frame, RGB or BGR (both ExG forms are symmetric in R and B).
/// The residue test (residue_red_excess) tells R from B by `format` (kRgb8 or kBgr8).
void segment_vegetation(const cv::Mat& frame, const VegetationParams& params,
                        VegetationScratch& scratch, VegetationResult& result,
                        PixelFormat format = PixelFormat::kRgb8);

/// Wraps an ImageView in a cv::Mat header without copying. Returns an empty Mat for a view
/// that is empty, not 3-channel, or has an impossible stride.
cv::Mat wrap_color_view(const ImageView& frame);

/// Robust estimate of the white-noise sigma of an 8-bit ExG code image, in ExG units: the
/// median absolute response to Immerkaer's Laplacian difference kernel (zero on planes and
/// smooth shading, 6 sigma std on white noise) over every other row. Median, not mean, so
/// plant edges (a minority of pixels) barely move it.
double estimate_exg_noise(const cv::Mat& exg8);

/// Copies `mask` (any resolution) into `out` at frame size (nearest-neighbour).
void export_mask(const cv::Mat& mask, int width, int height, Detections& out);

}  // namespace cropnav::exg
