// Closed canopy (rows whose plants touch, issue 12): the two ways the plain segmentation loses
// the row there, and their repair. Internal to the vegetation segmentation (vegetation.cpp
// calls both); see detectors/exg/README.md, "Closed canopy".
//
// 1. Shadowed canopy. When vegetation fills most of the frame, Otsu's two classes are no
//    longer soil and plants but lit and shadowed leaves (the robot's shadow covers the row
//    under the camera): the row being followed drops out of the mask. The threshold is lowered
//    to the floor (min_threshold; soil is below it lit or shadowed) when the pixels between
//    the floor and Otsu's threshold are many and vegetation by hue (chromatic ExG), not straw.
// 2. Merged rows. In a frame mostly covered by vegetation, a piece wider than
//    max_blob_width_frac of the frame (a row of large plants under the camera, or rows joined
//    by their leaves) is cut at the valleys of its column coverage (mask pixels per column):
//    one centre per part up to part_width_frac of the frame width.
// 3. Large rows. Outside such frames a wide piece that is solid (solid_min_fill of its box) is
//    one row of large plants near the camera (stage 0.8 from the headland): cut the same way.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "cropnav/core/param_binding.hpp"
#include "cropnav/core/types.hpp"

namespace cropnav::exg {

struct CanopyParams {
  // Shadowed canopy: pixels between the soil/shadow valley and Otsu's threshold must be at
  // least this fraction of the frame, with a chromatic ExG (255 (2g - r - b)) of at least
  // shadow_min_chroma_exg, for the threshold to drop to that valley. 0 = off.
  double shadow_min_frac = 0.05;
  double shadow_min_chroma_exg = 100.0;
  // Merged rows, only in frames whose mask covers at least min_cover_frac (closed canopy;
  // elsewhere wide pieces are dropped as before): a piece wider than max_blob_width_frac is cut
  // where its smoothed column coverage falls below valley_frac of its peak (0: not cut), and
  // each part up to part_width_frac of the frame width (a row of large plants under the
  // camera) gives one centre.
  double min_cover_frac = 0.5;
  double valley_frac = 0.5;
  double part_width_frac = 0.6;
  // Outside closed-canopy frames, a wide piece whose mask fills at least solid_min_fill of its
  // bounding box is one row of large plants (stage 0.8 seen from the headland), not rows
  // merging towards the horizon nor a net of weeds (CRBD): it is split the same way. 0 = off
  // (wide pieces are only split in closed-canopy frames): the default here, the exg plugin sets
  // 0.8 (hough's lattice lost CRBD dev 015 with it).
  double solid_min_fill = 0.0;

  template <class V>
  void visit(V& v) {
    v.field("canopy_shadow_min_frac", shadow_min_frac, Unit{""}, Range{0.0, 1.0},
            "closed canopy: fraction of the frame between soil and Otsu's threshold, green by "
            "hue, that lowers the threshold to the soil valley; 0 = off");
    v.field("canopy_shadow_min_chroma_exg", shadow_min_chroma_exg, Unit{"ExG"},
            Range{-510.0, 510.0},
            "closed canopy: chromatic ExG those pixels need on average to count as leaves");
    v.field("canopy_min_cover_frac", min_cover_frac, Unit{""}, Range{0.0, 1.0},
            "merged rows: mask fraction of the frame from which wide pieces are split, not "
            "dropped");
    v.field("canopy_valley_frac", valley_frac, Unit{""}, Range{0.0, 1.0},
            "merged rows: a too-wide piece is cut where its column coverage falls below this "
            "fraction of its peak; 0 = not cut");
    v.field("canopy_part_width_frac", part_width_frac, Unit{""}, Range{0.01, 1.0},
            "merged rows: widest part that still gives a centre (fraction of the frame width)");
    v.field("canopy_solid_min_fill", solid_min_fill, Unit{""}, Range{0.0, 1.0},
            "large rows: outside closed-canopy frames, a wide piece filling at least this "
            "fraction of its bounding box is split too; 0 = off");
  }
};

/// Threshold code (8-bit ExG code, e/2 + 128) to use instead of Otsu's `otsu_code` on a frame
/// whose vegetation is split into lit and shadowed leaves; `otsu_code` itself when it is not.
/// `frame` is the 3-channel frame the codes were computed from, `floor_code` the lowest
/// threshold allowed.
double shadowed_canopy_threshold(const cv::Mat& frame, const cv::Mat& exg8, double otsu_code,
                                 double floor_code, const CanopyParams& params);

/// Plant centres of the (processed-resolution) mask inside [x0, x1] x [y0, y1] (inclusive),
/// one per part between coverage valleys, when `cover_frac` (mask pixels / frame pixels) marks
/// a closed-canopy frame or the piece is solid (`solid_min_fill`); parts wider than part_width_frac
/// of the frame (or max_width_px, if larger) or smaller than min_area_px give none. Appends to
/// `centres` in frame pixels
/// (`scale` frame pixels per processed pixel).
void split_wide_piece(const cv::Mat& mask, int x0, int x1, int y0, int y1, double max_width_px,
                      double min_area_px, double scale, double cover_frac,
                      const CanopyParams& params, std::vector<PlantDetection>& centres);

}  // namespace cropnav::exg
