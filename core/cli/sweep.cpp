// `cropnav sweep SWEEP.yaml [--jobs N] [--out DIR]`: a grid of scenario overrides times seeds,
// each run its own `cropnav run` process, N at a time, resumable, with summary tables and plots.
// The sweep file, its expansion, the resume bookkeeping and the tables are cropnav_tools
// (cropnav/tools/sweep.hpp, worlds/sweeps/README.md); this file is the process pool.
// With --slurm the runs go to a Slurm cluster as one job array instead (cropnav/tools/slurm.hpp,
// docs/cluster.md); --status follows them and writes the same tables once all have ended.
#include "cropnav/tools/sweep.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/dll/runtime_symbol_info.hpp>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <thread>

#include "command.hpp"
#include "cropnav/core/host.hpp"
#include "cropnav/tools/files.hpp"
#include "cropnav/tools/slurm.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace cropnav::cli {

namespace {

volatile sig_atomic_t g_interrupted = 0;  // the signal number that stopped the sweep
void on_interrupt(int signal_number) { g_interrupted = signal_number; }

struct Running {
  tools::SweepRun run;
  pid_t pid = -1;
  std::chrono::steady_clock::time_point started;
};

// How long a resumed sweep waits for a run of an earlier, killed sweep to let go of its folder.
constexpr double kStaleRunWait_s = 10.0;

/// RUN/.lock, flock()ed for as long as a run of this folder lives: the sweep takes it, hands it
/// to the run's process (and so to everything that process starts) and lets go of its own copy.
/// A sweep that finds it taken (the run of a sweep that was killed with -9 still writing)
/// kills that run's process group, whose id the file holds, and waits for the lock; it never
/// clears a folder a live run writes into. Returns the locked descriptor, or -1 with `why`.
int lock_run_folder(const fs::path& dir, std::string& why) {
  fs::create_directories(dir);
  const fs::path path = dir / ".lock";
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    why = "cannot open " + path.string() + ": " + std::strerror(errno);
    return -1;
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return fd;
  char text[32] = {};
  const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
  const long group = n > 0 ? std::strtol(text, nullptr, 10) : 0;
  if (group > 1 && group != ::getpgrp()) ::kill(-static_cast<pid_t>(group), SIGKILL);
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(kStaleRunWait_s);
  while (std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return fd;
  }
  ::close(fd);
  why = "still in use by a process of an earlier run (lock " + path.string() +
        (group > 0 ? ", process group " + std::to_string(group) : std::string()) + " held after " +
        std::to_string(static_cast<int>(kStaleRunWait_s)) + " s)";
  return -1;
}

/// Starts `exe args` in its own process group with its output in `log`; the child takes
/// `lock_fd` across exec and dies with the sweep (PR_SET_PDEATHSIG), so a sweep killed with -9
/// leaves no run writing on.
pid_t launch(const std::string& exe, const std::vector<std::string>& args, const std::string& log,
             int lock_fd) {
  const pid_t sweep_pid = ::getpid();
  const pid_t pid = ::fork();
  if (pid != 0) {
    // Both sides set the group (the shell idiom), so a kill(-pid) right after fork() can not
    // miss a child that has not run setpgid yet.
    if (pid > 0) ::setpgid(pid, pid);
    return pid;
  }
  // Child: own process group (so a time-out kills the whole run), output to the run's log.
  ::setpgid(0, 0);
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != sweep_pid) ::_exit(127);  // the sweep died before prctl
  ::fcntl(lock_fd, F_SETFD, 0);                // kept across exec
  FILE* out = std::freopen(log.c_str(), "w", stdout);
  if (out) ::dup2(::fileno(stdout), ::fileno(stderr));
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(exe.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ::execv(exe.c_str(), argv.data());
  std::perror("execv");
  ::_exit(127);
}

// Kills a run and everything it started; falls back to the pid if its group is not there.
void kill_run(pid_t pid) {
  if (::kill(-pid, SIGKILL) != 0) ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
}

void print_progress(int done, int failed, int total, double elapsed_s, bool tty) {
  const int width = 30;
  const int filled = total ? done * width / total : width;
  std::ostringstream line;
  line << "[" << std::string(filled, '=') << std::string(width - filled, ' ') << "] " << done << "/"
       << total << " runs, " << failed << " failed";
  if (done > 0 && done < total) {
    const double left_s = elapsed_s / done * (total - done);
    line << ", about " << static_cast<int>(left_s / 60) << " min " << static_cast<int>(left_s) % 60
         << " s left";
  }
  if (tty) {
    std::cerr << "\r" << line.str() << "   " << std::flush;
  } else {
    std::cerr << line.str() << "\n";
  }
}

/// Counts of the runs this sweep started.
struct PoolTally {
  int done = 0, failed = 0;
  int outputs_lost = 0;           // runs that ended with exit code 3
  std::vector<std::string> busy;  // runs whose folder an old run still holds: not run
};

/// The exit code of a run that has ended (or ran out of time: then it is killed, 124 like
/// timeout(1)), or -1 while it runs.
int poll_run(const Running& r, double run_time_limit_s) {
  int status = 0;
  const pid_t result = ::waitpid(r.pid, &status, WNOHANG);
  if (result == r.pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  if (result < 0) return 125;  // lost track of the child: count the run as failed
  const double age_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - r.started).count();
  if (age_s <= run_time_limit_s) return -1;
  kill_run(r.pid);
  // Best effort: the exit code 124 is what records the time-out.
  std::ofstream(r.run.dir / "log.txt", std::ios::app)
      << "\ncropnav sweep: killed after the run time limit of " << run_time_limit_s << " s\n";
  return 124;
}

/// Starts `run` as `exe run ...` with its output in the run's log.txt. A run that cannot be
/// started is finished at once with exit code 126; false then. A folder an old run still
/// holds is left alone and listed in tally.busy. OutputError when command.txt or exit_code
/// can not be written.
bool start_run(const tools::SweepSpec& spec, const tools::SweepRun& run, const std::string& exe,
               std::vector<Running>& running, PoolTally& tally) {
  std::string why;
  const int lock_fd = lock_run_folder(run.dir, why);
  if (lock_fd < 0) {
    tally.busy.push_back(run.dir.string() + ": " + why);
    return true;
  }
  pid_t pid = -1;
  try {
    tools::start_run_folder(spec, run);
    pid = launch(exe, tools::run_arguments(spec, run), (run.dir / "log.txt").string(), lock_fd);
  } catch (...) {
    ::close(lock_fd);
    throw;
  }
  if (pid < 0) {
    const std::string error = std::strerror(errno);
    ::close(lock_fd);
    tools::write_text_file(run.dir / "log.txt",
                           "cropnav sweep: could not start the run: " + error + "\n");
    tools::finish_run_folder(run, 126);
    return false;
  }
  // The group to kill should this sweep die and a later one find the folder still locked.
  const std::string group = std::to_string(pid) + "\n";
  if (::ftruncate(lock_fd, 0) != 0 || ::pwrite(lock_fd, group.data(), group.size(), 0) < 0) {
    // Only the stale-run clean-up needs it; the lock itself holds.
  }
  ::close(lock_fd);  // the run holds the lock now
  running.push_back(Running{run, pid, std::chrono::steady_clock::now()});
  return true;
}

/// Runs `pending`, `jobs` at a time, until all have ended or SIGINT/SIGTERM; then kills and
/// discards the unfinished ones. Returns the signal that stopped it, 0 when all ran. A run
/// whose command.txt or exit_code can not be written stops the sweep: the running runs are
/// killed and OutputError names the file and the run.
int run_pool(const tools::SweepSpec& spec, const std::vector<tools::SweepRun>& pending, int jobs,
             PoolTally& tally) {
  const std::string exe = boost::dll::program_location().string();
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  const bool tty = ::isatty(::fileno(stderr));
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Running> running;
  const auto discard_running = [&]() {
    for (auto& r : running) {
      kill_run(r.pid);
      std::error_code ignored;
      fs::remove_all(r.run.dir, ignored);  // unfinished: run again on resume
    }
    running.clear();
  };
  size_t next = 0;
  try {
    while ((next < pending.size() || !running.empty()) && !g_interrupted) {
      while (next < pending.size() && static_cast<int>(running.size()) < jobs && !g_interrupted) {
        if (!start_run(spec, pending[next++], exe, running, tally)) {
          ++tally.done;
          ++tally.failed;
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      for (auto it = running.begin(); it != running.end();) {
        const int code = poll_run(*it, spec.run_time_limit_s);
        if (code < 0) {
          ++it;
          continue;
        }
        try {
          tools::finish_run_folder(it->run, code);
        } catch (const tools::OutputError& e) {
          const std::string dir = it->run.dir.string();
          running.erase(it);
          throw tools::OutputError(std::string(e.what()) + "\n" + dir + " ended with exit code " +
                                   std::to_string(code) +
                                   " but the sweep could not record it: the sweep stops; the "
                                   "run is run again on resume");
        }
        ++tally.done;
        if (code != 0) ++tally.failed;
        if (code == tools::kRunOutputsLost) ++tally.outputs_lost;
        const double elapsed_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        print_progress(tally.done, tally.failed, static_cast<int>(pending.size()), elapsed_s, tty);
        it = running.erase(it);
      }
    }
  } catch (const tools::OutputError&) {
    discard_running();
    throw;
  }
  if (g_interrupted) {
    discard_running();
    return g_interrupted;
  }
  if (tty) std::cerr << "\n";
  return 0;
}

/// One sweep per folder: a second one would start the same runs into the same folders. The
/// lock lasts as long as the process.
void lock_out_dir(const fs::path& out_dir) {
  const fs::path lock_path = out_dir / ".sweep.lock";
  const int lock_fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd < 0 || ::flock(lock_fd, LOCK_EX | LOCK_NB) != 0) {
    throw ConfigError(out_dir.string() +
                      ": another cropnav sweep is writing to this folder (lock " +
                      lock_path.string() + "); wait for it or choose another --out");
  }
}

struct SlurmCli {
  bool submit = false, status = false;
  std::string partition;
  int max_parallel = 0, cpus_per_run = 1;
  std::vector<std::string> sbatch_args;
};

/// `--slurm` submits the runs that are missing or failed, each running its effective scenario
/// (written to DIR/scenarios/); `--status` reports every run's state and, once all have
/// ended, writes the same tables and plots as a local sweep.
/// The Slurm view of each run; with `write_scenarios`, each run's effective scenario is written
/// to DIR/scenarios/ (rewritten only when it changed, so a resubmission keeps the files).
std::vector<tools::SlurmRun> slurm_runs_of(const tools::SweepSpec& spec,
                                           const std::vector<tools::SweepRun>& runs,
                                           const fs::path& out_dir, bool write_scenarios) {
  const fs::path scenario_dir = out_dir / "scenarios";
  fs::create_directories(scenario_dir);
  std::vector<tools::SlurmRun> slurm_runs;
  std::unique_ptr<PluginHost> host;
  for (const auto& run : runs) {
    tools::SlurmRun slurm_run;
    slurm_run.dir = run.dir.string();
    slurm_run.scenario_file = (scenario_dir / (run.dir.filename().string() + ".yaml")).string();
    if (write_scenarios) {
      if (!host) host = std::make_unique<PluginHost>();
      std::vector<Override> overrides;
      for (const auto& [key, value] : spec.fixed) overrides.push_back(Override{key, value});
      for (const auto& [key, value] : run.axis_values) {
        if (key != "scenario") overrides.push_back(Override{key, value});
      }
      overrides.push_back(Override{"run.seed", std::to_string(run.seed)});
      const std::string yaml = load_scenario(run.scenario, overrides, *host).effective_yaml;
      if (tools::read_text_file(slurm_run.scenario_file) != yaml) {
        tools::write_text_file(slurm_run.scenario_file, yaml);
      }
    }
    slurm_runs.push_back(slurm_run);
  }
  return slurm_runs;
}

/// Submits `to_submit` as one job array; prints what was submitted and how to follow it.
int submit_slurm(const tools::SweepSpec& spec, const std::string& sweep_file,
                 const fs::path& out_dir, const SlurmCli& cli,
                 const std::vector<tools::SlurmRun>& to_submit, size_t run_count) {
  tools::SlurmOptions options;
  options.cropnav_exe = boost::dll::program_location().string();
  options.job_name = "cropnav-" + spec.name();
  options.partition = cli.partition;
  options.max_parallel = cli.max_parallel;
  options.cpus_per_run = cli.cpus_per_run;
  options.run_time_limit_s = spec.run_time_limit_s;
  options.sbatch_args = cli.sbatch_args;
  tools::SlurmSubmission submission;
  try {
    submission = tools::submit_slurm_runs(out_dir.string(), to_submit, options);
  } catch (const tools::SlurmError& e) {
    std::cerr << "cropnav sweep: " << e.what() << "\n";
    return kExitRuntime;
  }
  for (const auto& w : submission.warnings) std::cerr << "cropnav sweep: warning: " << w << "\n";
  std::string jobs;
  for (const auto& id : submission.job_ids) jobs += (jobs.empty() ? "" : ", ") + id;
  std::cerr << "sweep " << sweep_file << ": submitted " << to_submit.size() << " of " << run_count
            << " runs as Slurm job array " << jobs << " (" << submission.script_file
            << "); follow with: cropnav sweep " << sweep_file << " --out " << out_dir.string()
            << " --status\n";
  return kExitOk;
}

int slurm_sweep(const tools::SweepSpec& spec, const std::string& sweep_file,
                const fs::path& out_dir, const SlurmCli& cli) {
  const std::vector<tools::SweepRun> runs = tools::expand_sweep(spec, out_dir);
  const std::vector<tools::SlurmRun> slurm_runs = slurm_runs_of(spec, runs, out_dir, cli.submit);
  const std::vector<tools::SlurmRunStatus> states =
      tools::slurm_run_status(out_dir.string(), slurm_runs);
  std::map<tools::SlurmRunState, int> count;
  for (const auto& s : states) ++count[s.state];
  using State = tools::SlurmRunState;
  std::ostringstream counts;
  counts << runs.size() << " runs: " << count[State::kDone] << " done, " << count[State::kFailed]
         << " failed, " << count[State::kRunning] << " running, " << count[State::kPending]
         << " pending, " << count[State::kMissing] << " missing";
  const std::string again = "cropnav sweep " + sweep_file + " --out " + out_dir.string();
  if (cli.submit) {
    std::vector<tools::SlurmRun> to_submit;
    for (size_t i = 0; i < runs.size(); ++i) {
      if (states[i].state == State::kMissing || states[i].state == State::kFailed) {
        to_submit.push_back(slurm_runs[i]);
      }
    }
    if (to_submit.empty()) {
      std::cerr << "sweep " << sweep_file << ": nothing to submit; " << counts.str() << "\n";
      return kExitOk;
    }
    return submit_slurm(spec, sweep_file, out_dir, cli, to_submit, runs.size());
  }
  std::cout << "sweep " << sweep_file << " on Slurm: " << counts.str() << "\n";
  for (size_t i = 0; i < runs.size(); ++i) {
    if (states[i].state == State::kDone) continue;
    std::cout << "  " << runs[i].dir.filename().string() << " "
              << tools::slurm_state_name(states[i].state);
    if (!states[i].job.empty()) std::cout << " [" << states[i].job << "]";
    if (!states[i].reason.empty()) std::cout << ": " << states[i].reason;
    std::cout << "\n";
  }
  if (count[State::kDone] + count[State::kFailed] == static_cast<int>(runs.size())) {
    std::vector<std::string> warnings;
    tools::write_sweep_outputs(spec, runs, out_dir, warnings);
    for (const auto& warning : warnings) std::cerr << "cropnav sweep: warning: " << warning << "\n";
    std::cout << "sweep done: " << runs.size() << " runs, " << count[State::kFailed] << " failed; "
              << (out_dir / "summary.csv").string() << "\n";
    if (count[State::kFailed] > 0) {
      std::cout << "resubmit the failed runs with: " << again << " --slurm\n";
    }
  }
  return kExitOk;
}

int sweep_command(const std::vector<std::string>& args) {
  po::options_description options("options");
  std::string sweep_file, out_text;
  int jobs = 1;
  SlurmCli slurm;
  options.add_options()("sweep", po::value(&sweep_file)->required(), "sweep YAML file")(
      "jobs,j", po::value(&jobs)->default_value(1), "runs at a time")(
      "out", po::value(&out_text), "output folder (default out/sweeps/<sweep name>)")(
      "slurm", po::bool_switch(&slurm.submit),
      "submit the missing and failed runs to Slurm as one job array")(
      "status", po::bool_switch(&slurm.status),
      "show the Slurm sweep's runs; write the tables once every run has ended")(
      "partition", po::value(&slurm.partition), "Slurm partition (default: the cluster's)")(
      "max-parallel", po::value(&slurm.max_parallel)->default_value(0),
      "array tasks running at once (0: no limit)")(
      "cpus-per-run", po::value(&slurm.cpus_per_run)->default_value(1), "CPUs of each task")(
      "sbatch-arg", po::value(&slurm.sbatch_args)->composing(),
      "one more sbatch option, e.g. --sbatch-arg=--mem=4G (repeatable)");
  po::positional_options_description positional;
  positional.add("sweep", 1);
  po::variables_map vm;
  int exit_code = 0;
  if (!parse_command_line(args, options, positional,
                          "cropnav sweep SWEEP.yaml [--out DIR] [--jobs N | --slurm "
                          "[--partition P] [--max-parallel N] [--cpus-per-run C] "
                          "[--sbatch-arg ARG]... | --status]",
                          vm, exit_code)) {
    return exit_code;
  }
  return run_guarded("sweep", [&]() {
    if (jobs < 1 || jobs > 64)
      throw ConfigError("--jobs " + std::to_string(jobs) + ": expected 1..64");
    const tools::SweepSpec spec = tools::load_sweep(sweep_file);
    const fs::path out_dir =
        out_text.empty() ? fs::path("out") / "sweeps" / spec.name() : fs::path(out_text);
    fs::create_directories(out_dir / "runs");
    lock_out_dir(out_dir);
    if (slurm.submit && slurm.status) throw ConfigError("--slurm, --status: give one of them");
    if (slurm.submit || slurm.status) {
      if (!vm["jobs"].defaulted()) throw ConfigError("--jobs: local sweeps only (--max-parallel)");
      // Absolute: the job script and the compute nodes know nothing of this working folder.
      return slurm_sweep(spec, sweep_file, fs::absolute(out_dir).lexically_normal(), slurm);
    }
    for (const char* option : {"partition", "max-parallel", "cpus-per-run", "sbatch-arg"}) {
      if (vm.count(option) && !vm[option].defaulted()) {
        throw ConfigError(std::string("--") + option + ": only with --slurm");
      }
    }
    const std::vector<tools::SweepRun> runs = tools::expand_sweep(spec, out_dir);
    const tools::ResumePlan plan = tools::plan_resume(spec, runs);
    std::cerr << "sweep " << sweep_file << ": " << runs.size() << " runs (" << plan.done
              << " already done), " << jobs << " at a time, results in " << out_dir.string()
              << "\n";
    if (plan.unrecorded > 0) {
      std::cerr << "sweep " << sweep_file << ": " << plan.unrecorded
                << " runs were started before but have no result (a sweep killed or stopped by a "
                   "full disk, or outputs lost): running them again\n";
    }
    PoolTally tally;
    if (const int signal_number = run_pool(spec, plan.pending, jobs, tally)) {
      std::cerr << "\ncropnav sweep: interrupted; finished runs are kept, run the same command "
                   "to resume\n";
      return 128 + signal_number;
    }
    std::vector<std::string> warnings;
    tools::write_sweep_outputs(spec, runs, out_dir, warnings);
    for (const auto& warning : warnings) std::cerr << "cropnav sweep: warning: " << warning << "\n";
    for (const auto& busy : tally.busy)
      std::cerr << "cropnav sweep: error: not run: " << busy << "\n";
    if (tally.outputs_lost > 0) {
      std::cerr << "cropnav sweep: error: " << tally.outputs_lost << " of " << runs.size()
                << " runs could not write their outputs (exit code 3, see their log.txt); run "
                   "the same command again to redo them\n";
      return kExitOutputLost;
    }
    if (!tally.busy.empty()) {
      std::cerr << "cropnav sweep: " << tally.busy.size() << " runs not run; run the same "
                << "command again once the processes holding them have ended\n";
      return kExitRuntime;
    }
    std::cerr << "sweep done: " << runs.size() << " runs, " << plan.failed + tally.failed
              << " failed; " << (out_dir / "summary.csv").string() << "\n";
    return kExitOk;
  });
}

}  // namespace

CROPNAV_COMMAND("sweep", "run a grid of scenario variations x seeds, resumable, with plots",
                sweep_command);

}  // namespace cropnav::cli
