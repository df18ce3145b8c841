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
