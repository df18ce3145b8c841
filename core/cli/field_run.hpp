// What every command that runs a field does around run_field() (`run`, `drive`, `replay`): the
// effective configuration saved first, SIGINT/SIGTERM turned into the run's stop request, the
// outputs written also for an interrupted run, the pictures and the summary table.
#pragma once

#include <string>
#include <vector>

#include "cropnav/core/config.hpp"
#include "cropnav/core/run_loop.hpp"

namespace cropnav::cli {

struct FieldRunOptions {
  std::string command;         // "run", "drive", "replay": labels the progress line and summary
  std::string scenario_label;  // the scenario's name in the first line of events.log
  std::string out_dir;         // created when missing
  bool quiet = false;          // no progress line, no summary table
  bool pictures = true;        // trajectory.png, signals.png and the camera_*.png key frames
  std::string video_path;      // the camera overlay stream as MJPEG; "" none
  std::vector<RunObserver*> observers;  // more observers (the bag recorder)
};

struct FieldRun {
  RunResult result;
  /// 3 (kExitOutputLost) when an output could not be written, else 128 + the signal for a run
  /// a signal stopped (130 SIGINT, 143 SIGTERM), else 0 when the field was completed, else 1.
  int exit_code = 0;
  /// The outputs lost, one "cannot write 'FILE': why" per line ("" when all were written).
  std::string outputs_lost;
};

/// Writes DIR/config.yaml (OutputError when it can not be written), runs the field with
/// SIGINT/SIGTERM stopping it at the next tick (a second signal of the same kind kills the
/// process as usual), then writes the pictures, trajectory.csv, events.log and, last,
/// metrics.json (only when all the others were written), prints every output lost as an error
/// and the summary.
FieldRun run_field_with_outputs(const Scenario& scenario, const FieldRunOptions& options);

}  // namespace cropnav::cli
