// Plots through gnuplot (Debian's gnuplot-nox), which is optional at run time: when it is
// missing, plotting is skipped with a warning and the job itself still succeeds.
#pragma once

#include <string>

namespace cropnav::tools {

/// True when a `gnuplot` executable is on PATH.
bool gnuplot_available();

/// Runs `script` with gnuplot (it should `set output` itself). Returns false and sets `error`
/// when gnuplot is missing or fails; never throws.
bool run_gnuplot(const std::string& script, std::string& error);

/// Quotes a file path for a gnuplot string literal.
std::string gnuplot_quote(const std::string& path);

}  // namespace cropnav::tools
