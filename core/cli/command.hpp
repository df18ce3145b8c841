// The registry of `cropnav` sub-commands. Each command is one .cpp file in this folder that
// registers itself with CROPNAV_COMMAND; main.cpp dispatches on the first argument.
#pragma once

#include <boost/program_options.hpp>
#include <functional>
#include <string>
#include <vector>

#include "cropnav/core/config.hpp"
#include "cropnav/core/run_loop.hpp"

namespace cropnav::cli {

constexpr int kExitOk = 0;       // success
constexpr int kExitRuntime = 1;  // the job ran and failed (field not completed, I/O error, ...)
constexpr int kExitUsage = 2;    // bad command line or configuration
/// An output could not be written (disk full, I/O error, folder gone): the job's results are
/// incomplete, whatever else happened. Each file lost is named on stderr.
constexpr int kExitOutputLost = 3;

/// args: everything after the command name. Return the exit code.
using CommandFn = std::function<int(const std::vector<std::string>& args)>;

struct CommandInfo {
  std::string name;
  std::string summary;  // one line for `cropnav --help`
  CommandFn run;
};

std::vector<CommandInfo>& command_registry();

struct CommandRegistrar {
  CommandRegistrar(std::string name, std::string summary, CommandFn run) {
    command_registry().push_back({std::move(name), std::move(summary), std::move(run)});
  }
};

#define CROPNAV_CONCAT_(a, b) a##b
#define CROPNAV_CONCAT(a, b) CROPNAV_CONCAT_(a, b)
/// CROPNAV_COMMAND("name", "summary", function) at namespace scope in a cli/*.cpp file.
#define CROPNAV_COMMAND(NAME, SUMMARY, FN)                                                 \
  static ::cropnav::cli::CommandRegistrar CROPNAV_CONCAT(cropnav_command_, __LINE__)(NAME, \
                                                                                     SUMMARY, FN)

/// Parses `args` with `options` (and positional names), printing `usage` + options for
/// --help. Returns true when the command should go on; otherwise sets exit_code (0 after
/// --help, 2 after a usage error, with the message on stderr).
bool parse_command_line(const std::vector<std::string>& args,
                        const boost::program_options::options_description& options,
                        const boost::program_options::positional_options_description& positional,
                        const std::string& usage, boost::program_options::variables_map& vm,
                        int& exit_code);

/// `--set KEY=VALUE` strings -> overrides (ConfigError on a malformed one).
std::vector<Override> parse_overrides(const std::vector<std::string>& sets);

/// The option preamble most commands share: SCENARIO (positional), --out DIR,
/// --set KEY=VALUE (repeatable) and --quiet.
struct ScenarioOptions {
  std::string scenario_path;
  std::string out_dir;
  std::vector<std::string> sets;
  bool quiet = false;

  /// Declares them; the help texts say what the command does with each.
  void declare(boost::program_options::options_description& options,
               boost::program_options::positional_options_description& positional,
               const std::string& scenario_help, const std::string& out_help,
               bool scenario_required);
  std::vector<Override> overrides() const { return parse_overrides(sets); }
};

/// The exit code of a run stopped by a signal: 128 + the signal (130 SIGINT, 143 SIGTERM);
/// kExitRuntime for a stop requested without one.
int exit_code_for_interrupt(const StopToken& token);

/// Runs body, turning ConfigError into exit 2, tools::OutputError into exit 3 and PluginError /
/// other exceptions into exit 1,
/// each with a one-line "cropnav COMMAND: error: ..." on stderr.
int run_guarded(const std::string& command, const std::function<int()>& body);

}  // namespace cropnav::cli
