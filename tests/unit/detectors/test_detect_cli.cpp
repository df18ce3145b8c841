// `cropnav detect` and `cropnav eval-rows` as a user runs them: the JSON-lines format, overlays,
// --set validation, bad input (each named, the others still processed), and the real CRBD
// benchmark on all 40 images for both detectors.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <sstream>

#include "files.hpp"
#include "synthetic_field.hpp"

namespace fs = std::filesystem;

namespace {

using cropnav::test::slurp;

struct Result {
  int exit_code = -1;
  std::string out, err;
};

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(CROPNAV_BINARY_DIR) / "tests" / "tmp_detectors" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Single-quoted for the shell.
std::string q(const fs::path& p) {
  std::string quoted = "'";
  quoted += p.string();
  quoted += "'";
  return quoted;
}

// Runs `cropnav ARGS` with the build tree's plugins, capturing stdout and stderr.
Result run_cropnav(const std::string& args, const fs::path& dir) {
  std::string cmd = "CROPNAV_PLUGIN_PATH='" CROPNAV_PLUGIN_DIR "' '" CROPNAV_BIN "' ";
  cmd += args;
  cmd += " > " + q(dir / "stdout.txt") + " 2> " + q(dir / "stderr.txt");
  const int status = std::system(cmd.c_str());
  Result r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(dir / "stdout.txt");
  r.err = slurp(dir / "stderr.txt");
  return r;
}

std::string crbd_dir() { return std::string(CROPNAV_SHARED_DATA_DIR) + "/real_rows/crbd"; }

double summary_value(const std::string& text, const std::string& pattern) {
  std::smatch m;
  REQUIRE(std::regex_search(text, m, std::regex(pattern)));
  return std::stod(m[1]);
}

}  // namespace

TEST_CASE("cropnav detect writes the JSON-lines format and overlays", "[cli][detect]") {
  const fs::path dir = fresh_dir("detect_json");
  cropnav::test::SyntheticField field;
  REQUIRE(cv::imwrite((dir / "field.png").string(), field.render()));
  for (const char* det : {"exg", "hough"}) {
    const fs::path json = dir / (std::string(det) + ".jsonl");
    const Result r = run_cropnav(std::string("detect --detector ") + det + " --json " + q(json) +
                                     " --overlay " + q(dir / det) + " " + q(dir / "field.png"),
                                 dir);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const std::string line = slurp(json);
    // Exactly the documented keys, in order, one object per line.
    const std::regex format(
        R"(^\{"image": "field\.png", "width": 640, "height": 480, "plants": \[(\[[-0-9.]+, [-0-9.]+\](, )?)+\], )"
        R"("rows": \[(\[[-0-9.]+, [-0-9.]+, [-0-9.]+, [-0-9.]+, [-0-9.]+, [-0-9.]+\](, )?)+\], )"
        R"("tracked": (-?[0-9]+)\}\n$)");
    std::smatch m;
    REQUIRE(std::regex_match(line, m, format));
    CHECK(std::stoi(m[5]) >= 0);
    CHECK(fs::exists(dir / det / "field.png"));
  }
  // Both report all 5 rows as [u0, v0, u1, v1, bend, s_bend], and the tracked row is the
  // centre row (bottom crossing 330 px); the synthetic rows are straight.
  for (const char* det : {"exg", "hough"}) {
    INFO(det);
    const std::string line = slurp(dir / (std::string(det) + ".jsonl"));
    std::smatch m;
    REQUIRE(std::regex_search(line, m, std::regex(R"("rows": \[(.*)\], "tracked": ([0-9]+))")));
    std::vector<double> values;
    const std::string rows = m[1];
    const std::regex number(R"(-?[0-9]+\.[0-9]+)");
    for (auto it = std::sregex_iterator(rows.begin(), rows.end(), number);
         it != std::sregex_iterator(); ++it)
      values.push_back(std::stod(it->str()));
    CHECK(values.size() == 6u * 5u);
    const int tracked = std::stoi(m[2]);
    REQUIRE(values.size() >= 6u * (tracked + 1));
    CHECK(values[6 * tracked] == Approx(330.0).margin(3.0));       // u0: bottom end
    CHECK(values[6 * tracked + 1] == Approx(479.0).margin(0.01));  // v0: the bottom edge
    CHECK(std::abs(values[6 * tracked + 4]) < 2.0);                // bend
    CHECK(std::abs(values[6 * tracked + 5]) < 2.0);                // s_bend
  }
}

