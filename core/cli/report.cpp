// `cropnav report DIR`: report.html for a run folder, or for a sweep folder with its plots and
// a page per run (cropnav/tools/report.hpp); the folder opens offline.
#include "cropnav/tools/report.hpp"

#include <iostream>

#include "command.hpp"

namespace po = boost::program_options;

namespace cropnav::cli {
namespace {

int report_command(const std::vector<std::string>& args) {
  po::options_description options("options");
  std::string dir;
  options.add_options()("dir", po::value(&dir)->required(),
                        "a run folder (metrics.json) or a sweep folder (summary.csv)");
  po::positional_options_description positional;
  positional.add("dir", 1);
  po::variables_map vm;
  int exit_code = 0;
  if (!parse_command_line(args, options, positional, "cropnav report DIR", vm, exit_code)) {
    return exit_code;
  }
  return run_guarded("report", [&]() {
    std::vector<std::string> warnings;
    const auto page = tools::write_report(dir, warnings);
    for (const auto& warning : warnings)
      std::cerr << "cropnav report: warning: " << warning << "\n";
    std::cout << page.string() << "\n";
    return kExitOk;
  });
}

}  // namespace

CROPNAV_COMMAND("report", "write report.html (and a page per run) for a run or a sweep folder",
                report_command);

}  // namespace cropnav::cli
