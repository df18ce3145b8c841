// CRBD scoring on synthetic ground truth: a .crp written here (straight rows converging to a
// vanishing point, so every ground-truth row is exactly a line) and detections built from it.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "cropnav/tools/crbd.hpp"

namespace fs = std::filesystem;
using namespace cropnav;
using namespace cropnav::tools;

namespace {

constexpr int kW = 320, kH = 240, kLines = 200;  // ground truth for v = 40..239

// c(v), d(v) linear in v: rows converge to a vanishing point above the image.
double gt_c(int v) { return 12.0 + 0.05 * (239 - v); }
double gt_d(int v) { return 90.0 - 0.3 * (239 - v); }

fs::path write_crp(const std::string& name, const std::string& extra_line = "") {
  const fs::path dir = fs::path(CROPNAV_BINARY_DIR) / "test_out" / "crbd";
  fs::create_directories(dir);
  const fs::path path = dir / name;
  std::ofstream out(path, std::ios::binary);
  for (int v = kH - kLines; v < kH; ++v) {
    if (v == kH - kLines + 3 && !extra_line.empty()) out << extra_line << "\r\n";
    out << gt_c(v) << "\t" << gt_d(v) << "\r\n";  // CRLF as in the data set
  }
  return path;
}

CrbdGroundTruth read_gt() {
  CrbdGroundTruth gt;
  std::string error;
  REQUIRE(read_crp(write_crp("synthetic.crp").string(), kW, kH, gt, error));
  return gt;
}

// Ground-truth row k as a detected line, moved sideways by `shift_frac` of the local spacing
// (d is linear in v, so the moved row is still a line).
RowLine gt_line(const CrbdGroundTruth& gt, int k, double shift_frac) {
  RowLine r;
  r.v0_px = kH - 1;
  r.u0_px = gt.u(k, kH - 1) + shift_frac * gt.spacing(kH - 1);
  r.v1_px = gt.v0;
  r.u1_px = gt.u(k, gt.v0) + shift_frac * gt.spacing(gt.v0);
  return r;
}

RowsResult rows_of(const CrbdGroundTruth& gt, std::initializer_list<int> ks, int tracked_k,
                   double shift_frac = 0.0) {
  RowsResult rows;
  for (int k : ks) {
    if (k == tracked_k) rows.tracked = static_cast<int>(rows.rows.size());
    rows.rows.push_back(gt_line(gt, k, shift_frac));
  }
  return rows;
}

}  // namespace

TEST_CASE("read_crp reads CRLF ground truth and names a bad line", "[crbd]") {
  const CrbdGroundTruth gt = read_gt();
  CHECK(gt.v0 == kH - kLines);
  CHECK(gt.c.size() == kLines);
  // Pixel-centre scale: c = 0 is the image centre (W - 1) / 2.
  CHECK(gt.u(0, 239) == Approx(159.5 + 12.0));
  CHECK(gt.u(1, 239) == Approx(159.5 + 12.0 + 90.0));
  CrbdGroundTruth bad;
  std::string error;
  CHECK_FALSE(read_crp(write_crp("bad.crp", "1.0\tx").string(), kW, kH, bad, error));
  CHECK(error.find("line 4") != std::string::npos);
  CHECK_FALSE(read_crp(write_crp("zero.crp", "1.0\t0.1").string(), kW, kH, bad, error));
  CHECK(error.find("line 4") != std::string::npos);
  // Offsets or spacings far outside the image (they overflowed the scoring's row indices).
  for (const char* far : {"-2.6e117\t60", "1.0\t1e300", "3201\t60", "1.0\t3201"}) {
    CHECK_FALSE(read_crp(write_crp("far.crp", far).string(), kW, kH, bad, error));
    CHECK(error.find("line 4") != std::string::npos);
  }
  CHECK_FALSE(read_crp("/nonexistent/x.crp", kW, kH, bad, error));
  CHECK(error.find("missing") != std::string::npos);
  // More lines than image rows.
  CHECK_FALSE(read_crp(write_crp("tall.crp").string(), kW, 100, bad, error));
  CHECK(error.find("only 100 rows") != std::string::npos);
}

TEST_CASE("perfect rows score error 0, success and CRDA 1", "[crbd]") {
  const CrbdGroundTruth gt = read_gt();
  REQUIRE(crbd_tracked_row(gt) == 0);  // c = 12 px, d = 90 px at the bottom: row 0
  const CrbdImageScore s = score_crbd_image(gt, rows_of(gt, {-1, 0, 1}, 0));
  CHECK(s.tracked_error == Approx(0.0).margin(1e-9));
  CHECK(s.success);
  CHECK(s.heading_error_deg == Approx(0.0).margin(1e-6));
  CHECK(s.crda == Approx(1.0));
  CHECK(s.crda_shift == 0);
  // Rows crossing the bottom edge: u = 171.5 + 90 k in [-0.5, 319.5) for k = -1, 0, 1.
  CHECK(s.gt_rows == 3);
  CHECK(s.det_rows == 3);
  CHECK(s.matched == 3);
}