TEST_CASE("cropnav detect: bad images are named, the others still processed", "[cli][detect]") {
  const fs::path dir = fresh_dir("detect_bad");
  cropnav::test::SyntheticField field;
  field.width_px = 320;
  field.height_px = 240;
  field.centre_row_u_px = 165;
  field.bottom_spacing_px = 80;
  field.plant_radius_bottom_px = 5;
  const cv::Mat good = field.render();
  REQUIRE(cv::imwrite((dir / "good.png").string(), good));
  std::ofstream(dir / "empty.jpg").close();
  std::ofstream(dir / "text.png") << "not an image\n";
  cv::Mat gray;
  cv::cvtColor(good, gray, cv::COLOR_BGR2GRAY);
  REQUIRE(cv::imwrite((dir / "gray.png").string(), gray));
  cv::Mat bgra;
  cv::cvtColor(good, bgra, cv::COLOR_BGR2BGRA);
  REQUIRE(cv::imwrite((dir / "alpha.png").string(), bgra));
  REQUIRE(
      cv::imwrite((dir / "tiny.png").string(), cv::Mat(1, 1, CV_8UC3, cv::Scalar(40, 160, 50))));
  // 10000 x 10000: a uniform soil image with one big plant (JPEG keeps the file small).
  cv::Mat huge(10000, 10000, CV_8UC3, cv::Scalar(60, 90, 120));
  cv::circle(huge, {5000, 8000}, 400, cv::Scalar(40, 160, 50), cv::FILLED);
  REQUIRE(cv::imwrite((dir / "huge.jpg").string(), huge, {cv::IMWRITE_JPEG_QUALITY, 50}));
  huge.release();

  const std::vector<std::string> names = {"empty.jpg", "text.png", "missing.png", "gray.png",
                                          "alpha.png", "tiny.png", "huge.jpg",    "good.png"};
  std::string args = "detect --detector exg --json " + q(dir / "out.jsonl");
  for (const auto& n : names) args += " " + q(dir / n);
  const Result r = run_cropnav(args, dir);
  CHECK(r.exit_code == 1);  // some images failed
  CHECK(r.err.find("empty.jpg': empty file") != std::string::npos);
  CHECK(r.err.find("text.png': cannot decode") != std::string::npos);
  CHECK(r.err.find("missing.png': no such file") != std::string::npos);
  CHECK(r.err.find("gray.png' is grayscale") != std::string::npos);
  CHECK(r.err.find("3 of 8 images failed") != std::string::npos);
  // Five images made it into the JSON, in order, with their sizes.
  std::istringstream lines(slurp(dir / "out.jsonl"));
  std::vector<std::string> got;
  for (std::string l; std::getline(lines, l);) got.push_back(l);
  REQUIRE(got.size() == 5);
  CHECK(got[0].find("\"image\": \"gray.png\", \"width\": 320, \"height\": 240, \"plants\": []") !=
        std::string::npos);
  CHECK(got[1].find("\"image\": \"alpha.png\"") != std::string::npos);
  CHECK(std::regex_search(got[1], std::regex(R"("rows": \[\[.*\], "tracked": [0-9]+\})")));
  CHECK(got[2].find("\"image\": \"tiny.png\", \"width\": 1, \"height\": 1") != std::string::npos);
  CHECK(got[3].find("\"width\": 10000, \"height\": 10000, \"plants\": [[") != std::string::npos);
  CHECK(got[4].find("\"image\": \"good.png\"") != std::string::npos);
}

TEST_CASE("cropnav detect: usage and --set errors", "[cli][detect]") {
  const fs::path dir = fresh_dir("detect_usage");
  Result r = run_cropnav("detect --detector exg --set no_such=1 x.png", dir);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("no_such") != std::string::npos);
  r = run_cropnav("detect --detector exg --set open_px=99 x.png", dir);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("open_px") != std::string::npos);
  r = run_cropnav("detect --detector nonexistent x.png", dir);
  CHECK(r.exit_code == 1);
  CHECK(r.err.find("nonexistent") != std::string::npos);
  r = run_cropnav("detect --detector exg", dir);
  CHECK(r.exit_code == 2);
}

