// Pictures of one run, drawn with gnuplot: trajectory.png (the field from above, rows, covered
// and missed crops, the path coloured by navigation state, row changes numbered; the paper's
// Fig. 4) and signals.png (omega, e_X and e_Theta over time with the phases shaded; Fig. 5).
#pragma once

#include <filesystem>
#include <string>

#include "cropnav/core/trajectory.hpp"
#include "cropnav/core/types.hpp"

namespace cropnav::tools {

/// The gnuplot script of trajectory.png: crops covered and missed as the evaluator counts them
/// (crop_coverage() in core/evaluator.hpp), in the data blocks $COVERED and $MISSED, one
/// "x y" line per crop.
std::string trajectory_plot_script(const std::filesystem::path& png, const RunRecord& record,
                                   const GroundTruth& truth, double cover_radius_m);

/// Writes trajectory.png (needs ground truth; skipped without) and signals.png into dir.
/// Returns false with `warning` set when plotting was skipped or failed; never throws.
bool write_run_plots(const std::filesystem::path& dir, const RunRecord& record,
                     const GroundTruth* truth, double cover_radius_m, std::string& warning);

}  // namespace cropnav::tools
