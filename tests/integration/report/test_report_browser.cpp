// The report of a real sweep in a real browser: headless chromium loads report.html and a
// run's page from the folder alone (file://, nothing from outside), every image decodes, and
// the screenshots show a page, not a blank. A broken image link must make the check fail.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <sstream>
#include <string>

#include "files.hpp"
#include "process.hpp"

namespace fs = std::filesystem;

namespace {

using cropnav::test::slurp;

// Runs in the page once everything has loaded and writes its verdict into the DOM, which
// --dump-dom prints: how many images there are and which of them did not decode.
const char* kImageCheck =
    "<script>window.addEventListener('load', function () {"
    "  var images = document.images, broken = [];"
    "  for (var i = 0; i < images.length; i++)"
    "    if (!images[i].complete || images[i].naturalWidth === 0)"
    "      broken.push(images[i].getAttribute('src'));"
    "  var verdict = document.createElement('pre');"
    "  verdict.textContent = 'CROPNAV-CHECK images=' + images.length + ' broken=' +"
    "      broken.length + ' [' + broken.join(' ') + '] END';"
    "  document.body.appendChild(verdict);"
    "});</script>";

/// chromium headless with a private profile, a time limit and no sandbox (needed as root).
cropnav::test::ProcessResult chromium(const fs::path& work, const std::string& args) {
  const fs::path profile = work / "chromium-profile";
  fs::remove_all(profile);
  fs::create_directories(profile);
  return cropnav::test::run_process(
      "HOME=" + work.string() + " XDG_CONFIG_HOME=" + profile.string() +
      " XDG_CACHE_HOME=" + profile.string() + " timeout -k 5 90 " + CROPNAV_CHROMIUM +
      " --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --no-first-run"
      " --hide-scrollbars --user-data-dir=" +
      profile.string() + " " + args);
}

/// The verdict of kImageCheck for `page` (a copy of it with the check is made beside it, so
/// its relative links stay the same).
std::string image_verdict(const fs::path& work, const fs::path& page) {
  std::string html = slurp(page);
  const size_t body_end = html.rfind("</body>");
  REQUIRE(body_end != std::string::npos);
  html.insert(body_end, kImageCheck);
  const fs::path checked = page.parent_path() / "browser-check.html";
  std::ofstream(checked) << html;
  const auto result =
      chromium(work, "--virtual-time-budget=15000 --dump-dom file://" + checked.string());
  fs::remove(checked);
  INFO(result.output.substr(0, 2000));
  REQUIRE(result.exit_code == 0);
  std::smatch match;
  const std::regex verdict("CROPNAV-CHECK images=(\\d+) broken=(\\d+) \\[([^\\]]*)\\] END");
  REQUIRE(std::regex_search(result.output, match, verdict));
  return match[0];
}

int image_count(const std::string& verdict) {
  std::smatch m;
  std::regex_search(verdict, m, std::regex("images=(\\d+)"));
  return std::stoi(m[1]);
}

/// A screenshot of `page` at 1200 px wide: not blank (some ink, some variation).
void check_screenshot(const fs::path& work, const fs::path& page, const fs::path& png) {
  fs::remove(png);
  const auto result = chromium(
      work, "--window-size=1200,2400 --screenshot=" + png.string() + " file://" + page.string());
  INFO(result.output.substr(0, 2000));
  REQUIRE(result.exit_code == 0);
  const cv::Mat shot = cv::imread(png.string(), cv::IMREAD_GRAYSCALE);
  REQUIRE(!shot.empty());
  CHECK(shot.cols == 1200);
  CHECK(shot.rows == 2400);
  cv::Mat ink;
  cv::threshold(shot, ink, 200, 255, cv::THRESH_BINARY_INV);
  const double ink_share = cv::countNonZero(ink) / static_cast<double>(shot.total());
  INFO("share of dark pixels " << ink_share);
  CHECK(ink_share > 0.02);  // text, tables and plots
  CHECK(ink_share < 0.8);   // not a black or error page
}

}  // namespace

TEST_CASE("report: headless chromium renders a real sweep's report with every image",
          "[integration][report]") {
  const fs::path work = fs::path(CROPNAV_BINARY_DIR) / "tests" / "report-browser";
  fs::remove_all(work);
  fs::create_directories(work);
  // Four tiny runs: two speeds, two seeds, low resolution (about 10 s on 2 cores).
  std::ofstream(work / "tiny_speeds.yaml")
      << "# Two forward speeds on the tiny field, two seeds.\n"
      << "scenario: " << CROPNAV_SOURCE_DIR << "/worlds/tiny.yaml\nseeds: [0, 1]\nset:\n"
      << "  robot.params.front_camera.width_px: 320\n"
      << "  robot.params.front_camera.height_px: 240\n"
      << "grid:\n  navigation.forward_speed_mps: [0.4, 0.5]\n";
  const fs::path out = work / "out";
  const auto sweep = cropnav::test::run_process(std::string("CROPNAV_PLUGIN_PATH= ") + CROPNAV_BIN +
                                                " sweep " + (work / "tiny_speeds.yaml").string() +
                                                " --jobs 2 --out " + out.string());
  INFO(sweep.output);
  REQUIRE(sweep.exit_code == 0);
  REQUIRE(fs::is_regular_file(out / "report.html"));
  const fs::path run_page = out / "runs" / "run_0001" / "report.html";
  REQUIRE(fs::is_regular_file(run_page));

  // The sweep's page: its plots; a run's page: its plots and key frames. All decode.
  const std::string sweep_verdict = image_verdict(work, out / "report.html");
  CHECK_THAT(sweep_verdict, Catch::Contains("broken=0 "));
  CHECK(image_count(sweep_verdict) == 2);
  const std::string run_verdict = image_verdict(work, run_page);
  CHECK_THAT(run_verdict, Catch::Contains("broken=0 "));
  CHECK(image_count(run_verdict) >= 3);  // trajectory, signals, key frames

  // The same check on a page with one image link broken names that image.
  const fs::path broken_page = out / "broken.html";
  std::string html = slurp(out / "report.html");
  const size_t src = html.find("src=\"report_plots/");
  REQUIRE(src != std::string::npos);
  html.replace(src, 18, "src=\"report_plots/missing-");
  std::ofstream(broken_page) << html;
  CHECK_THAT(image_verdict(work, broken_page), Catch::Contains("broken=1 [report_plots/missing-"));
  fs::remove(broken_page);

  check_screenshot(work, out / "report.html", work / "sweep.png");
  check_screenshot(work, run_page, work / "run.png");
}
