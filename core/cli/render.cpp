// `cropnav render SCENARIO --out DIR [--set KEY=VALUE]...`: what each camera sees at the start
// pose (front.png, back.png) and a top view of the world (topdown.png).
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "command.hpp"
#include "cropnav/core/host.hpp"

namespace po = boost::program_options;

namespace cropnav::cli {
namespace {

// Writes an RGB/BGR/gray image view as PNG; throws on failure.
void write_png(const ImageView& view, const std::filesystem::path& path) {
  const int type = view.format == PixelFormat::kGray8 ? CV_8UC1 : CV_8UC3;
  const cv::Mat wrapped(view.height, view.width, type, const_cast<std::uint8_t*>(view.data),
                        static_cast<std::size_t>(view.stride_bytes));
  cv::Mat bgr;
  if (view.format == PixelFormat::kRgb8) {
    cv::cvtColor(wrapped, bgr, cv::COLOR_RGB2BGR);
  } else {
    bgr = wrapped;
  }
  if (!cv::imwrite(path.string(), bgr)) {
    throw std::runtime_error("cannot write " + path.string());
  }
  std::cout << path.string() << " (" << view.width << "x" << view.height << ")\n";
}

int render_command(const std::vector<std::string>& args) {
  po::options_description options("options");
  std::string scenario_path, out_dir;
  std::vector<std::string> sets;
  int topdown_px = 1600;
  options.add_options()("scenario", po::value(&scenario_path)->required(), "scenario YAML file")(
      "out", po::value(&out_dir)->required(), "output directory (created if missing)")(
      "set", po::value(&sets)->composing(), "override a key: --set a.b.c=value (repeatable)")(
      "topdown-px", po::value(&topdown_px)->default_value(1600),
      "longest side of topdown.png in pixels");
  po::positional_options_description positional;
  positional.add("scenario", 1);
  po::variables_map vm;
  int exit_code = 0;
  if (!parse_command_line(args, options, positional,
                          "cropnav render SCENARIO --out DIR [--set KEY=VALUE]...", vm,
                          exit_code)) {
    return exit_code;
  }
  if (topdown_px < 64 || topdown_px > 16384) {
    std::cerr << "cropnav render: error: --topdown-px must be in [64, 16384], got " << topdown_px
              << "\n";
    return kExitUsage;
  }
  return run_guarded("render", [&]() {
    PluginHost host;
    const Scenario scenario = load_scenario(scenario_path, parse_overrides(sets), host);
    Backend& backend = *scenario.backend_plugin;
    try {
      backend.start(*scenario.robot_plugin, scenario.world,
                    static_cast<std::uint64_t>(scenario.run.get_int("seed")));
    } catch (const std::invalid_argument& e) {
      // The backend refuses world values that contradict each other: a configuration error.
      throw ConfigError(scenario_path + ": " + e.what());
    }
    std::filesystem::create_directories(out_dir);
    const std::filesystem::path dir(out_dir);
    for (const CameraId camera : {CameraId::kFront, CameraId::kBack}) {
      ImageView frame;
      if (!backend.grab(camera, frame)) {
        throw std::runtime_error(std::string("backend '") + scenario.backend.plugin + "' gave no " +
                                 to_string(camera) + " frame: " + backend.why());
      }
      write_png(frame, dir / (std::string(to_string(camera)) + ".png"));
    }
    ImageView overview;
    if (backend.render_overview(topdown_px, overview)) {
      write_png(overview, dir / "topdown.png");
    } else {
      std::cerr << "cropnav render: backend '" << scenario.backend.plugin
                << "' has no top view; topdown.png not written\n";
    }
    backend.stop();
    return kExitOk;
  });
}

}  // namespace

CROPNAV_COMMAND("render", "render the start view of both cameras and a top view of the world",
                render_command);

}  // namespace cropnav::cli
