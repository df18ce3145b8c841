#include "cropnav/tools/slurm.hpp"

#include <poll.h>
#include <pwd.h>
#include <sys/statfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <boost/filesystem.hpp>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <map>
#include <optional>
#include <sstream>

#include "cropnav/tools/files.hpp"

namespace cropnav::tools {
namespace fs = boost::filesystem;

namespace {

// The executable `name` on PATH, or empty.
std::string find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) dir = ".";
    const std::string candidate = dir + "/" + name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

struct ProgramResult {
  int exit_code = -1;  // 127: could not be started
  std::string out, err;
};

// Runs argv[0] (looked up on PATH) with its stdout and stderr captured apart.
ProgramResult run_program(const std::vector<std::string>& argv) {
  ProgramResult result;
  int out_pipe[2], err_pipe[2];
  if (::pipe(out_pipe) != 0) {
    result.err = std::strerror(errno);
    return result;
  }
  if (::pipe(err_pipe) != 0) {
    result.err = std::strerror(errno);
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    return result;
  }
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(out_pipe[1], STDOUT_FILENO);
    ::dup2(err_pipe[1], STDERR_FILENO);
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    ::close(err_pipe[0]);
    ::close(err_pipe[1]);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  if (pid < 0) {
    result.err = std::string("fork: ") + std::strerror(errno);
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    return result;
  }
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&result.out, &result.err};
  int open_fds = 2;
  char buffer[4096];
  while (open_fds > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = ::read(fds[i].fd, buffer, sizeof buffer);
      if (n > 0) {
        sinks[i]->append(buffer, static_cast<size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  for (auto& f : fds) {
    if (f.fd >= 0) ::close(f.fd);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

std::string trim(const std::string& text) {
  const size_t begin = text.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  const size_t end = text.find_last_not_of(" \t\r\n");
  return text.substr(begin, end - begin + 1);
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path.string());
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

bool write_text(const fs::path& path, const std::string& text) {
  try {
    write_text_file(path.string(), text);  // checked through close, renamed into place
    return true;
  } catch (const OutputError&) {
    return false;
  }
}

std::optional<int> read_exit_code(const fs::path& file) {
  std::ifstream in(file.string());
  int code = 0;
  if (!(in >> code)) return std::nullopt;
  return code;
}

// A word for bash: single-quoted, so nothing in it expands.
std::string shell_quote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) quoted += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::string format_seconds(double seconds) {
  std::ostringstream out;
  out << seconds;  // as a local sweep prints the limit in its log message
  return out.str();
}

std::string user_name() {
  if (const passwd* pw = ::getpwuid(::getuid())) return pw->pw_name;
  const char* user = std::getenv("USER");
  return user ? user : "";
}

double unix_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

fs::path slurm_dir(const std::string& sweep_dir) { return fs::path(sweep_dir) / "slurm"; }

fs::path task_log(const std::string& sweep_dir, const std::string& array_job,
                  const std::string& task) {
  return slurm_dir(sweep_dir) / "logs" / ("task_" + array_job + "_" + task + ".log");
}

// Filesystems that several machines mount (statfs f_type): NFS, Lustre, GPFS, BeeGFS, CephFS,
// SMB/CIFS, AFS, FUSE (sshfs, GlusterFS and others).
bool is_network_filesystem(const std::string& dir) {
  struct statfs info {};
  if (::statfs(dir.c_str(), &info) != 0) return false;
  const unsigned long type = static_cast<unsigned long>(info.f_type);
  for (unsigned long shared : {0x6969UL, 0x0BD00BD0UL, 0x47504653UL, 0x19830326UL, 0x00C36400UL,
                               0xFF534D42UL, 0xFE534D42UL, 0x517BUL, 0x5346414FUL, 0x65735546UL}) {
    if (type == shared) return true;
  }
  return false;
}

std::string short_host_name() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0) return "";
  std::string host = name;
  return host.substr(0, host.find('.'));
}

int max_array_size() {
  const ProgramResult config = run_program({"scontrol", "show", "config"});
  if (config.exit_code == 0) {
    std::stringstream lines(config.out);
    std::string line;
    while (std::getline(lines, line)) {
      if (line.rfind("MaxArraySize", 0) != 0) continue;
      const size_t eq = line.find('=');
      if (eq != std::string::npos) {
        const int value = std::atoi(line.c_str() + eq + 1);
        if (value > 1) return value;
      }
    }
  }
  return 1001;  // Slurm's default
}

struct Submitted {
  std::string array_job, task;
};

// The latest submission of each run folder, from sweep_dir/slurm/submissions.tsv.
std::map<std::string, Submitted> read_submissions(const std::string& sweep_dir) {
  std::map<std::string, Submitted> latest;
  std::ifstream in((slurm_dir(sweep_dir) / "submissions.tsv").string());
  std::string line;
  while (std::getline(in, line)) {
    std::stringstream fields(line);
    std::string job, task, dir;
    if (std::getline(fields, job, '\t') && std::getline(fields, task, '\t') &&
        std::getline(fields, dir, '\t') && job != "array_job") {
      latest[dir] = Submitted{job, task};
    }
  }
  return latest;
}

struct TaskState {
  std::string state;   // Slurm's job state, e.g. RUNNING, CANCELLED
  std::string reason;  // squeue's reason (pending) or sacct's exit code
};

bool is_active_state(const std::string& state) {
  static const char* kActive[] = {"PENDING",       "RUNNING",      "CONFIGURING", "COMPLETING",
                                  "REQUEUED",      "REQUEUE_HOLD", "REQUEUE_FED", "RESIZING",
                                  "SUSPENDED",     "STOPPED",      "SIGNALING",   "STAGE_OUT",
                                  "RESV_DEL_HOLD", "SPECIAL_EXIT"};
  for (const char* s : kActive) {
    if (state == s) return true;
  }
  return false;
}

// The failure a task's Slurm end state stands for: exit code for the run's record and words.
std::pair<int, std::string> describe_end_state(const std::string& state) {
  if (state == "CANCELLED") return {143, "cancelled (scancel or an administrator)"};
  if (state == "TIMEOUT") return {143, "killed at the task's Slurm time limit"};
  if (state == "PREEMPTED") return {143, "preempted"};
  if (state == "NODE_FAIL") return {125, "its node failed"};
  if (state == "BOOT_FAIL") return {125, "its node failed to boot"};
  if (state == "OUT_OF_MEMORY") return {137, "out of memory"};
  if (state == "DEADLINE") return {143, "past its deadline"};
  if (state == "FAILED") return {125, "the task script failed"};
  if (state == "COMPLETED") return {125, "the task ended without renaming its result"};
  if (state.empty()) {
    return {125,
            "is no longer listed by Slurm (cancelled before it started, or ended longer ago "
            "than squeue remembers and there is no sacct)"};
  }
  return {125, "ended (" + state + ")"};
}

std::string last_line(const std::string& text) {
  const std::string t = trim(text);
  const size_t nl = t.rfind('\n');
  return nl == std::string::npos ? t : t.substr(nl + 1);
}

}  // namespace

std::string slurm_run_command(const SlurmRun& run) {
  return "run " + run.scenario_file + " --out " + run.dir + " --quiet";
}

std::string slurm_job_script(const std::string& sweep_dir, const std::vector<SlurmRun>& runs,
                             const SlurmOptions& options) {
  if (runs.empty()) throw SlurmError("slurm: no runs to put into a job array");
  if (options.max_parallel < 0) {
    throw SlurmError("--max-parallel " + std::to_string(options.max_parallel) +
                     ": expected 0 (no limit) or more");
  }
  if (options.cpus_per_run < 1) {
    throw SlurmError("--cpus-per-run " + std::to_string(options.cpus_per_run) +
                     ": expected 1 or more");
  }
  if (!(options.run_time_limit_s > 0)) throw SlurmError("slurm: run time limit must be > 0 s");
  auto check_line = [](const std::string& what, const std::string& text) {
    if (text.find_first_of("\n\r") != std::string::npos) {
      throw SlurmError(what + ": a newline can not go into a job script");
    }
  };
  check_line("job name", options.job_name);
  check_line("--partition", options.partition);
  for (const auto& arg : options.sbatch_args) {
    check_line("--sbatch-arg " + arg, arg);
    if (arg.empty() || arg[0] != '-') {
      throw SlurmError("--sbatch-arg '" + arg + "': expected an sbatch option such as --mem=4G");
    }
  }
  const std::string logs = (slurm_dir(sweep_dir) / "logs").string();
  // Slurm counts time limits in minutes; the run's own limit is enforced inside the task,
  // exactly as a local sweep does, and the Slurm limit only catches a task that hangs beyond.
  const long limit_min = static_cast<long>(std::ceil((options.run_time_limit_s + 60.0) / 60.0));
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Written by `cropnav sweep --slurm`: each array task runs one `cropnav run` of the sweep\n"
    << "# in " << sweep_dir << " (" << runs.size() << " runs in this array).\n"
    << "#SBATCH --job-name=" << options.job_name << "\n"
    << "#SBATCH --array=0-" << runs.size() - 1;
  if (options.max_parallel > 0) s << "%" << options.max_parallel;
  s << "\n#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=" << options.cpus_per_run << "\n"
    << "#SBATCH --time=" << limit_min << "\n"
    << "#SBATCH --requeue\n"
    << "#SBATCH --open-mode=append\n"
    << "#SBATCH --output=" << logs << "/task_%A_%a.log\n"
    << "#SBATCH --chdir=" << sweep_dir << "\n";
  if (!options.partition.empty()) s << "#SBATCH --partition=" << options.partition << "\n";
  for (const auto& arg : options.sbatch_args) s << "#SBATCH " << arg << "\n";
  s << "set -u\n"
    << "SWEEP_DIR=" << shell_quote(sweep_dir) << "\n"
    << "CROPNAV=" << shell_quote(options.cropnav_exe) << "\n"
    << "RUN_TIME_LIMIT_S=" << format_seconds(options.run_time_limit_s) << "\n"
    << "# A sweep larger than the cluster's MaxArraySize goes out as several arrays of this "
       "script.\n"
    << "TASK=$(( ${SLURM_ARRAY_TASK_ID:-0} + ${CROPNAV_TASK_OFFSET:-0} ))\n"
    << "case \"$TASK\" in\n";
  for (size_t i = 0; i < runs.size(); ++i) {
    check_line("run folder", runs[i].dir);
    check_line("scenario file", runs[i].scenario_file);
    s << "  " << i << ") RUN_DIR=" << shell_quote(runs[i].dir)
      << " SCENARIO=" << shell_quote(runs[i].scenario_file) << " ;;\n";
  }
  s << "  *) echo \"cropnav task: no run for task $TASK\" >&2; exit 2 ;;\n"
    << "esac\n"
    << "JOB=\"${SLURM_ARRAY_JOB_ID:-manual}_${SLURM_ARRAY_TASK_ID:-0}\"\n"
    << "echo \"cropnav task $JOB (job ${SLURM_JOB_ID:-}, restart ${SLURM_RESTART_COUNT:-0}) on "
       "$(hostname): $RUN_DIR\"\n"
    << "if [ ! -d \"$SWEEP_DIR/runs\" ]; then\n"
    << "  echo \"cropnav task: $SWEEP_DIR/runs is not visible on $(hostname): the sweep folder "
       "must be on a filesystem the compute nodes share, at the same path\" >&2\n"
    << "  exit 3\n"
    << "fi\n"
    << "if [ ! -x \"$CROPNAV\" ]; then\n"
    << "  echo \"cropnav task: $CROPNAV not found on $(hostname): cropnav must be installed at "
       "the same path on every node\" >&2\n"
    << "  exit 127\n"
    << "fi\n"
    << "# The run writes aside and is renamed into place when it has ended: a killed, cancelled\n"
    << "# or preempted task never leaves half a result in RUN_DIR.\n"
    << "PARTIAL=\"$RUN_DIR.partial-${SLURM_JOB_ID:-$$}\"\n"
    << "rm -rf \"$PARTIAL\" && mkdir -p \"$PARTIAL\" || exit 3\n"
    << "cp \"$SCENARIO\" \"$PARTIAL/scenario.yaml\" || exit 3\n"
    << "printf '%s\\n' \"run $SCENARIO --out $RUN_DIR --quiet\" >\"$PARTIAL/command.txt\"\n"
    << "STARTED=$(date +%s.%N)\n"
    << "TERMINATED=\n"
    << "CHILD=\n"
    << "trap 'TERMINATED=1; [ -n \"$CHILD\" ] && kill -TERM \"$CHILD\" 2>/dev/null' TERM\n"
    << "timeout --kill-after=5 \"$RUN_TIME_LIMIT_S\" \"$CROPNAV\" run \"$SCENARIO\" --out "
       "\"$PARTIAL\" --quiet >\"$PARTIAL/log.txt\" 2>&1 &\n"
    << "CHILD=$!\n"
    << "# wait returns early when the TERM trap runs; wait again for the run's own exit status.\n"
    << "while :; do\n"
    << "  wait \"$CHILD\"\n"
    << "  CODE=$?\n"
    << "  kill -0 \"$CHILD\" 2>/dev/null || break\n"
    << "done\n"
    << "if [ -n \"$TERMINATED\" ]; then\n"
    << "  echo \"cropnav task: terminated by Slurm (scancel, preemption or the task's time limit); "
       "no result\" | tee \"$PARTIAL/terminated\"\n"
    << "  exit 143\n"
    << "fi\n"
    << "if [ \"$CODE\" -eq 124 ]; then\n"
    << "  printf '\\ncropnav sweep: killed after the run time limit of %s s\\n' "
       "\"$RUN_TIME_LIMIT_S\" >>\"$PARTIAL/log.txt\"\n"
    << "fi\n"
    << "echo \"$CODE\" >\"$PARTIAL/exit_code\"\n"
    << "printf 'job %s\\nnode %s\\nrestarts %s\\nstart_unix_s %s\\nend_unix_s %s\\n' \"$JOB\" "
       "\"$(hostname)\" \"${SLURM_RESTART_COUNT:-0}\" \"$STARTED\" \"$(date +%s.%N)\" "
       ">\"$PARTIAL/slurm_task.txt\"\n"
    << "rm -rf \"$RUN_DIR\"\n"
    << "mv \"$PARTIAL\" \"$RUN_DIR\" || { echo \"cropnav task: can not rename $PARTIAL\" >&2; "
       "exit 3; }\n"
    << "echo \"cropnav task: run ended with exit code $CODE\"\n"
    << "exit \"$CODE\"\n";
  return s.str();
}

SlurmSubmission submit_slurm_runs(const std::string& sweep_dir, const std::vector<SlurmRun>& runs,
                                  const SlurmOptions& options) {
  if (find_on_path("sbatch").empty()) {
    throw SlurmError(
        "sbatch not found on the PATH: run this on a Slurm login node (or install Slurm's "
        "client, Debian: slurm-client; scripts/local-slurm starts a one-node cluster here)");
  }
  const std::string script = slurm_job_script(sweep_dir, runs, options);
  SlurmSubmission submission;
  const fs::path dir = slurm_dir(sweep_dir);
  fs::create_directories(dir / "logs");
  fs::create_directories(fs::path(sweep_dir) / "runs");

  // Earlier attempts of these runs: a stale or failed result and the partial folders of
  // tasks that were killed.
  for (const auto& run : runs) {
    const fs::path run_dir(run.dir);
    fs::remove_all(run_dir);
    const std::string prefix = run_dir.filename().string() + ".partial-";
    if (!fs::is_directory(run_dir.parent_path())) continue;
    for (const auto& entry : fs::directory_iterator(run_dir.parent_path())) {
      if (entry.path().filename().string().rfind(prefix, 0) == 0) fs::remove_all(entry.path());
    }
  }

  int number = 1;
  while (fs::exists(dir / ("submit_" + std::to_string(number) + ".sbatch"))) ++number;
  submission.script_file = (dir / ("submit_" + std::to_string(number) + ".sbatch")).string();
  if (!write_text(submission.script_file, script)) {
    throw SlurmError("can not write the job script " + submission.script_file);
  }
  fs::permissions(submission.script_file, fs::add_perms | fs::owner_exe | fs::group_exe);

  if (!is_network_filesystem(sweep_dir)) {
    std::vector<std::string> probe = {"sinfo", "-h", "-o", "%N"};
    if (!options.partition.empty()) probe.insert(probe.end(), {"-p", options.partition});
    const ProgramResult nodes = run_program(probe);
    if (nodes.exit_code != 0 || trim(nodes.out) != short_host_name()) {
      submission.warnings.push_back(
          sweep_dir +
          " is on a local filesystem: tasks on other nodes will not see it (the "
          "sweep folder must be on a filesystem shared with the compute nodes)");
    }
  }

  const int chunk = max_array_size();
  std::ofstream record((dir / "submissions.tsv").string(), std::ios::app);
  if (!record) throw SlurmError("can not write " + (dir / "submissions.tsv").string());
  for (size_t first = 0; first < runs.size(); first += static_cast<size_t>(chunk)) {
    const size_t count = std::min(runs.size() - first, static_cast<size_t>(chunk));
    std::string array = "--array=0-" + std::to_string(count - 1);
    if (options.max_parallel > 0) array += "%" + std::to_string(options.max_parallel);
    const double submitted_s = unix_now_s();
    const ProgramResult sbatch = run_program(
        {"sbatch", "--parsable", array, "--export=ALL,CROPNAV_TASK_OFFSET=" + std::to_string(first),
         submission.script_file});
    const std::string job_id = trim(sbatch.out).substr(0, trim(sbatch.out).find(';'));
    if (sbatch.exit_code != 0 || job_id.empty() ||
        job_id.find_first_not_of("0123456789") != std::string::npos) {
      std::string message = trim(sbatch.err);
      if (message.empty()) message = trim(sbatch.out);
      throw SlurmError("sbatch refused the job array " + submission.script_file + " (exit " +
                       std::to_string(sbatch.exit_code) +
                       "): " + (message.empty() ? std::string("no message") : message) +
                       (first > 0 ? " (the first " + std::to_string(first) + " runs were submitted)"
                                  : std::string()));
    }
    submission.job_ids.push_back(job_id);
    for (size_t i = 0; i < count; ++i) {
      record << job_id << "\t" << i << "\t" << runs[first + i].dir << "\t" << std::fixed
             << std::setprecision(3) << submitted_s << "\n";
    }
    record.flush();
  }
  return submission;
}

const char* slurm_state_name(SlurmRunState state) {
  switch (state) {
    case SlurmRunState::kDone:
      return "done";
    case SlurmRunState::kFailed:
      return "failed";
    case SlurmRunState::kRunning:
      return "running";
    case SlurmRunState::kPending:
      return "pending";
    case SlurmRunState::kMissing:
      return "missing";
  }
  return "missing";
}

std::vector<SlurmRunStatus> slurm_run_status(const std::string& sweep_dir,
                                             const std::vector<SlurmRun>& runs) {
  const std::map<std::string, Submitted> submitted = read_submissions(sweep_dir);

  // Slurm's view of our tasks: squeue knows queued ones and, for MinJobAge, ended ones.
  bool squeue_ok = false;
  std::map<std::string, TaskState> tasks;  // "ARRAYJOB_TASK" -> state
  if (!submitted.empty() && !find_on_path("squeue").empty()) {
    const ProgramResult queue =
        run_program({"squeue", "-h", "-r", "-t", "all", "-u", user_name(), "-o", "%F|%K|%T|%r"});
    if (queue.exit_code == 0) {
      squeue_ok = true;
      std::stringstream lines(queue.out);
      std::string line;
      while (std::getline(lines, line)) {
        std::stringstream fields(line);
        std::string job, task, state, reason;
        std::getline(fields, job, '|');
        std::getline(fields, task, '|');
        std::getline(fields, state, '|');
        std::getline(fields, reason);
        tasks[job + "_" + task] = TaskState{state, reason};
      }
    }
  }
  // Tasks squeue has forgotten: sacct, where the cluster keeps accounting.
  std::vector<std::string> unknown_jobs;
  for (const auto& [dir, sub] : submitted) {
    if (!tasks.count(sub.array_job + "_" + sub.task)) unknown_jobs.push_back(sub.array_job);
  }
  std::sort(unknown_jobs.begin(), unknown_jobs.end());
  unknown_jobs.erase(std::unique(unknown_jobs.begin(), unknown_jobs.end()), unknown_jobs.end());
  if (squeue_ok && !unknown_jobs.empty() && !find_on_path("sacct").empty()) {
    std::string ids;
    for (const auto& id : unknown_jobs) ids += (ids.empty() ? "" : ",") + id;
    const ProgramResult acct =
        run_program({"sacct", "-n", "-P", "-X", "-j", ids, "-o", "JobID,State,ExitCode"});
    if (acct.exit_code == 0) {
      std::stringstream lines(acct.out);
      std::string line;
      while (std::getline(lines, line)) {
        std::stringstream fields(line);
        std::string id, state, code;
        std::getline(fields, id, '|');
        std::getline(fields, state, '|');
        std::getline(fields, code);
        state = state.substr(0, state.find(' '));  // "CANCELLED by 0"
        if (id.find('_') != std::string::npos) tasks[id] = TaskState{state, "exit " + code};
      }
    }
  }

  std::vector<SlurmRunStatus> statuses;
  for (const auto& run : runs) {
    SlurmRunStatus status;
    const fs::path dir(run.dir);
    const auto sub = submitted.find(run.dir);
    std::string task_key;
    if (sub != submitted.end()) {
      task_key = sub->second.array_job + "_" + sub->second.task;
      status.job = task_key;
    }
    // A result made for this scenario decides.
    const std::optional<int> code = read_exit_code(dir / "exit_code");
    const bool same_run = code && trim(read_text(dir / "command.txt")) == slurm_run_command(run) &&
                          read_text(dir / "scenario.yaml") == read_text(run.scenario_file);
    if (same_run) {
      status.exit_code = *code;
      if (*code == 0) {
        status.state = SlurmRunState::kDone;
      } else {
        status.state = SlurmRunState::kFailed;
        const std::string log_tail = last_line(read_text(dir / "log.txt"));
        status.reason = "exit code " + std::to_string(*code) +
                        (log_tail.empty() ? std::string() : ": " + log_tail);
      }
      statuses.push_back(status);
      continue;
    }
    const auto task = sub == submitted.end() ? tasks.end() : tasks.find(task_key);
    if (task != tasks.end() && is_active_state(task->second.state)) {
      const bool waiting = task->second.state == "PENDING" || task->second.state == "REQUEUED";
      status.state = waiting ? SlurmRunState::kPending : SlurmRunState::kRunning;
      if (task->second.state != "PENDING") {
        status.reason = task->second.state;
      } else if (task->second.reason != "None") {
        status.reason = task->second.reason;  // e.g. Resources, JobArrayTaskLimit, Priority
      }
      statuses.push_back(status);
      continue;
    }
    if (code) {
      status.reason = "its result is of another scenario or command (the sweep changed)";
      statuses.push_back(status);
      continue;
    }
    if (sub == submitted.end()) {
      status.reason = "not submitted";
      statuses.push_back(status);
      continue;
    }
    if (!squeue_ok) {
      status.state = SlurmRunState::kPending;
      status.reason = "submitted as " + task_key + "; state unknown (squeue not available)";
      statuses.push_back(status);
      continue;
    }
    // Ended without a result: record the failure in the run's folder.
    const std::string slurm_state = task == tasks.end() ? std::string() : task->second.state;
    auto [failure_code, words] = describe_end_state(slurm_state);
    fs::path partial;
    if (fs::is_directory(dir.parent_path())) {
      for (const auto& entry : fs::directory_iterator(dir.parent_path())) {
        if (entry.path().filename().string().rfind(dir.filename().string() + ".partial-", 0) == 0) {
          partial = entry.path();
        }
      }
    }
    const fs::path log = task_log(sweep_dir, sub->second.array_job, sub->second.task);
    std::string why = "Slurm task " + task_key + " " + words;
    if (!partial.empty() && fs::exists(partial / "terminated")) {
      why += "; the run was stopped while running";
    } else if (fs::exists(log)) {
      const std::string tail = last_line(read_text(log));
      if (!tail.empty()) why += "; its log ends: " + tail;
    } else if (slurm_state == "COMPLETED" || slurm_state == "FAILED") {
      // It ran but wrote nothing here: the node does not see this folder.
      why += "; it left no log (" + log.string() +
             "): is the sweep folder on a filesystem the compute nodes see at the same path?";
    }
    fs::remove_all(dir);
    if (!partial.empty()) {
      fs::rename(partial, dir);
    } else {
      fs::create_directories(dir);
    }
    if (!fs::exists(dir / "command.txt"))
      write_text(dir / "command.txt", slurm_run_command(run) + "\n");
    if (!fs::exists(dir / "scenario.yaml") && fs::exists(run.scenario_file)) {
      fs::copy_file(run.scenario_file, dir / "scenario.yaml");
    }
    std::ofstream(dir.string() + "/log.txt", std::ios::app)
        << "\ncropnav sweep: " << why << " (Slurm's log: " << log.string() << ")\n";
    write_text(dir / "exit_code", std::to_string(failure_code) + "\n");
    status.state = SlurmRunState::kFailed;
    status.exit_code = failure_code;
    status.reason = why;
    statuses.push_back(status);
  }
  return statuses;
}

}  // namespace cropnav::tools