TEST_CASE("rows shifted by a fraction of the spacing give that error and CRDA", "[crbd]") {
  const CrbdGroundTruth gt = read_gt();
  // 0.05 spacing: error 0.05 (success), CRDA 1 - (0.05 / 0.1)^2 = 0.75.
  CrbdImageScore s = score_crbd_image(gt, rows_of(gt, {-1, 0, 1}, 0, 0.05));
  CHECK(s.tracked_error == Approx(0.05).epsilon(1e-6));
  CHECK(s.success);
  CHECK(s.crda == Approx(0.75).epsilon(1e-6));
  CHECK(s.matched == 3);
  // 0.15 spacing: a failure, and every pixel is beyond sigma, so CRDA 0.
  s = score_crbd_image(gt, rows_of(gt, {-1, 0, 1}, 0, 0.15));
  CHECK(s.tracked_error == Approx(0.15).epsilon(1e-6));
  CHECK_FALSE(s.success);
  CHECK(s.crda == Approx(0.0).margin(1e-12));
  CHECK(s.matched == 0);
}

TEST_CASE("tracking the wrong row fails; CRDA aligns the row index", "[crbd]") {
  const CrbdGroundTruth gt = read_gt();
  // Rows -1..2 detected correctly, but row 1 is the tracked one.
  const CrbdImageScore s = score_crbd_image(gt, rows_of(gt, {-1, 0, 1, 2}, 1));
  CHECK(s.tracked_error == Approx(1.0));  // one spacing off, capped at 1
  CHECK_FALSE(s.success);
  // The central rows 0, 1, 2 line up with ground-truth rows 0..2 at a shift of +1.
  CHECK(s.crda == Approx(1.0));
  CHECK(s.crda_shift == 1);
  // No tracked row: error 1, CRDA 0.
  RowsResult none = rows_of(gt, {0}, 5);
  const CrbdImageScore n = score_crbd_image(gt, none);
  CHECK(n.tracked_error == 1.0);
  CHECK(n.crda == 0.0);
  CHECK(std::isnan(n.heading_error_deg));
  // A missing neighbour scores 0 for its third of CRDA.
  const CrbdImageScore one = score_crbd_image(gt, rows_of(gt, {0}, 0));
  CHECK(one.crda == Approx(1.0 / 3.0));
}

TEST_CASE("summary pools images", "[crbd]") {
  const CrbdGroundTruth gt = read_gt();
  const std::vector<CrbdImageScore> scores{score_crbd_image(gt, rows_of(gt, {-1, 0, 1}, 0)),
                                           score_crbd_image(gt, rows_of(gt, {-1, 0, 1}, 1))};
  const CrbdSummary sum = summarize_crbd(scores);
  CHECK(sum.scored == 2);
  CHECK(sum.successes == 1);
  CHECK(sum.success_pct == Approx(50.0));
  CHECK(sum.mean_error == Approx(0.5));
  CHECK(sum.precision == Approx(1.0));
  CHECK(sum.recall == Approx(1.0));
}

TEST_CASE("tracked-row rule: nearest the centre, near-ties to the left", "[crbd]") {
  CHECK(tracked_by_bottom_crossing({}, 100.0) == -1);
  CHECK(tracked_by_bottom_crossing({40.0}, 100.0) == 0);
  // Distances 30 and 5: clearly the right one.
  CHECK(tracked_by_bottom_crossing({70.0, 105.0, 200.0}, 100.0) == 1);
  // Rows at 100 and 120, centre 110.5: distances 10.5 and 9.5 differ by 1 < 0.1 * 20.
  CHECK(tracked_by_bottom_crossing({120.0, 100.0}, 110.5) == 1);
  // Centre 112: distances 12 and 8 differ by 4 >= 2, the nearer (right) one.
  CHECK(tracked_by_bottom_crossing({120.0, 100.0}, 112.0) == 0);
}

