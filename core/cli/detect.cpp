// `cropnav detect --detector NAME [--set KEY=VALUE]... [--json OUT.jsonl] [--overlay DIR]
// IMAGE...`: runs one detector plugin on image files.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "command.hpp"
#include "cropnav/tools/detect_rows.hpp"

namespace po = boost::program_options;

namespace cropnav::cli {
namespace {

// Runs the detector on one image: a JSON line (when json is open), an overlay (unless
// overlay_dir is empty) and a line on stdout. False when the image or its overlay failed.
bool detect_one(Detector& detector, const std::string& path, const DetectOptions& options,
                const std::string& overlay_dir, std::ofstream& json) {
  cv::Mat image;
  std::string error;
  if (!tools::load_frame(path, image, error)) {
    std::cerr << "cropnav detect: error: image '" << path << "': " << error << "\n";
    return false;
  }
  if (image.channels() == 1)
    std::cerr << "cropnav detect: warning: image '" << path
              << "' is grayscale: colour-based detectors find nothing in it\n";
  Detections det;
  detector.detect(tools::view_of(image), options, det);
  const tools::RowsResult rows = tools::rows_for(det, image.cols, image.rows);
  if (json)
    json << tools::detection_json(tools::file_name_of(path), image.cols, image.rows, det, rows)
         << "\n";
  bool ok = true;
  if (!overlay_dir.empty()) {
    const std::string out_path =
        (std::filesystem::path(overlay_dir) / (tools::stem_of(path) + ".png")).string();
    bool written = false;
    try {
      written = cv::imwrite(out_path, tools::draw_detection(image, det, rows));
    } catch (const cv::Exception&) {
      written = false;
    }
    if (!written) {
      std::cerr << "cropnav detect: error: cannot write overlay '" << out_path << "'\n";
      ok = false;
    }
  }
  std::cout << tools::file_name_of(path) << ": " << det.plants.size() << " plants, "
            << rows.rows.size() << " rows, tracked " << rows.tracked << "\n";
  return ok;
}

int run_detect(const std::vector<std::string>& args) {
  po::options_description options("options");
  std::string detector_name, library, json_path, overlay_dir;
  std::vector<std::string> sets, images;
  options.add_options()                                                                         //
      ("detector", po::value(&detector_name)->required(), "detector plugin name (exg, hough)")  //
      ("library", po::value(&library), "explicit plugin library path")                          //
      ("set", po::value(&sets)->composing(), "KEY=VALUE detector parameter (repeatable)")       //
      ("json", po::value(&json_path), "write one JSON object per image and line to this file")  //
      ("overlay", po::value(&overlay_dir), "write overlay images into this directory")          //
      ("image", po::value(&images)->composing(), "input image (positional)");
  po::positional_options_description positional;
  positional.add("image", -1);
  po::variables_map vm;
  int exit_code = kExitOk;
  const std::string usage =
      "cropnav detect --detector NAME [--set KEY=VALUE]... [--json OUT.jsonl] [--overlay DIR] "
      "IMAGE...";
  if (!parse_command_line(args, options, positional, usage, vm, exit_code)) return exit_code;
  if (images.empty()) {
    std::cerr << "cropnav detect: error: no IMAGE given\nusage: " << usage << "\n";
    return kExitUsage;
  }

  return run_guarded("detect", [&]() -> int {
    const PluginHost host;
    std::shared_ptr<Detector> detector = tools::make_detector(host, detector_name, library, sets);

    std::ofstream json;
    if (!json_path.empty()) {
      json.open(json_path);
      if (!json) throw std::runtime_error("cannot write --json file '" + json_path + "'");
    }
    if (!overlay_dir.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(overlay_dir, ec);
      if (ec)
        throw std::runtime_error("cannot create --overlay directory '" + overlay_dir +
                                 "': " + ec.message());
    }

    int failed = 0;
    DetectOptions detect_options;
    detect_options.want_mask = !overlay_dir.empty();
    for (const std::string& path : images)
      failed += detect_one(*detector, path, detect_options, overlay_dir, json) ? 0 : 1;
    if (json) {
      json.flush();
      if (!json) throw std::runtime_error("error writing --json file '" + json_path + "'");
    }
    if (failed > 0) {
      std::cerr << "cropnav detect: " << failed << " of " << images.size()
                << " images failed (see above)\n";
      return kExitRuntime;
    }
    return kExitOk;
  });
}

}  // namespace

CROPNAV_COMMAND("detect", "run a detector plugin on images (JSON lines, overlays)", run_detect);

}  // namespace cropnav::cli
