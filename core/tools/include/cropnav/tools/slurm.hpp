// Sweeps on a Slurm cluster: the runs to do go out as one `sbatch` job array, each array task
// runs exactly one `cropnav run` into a folder of its own and renames it into place when the
// run has ended, and the state of every run is read back from the result folders and, where
// available, `squeue` and `sacct`. The sweep folder must be on a filesystem the compute nodes
// see at the same path (see docs/cluster.md).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace cropnav::tools {

/// A Slurm command is missing, failed or refused the job. what() is the full, user-facing
/// message (for a rejected submission it includes sbatch's own).
class SlurmError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One run of a sweep, as an array task executes it.
struct SlurmRun {
  std::string dir;            // result folder, absolute; appears only once the run has ended
  std::string scenario_file;  // effective scenario, absolute: the task runs `cropnav run FILE`
};

struct SlurmOptions {
  std::string cropnav_exe;  // absolute path of `cropnav` as the compute nodes see it
  std::string job_name = "cropnav-sweep";
  std::string partition;                 // empty: the cluster's default partition
  int max_parallel = 0;                  // array tasks running at once (sbatch's `%N`); 0: no limit
  int cpus_per_run = 1;                  // --cpus-per-task
  double run_time_limit_s = 1800.0;      // one run; the task gets this plus a margin
  std::vector<std::string> sbatch_args;  // further sbatch options, one per element
};

/// What `cropnav run` is asked to do for `run`, as its command.txt records it (the task runs
/// it with --out pointing at a temporary folder beside run.dir).
std::string slurm_run_command(const SlurmRun& run);

/// The sbatch script that runs `runs` as array tasks 0..N-1, in that order. Each task runs
/// into RUN_DIR.partial-JOBID, ends the run after run_time_limit_s (exit 124, as a local
/// sweep), writes exit_code and renames the folder to RUN_DIR; a task terminated by Slurm
/// (scancel, preemption, its time limit) leaves no RUN_DIR. Throws SlurmError for options
/// sbatch would misread (a newline in an argument, max_parallel < 0, cpus_per_run < 1).
std::string slurm_job_script(const std::string& sweep_dir, const std::vector<SlurmRun>& runs,
                             const SlurmOptions& options);

struct SlurmSubmission {
  std::string script_file;            // the job script written into sweep_dir/slurm/
  std::vector<std::string> job_ids;   // one array job per sbatch call (more when N exceeds
                                      // the cluster's MaxArraySize)
  std::vector<std::string> warnings;  // e.g. a sweep folder on a local filesystem
};

/// Removes what earlier attempts left of `runs` (result and partial folders), writes the job
/// script into sweep_dir/slurm/, submits it and appends the array tasks to
/// sweep_dir/slurm/submissions.tsv. Throws SlurmError when sbatch is not on the PATH or
/// refuses the job (with sbatch's message). The caller must not pass runs that are pending or
/// running.
SlurmSubmission submit_slurm_runs(const std::string& sweep_dir, const std::vector<SlurmRun>& runs,
                                  const SlurmOptions& options);

enum class SlurmRunState { kDone, kFailed, kRunning, kPending, kMissing };

/// "done", "failed", "running", "pending", "missing".
const char* slurm_state_name(SlurmRunState state);

struct SlurmRunStatus {
  SlurmRunState state = SlurmRunState::kMissing;
  int exit_code = -1;  // done or failed: the code in the run's exit_code file
  std::string job;     // the latest array task of this run, "ARRAYJOB_TASK", or empty
  std::string reason;  // failed: why; pending: Slurm's reason; missing: never submitted or stale
};

/// The state of every run of `runs` (same order). A run's result folder decides when it is
/// there and was made for the same scenario; else the latest submitted task's Slurm state.
/// A task that has ended without leaving a result (cancelled, node failure, Slurm's time
/// limit) is recorded as a failed run as a local sweep records one: its folder gets an
/// exit_code file and log.txt says why. Without a usable `squeue`, submitted runs without a
/// result are reported pending with that reason and nothing is recorded.
std::vector<SlurmRunStatus> slurm_run_status(const std::string& sweep_dir,
                                             const std::vector<SlurmRun>& runs);

}  // namespace cropnav::tools
