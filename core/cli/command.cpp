#include "command.hpp"

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "cropnav/core/host.hpp"

namespace po = boost::program_options;

namespace cropnav::cli {

std::vector<CommandInfo>& command_registry() {
  static std::vector<CommandInfo> registry;
  return registry;
}

bool parse_command_line(const std::vector<std::string>& args,
                        const po::options_description& options,
                        const po::positional_options_description& positional,
                        const std::string& usage, po::variables_map& vm, int& exit_code) {
  po::options_description all(options);
  all.add_options()("help,h", "show this help");
  try {
    po::store(po::command_line_parser(args).options(all).positional(positional).run(), vm);
    if (vm.count("help")) {
      std::cout << "usage: " << usage << "\n\n" << all << "\n";
      exit_code = kExitOk;
      return false;
    }
    po::notify(vm);
  } catch (const po::error& e) {
    std::cerr << "cropnav: " << e.what() << "\nusage: " << usage << "\n(see --help)\n";
    exit_code = kExitUsage;
    return false;
  }
  return true;
}

std::vector<Override> parse_overrides(const std::vector<std::string>& sets) {
  std::vector<Override> overrides;
  for (const auto& text : sets) overrides.push_back(parse_override(text));
  return overrides;
}

void ScenarioOptions::declare(po::options_description& options,
                              po::positional_options_description& positional,
                              const std::string& scenario_help, const std::string& out_help,
                              bool scenario_required) {
  po::typed_value<std::string>* scenario = po::value(&scenario_path);
  if (scenario_required) scenario->required();
  options.add_options()                                                                         //
      ("scenario", scenario, scenario_help.c_str())                                             //
      ("out", po::value(&out_dir), out_help.c_str())                                            //
      ("set", po::value(&sets)->composing(), "override a key: --set a.b.c=value (repeatable)")  //
      ("quiet", po::bool_switch(&quiet), "no progress line and no summary table");
  positional.add("scenario", 1);
}

void create_output_folder(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create --out folder '" + dir + "': " + ec.message());
}

void write_output_file(const std::string& path, const std::function<void(std::ostream&)>& write) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot open '" + path + "' for writing");
  write(out);
  out.close();
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
}

namespace {
// The stop token of the run in progress, for the signal handler.
std::atomic<StopToken*> g_stop_token{nullptr};

extern "C" void request_stop(int signal_number) {
  if (StopToken* token = g_stop_token.load()) token->request(signal_number);
}
}  // namespace

StopOnSignals::StopOnSignals(StopToken& token) {
  g_stop_token.store(&token);
  struct sigaction action {};
  action.sa_handler = request_stop;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;  // the second signal takes the default action
  sigaction(SIGINT, &action, &previous_sigint_);
  sigaction(SIGTERM, &action, &previous_sigterm_);
}

StopOnSignals::~StopOnSignals() {
  sigaction(SIGINT, &previous_sigint_, nullptr);
  sigaction(SIGTERM, &previous_sigterm_, nullptr);
  g_stop_token.store(nullptr);
}

int exit_code_for_interrupt(const StopToken& token) {
  return token.signal_number() > 0 ? 128 + token.signal_number() : kExitRuntime;
}

int run_guarded(const std::string& command, const std::function<int()>& body) {
  try {
    return body();
  } catch (const ConfigError& e) {
    std::cerr << "cropnav " << command << ": error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const PluginError& e) {
    std::cerr << "cropnav " << command << ": error: " << e.what() << "\n";
    return kExitRuntime;
  } catch (const std::exception& e) {
    std::cerr << "cropnav " << command << ": error: " << e.what() << "\n";
    return kExitRuntime;
  }
}

}  // namespace cropnav::cli
