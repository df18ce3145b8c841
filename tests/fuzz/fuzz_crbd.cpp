// Fuzzes the CRBD ground-truth reader (.crp) and the scoring that uses what it read. The first
// two bytes choose the image size (so line counts above and below the height are both tried),
// the rest is the file.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "cropnav/tools/crbd.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const int width = 8 + data[0] * 2;   // 8..518 px
  const int height = 1 + data[1] * 2;  // 1..511 px
  const std::string body(reinterpret_cast<const char*>(data + 2), size - 2);
  const auto path = cropnav::fuzz::temp_dir() / "ground_truth.crp";
  cropnav::fuzz::write_file(path, body);

  cropnav::tools::CrbdGroundTruth gt;
  std::string error;
  if (!cropnav::tools::read_crp(path.string(), width, height, gt, error)) {
    if (error.empty()) std::abort();  // a refusal names its reason
    return 0;
  }
  if (gt.v0 < 0 || gt.v0 >= height || gt.c.size() != gt.d.size() ||
      static_cast<int>(gt.c.size()) != height - gt.v0) {
    std::abort();
  }
  // Score a plausible detection (a straight row through the bottom centre) and no detection.
  cropnav::tools::RowsResult rows;
  cropnav::RowLine line;
  line.u0_px = (width - 1) / 2.0;
  line.v0_px = height - 1.0;
  line.u1_px = (width - 1) / 2.0 + 3.0;
  line.v1_px = 0.0;
  rows.rows.push_back(line);
  rows.tracked = 0;
  const cropnav::tools::CrbdImageScore detected = cropnav::tools::score_crbd_image(gt, rows);
  const cropnav::tools::CrbdImageScore none = cropnav::tools::score_crbd_image(gt, {});
  if (!(detected.tracked_error >= 0.0 && detected.tracked_error <= 1.0) ||
      !(detected.crda >= 0.0 && detected.crda <= 1.0 + 1e-9) || none.success) {
    std::abort();
  }
  cropnav::tools::summarize_crbd({detected, none});
  return 0;
}
