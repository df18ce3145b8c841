// Plots through gnuplot (Debian's gnuplot-nox), which is optional at run time: when it is
// missing, plotting is skipped with a warning and the job itself still succeeds.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace cropnav::tools {

/// True when a `gnuplot` executable is on PATH.
bool gnuplot_available();

/// Runs `script` with gnuplot (it should `set output` itself). Returns false and sets `error`
/// when gnuplot is missing or fails; never throws.
bool run_gnuplot(const std::string& script, std::string& error);

/// Quotes a file path for a gnuplot string literal.
std::string gnuplot_quote(const std::string& path);

/// One point of a plot with error bars: a mean and its spread (NaN: no bar, a single run;
/// a NaN mean leaves the point out).
struct ErrorBarPoint {
  double x = 0.0;
  double mean = 0.0;
  double spread = 0.0;
};

struct ErrorBarSeries {
  std::string name;
  std::vector<ErrorBarPoint> points;  // in x order
};

/// A metric over a swept value: one line with error bars per series. Series that share an x
/// are drawn slightly apart along x (at most 2 % of the x range) so their bars stay visible.
struct ErrorBarPlot {
  std::string title, x_label, y_label;
  bool percent = false;                              // y from 0 to 105
  std::optional<std::pair<double, double>> shade_x;  // a range of x drawn shaded behind
  std::string shade_label;
  std::vector<ErrorBarSeries> series;
};
std::string error_bar_lines_script(const ErrorBarPlot& plot, const std::filesystem::path& png);

/// The same without a numeric x: one bar with its error bar per labelled setting.
struct ErrorBar {
  std::string label;
  double mean = 0.0, spread = 0.0;
};
std::string error_bar_bars_script(const std::string& title, const std::string& y_label,
                                  bool percent, const std::vector<ErrorBar>& bars,
                                  const std::filesystem::path& png);

}  // namespace cropnav::tools
