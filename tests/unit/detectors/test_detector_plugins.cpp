// The exg and hough detector plugins, loaded through the plugin host from the build tree:
// plant centres and areas on a synthetic frame, row lines on a synthetic field and on real
// CRBD photographs, and frames they cannot use (gray, 1x1, broken stride, huge).
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <utility>
#include <vector>

#include "cropnav/core/config.hpp"
#include "cropnav/core/host.hpp"
#include "synthetic_field.hpp"

using namespace cropnav;

namespace {

std::shared_ptr<Detector> make(const std::string& name, const std::vector<Override>& sets = {}) {
  PluginHost host(std::vector<std::string>{CROPNAV_PLUGIN_DIR});
  std::shared_ptr<Detector> det = host.create_detector(name);
  det->configure(params_from_overrides(det->parameters(), sets, "test"));
  return det;
}

ImageView view(const cv::Mat& m, PixelFormat format) {
  return ImageView{m.data, m.cols, m.rows, static_cast<int>(m.step[0]), format, 0.0};
}

double row_u(const RowLine& r, double v) { return r.u_at(v); }

}  // namespace

TEST_CASE("exg finds plant centres and areas, drops specks", "[exg]") {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(60, 90, 120));  // BGR soil
  const cv::Scalar green(40, 160, 50);
  cv::circle(img, {80, 60}, 10, green, cv::FILLED);
  cv::circle(img, {200, 120}, 14, green, cv::FILLED);
  cv::circle(img, {260, 200}, 8, green, cv::FILLED);
  img.at<cv::Vec3b>(30, 300) = cv::Vec3b(40, 160, 50);  // a one-pixel speck
  auto det = make("exg");
  Detections out;
  DetectOptions opt;
  opt.want_mask = true;
  det->detect(view(img, PixelFormat::kBgr8), opt, out);
  REQUIRE(out.plants.size() == 3);
  const double want[3][3] = {{80, 60, 10}, {200, 120, 14}, {260, 200, 8}};
  for (const auto& w : want) {
    bool found = false;
    for (const auto& p : out.plants) {
      if (std::hypot(p.u_px - w[0], p.v_px - w[1]) < 1.0) {
        found = true;
        CHECK(p.area_px == Approx(M_PI * w[2] * w[2]).epsilon(0.2));
      }
    }
    CHECK(found);
  }
  CHECK(out.rows.empty());
  REQUIRE(out.mask_width == 320);
  REQUIRE(out.mask_height == 240);
  CHECK(out.mask[120 * 320 + 200] == 255);
  CHECK(out.mask[5 * 320 + 5] == 0);

  // The same frame in RGB order gives the same plants.
  cv::Mat rgb;
  cv::cvtColor(img, rgb, cv::COLOR_BGR2RGB);
  Detections out_rgb;
  det->detect(view(rgb, PixelFormat::kRgb8), {}, out_rgb);
  REQUIRE(out_rgb.plants.size() == 3);
  CHECK(out_rgb.mask.empty());
  for (std::size_t i = 0; i < out.plants.size(); ++i) {
    CHECK(out_rgb.plants[i].u_px == Approx(out.plants[i].u_px));
    CHECK(out_rgb.plants[i].v_px == Approx(out.plants[i].v_px));
  }
}

TEST_CASE("exg options: normalized form and a fixed threshold", "[exg]") {
  cv::Mat img(120, 160, CV_8UC3, cv::Scalar(60, 90, 120));
  cv::circle(img, {80, 60}, 12, cv::Scalar(40, 160, 50), cv::FILLED);
  Detections out;
  make("exg", {{"form", "normalized"}})->detect(view(img, PixelFormat::kBgr8), {}, out);
  CHECK(out.plants.size() == 1);
  // A fixed threshold above the plant's ExG (2*160-50-40 = 230) finds nothing.
  make("exg", {{"threshold", "240"}})->detect(view(img, PixelFormat::kBgr8), {}, out);
  CHECK(out.plants.empty());
  make("exg", {{"threshold", "100"}})->detect(view(img, PixelFormat::kBgr8), {}, out);
  CHECK(out.plants.size() == 1);
  // Out-of-range and unknown parameters are refused by the host's validation.
  auto det = make("exg");
  CHECK_THROWS_AS(params_from_overrides(det->parameters(), {{"min_area_px", "-1"}}, "t"),
                  ConfigError);
  CHECK_THROWS_AS(params_from_overrides(det->parameters(), {{"no_such_key", "1"}}, "t"),
                  ConfigError);
}