TEST_CASE("cropnav eval-rows: a missing ground-truth file is named, the rest scored",
          "[cli][eval]") {
  const fs::path dir = fresh_dir("eval_missing");
  fs::create_directories(dir / "crbd" / "images");
  fs::create_directories(dir / "crbd" / "gt");
  for (const char* n : {"crop_row_001", "crop_row_008"}) {
    const std::string ext = std::string(n) == "crop_row_008" ? ".jpg" : ".JPG";
    fs::copy_file(crbd_dir() + "/images/" + n + ext, dir / "crbd" / "images" / (n + ext));
  }
  fs::copy_file(crbd_dir() + "/gt/crop_row_001.crp", dir / "crbd" / "gt" / "crop_row_001.crp");
  std::ofstream(dir / "crbd" / "images" / "broken.jpg") << "garbage";
  const Result r = run_cropnav(
      "eval-rows --detector hough --crbd " + q(dir / "crbd") + " --out " + q(dir / "out"), dir);
  CHECK(r.exit_code == 1);
  CHECK(r.err.find("crop_row_008.crp': missing or unreadable ground truth") != std::string::npos);
  CHECK(r.err.find("broken.jpg'") != std::string::npos);
  CHECK(r.out.find("images: 3 (scored 1)") != std::string::npos);
  const std::string csv = slurp(dir / "out" / "eval_rows.csv");
  CHECK(csv.find("crop_row_008.jpg,320,240,no ground truth") != std::string::npos);
  CHECK(csv.find("broken.jpg,0,0,unreadable image") != std::string::npos);
  CHECK(fs::exists(dir / "out" / "overlays" / "crop_row_001.png"));
  // A folder without images/ is a usage error.
  CHECK(run_cropnav("eval-rows --detector hough --crbd " + q(dir), dir).exit_code == 2);
}

// The benchmark on the 120 CRBD photographs. The floors sit just under the measured numbers
// (see detectors/README.md) so a regression fails the test.
TEST_CASE("cropnav eval-rows on the 120 CRBD images", "[cli][eval][crbd]") {
  struct Floor {
    const char* detector;
    double min_success_pct, max_mean_error, min_f1, min_crda;
  };
  for (const Floor& f :
       {Floor{"exg", 90.0, 0.07, 0.84, 0.54}, Floor{"hough", 92.0, 0.07, 0.87, 0.71}}) {
    const fs::path dir = fresh_dir(std::string("eval_crbd_") + f.detector);
    const Result r = run_cropnav(std::string("eval-rows --detector ") + f.detector + " --crbd " +
                                     q(crbd_dir()) + " --out " + q(dir / "out"),
                                 dir);
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("images: 120 (scored 120)") != std::string::npos);
    const double success =
        summary_value(r.out, R"(success \(error < 0\.1000\): \d+/120 = ([0-9.]+) %)");
    const double mean_error = summary_value(r.out, R"(spacing\): mean ([0-9.]+))");
    const double f1 = summary_value(r.out, R"(F1 ([0-9.]+))");
    const double crda =
        summary_value(r.out, R"(CRDA \(3 central rows, sigma 0\.1 spacing\): ([0-9.]+))");
    CHECK(success >= f.min_success_pct);
    CHECK(mean_error <= f.max_mean_error);
    CHECK(f1 >= f.min_f1);
    CHECK(crda >= f.min_crda);
    // Both halves of the split are reported.
    CHECK(std::regex_search(r.out, std::regex(R"(part dev: success \d+/60 )")));
    CHECK(std::regex_search(r.out, std::regex(R"(part val: success \d+/60 )")));
    // Per-image CSV (header + 120 rows) and 120 side-by-side overlays.
    std::istringstream csv(slurp(dir / "out" / "eval_rows.csv"));
    int lines = 0;
    for (std::string l; std::getline(csv, l);) ++lines;
    CHECK(lines == 121);
    int overlays = 0;
    for (const auto& e : fs::directory_iterator(dir / "out" / "overlays"))
      overlays += e.is_regular_file();
    CHECK(overlays == 120);
  }
}

TEST_CASE("cropnav eval-rows --split selects the development or validation half",
          "[cli][eval][crbd]") {
  const fs::path dir = fresh_dir("eval_split");
  for (const char* split : {"dev", "val"}) {
    const Result r = run_cropnav(
        std::string("eval-rows --detector exg --split ") + split + " --crbd " + q(crbd_dir()), dir);
    INFO(r.out << r.err);
    CHECK(r.exit_code == 0);
    CHECK(r.out.find(std::string("split: ") + split + "\nimages: 60 (scored 60)") !=
          std::string::npos);
  }
  const Result bad =
      run_cropnav("eval-rows --detector exg --split test --crbd " + q(crbd_dir()), dir);
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.find("--split 'test'") != std::string::npos);
}
