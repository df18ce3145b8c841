#include "cropnav/tools/gnuplot.hpp"

#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "cropnav/core/text_format.hpp"
#include "cropnav/tools/files.hpp"

namespace cropnav::tools {

bool gnuplot_available() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

bool run_gnuplot(const std::string& script, std::string& error) {
  namespace fs = std::filesystem;
  if (!gnuplot_available()) {
    error = "gnuplot not found (install gnuplot-nox); plots skipped";
    return false;
  }
  // A unique script file: sweeps plot from several processes at once.
  std::string name = (fs::temp_directory_path() / "cropnav-plot-XXXXXX.gp").string();
  const int fd = ::mkstemps(name.data(), 3);
  if (fd < 0) {
    error = "cannot create a temporary gnuplot script in " + fs::temp_directory_path().string();
    return false;
  }
  ::close(fd);
  const fs::path file = name;
  try {
    write_text_file(file, script);
  } catch (const std::exception& e) {
    error = e.what();
    std::error_code ignored;
    fs::remove(file, ignored);
    return false;
  }
  const fs::path log = file.string() + ".log";
  const int status =
      std::system(("gnuplot '" + file.string() + "' >'" + log.string() + "' 2>&1").c_str());
  if (status != 0) {
    error = "gnuplot failed: " + read_text_file(log).value_or("").substr(0, 400);
  }
  std::error_code ignored;
  fs::remove(file, ignored);
  fs::remove(log, ignored);
  return status == 0;
}

namespace {

/// Why the picture gnuplot wrote at `path` is not a whole one; "" when it is.
std::string incomplete_picture(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) return "gnuplot exited with 0 but wrote no file";
  if (size == 0) return "gnuplot wrote an empty file";
  if (path.extension() == ".png") {
    // A PNG ends with the 12-byte IEND chunk; a cut-off file does not.
    static const std::string kIend("\0\0\0\0IEND\xae\x42\x60\x82", 12);
    const std::string bytes = read_text_file(path).value_or("");
    if (bytes.size() < 8 + kIend.size() || bytes.compare(0, 4, "\x89PNG") != 0 ||
        bytes.compare(bytes.size() - kIend.size(), kIend.size(), kIend) != 0)
      return "gnuplot's PNG is cut off (" + std::to_string(size) + " bytes, no IEND chunk)";
  }
  return "";
}

}  // namespace

PlotResult plot_to_file(const std::filesystem::path& output,
                        const std::function<std::string(const std::filesystem::path&)>& script_for,
                        std::string& error) {
  namespace fs = std::filesystem;
  if (!gnuplot_available()) {
    error = "gnuplot not found (install gnuplot-nox); plots skipped";
    return PlotResult::kNoGnuplot;
  }
  const fs::path temporary = temporary_name_for(output);
  std::error_code ignored;
  std::string why;
  if (!run_gnuplot(script_for(temporary), why)) {
    fs::remove(temporary, ignored);
    error = output.filename().string() + ": " + (why.empty() ? "gnuplot failed" : why);
    return PlotResult::kNotDrawn;
  }
  why = incomplete_picture(temporary);
  if (why.empty()) {
    try {
      commit_file(temporary, output);
      return PlotResult::kWritten;
    } catch (const std::exception& e) {
      error = e.what();
      return PlotResult::kFailed;
    }
  }
  fs::remove(temporary, ignored);
  fs::remove(output, ignored);  // an old picture must not pass for this one
  error = "cannot write '" + output.string() + "': " + why;
  return PlotResult::kFailed;
}

std::string gnuplot_quote(const std::string& path) {
  std::string quoted = "'";
  for (char c : path) {
    if (c == '\'')
      quoted += "''";  // gnuplot doubles single quotes inside '...'
    else
      quoted += c;
  }
  return quoted + "'";
}

