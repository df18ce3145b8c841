// `cropnav render SCENARIO --out DIR [--set KEY=VALUE]...`: what each camera sees at the start
// pose (front.png, back.png) and a top view of the world (topdown.png).
// `cropnav render SCENARIO --dataset N --out DIR [--image-size WxH]`: a synthetic crop-row
// benchmark in the CRBD layout (images/, gt/*.crp) for `cropnav eval-rows --crbd DIR`.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "command.hpp"
#include "cropnav/core/host.hpp"
#include "cropnav/tools/dataset.hpp"
#include "cropnav/tools/start_views.hpp"

namespace po = boost::program_options;

namespace cropnav::cli {
namespace {

int render_command(const std::vector<std::string>& args) {
  po::options_description options("options");
  std::string scenario_path, out_dir;
  std::vector<std::string> sets;
  int topdown_px = 1600;
  int dataset_count = 0;
  std::string image_size, camera_name = "front";
  long long dataset_seed = -1;
  options.add_options()("scenario", po::value(&scenario_path)->required(), "scenario YAML file")(
      "out", po::value(&out_dir)->required(), "output directory (created if missing)")(
      "set", po::value(&sets)->composing(), "override a key: --set a.b.c=value (repeatable)")(
      "topdown-px", po::value(&topdown_px)->default_value(1600),
      "longest side of topdown.png in pixels")(
      "dataset", po::value(&dataset_count),
      "write N images from random poses with CRBD ground truth (images/, gt/, poses.csv, "
      "preview.png) instead of the start views")(
      "image-size", po::value(&image_size),
      "with --dataset: scale the images to WxH (e.g. 320x240, the CRBD size); default: the "
      "camera's own")("camera", po::value(&camera_name)->default_value("front"),
                      "with --dataset: front or back")(
      "dataset-seed", po::value(&dataset_seed),
      "with --dataset: seed of the poses and fields (default: the scenario's run.seed)");
  po::positional_options_description positional;
  positional.add("scenario", 1);
  po::variables_map vm;
  int exit_code = 0;
  if (!parse_command_line(args, options, positional,
                          "cropnav render SCENARIO --out DIR [--set KEY=VALUE]... [--dataset N "
                          "[--image-size WxH]]",
                          vm, exit_code)) {
    return exit_code;
  }
  if (topdown_px < 64 || topdown_px > 16384) {
    std::cerr << "cropnav render: error: --topdown-px must be in [64, 16384], got " << topdown_px
              << "\n";
    return kExitUsage;
  }
  const bool dataset = vm.count("dataset") != 0;
  tools::DatasetOptions dataset_options;
  if (dataset) {
    if (dataset_count < 1 || dataset_count > 1000000) {
      std::cerr << "cropnav render: error: --dataset must be in [1, 1000000], got " << dataset_count
                << "\n";
      return kExitUsage;
    }
    dataset_options.count = dataset_count;
    if (!image_size.empty()) {
      int w = 0, h = 0;
      char x = 0, extra = 0;
      if (std::sscanf(image_size.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || x != 'x' ||
          w < 16 || h < 16 || w > 8192 || h > 8192) {
        std::cerr << "cropnav render: error: --image-size must be WxH with both in [16, 8192], "
                     "got '"
                  << image_size << "'\n";
        return kExitUsage;
      }
      dataset_options.out_width_px = w;
      dataset_options.out_height_px = h;
    }
    if (camera_name == "front" || camera_name == "back") {
      dataset_options.camera = camera_name == "front" ? CameraId::kFront : CameraId::kBack;
    } else {
      std::cerr << "cropnav render: error: --camera must be front or back, got '" << camera_name
                << "'\n";
      return kExitUsage;
    }
    if (vm.count("dataset-seed") && (dataset_seed < 0 || dataset_seed > 4294967295LL)) {
      std::cerr << "cropnav render: error: --dataset-seed must be in [0, 4294967295], got "
                << dataset_seed << "\n";
      return kExitUsage;
    }
  } else if (!image_size.empty() || vm.count("dataset-seed") || !vm["camera"].defaulted()) {
    std::cerr
        << "cropnav render: error: --image-size, --camera and --dataset-seed need --dataset\n";
    return kExitUsage;
  }
  return run_guarded("render", [&]() {
    PluginHost host;
    const Scenario scenario = load_scenario(scenario_path, parse_overrides(sets), host);
    std::filesystem::create_directories(out_dir);
    if (dataset) {
      dataset_options.seed = vm.count("dataset-seed")
                                 ? static_cast<std::uint64_t>(dataset_seed)
                                 : static_cast<std::uint64_t>(scenario.run.get_int("seed"));
      const tools::DatasetSummary summary =
          tools::write_dataset(scenario, out_dir, dataset_options, &std::cerr);
      int retries = 0;
      for (const tools::DatasetPose& pose : summary.poses) retries += pose.attempts - 1;
      std::cout << summary.written << " images in " << summary.images_dir.string()
                << ", ground truth in " << summary.gt_dir.string() << " (" << summary.seconds
                << " s; " << retries << " poses redrawn)\n"
                << "score a detector: cropnav eval-rows --detector exg --crbd " << out_dir << "\n";
      return kExitOk;
    }
    const tools::StartViews views =
        tools::write_start_views(scenario, scenario_path, out_dir, topdown_px);
    for (const tools::WrittenImage& image : views.images)
      std::cout << image.path.string() << " (" << image.width_px << "x" << image.height_px << ")\n";
    if (!views.has_top_view) {
      std::cerr << "cropnav render: backend '" << scenario.backend.plugin
                << "' has no top view; topdown.png not written\n";
    }
    return kExitOk;
  });
}

}  // namespace

CROPNAV_COMMAND("render", "render the start view of both cameras and a top view of the world",
                render_command);

}  // namespace cropnav::cli
