// Running a detector plugin on image files, shared by `cropnav detect` and `cropnav eval-rows`:
// image loading with clear errors, the detector set-up from --set overrides, the rows to
// report (the detector's own, or for plant-only detectors the core's robust row fit in a
// window centred in the image), the tracked-row rule, JSON lines and overlays.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "cropnav/core/host.hpp"
#include "cropnav/core/plugin.hpp"

namespace cropnav::tools {

/// Creates detector `name` (from `library` when given) and configures it with the validated
/// overrides. Throws ConfigError (bad --set, configure() refused) or PluginError.
std::shared_ptr<Detector> make_detector(const PluginHost& host, const std::string& name,
                                        const std::string& library,
                                        const std::vector<std::string>& sets);

/// Loads an image for a detector: 8-bit BGR (3 channels, also from 4-channel or 16-bit files)
/// or 8-bit gray. Returns false with `error` set (naming nothing: the caller adds the path)
/// for a missing, unreadable or empty file, a directory, a FIFO/socket/device (never opened,
/// so it can not block), and a cut-off JPEG (no FF D9 end marker), PNG (no IEND chunk) or
/// BMP (shorter than its header says), which OpenCV would decode with a grey or black tail.
bool load_frame(const std::string& path, cv::Mat& image, std::string& error);

/// An ImageView onto `image` (BGR or gray), no copy.
ImageView view_of(const cv::Mat& image);

/// u of a row at image row v (its curve through both ends, extended; RowLine::u_at).
double row_u_at(const RowLine& row, double v_px);

/// The rows to report and the tracked one. Detectors that output rows are taken as they are;
/// for plant-only detectors every row is the core's robust row fit in a window (half-width
/// window_half_frac of the width) over the lower 55 % of the frame, the windows placed every
/// half-width across the bottom from the centre outwards (fits with bottom crossings closer
/// than a half-width are one row), sorted left to right; the tracked row follows
/// tracked_by_bottom_crossing.
struct RowsResult {
  std::vector<RowLine> rows;
  int tracked = -1;
};

/// The tracked-row rule, on the rows' crossings of the bottom image row (`bottom_u_px`, any
/// order): the crossing nearest `centre_u_px`; when the second nearest is within
/// `tie_frac` of their distance apart (both equally near, up to tie_frac of the spacing)
/// the left one (smaller u) wins. Returns the index into bottom_u_px, or -1 when empty.
int tracked_by_bottom_crossing(const std::vector<double>& bottom_u_px, double centre_u_px,
                               double tie_frac = 0.1);
RowsResult rows_for(const Detections& det, int width, int height, double window_half_frac = 0.125);

/// One JSON object (no trailing newline) in the `cropnav detect --json` format.
std::string detection_json(const std::string& image_name, int width, int height,
                           const Detections& det, const RowsResult& rows);

/// Draws mask outline, plants, rows and the tracked row onto a BGR copy of `image`.
cv::Mat draw_detection(const cv::Mat& image, const Detections& det, const RowsResult& rows);

/// The file name of a path (no directory).
std::string file_name_of(const std::string& path);
/// The file name without its last extension.
std::string stem_of(const std::string& path);

}  // namespace cropnav::tools