namespace {

std::string data_number(double value) {
  return std::isfinite(value) ? format_number(value) : "NaN";
}

// A bar of 0 is drawn as none; gnuplot drops a whole point when one of its columns is NaN.
std::string data_spread(double value) { return std::isfinite(value) ? format_number(value) : "0"; }

// A label in a data block: double-quoted, so it may hold spaces.
std::string data_label(const std::string& text) {
  std::string label = "\"";
  for (char c : text) label += c == '"' ? '\'' : c;
  return label + "\"";
}

void plot_header(std::ostringstream& gp, const std::string& title, const std::string& y_label,
                 bool percent, const std::filesystem::path& png, int legend_entries) {
  // Many series: the legend goes under the plot, where it has the page's width.
  gp << "set terminal pngcairo size 1000," << (legend_entries > 6 ? 640 : 520)
     << " font 'DejaVu Sans,11'\n"
     << "set output " << gnuplot_quote(png.string()) << "\n"
     << (legend_entries > 6 ? "set key below maxrows 4 noenhanced\n"
                            : "set key outside right top noenhanced\n")
     << "set grid\nset title " << gnuplot_quote(title) << " noenhanced\n"
     << "set ylabel " << gnuplot_quote(y_label) << " noenhanced\n";
  if (percent) gp << "set yrange [0:105]\n";
}

}  // namespace

std::string error_bar_lines_script(const ErrorBarPlot& plot, const std::filesystem::path& png) {
  std::ostringstream gp;
  plot_header(gp, plot.title, plot.y_label, plot.percent, png,
              static_cast<int>(plot.series.size()));
  gp << "set xlabel " << gnuplot_quote(plot.x_label) << " noenhanced\n";
  double x_min = INFINITY, x_max = -INFINITY;
  for (const ErrorBarSeries& s : plot.series)
    for (const ErrorBarPoint& p : s.points) {
      x_min = std::min(x_min, p.x);
      x_max = std::max(x_max, p.x);
    }
  const double x_range = x_max > x_min ? x_max - x_min : 1.0;
  if (x_max > x_min) {
    // A margin on both sides: the outermost error bars are not cut by the frame.
    gp << "set xrange [" << format_number(x_min - 0.05 * x_range) << ":"
       << format_number(x_max + 0.05 * x_range) << "]\n";
  }
  if (plot.shade_x) {
    gp << "set object 1 rect from " << format_number(plot.shade_x->first) << ", graph 0 to "
       << format_number(plot.shade_x->second)
       << ", graph 1 behind fillcolor rgb '#dde8f5' fillstyle solid 1.0 noborder\n"
       << "set label 1 " << gnuplot_quote(plot.shade_label) << " at "
       << format_number(plot.shade_x->first) << ", graph 0.06 offset 0.5,0 noenhanced\n";
  }
  const size_t n = plot.series.size();
  const double step =
      n > 1 ? std::min(0.02 * x_range / static_cast<double>(n - 1), 0.01 * x_range) : 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double offset = step * (static_cast<double>(i) - 0.5 * static_cast<double>(n - 1));
    gp << "$S" << i << " << EOD\n";
    for (const ErrorBarPoint& p : plot.series[i].points)
      gp << data_number(p.x + offset) << " " << data_number(p.mean) << " " << data_spread(p.spread)
         << "\n";
    gp << "EOD\n";
  }
  gp << "plot ";
  for (size_t i = 0; i < n; ++i) {
    gp << (i ? ", " : "") << "$S" << i << " using 1:2:3 with yerrorlines lw 2 pt 7 title "
       << gnuplot_quote(plot.series[i].name);
  }
  if (n == 0) gp << "NaN notitle";
  gp << "\n";
  return gp.str();
}

std::string error_bar_bars_script(const std::string& title, const std::string& y_label,
                                  bool percent, const std::vector<ErrorBar>& bars,
                                  const std::filesystem::path& png) {
  std::ostringstream gp;
  plot_header(gp, title, y_label, percent, png, 0);
  gp << "$BARS << EOD\n";
  for (const ErrorBar& b : bars)
    gp << data_label(b.label) << " " << data_number(b.mean) << " " << data_spread(b.spread) << "\n";
  gp << "EOD\nset style data histograms\nset style histogram errorbars gap 1 lw 1.5\n"
     << "set style fill solid 0.8 border -1\nset xtics rotate by -35 left noenhanced\n"
     << "set bmargin 8\nset boxwidth 0.8\n"
     << "plot $BARS using 2:3:xtic(1) notitle\n";
  return gp.str();
}

}  // namespace cropnav::tools
