// `cropnav render`: the three images of a scenario, and clear errors for bad input.
#include <catch2/catch.hpp>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "process.hpp"

namespace fs = std::filesystem;
using cropnav::test::run_cropnav;

TEST_CASE("cropnav render writes front.png, back.png and topdown.png", "[render][cli]") {
  const fs::path out = fs::path(CROPNAV_BINARY_DIR) / "test_out" / "render_tiny";
  fs::remove_all(out);
  const auto r = run_cropnav(std::string("render ") + CROPNAV_SOURCE_DIR +
                                 "/worlds/tiny.yaml --topdown-px 400 --out " + out.string(),
                             false);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  for (const char* name : {"front.png", "back.png", "topdown.png"}) {
    const cv::Mat img = cv::imread((out / name).string());
    INFO(name);
    REQUIRE_FALSE(img.empty());
    if (std::string(name) == "topdown.png") {
      CHECK(std::max(img.cols, img.rows) == 400);
    } else {
      CHECK(img.cols == 640);
      CHECK(img.rows == 480);
    }
  }
}

TEST_CASE("cropnav render refuses bad world values with a configuration error", "[render][cli]") {
  const fs::path out = fs::path(CROPNAV_BINARY_DIR) / "test_out" / "render_bad";
  const std::string scenario = std::string(CROPNAV_SOURCE_DIR) + "/worlds/tiny.yaml";
  auto r = run_cropnav("render " + scenario + " --out " + out.string() +
                           " --set world.field.shape=arc --set world.field.arc_radius_m=1",
                       false);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("field.arc_radius_m"));
  r = run_cropnav("render " + scenario + " --out " + out.string() + " --set world.field.rowz=3",
                  false);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("rowz"));
}

TEST_CASE("cropnav render --dataset writes a CRBD-form benchmark that eval-rows scores",
          "[render][cli][dataset]") {
  const fs::path base = fs::path(CROPNAV_BINARY_DIR) / "test_out";
  const std::string scenario = std::string(CROPNAV_SOURCE_DIR) + "/worlds/tiny.yaml";
  const std::string common = "render " + scenario + " --dataset 6 --image-size 320x240 --out ";
  fs::remove_all(base / "dataset_a");
  fs::remove_all(base / "dataset_b");
  auto r = run_cropnav(common + (base / "dataset_a").string(), false);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  r = run_cropnav(common + (base / "dataset_b").string(), false);
  REQUIRE(r.exit_code == 0);
  for (int i = 1; i <= 6; ++i) {
    const std::string name = "crop_row_00" + std::to_string(i);
    const cv::Mat a = cv::imread((base / "dataset_a" / "images" / (name + ".png")).string());
    const cv::Mat b = cv::imread((base / "dataset_b" / "images" / (name + ".png")).string());
    REQUIRE(a.cols == 320);
    REQUIRE(a.rows == 240);
    // Same scenario and seed: the same pixels.
    CHECK(cv::norm(a, b, cv::NORM_INF) == 0.0);
    CHECK(fs::file_size(base / "dataset_a" / "gt" / (name + ".crp")) > 100);
  }
  // Different poses: the images differ from each other.
  const cv::Mat first = cv::imread((base / "dataset_a" / "images" / "crop_row_001.png").string());
  const cv::Mat second = cv::imread((base / "dataset_a" / "images" / "crop_row_002.png").string());
  CHECK(cv::norm(first, second, cv::NORM_L1) > 0.0);
  CHECK(fs::exists(base / "dataset_a" / "poses.csv"));
  CHECK(fs::exists(base / "dataset_a" / "preview.png"));
  // The real scorer reads it like the real data set; the exg detector finds the rows of this
  // plain field in most of the images.
  r = run_cropnav("eval-rows --detector exg --crbd " + (base / "dataset_a").string(), false);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Catch::Contains("images: 6 (scored 6)"));
  CHECK_THAT(r.output, Catch::Contains("tracked-row success"));
}

TEST_CASE("cropnav render --dataset refuses bad options", "[render][cli][dataset]") {
  const fs::path out = fs::path(CROPNAV_BINARY_DIR) / "test_out" / "dataset_bad";
  const std::string scenario = std::string(CROPNAV_SOURCE_DIR) + "/worlds/tiny.yaml";
  for (const std::string& bad :
       {std::string(" --dataset 0"), std::string(" --dataset 3 --image-size 320"),
        std::string(" --dataset 3 --image-size 8x8"), std::string(" --dataset 3 --camera left"),
        std::string(" --image-size 320x240")}) {
    INFO(bad);
    const auto r = run_cropnav("render " + scenario + " --out " + out.string() + bad, false);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Catch::Contains("error"));
  }
}