TEST_CASE("detectors give empty detections for frames they cannot use", "[exg][hough]") {
  for (const char* name : {"exg", "hough"}) {
    auto det = make(name);
    Detections out;
    out.plants.push_back({1, 1, 1});  // stale content must be cleared
    cv::Mat gray(240, 320, CV_8UC1, cv::Scalar(128));
    det->detect(view(gray, PixelFormat::kGray8), {}, out);
    CHECK(out.plants.empty());
    CHECK(out.rows.empty());
    CHECK(out.tracked_row == -1);
    cv::Mat one(1, 1, CV_8UC3, cv::Scalar(40, 160, 50));
    det->detect(view(one, PixelFormat::kBgr8), {}, out);
    CHECK(out.rows.empty());
    det->detect(ImageView{}, {}, out);
    CHECK(out.plants.empty());
    ImageView bad = view(one, PixelFormat::kBgr8);
    bad.stride_bytes = 1;  // shorter than a row
    det->detect(bad, {}, out);
    CHECK(out.plants.empty());
  }
}

TEST_CASE("a very wide frame is downscaled and plant positions scale back", "[exg]") {
  cv::Mat img(1500, 4000, CV_8UC3, cv::Scalar(60, 90, 120));
  cv::circle(img, {1000, 700}, 60, cv::Scalar(40, 160, 50), cv::FILLED);
  Detections out;
  make("exg")->detect(view(img, PixelFormat::kBgr8), {}, out);
  REQUIRE(out.plants.size() == 1);
  CHECK(out.plants[0].u_px == Approx(1000).margin(3));
  CHECK(out.plants[0].v_px == Approx(700).margin(3));
  CHECK(out.plants[0].area_px == Approx(M_PI * 60 * 60).epsilon(0.1));
}

TEST_CASE("hough finds every row of a synthetic field, weeds or not", "[hough]") {
  test::SyntheticField field;
  field.weeds = 60;
  const cv::Mat img = field.render(true);
  // Both refit point sources: mask runs (default) and plant centres.
  const std::string points = GENERATE(std::string("runs"), std::string("plants"));
  INFO("row_points=" << points);
  auto det = make("hough", {{"row_points", points}});
  Detections out;
  det->detect(view(img, PixelFormat::kRgb8), {}, out);
  const double v_b = field.height_px - 1.0;
  // Rows crossing the bottom edge: k = -2..1 (k = 2 crosses at 630 < 640 as well).
  int expected = 0;
  for (int k = -field.rows_each_side; k <= field.rows_each_side; ++k)
    expected += field.row_bottom_u(k) >= 0 && field.row_bottom_u(k) < field.width_px;
  REQUIRE(static_cast<int>(out.rows.size()) == expected);
  for (const RowLine& r : out.rows) {
    // Each row matches one true row over the lower half of the frame, within 3 px.
    double best = 1e9;
    for (int k = -field.rows_each_side; k <= field.rows_each_side; ++k) {
      double worst = 0;
      for (double v = field.height_px / 2.0; v <= v_b; v += 10)
        worst = std::max(worst, std::abs(row_u(r, v) - field.row_u(k, v)));
      best = std::min(best, worst);
    }
    CHECK(best < 3.0);
    CHECK(r.v0_px >= r.v1_px);  // bottom end first
  }
  REQUIRE(out.tracked_row >= 0);
  CHECK(row_u(out.rows[out.tracked_row], v_b) == Approx(field.centre_row_u_px).margin(3.0));

  // Deterministic: the same frame gives the same rows.
  Detections again;
  det->detect(view(img, PixelFormat::kRgb8), {}, again);
  REQUIRE(again.rows.size() == out.rows.size());
  for (std::size_t i = 0; i < out.rows.size(); ++i) CHECK(again.rows[i].u0_px == out.rows[i].u0_px);
}

