// `cropnav report DIR`: one self-contained report.html for a run folder or a sweep folder
// (cropnav/tools/report.hpp).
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
    std::cout << tools::write_report(dir).string() << "\n";
    return kExitOk;
  });
}

}  // namespace

CROPNAV_COMMAND("report", "write a self-contained report.html for a run or a sweep folder",
                report_command);

}  // namespace cropnav::cli
