// Sweeps: a grid of scenario overrides times seeds (worlds/sweeps/README.md describes the
// file). This is the domain half of `cropnav sweep`: the spec, its expansion into runs, the
// resume bookkeeping in each run's folder and the tables and plots over the results. Starting
// the `cropnav run` processes is the command's job (core/cli/sweep.cpp).
//
// A run folder is done when it holds `exit_code` and its `command.txt` is the run's command
// now; anything else runs (again). Results: summary.csv (one row per run), aggregate.csv (mean
// over seeds per setting), one plot per schema metric with sweep_plot, and sweep.json (what
// the report needs from the sweep file: the swept axes and the paper's claim).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cropnav/core/evaluator.hpp"

namespace cropnav::tools {

/// One grid axis: every key takes the same value (e.g. both camera tilts).
struct SweepAxis {
  std::vector<std::string> keys;
  std::vector<std::string> values;  // scenario values already resolved against the sweep file
};

/// What the paper reports over the swept values (`paper:` in a sweep file).
struct PaperClaim {
  std::string source;  // e.g. "Ahmadi et al., ICRA 2020, Fig. 7 top"
  std::string claim;   // the sentence shown with the sweep's results
  bool has_range = false;
  double range_low = 0.0, range_high = 0.0;  // values of the x axis the claim covers
  std::string metric;                        // with a range: an aggregated schema metric
  double value = 0.0;                        // with a range: the paper's value inside it
};

struct SweepSpec {
  std::filesystem::path file;
  std::string scenario;  // resolved against the sweep file's folder; empty with a scenario axis
  std::vector<std::int64_t> seeds{0};
  double run_time_limit_s = 1800.0;
  std::vector<std::pair<std::string, std::string>> fixed;  // `set:` key path -> value
  std::vector<SweepAxis> axes;
  std::string x_label;
  std::optional<PaperClaim> paper;
  // The comment block at the top of the sweep file, '#' and line breaks removed: what the
  // sweep is for, shown under its name in the report.
  std::string description;

  std::string name() const { return file.stem().string(); }
  /// The axis the plots use as x: the first one with several values, all numbers; -1: none.
  int x_axis() const;
};

/// Reads and checks a sweep file. Throws ConfigError "FILE:LINE:COLUMN: key.path: what" (the
/// scenario files' format, core/source_location.hpp) for every mistake in it.
SweepSpec load_sweep(const std::filesystem::path& file);

struct SweepRun {
  int index = 0;  // position in the grid; the folder is runs/run_NNNN
  std::string scenario;
  std::vector<std::pair<std::string, std::string>> axis_values;  // every axis key -> value
  std::int64_t seed = 0;
  std::filesystem::path dir;
};

/// Every combination of the axes (the last axis changes fastest), each with every seed.
std::vector<SweepRun> expand_sweep(const SweepSpec& spec, const std::filesystem::path& out_dir);

/// `cropnav run` arguments of one run (without the program): scenario, --out, --quiet, --seed
/// and the fixed and swept --set overrides.
std::vector<std::string> run_arguments(const SweepSpec& spec, const SweepRun& run);

/// The arguments joined by spaces, as command.txt holds them.
std::string describe_command(const std::vector<std::string>& args);

// ---------------------------------------------------------------- resume bookkeeping

/// The exit code in DIR/exit_code, or nullopt when it is missing or unreadable (the run was
/// interrupted, or never started).
std::optional<int> read_exit_code(const std::filesystem::path& run_dir);

/// The exit code of a run that could not write all its outputs (`cropnav run` exit 3): its
/// result is incomplete, so a resume runs it again.
constexpr int kRunOutputsLost = 3;

struct ResumePlan {
  std::vector<SweepRun> pending;  // to run, in grid order
  int done = 0;                   // finished with the same command
  int failed = 0;                 // of those, with a non-zero exit code
  int unrecorded = 0;  // of the pending: started before but with no exit code (a killed sweep,
                       // a full disk) or with outputs lost (exit code 3): run again
};
ResumePlan plan_resume(const SweepSpec& spec, const std::vector<SweepRun>& runs);

/// Empties the run's folder (all but its .lock, see cli/sweep.cpp) and writes its command.txt
/// (before the process starts). OutputError when that can not be written.
void start_run_folder(const SweepSpec& spec, const SweepRun& run);
/// Writes the run's exit_code, fsynced: from now on the run is done. OutputError when it can
/// not be written (the run is then not done, and runs again on resume).
void finish_run_folder(const SweepRun& run, int exit_code);

// ---------------------------------------------------------------- results

struct SweepResult {
  const SweepRun* run = nullptr;
  int exit_code = -1;                          // -1: no exit_code file
  std::map<std::string, std::string> metrics;  // metrics.json; empty when missing or bad
};

/// Reads every run's exit_code and metrics.json; unreadable metrics.json files become
/// warnings (the run then has no metrics).
std::vector<SweepResult> collect_results(const std::vector<SweepRun>& runs,
                                         std::vector<std::string>& warnings);

/// One setting: a combination of the swept values, over its seeds.
struct SweepGroup {
  std::vector<std::string> values;  // in axis_values order
  std::string label;                // the values joined by spaces (scenarios by file stem)
  std::vector<const SweepResult*> runs;
  int failed = 0;                      // non-zero exit code
  int completed = 0;                   // metrics say completed
  std::map<std::string, double> mean;  // aggregated metric -> mean over the runs that have it
};

/// The settings in grid order. A run without metrics counts as 0 % rows visited; other
/// metrics average over the runs that have a number.
std::vector<SweepGroup> group_results(const std::vector<SweepResult>& results);

/// summary.csv: run, every axis key, seed, every schema metric, exit_code.
std::string summary_csv(const SweepSpec& spec, const std::vector<SweepResult>& results);
/// aggregate.csv: group, every axis key, runs, failed, completed_pct, every aggregated metric.
std::string aggregate_csv(const SweepSpec& spec, const std::vector<SweepGroup>& groups);

/// A plot's series name for a setting: the values of every axis but the x axis, as
/// "last_key_part=value" (scenarios by file stem). `keys` and `values` are pairs.
std::string series_name(const std::vector<std::string>& keys,
                        const std::vector<std::string>& values);

/// The gnuplot script of one metric over the sweep: lines against the x axis (one per series,
/// the paper's range shaded), or bars per setting when no axis is numeric.
std::string sweep_plot_script(const SweepSpec& spec, const std::vector<SweepGroup>& groups,
                              const MetricSpec& metric, const std::filesystem::path& png);

/// The text of the `#` comment lines that open a sweep file (blank lines before them allowed),
/// joined by single spaces; "" when the file starts with something else.
std::string leading_comment(const std::string& file_text);

/// sweep.json: name, description, file, x_axis (its first key or ""), x_label, series_axes (first
/// keys of the other axes, comma-separated) and paper_source, paper_claim, paper_range_low/high,
/// paper_metric, paper_value when the file declares them.
std::string sweep_info_json(const SweepSpec& spec);

/// Writes summary.csv, aggregate.csv, sweep.json and the plots into out_dir, each written
/// aside and renamed into place (files.hpp). gnuplot missing and unreadable metrics become
/// warnings; a table that cannot be written throws OutputError naming it, and so do plots
/// gnuplot failed to write whole (after trying all of them, one line per picture).
void write_sweep_outputs(const SweepSpec& spec, const std::vector<SweepRun>& runs,
                         const std::filesystem::path& out_dir, std::vector<std::string>& warnings);

}  // namespace cropnav::tools