TEST_CASE("hough reports rows that bend together as curves", "[hough]") {
  test::SyntheticField field;
  field.bend_px = 60.0;  // 60 px to the right at the top, 15 px half-way up
  const cv::Mat img = field.render();
  // Worst distance over v = 0.2 H .. H - 1 of each reported row to its nearest true row.
  auto worst_of = [&](const Detections& out) {
    double worst_all = 0.0;
    for (const RowLine& r : out.rows) {
      double best = 1e9;
      for (int k = -field.rows_each_side; k <= field.rows_each_side; ++k) {
        double worst = 0;
        for (double v = 0.2 * field.height_px; v <= field.height_px - 1.0; v += 5)
          worst = std::max(worst, std::abs(row_u(r, v) - field.row_u(k, v)));
        best = std::min(best, worst);
      }
      worst_all = std::max(worst_all, best);
    }
    return worst_all;
  };
  Detections curves, lines;
  make("hough")->detect(view(img, PixelFormat::kBgr8), {}, curves);
  make("hough", {{"row_shape", "line"}})->detect(view(img, PixelFormat::kBgr8), {}, lines);
  REQUIRE(curves.rows.size() >= 4);
  REQUIRE(lines.rows.size() == curves.rows.size());
  INFO("worst px: curves " << worst_of(curves) << ", lines " << worst_of(lines));
  CHECK(worst_of(curves) < 5.0);
  CHECK(worst_of(curves) < 0.7 * worst_of(lines));
  // Bent to the right going up: mid-way the curve is left of its chord.
  for (const RowLine& r : curves.rows) CHECK(r.bend_px < -3.0);
  for (const RowLine& r : lines.rows) CHECK(r.straight());
  REQUIRE(curves.tracked_row >= 0);
  CHECK(row_u(curves.rows[curves.tracked_row], field.height_px - 1.0) ==
        Approx(field.centre_row_u_px).margin(5.0));
}

TEST_CASE("hough on a real CRBD photograph", "[hough]") {
  const std::string path =
      std::string(CROPNAV_SHARED_DATA_DIR) + "/real_rows/crbd/images/crop_row_001.JPG";
  const cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
  REQUIRE(!img.empty());
  Detections out;
  make("hough")->detect(view(img, PixelFormat::kBgr8), {}, out);
  // Ground truth (crop_row_001.crp, bottom row): rows at 160 + c + k d = 159.9 + k 111.6.
  REQUIRE(out.tracked_row >= 0);
  CHECK(row_u(out.rows[out.tracked_row], 239) == Approx(159.9).margin(8.0));
  CHECK(out.rows.size() >= 3);
}

// CRBD 020 is a near-tie: ground truth (crop_row_020.crp, bottom row) puts rows at
// 159.5 - 60.3 = 99.2 and 203.9 px, 60.3 and 44.4 px from the centre, so the right row is
// tracked. The rows' cubics, pulled by the far rows, cross the bottom at about 103 and 208
// px (56.5 / 48.7 px: within 10 % of the gap, so left); the straight lattice refitted on the
// bottom half of the frame (tracked_bottom_frac) gets the right one.
TEST_CASE("hough picks the tracked row from the bottom of the frame on a near-tie", "[hough]") {
  const std::string path =
      std::string(CROPNAV_SHARED_DATA_DIR) + "/real_rows/crbd/images/crop_row_020.JPG";
  const cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
  REQUIRE(!img.empty());
  Detections out;
  make("hough")->detect(view(img, PixelFormat::kBgr8), {}, out);
  REQUIRE(out.tracked_row >= 0);
  CHECK(row_u(out.rows[out.tracked_row], 239) == Approx(203.9).margin(8.0));
  // The rows' own crossings (the previous rule) track the left row.
  Detections curves;
  make("hough", {{"tracked_bottom_frac", "0"}})->detect(view(img, PixelFormat::kBgr8), {}, curves);
  REQUIRE(curves.tracked_row >= 0);
  CHECK(row_u(curves.rows[curves.tracked_row], 239) == Approx(99.2).margin(8.0));
}