TEST_CASE("development / validation split by image number", "[crbd]") {
  int n = 0;
  REQUIRE(crbd_image_number("crop_row_013.JPG", n));
  CHECK(n == 13);
  CHECK_FALSE(crbd_image_number("broken.jpg", n));
  // floor(n / 7) even: development.
  CHECK(in_crbd_split("crop_row_001.JPG", CrbdSplit::kDevelopment));
  CHECK(in_crbd_split("crop_row_006.JPG", CrbdSplit::kDevelopment));
  CHECK(in_crbd_split("crop_row_008.jpg", CrbdSplit::kValidation));
  CHECK(in_crbd_split("crop_row_013.JPG", CrbdSplit::kValidation));
  CHECK(in_crbd_split("crop_row_015.JPG", CrbdSplit::kDevelopment));
  CHECK_FALSE(in_crbd_split("crop_row_015.JPG", CrbdSplit::kValidation));
  CHECK(in_crbd_split("broken.jpg", CrbdSplit::kAll));
  CHECK_FALSE(in_crbd_split("broken.jpg", CrbdSplit::kDevelopment));
  CrbdSplit split = CrbdSplit::kAll;
  CHECK(parse_crbd_split("val", split));
  CHECK(split == CrbdSplit::kValidation);
  CHECK_FALSE(parse_crbd_split("test", split));
}

TEST_CASE("RowLine: a cubic through its ends, bend at the middle row, S at the quarter rows",
          "[crbd]") {
  RowLine r;
  r.u0_px = 100.0;
  r.v0_px = 239.0;
  r.u1_px = 140.0;
  r.v1_px = 39.0;
  CHECK(r.straight());
  CHECK(r.u_at(139.0) == Approx(120.0));
  CHECK(r.u_at(339.0) == Approx(80.0));  // extended beyond the bottom end
  r.bend_px = 10.0;
  r.s_bend_px = -4.0;
  CHECK_FALSE(r.straight());
  CHECK(r.u_at(239.0) == Approx(100.0));
  CHECK(r.u_at(39.0) == Approx(140.0));
  CHECK(r.u_at(139.0) == Approx(130.0));                      // chord 120 + bend
  CHECK(r.u_at(189.0) == Approx(110.0 + 0.75 * 10.0 - 4.0));  // s = 1/4: parabola + S
  CHECK(r.u_at(89.0) == Approx(130.0 + 0.75 * 10.0 + 4.0));   // s = 3/4: parabola - S
  CHECK(row_u_at(r, 189.0) == Approx(r.u_at(189.0)));
}

TEST_CASE("curved rows are scored along their curve, every image row", "[crbd]") {
  // Ground truth whose rows bend and turn (c cubic in v): a curve through them scores 0 and
  // CRDA 1; the chord through the same ends is off by up to ~12 px (0.15 spacing) mid-way.
  const fs::path dir = fs::path(CROPNAV_BINARY_DIR) / "test_out" / "crbd";
  fs::create_directories(dir);
  const fs::path path = dir / "curved.crp";
  auto t_of = [](double v) { return (239.0 - v) / 199.0; };
  auto c_of = [&](double v) {
    const double t = t_of(v);
    return 12.0 + 30.0 * t + 60.0 * t * t - 50.0 * t * t * t;
  };
  {
    std::ofstream out(path, std::ios::binary);
    for (int v = kH - kLines; v < kH; ++v) out << c_of(v) << "\t" << gt_d(v) << "\n";
  }
  CrbdGroundTruth gt;
  std::string error;
  REQUIRE(read_crp(path.string(), kW, kH, gt, error));
  RowsResult curves, chords;
  for (int k = -1; k <= 1; ++k) {
    // The cubic through the row's ends (v = 239, 40) from its values at s = 1/2 and 1/4.
    RowLine r = gt_line(gt, k, 0.0);
    chords.rows.push_back(r);
    auto u_true = [&](double v) { return 159.5 + c_of(v) + k * (90.0 - 0.3 * (239.0 - v)); };
    r.bend_px = u_true(139.5) - 0.5 * (r.u0_px + r.u1_px);
    r.s_bend_px = u_true(189.25) - (0.75 * r.u0_px + 0.25 * r.u1_px + 0.75 * r.bend_px);
    curves.rows.push_back(r);
  }
  curves.tracked = chords.tracked = 1;
  REQUIRE(crbd_tracked_row(gt) == 0);
  const CrbdImageScore s = score_crbd_image(gt, curves);
  CHECK(s.tracked_error < 1e-3);
  CHECK(s.success);
  CHECK(s.crda > 0.999);
  CHECK(s.heading_error_deg == Approx(0.0).margin(0.05));
  CHECK(s.matched == 3);
  const CrbdImageScore chord = score_crbd_image(gt, chords);
  CHECK(chord.crda < 0.7);
  CHECK(chord.tracked_error > 0.02);
}
