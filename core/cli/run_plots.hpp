// Pictures of one run, drawn with gnuplot: trajectory.png (the field from above, rows, covered
// and missed crops, the path coloured by navigation state, row changes numbered; the paper's
// Fig. 4) and signals.png (omega, e_X and e_Theta over time with the phases shaded; Fig. 5).
#pragma once

#include <string>
#include <vector>

#include "cropnav/core/trajectory.hpp"
#include "cropnav/core/types.hpp"

namespace cropnav::cli {

/// Which crops (row >= 0) of `truth.plants` the path passed within cover_radius_m of.
std::vector<bool> covered_plants(const GroundTruth& truth, const RunRecord& record,
                                 double cover_radius_m);

/// Writes trajectory.png (needs ground truth; skipped without) and signals.png into dir.
/// Returns false with `warning` set when plotting was skipped or failed; never throws.
bool write_run_plots(const std::string& dir, const RunRecord& record, const GroundTruth* truth,
                     double cover_radius_m, std::string& warning);

}  // namespace cropnav::cli