// CRBD 195 (a validation image): rows in a strong S. The bottom lattice (tracked_bottom_frac)
// used to start from the model's tangent at the bottom row, which is more than half a spacing
// off at mid-height there, and its fit numbered the rows one off: the row left of the right
// one was tracked (error 0.98). It now starts from the model's secant over the bottom half
// and is renumbered to the model at the bottom row. Ground truth (crop_row_195.crp, bottom
// row): rows at 159.5 + 25.8 + k 70.4, so 185.3 (25.8 px from the centre) is tracked.
TEST_CASE("hough numbers the bottom lattice's rows as the model's on S-curved rows", "[hough]") {
  const std::string path =
      std::string(CROPNAV_SHARED_DATA_DIR) + "/real_rows/crbd/images/crop_row_195.JPG";
  const cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
  REQUIRE(!img.empty());
  Detections out;
  make("hough")->detect(view(img, PixelFormat::kBgr8), {}, out);
  REQUIRE(out.tracked_row >= 0);
  CHECK(row_u(out.rows[out.tracked_row], 239) == Approx(185.3).margin(8.0));
}

namespace {

// Ground truth of a CRBD image, (c, d) per image row from v0 = 240 - N down (crbd README).
std::vector<std::pair<double, double>> crbd_truth(const std::string& number, int& v0) {
  std::ifstream in(std::string(CROPNAV_SHARED_DATA_DIR) + "/real_rows/crbd/gt/crop_row_" + number +
                   ".crp");
  std::vector<std::pair<double, double>> gt;
  double c = 0.0, d = 0.0;
  while (in >> c >> d) gt.emplace_back(c, d);
  v0 = 240 - static_cast<int>(gt.size());
  return gt;
}

}  // namespace

// CRBD 160 (development): wide rows with vegetated inter-rows; the lattice was found at half
// the rows' spacing (every other row on the strip between two rows, CRDA 0.26). The double
// spacing check refits the lattice of every other row and keeps it, as the index lies more
// coherently on its rows. Ground truth (crop_row_160.crp, bottom row): spacing 120.0 px.
TEST_CASE("hough undoes a lattice at half the rows' spacing", "[hough]") {
  const std::string path =
      std::string(CROPNAV_SHARED_DATA_DIR) + "/real_rows/crbd/images/crop_row_160.JPG";
  const cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
  REQUIRE(!img.empty());
  auto bottom_spacing = [&](const std::vector<Override>& sets) {
    Detections out;
    make("hough", sets)->detect(view(img, PixelFormat::kBgr8), {}, out);
    REQUIRE(out.tracked_row >= 0);
    REQUIRE(out.rows.size() >= 2);
    const std::size_t t = static_cast<std::size_t>(out.tracked_row);
    const std::size_t n = t + 1 < out.rows.size() ? t + 1 : t - 1;
    return std::abs(row_u(out.rows[n], 239) - row_u(out.rows[t], 239));
  };
  CHECK(bottom_spacing({}) == Approx(120.0).epsilon(0.12));
  CHECK(bottom_spacing({{"double_spacing_check", "false"}}) == Approx(60.0).epsilon(0.15));
}

