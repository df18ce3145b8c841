// `cropnav render SCENARIO --out DIR [--set KEY=VALUE]...`: what each camera sees at the start
// pose (front.png, back.png) and a top view of the world (topdown.png).
#include <filesystem>
#include <iostream>

#include "command.hpp"
#include "cropnav/core/host.hpp"
#include "cropnav/tools/start_views.hpp"

namespace po = boost::program_options;

namespace cropnav::cli {
namespace {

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
    std::filesystem::create_directories(out_dir);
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
