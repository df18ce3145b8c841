// `cropnav plugins [--params NAME] [--kind KIND]`: what the host finds, and what a plugin takes.
#include <algorithm>
#include <array>
#include <iomanip>
#include <iostream>

#include "command.hpp"
#include "cropnav/core/host.hpp"

namespace po = boost::program_options;

namespace cropnav::cli {
namespace {

void print_table(const std::vector<PluginListing>& listings, const PluginHost& host) {
  std::cout << "search path (in order):\n";
  for (const auto& dir : host.search_dirs()) std::cout << "  " << dir << "\n";
  std::cout << "\n"
            << std::left << std::setw(11) << "KIND" << std::setw(10) << "NAME" << std::setw(5)
            << "ABI"
            << "LIBRARY\n";
  int refused = 0;
  for (const auto& l : listings) {
    if (!l.error.empty()) continue;
    std::cout << std::setw(11) << l.kind << std::setw(10) << l.name << std::setw(5) << l.abi_version
              << l.path << "\n"
              << std::setw(26) << "" << l.summary << "\n";
  }
  for (const auto& l : listings) {
    if (l.error.empty()) continue;
    if (refused++ == 0) std::cout << "\nrefused libraries:\n";
    std::cout << "  " << l.error << "\n";
  }
}

int print_params(const PluginHost& host, const std::string& name, const std::string& kind_text) {
  std::vector<PluginListing> matches;
  for (const auto& l : host.discover()) {
    if (l.error.empty() && l.name == name && (kind_text.empty() || l.kind == kind_text)) {
      matches.push_back(l);
    }
  }
  if (matches.empty()) {
    std::cerr << "cropnav plugins: error: no plugin named '" << name << "'"
              << (kind_text.empty() ? "" : " of kind " + kind_text)
              << " (run `cropnav plugins` to list them)\n";
    return kExitUsage;
  }
  if (matches.size() > 1) {
    std::cerr << "cropnav plugins: error: '" << name
              << "' names plugins of several kinds; add --kind KIND\n";
    return kExitUsage;
  }
  PluginKind kind;
  parse_plugin_kind(matches[0].kind, kind);
  std::shared_ptr<Plugin> plugin = host.create(kind, name, matches[0].path);
  // Columns as wide as their longest entry plus two spaces, so long names never run together.
  auto print_specs = [](const std::string& title, const ParamSpecs& specs) {
    std::cout << title << "\n";
    if (specs.empty()) {
      std::cout << "  (none)\n";
      return;
    }
    auto bound = [](const ParamSpec& s, double value) {
      return s.type == ParamType::kInt ? to_string(ParamValue(static_cast<std::int64_t>(value)))
                                       : to_string(ParamValue(value));
    };
    std::vector<std::array<std::string, 6>> rows;
    rows.push_back({"NAME", "TYPE", "DEFAULT", "UNIT", "RANGE", "DOC"});
    for (const auto& s : specs) {
      std::string range;
      if (s.min || s.max) {
        // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "[" + std::string.
        range.append("[").append(s.min ? bound(s, *s.min) : "-inf");
        range.append(", ").append(s.max ? bound(s, *s.max) : "inf").append("]");
      }
      for (size_t i = 0; i < s.choices.size(); ++i) range += (i ? "|" : "") + s.choices[i];
      rows.push_back({s.name, to_string(s.type),
                      s.default_value ? to_string(*s.default_value) : "(unset)",
                      s.unit.empty() ? "-" : s.unit, range.empty() ? "-" : range, s.doc});
    }
    std::array<size_t, 6> width{};
    for (const auto& row : rows) {
      for (size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size() + 2);
    }
    for (const auto& row : rows) {
      std::cout << "  ";
      for (size_t c = 0; c + 1 < row.size(); ++c) {
        std::cout << std::left << std::setw(static_cast<int>(width[c])) << row[c];
      }
      std::cout << row.back() << "\n";
    }
  };
  std::cout << matches[0].kind << " '" << name << "' (" << matches[0].path << ")\n"
            << matches[0].summary << "\n\n";
  print_specs("params:", plugin->parameters());
  if (auto backend = std::dynamic_pointer_cast<Backend>(plugin)) {
    std::cout << "\n";
    print_specs("world (the scenario's `world` section):", backend->world_parameters());
  }
  return kExitOk;
}

int plugins_command(const std::vector<std::string>& args) {
  po::options_description options("options");
  std::string params_of, kind;
  options.add_options()("params", po::value(&params_of),
                        "print the parameters plugin NAME declares")(
      "kind", po::value(&kind), "with --params: the plugin's kind when a name is ambiguous");
  po::variables_map vm;
  int exit_code = 0;
  if (!parse_command_line(args, options, {}, "cropnav plugins [--params NAME [--kind KIND]]", vm,
                          exit_code)) {
    return exit_code;
  }
  return run_guarded("plugins", [&]() {
    PluginHost host;
    if (!params_of.empty()) return print_params(host, params_of, kind);
    print_table(host.discover(), host);
    return kExitOk;
  });
}

}  // namespace

CROPNAV_COMMAND("plugins", "list the plugins found, or one plugin's parameters", plugins_command);

}  // namespace cropnav::cli