// Each row's own t^2 and t^3 terms (row_refine_prior) follow the far rows better than the
// joint model alone: CRBD 004 (development), the tracked row and its neighbours over the top
// third of the ground truth, mean error 0.038 spacings with the model's curves, about 0.02
// refined.
TEST_CASE("hough refines each row's far part on its own", "[hough]") {
  const std::string path =
      std::string(CROPNAV_SHARED_DATA_DIR) + "/real_rows/crbd/images/crop_row_004.jpg";
  const cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
  REQUIRE(!img.empty());
  int v0 = 0;
  const auto gt = crbd_truth("004", v0);
  REQUIRE(gt.size() > 100);
  auto top_error = [&](const std::vector<Override>& sets) {
    Detections out;
    make("hough", sets)->detect(view(img, PixelFormat::kBgr8), {}, out);
    REQUIRE(out.tracked_row >= 1);
    REQUIRE(out.tracked_row + 1 < static_cast<int>(out.rows.size()));
    const auto [c_b, d_b] = gt.back();
    const double k_t = std::round(
        (row_u(out.rows[static_cast<std::size_t>(out.tracked_row)], 239) - 159.5 - c_b) / d_b);
    double sum = 0.0;
    int n = 0;
    for (int dk = -1; dk <= 1; ++dk) {
      const RowLine& r = out.rows[static_cast<std::size_t>(out.tracked_row + dk)];
      for (std::size_t i = 0; i < gt.size() / 3; ++i) {
        const double v = v0 + static_cast<double>(i);
        if (v < std::min(r.v0_px, r.v1_px)) continue;
        const auto [c, d] = gt[i];
        sum += std::abs(row_u(r, v) - (159.5 + c + (k_t + dk) * d)) / d;
        ++n;
      }
    }
    REQUIRE(n > 50);
    return sum / n;
  };
  const double refined = top_error({});
  const double joint = top_error({{"row_refine_prior", "1e6"}});
  CHECK(refined < 0.8 * joint);
  CHECK(refined < 0.03);
}

// The hough detector keeps the last few profile readings of a frame (the same model is read
// more than once a frame); a frame's rows must not depend on the frames before it. CRBD 160
// (a lattice at half the spacing, refitted at twice it) and 195 (rows that slip toward the
// top) exercise the readings most; 001 is read fresh and after them.
TEST_CASE("hough: a frame's rows do not depend on the frames before it", "[hough]") {
  auto read = [](const char* number) {
    const std::string dir = std::string(CROPNAV_SHARED_DATA_DIR) + "/real_rows/crbd/images/";
    cv::Mat img = cv::imread(dir + "crop_row_" + number + ".JPG", cv::IMREAD_UNCHANGED);
    if (img.empty()) img = cv::imread(dir + "crop_row_" + number + ".jpg", cv::IMREAD_UNCHANGED);
    return img;
  };
  const cv::Mat a = read("001"), b = read("160"), c = read("195");
  REQUIRE(!a.empty());
  REQUIRE(!b.empty());
  REQUIRE(!c.empty());
  auto same = [](const Detections& x, const Detections& y) {
    REQUIRE(x.rows.size() == y.rows.size());
    CHECK(x.tracked_row == y.tracked_row);
    for (std::size_t i = 0; i < x.rows.size(); ++i) {
      CHECK(x.rows[i].u0_px == y.rows[i].u0_px);
      CHECK(x.rows[i].v0_px == y.rows[i].v0_px);
      CHECK(x.rows[i].u1_px == y.rows[i].u1_px);
      CHECK(x.rows[i].v1_px == y.rows[i].v1_px);
      CHECK(x.rows[i].bend_px == y.rows[i].bend_px);
      CHECK(x.rows[i].s_bend_px == y.rows[i].s_bend_px);
      CHECK(x.rows[i].support == y.rows[i].support);
    }
  };
  for (const cv::Mat* img : {&a, &b, &c}) {
    Detections fresh, after;
    make("hough")->detect(view(*img, PixelFormat::kBgr8), {}, fresh);
    REQUIRE(!fresh.rows.empty());
    const std::shared_ptr<Detector> det = make("hough");
    for (const cv::Mat* before : {&a, &b, &c})
      det->detect(view(*before, PixelFormat::kBgr8), {}, after);
    det->detect(view(*img, PixelFormat::kBgr8), {}, after);
    same(fresh, after);
  }
}

