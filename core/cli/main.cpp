// `cropnav COMMAND [options]`: dispatches to the commands registered in this folder.
#include <algorithm>
#include <iostream>

#include "command.hpp"

namespace {

void print_usage(std::ostream& out) {
  auto commands = cropnav::cli::command_registry();
  std::sort(commands.begin(), commands.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  out << "cropnav " CROPNAV_CORE_VERSION
         " - camera-only crop-row navigation (visual servoing, row-by-row field coverage)\n\n"
         "usage: cropnav COMMAND [options]\n       cropnav COMMAND --help\n\ncommands:\n";
  for (const auto& command : commands) {
    out << "  " << command.name
        << std::string(command.name.size() < 12 ? 12 - command.name.size() : 1, ' ')
        << command.summary << "\n";
  }
  out << "\nexit codes: 0 success, 1 runtime failure, 2 usage or configuration error\n"
         "plugins are searched in: CROPNAV_PLUGIN_PATH, <build>/lib/cropnav, the install prefix\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    print_usage(std::cerr);
    return cropnav::cli::kExitUsage;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_usage(std::cout);
    return cropnav::cli::kExitOk;
  }
  if (name == "--version") {
    std::cout << "cropnav " CROPNAV_CORE_VERSION " (ABI " << cropnav::kAbiVersion << ")\n";
    return cropnav::cli::kExitOk;
  }
  for (const auto& command : cropnav::cli::command_registry()) {
    if (command.name == name) {
      return command.run(std::vector<std::string>(argv + 2, argv + argc));
    }
  }
  std::cerr << "cropnav: unknown command '" << name << "'\n\n";
  print_usage(std::cerr);
  return cropnav::cli::kExitUsage;
}
