// `cropnav report`: one self-contained report.html (images inlined as data URIs, no scripts,
// no external files) for a run folder or a sweep folder.
//
// A run's page compares its metrics (every schema metric) with the paper's Table II; a
// sweep's page shows its plots and tables and, when the sweep file declared one (`paper:`,
// kept in the sweep folder's sweep.json), the paper's claim beside what the sweep measured
// inside the claim's range.
#pragma once

#include <filesystem>
#include <string>

namespace cropnav::tools {

/// The page for `dir`. Throws ConfigError when dir holds neither metrics.json nor summary.csv.
std::string report_html(const std::filesystem::path& dir);

/// Writes report_html(dir) to dir/report.html and returns that path. Throws ConfigError as
/// report_html does, std::runtime_error when the file cannot be written.
std::filesystem::path write_report(const std::filesystem::path& dir);

}  // namespace cropnav::tools