// Lens distortion compresses the outer rows (barrel: most at the frame's top and bottom
// edges), so an even-spacing lattice fitted on every row with the same weight misplaces the
// central ones, the tracked row and its neighbours. The profile fits weight points toward the
// centre column (centre_weight_frac), so the central rows follow the drawn ones more closely.
TEST_CASE("hough weights the profile fits toward the centre under barrel distortion", "[hough]") {
  test::SyntheticField field;
  field.barrel_per_px2 = 4e-7;  // 6 % at the corners of 640 x 480
  field.rows_each_side = 3;
  const cv::Mat img = field.render();
  // Mean error (px) over v = 0.3 H .. H - 1 of the tracked row and its two neighbours against
  // the drawn rows k = -1, 0, 1.
  auto central_error = [&](const std::vector<Override>& sets) {
    Detections out;
    make("hough", sets)->detect(view(img, PixelFormat::kBgr8), {}, out);
    REQUIRE(out.tracked_row >= 1);
    REQUIRE(out.tracked_row + 1 < static_cast<int>(out.rows.size()));
    double sum = 0.0;
    int n = 0;
    for (int k = -1; k <= 1; ++k)
      for (double v = 0.3 * field.height_px; v <= field.height_px - 1.0; v += 4.0) {
        sum += std::abs(row_u(out.rows[static_cast<std::size_t>(out.tracked_row + k)], v) -
                        field.drawn_row_u(k, v));
        ++n;
      }
    return sum / n;
  };
  const double weighted = central_error({{"centre_weight_frac", "0.35"}}), even = central_error({});
  INFO("central rows' mean error px: centre-weighted " << weighted << ", even " << even);
  CHECK(weighted < 0.9 * even);  // measured 0.86 against 1.08 px
  CHECK(weighted < 2.0);
}

// The profile rounds end once a round moved no row by more than profile_stop_px: with a stop
// no round can pass, the first round ends them (the rows of a single round), and with the
// stop off every round runs.
TEST_CASE("hough ends the profile rounds once the rows settle", "[hough]") {
  const std::string path =
      std::string(CROPNAV_SHARED_DATA_DIR) + "/real_rows/crbd/images/crop_row_004.jpg";
  const cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
  REQUIRE(!img.empty());
  auto rows_of = [&](const std::vector<Override>& sets) {
    Detections out;
    make("hough", sets)->detect(view(img, PixelFormat::kBgr8), {}, out);
    REQUIRE(!out.rows.empty());
    return out;
  };
  auto same = [](const Detections& x, const Detections& y) {
    if (x.rows.size() != y.rows.size() || x.tracked_row != y.tracked_row) return false;
    for (std::size_t i = 0; i < x.rows.size(); ++i)
      if (x.rows[i].u0_px != y.rows[i].u0_px || x.rows[i].u1_px != y.rows[i].u1_px ||
          x.rows[i].bend_px != y.rows[i].bend_px || x.rows[i].s_bend_px != y.rows[i].s_bend_px)
        return false;
    return true;
  };
  const Detections one = rows_of({{"profile_iterations", "1"}, {"profile_stop_px", "0"}});
  const Detections ten = rows_of({{"profile_iterations", "10"}, {"profile_stop_px", "0"}});
  const Detections stopped = rows_of({{"profile_iterations", "10"}, {"profile_stop_px", "100"}});
  CHECK(same(stopped, one));
  CHECK_FALSE(same(ten, one));  // the rounds do move the rows, so the stop is what ended them
}

