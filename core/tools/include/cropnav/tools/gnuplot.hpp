// Plots through gnuplot (Debian's gnuplot-nox), which is optional at run time: when it is
// missing, plotting is skipped with a warning and the job itself still succeeds.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace cropnav::tools {

/// True when a `gnuplot` executable is on PATH.
bool gnuplot_available();

/// Runs `script` with gnuplot (it should `set output` itself). Returns false and sets `error`
/// when gnuplot is missing or fails; never throws.
bool run_gnuplot(const std::string& script, std::string& error);

enum class PlotResult {
  kWritten,    // the picture is in place, complete
  kNoGnuplot,  // gnuplot is not installed: nothing written (a warning, not an error)
  kNotDrawn,   // gnuplot refused the script or its data (exit status not 0): a warning
  kFailed,     // gnuplot exited with 0 but its picture is missing, empty or cut off (a full
               // disk), or it could not be renamed into place: an output lost
};

/// Draws the picture `output` with gnuplot: `script_for(path)` must `set output` to the path
/// it is given, a temporary name beside `output`. After gnuplot exits with 0 the picture is
/// checked (there, not empty, and a complete PNG for .png: it ends with the IEND chunk), then
/// renamed into place. kFailed leaves no file at `output` and sets `error`: "cannot write
/// 'OUTPUT': why"; kNotDrawn ("NAME: gnuplot failed: ...") and kNoGnuplot set `error` to the
/// warning. Never throws.
PlotResult plot_to_file(const std::filesystem::path& output,
                        const std::function<std::string(const std::filesystem::path&)>& script_for,
                        std::string& error);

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
