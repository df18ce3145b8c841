// `cropnav report`: the HTML report of a run folder or a sweep folder, plain HTML and CSS with
// no scripts and nothing from outside the folder, so it opens offline and prints.
//
// A sweep's report.html has the sweep's name and description (sweep.json), its plots with the
// mean ± std over the seeds of every setting as error bars (report_plots/), a table per setting
// (mean ± std) and one row per run linking that run's own page, runs/run_NNNN/report.html:
// its metrics with units, its images (trajectory, signals, key frames), events and config.yaml.
// The paper's claim appears only when the sweep file declared one (`paper:`). Every link and
// image is relative to the sweep folder.
#pragma once

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "cropnav/core/evaluator.hpp"

namespace cropnav::tools {

/// A metric over several runs.
struct MeanSpread {
  int count = 0;        // runs with a number
  double mean = NAN;    // NaN without any
  double spread = NAN;  // sample standard deviation; NaN with fewer than two runs
};
MeanSpread mean_spread(const std::vector<double>& values);

/// A value for people: the schema's decimals and its unit ("0.72 cm", "100.0 %", "1.25×"),
/// flags as yes/no, text as it is.
std::string format_with_unit(const MetricSpec& spec, const std::string& value_text);

/// "0.72 ± 0.05" with the schema's decimals (no unit: tables carry it in the header); the mean
/// alone for one run, "–" for none.
std::string format_mean_spread(const MetricSpec& spec, const MeanSpread& value);

/// The page for `dir` (report.html's text). A sweep page refers to report_plots/ and to the
/// runs' pages that write_report makes. Throws ConfigError when dir holds neither metrics.json
/// nor summary.csv, or summary.csv is no sweep table.
std::string report_html(const std::filesystem::path& dir);

/// Writes dir/report.html and returns its path; for a sweep also the plots (report_plots/,
/// with gnuplot) and every run's page. Plots that cannot be drawn (gnuplot missing) become
/// warnings. Throws ConfigError as report_html does, std::runtime_error when a page cannot
/// be written.
std::filesystem::path write_report(const std::filesystem::path& dir,
                                   std::vector<std::string>& warnings);

}  // namespace cropnav::tools