// Thin rows at 0.07 of the width (as CRBD `174`, 21 px at 320): below the comb's smallest
// spacing (min_spacing_frac 0.1), so every start is a wrong lattice on which almost none of
// the index lies. The wrong-lattice rescue (rescue_coherence) also searches the starts' combs
// down to half that spacing and keeps the most coherent lattice.
TEST_CASE("hough finds rows finer than the comb's smallest spacing", "[hough]") {
  test::SyntheticField field;
  field.bottom_spacing_px = 45.0;  // 0.07 of 640
  field.centre_row_u_px = 330.0;
  field.rows_each_side = 12;
  field.plant_radius_bottom_px = 4.0;
  field.plant_step_frac = 0.03;
  const cv::Mat img = field.render();
  auto spacing_and_error = [&](const std::vector<Override>& sets, double& error_px) {
    Detections out;
    make("hough", sets)->detect(view(img, PixelFormat::kBgr8), {}, out);
    error_px = 1e9;
    if (out.tracked_row < 0 || out.rows.size() < 2) return 0.0;
    const std::size_t t = static_cast<std::size_t>(out.tracked_row);
    const std::size_t n = t + 1 < out.rows.size() ? t + 1 : t - 1;
    const double v_b = field.height_px - 1.0;
    error_px = std::abs(row_u(out.rows[t], v_b) - field.centre_row_u_px);
    return std::abs(row_u(out.rows[n], v_b) - row_u(out.rows[t], v_b));
  };
  double error_px = 0.0, old_error_px = 0.0;
  const double spacing = spacing_and_error({}, error_px);
  const double old_spacing = spacing_and_error({{"rescue_coherence", "0"}}, old_error_px);
  INFO("spacing " << spacing << " px (without the rescue " << old_spacing << "), tracked "
                  << error_px << " px off (" << old_error_px << ")");
  CHECK(spacing == Approx(field.bottom_spacing_px).epsilon(0.1));
  CHECK(error_px < 5.0);
  CHECK(std::abs(old_spacing - field.bottom_spacing_px) > 0.2 * field.bottom_spacing_px);
}

// CRBD 174 (development): thin seedling rows in a strong S at 21 px spacing. Every start of
// the comb is a wrong lattice (coherence 0.06, its rows leaning off the side of the frame);
// the rescue's finer comb finds the spacing (coherence 0.23). Over the bottom half the rows
// then still curve by 0.6 spacings away from a straight line, so the straight bottom lattice
// (step 5c) settled half a spacing beside the rows; its part is halved until the rows are
// straight there (bottom_straight_max). Ground truth (crop_row_174.crp, bottom row): rows at
// 159.5 + 6.1 + k 21.2, so 165.6 is tracked.
TEST_CASE("hough finds thin S-curved rows at a fine spacing (CRBD 174)", "[hough]") {
  const std::string path =
      std::string(CROPNAV_SHARED_DATA_DIR) + "/real_rows/crbd/images/crop_row_174.jpg";
  const cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
  REQUIRE(!img.empty());
  auto tracked_bottom = [&](const std::vector<Override>& sets, double& spacing) {
    Detections out;
    make("hough", sets)->detect(view(img, PixelFormat::kBgr8), {}, out);
    spacing = 0.0;
    if (out.tracked_row < 0 || out.rows.size() < 2) return -1e9;
    const std::size_t t = static_cast<std::size_t>(out.tracked_row);
    const std::size_t n = t + 1 < out.rows.size() ? t + 1 : t - 1;
    spacing = std::abs(row_u(out.rows[n], 239) - row_u(out.rows[t], 239));
    return row_u(out.rows[t], 239);
  };
  double spacing = 0.0;
  CHECK(tracked_bottom({}, spacing) == Approx(165.6).margin(3.0));
  CHECK(spacing == Approx(21.2).margin(2.0));
  // Without the rescue: the wrong lattice (spacing and tracked row far off).
  const double old_u = tracked_bottom({{"rescue_coherence", "0"}}, spacing);
  CHECK((std::abs(old_u - 165.6) > 5.0 || std::abs(spacing - 21.2) > 5.0));
  // With the rescue but the bottom lattice over the whole bottom half: about half a spacing
  // off.
  CHECK(std::abs(tracked_bottom({{"bottom_straight_max", "0"}}, spacing) - 165.6) > 5.0);
}
