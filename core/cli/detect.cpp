// `cropnav detect --detector NAME [--set KEY=VALUE]... [--json OUT.jsonl] [--overlay DIR]
// IMAGE...`: runs one detector plugin on image files. Exit 0; 1 when an image could not be read
// (missing, a directory or FIFO, cut off, not an image: each named, the others still
// processed); 2 for a bad command line, also two images whose overlays would have the same
// name DIR/STEM.png; 3 when the JSON file or an overlay could not be written.
#include <filesystem>
#include <iostream>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "command.hpp"
#include "cropnav/tools/detect_rows.hpp"
#include "cropnav/tools/files.hpp"

namespace po = boost::program_options;

namespace cropnav::cli {
namespace {

// Runs the detector on one image: a JSON line (appended to `json` when it is not null), an
// overlay at `overlay_path` (unless empty) and a line on stdout. False when the image failed;
// an overlay that can not be written counts in `outputs_lost`.
bool detect_one(Detector& detector, const std::string& path, const DetectOptions& options,
                const std::string& overlay_path, std::string* json, int& outputs_lost) {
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
    *json +=
        tools::detection_json(tools::file_name_of(path), image.cols, image.rows, det, rows) + "\n";
  if (!overlay_path.empty()) {
    try {
      tools::write_image_file(overlay_path, tools::draw_detection(image, det, rows));
    } catch (const tools::OutputError& e) {
      std::cerr << "cropnav detect: error: overlay of '" << path << "': " << e.what() << "\n";
      ++outputs_lost;
    }
  }
  std::cout << tools::file_name_of(path) << ": " << det.plants.size() << " plants, "
            << rows.rows.size() << " rows, tracked " << rows.tracked << "\n";
  return true;
}

/// DIR/STEM.png of each image; a ConfigError when two images would write the same overlay
/// (a.png and a.jpg, or x/a.png and y/a.png): one would silently replace the other.
std::vector<std::string> overlay_paths(const std::vector<std::string>& images,
                                       const std::string& overlay_dir) {
  std::vector<std::string> paths;
  std::map<std::string, std::string> image_of;
  for (const std::string& image : images) {
    if (overlay_dir.empty()) {
      paths.emplace_back();
      continue;
    }
    const std::string path =
        (std::filesystem::path(overlay_dir) / (tools::stem_of(image) + ".png")).string();
    const auto [it, fresh] = image_of.emplace(path, image);
    if (!fresh) {
      throw ConfigError("--overlay: images '" + it->second + "' and '" + image +
                        "' would both write the overlay '" + path +
                        "' (overlays are named STEM.png); give them names that differ before "
                        "the extension, or run them separately");
    }
    paths.push_back(path);
  }
  return paths;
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

    const std::vector<std::string> overlays = overlay_paths(images, overlay_dir);
    if (!overlay_dir.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(overlay_dir, ec);
      if (ec)
        throw tools::OutputError("cannot create --overlay directory '" + overlay_dir +
                                 "': " + ec.message());
    }

    int failed = 0, outputs_lost = 0;
    std::string json;
    DetectOptions detect_options;
    detect_options.want_mask = !overlay_dir.empty();
    for (size_t i = 0; i < images.size(); ++i) {
      failed += detect_one(*detector, images[i], detect_options, overlays[i],
                           json_path.empty() ? nullptr : &json, outputs_lost)
                    ? 0
                    : 1;
    }
    // Written once, aside and renamed into place: never a file cut short.
    if (!json_path.empty()) tools::write_text_file(json_path, json);
    if (failed > 0) {
      std::cerr << "cropnav detect: " << failed << " of " << images.size()
                << " images failed (see above)\n";
    }
    if (outputs_lost > 0) {
      std::cerr << "cropnav detect: " << outputs_lost << " overlays could not be written\n";
      return kExitOutputLost;
    }
    return failed > 0 ? kExitRuntime : kExitOk;
  });
}

}  // namespace

CROPNAV_COMMAND("detect", "run a detector plugin on images (JSON lines, overlays)", run_detect);

}  // namespace cropnav::cli
