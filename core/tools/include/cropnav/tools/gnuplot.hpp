// Plots through gnuplot (Debian's gnuplot-nox), which is optional at run time: when it is
// missing, plotting is skipped with a warning and the job itself still succeeds.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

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

}  // namespace cropnav::tools
