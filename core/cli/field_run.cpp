// See field_run.hpp.
#include "field_run.hpp"

#include <filesystem>
#include <iostream>

#include "command.hpp"
#include "cropnav/core/evaluator.hpp"
#include "cropnav/tools/files.hpp"
#include "cropnav/tools/nav_overlay.hpp"
#include "cropnav/tools/progress_line.hpp"
#include "cropnav/tools/run_outputs.hpp"
#include "cropnav/tools/run_plots.hpp"
#include "cropnav/tools/run_summary.hpp"
#include "cropnav/tools/stop_on_signals.hpp"

namespace fs = std::filesystem;

namespace cropnav::cli {

FieldRun run_field_with_outputs(const Scenario& sc, const FieldRunOptions& options) {
  const std::string& out_dir = options.out_dir;
  tools::create_output_folder(out_dir);
  tools::write_text_file(fs::path(out_dir) / "config.yaml", sc.effective_yaml);

  tools::RunImagery imagery(out_dir, options.pictures, options.video_path,
                            sc.run.get_double("control_rate_hz"));
  tools::ProgressLine progress(std::cerr, "cropnav " + options.command,
                               !options.quiet && tools::ProgressLine::enabled_for_stderr());
  std::vector<RunObserver*> observers{&imagery, &progress};
  observers.insert(observers.end(), options.observers.begin(), options.observers.end());

  StopToken token;
  FieldRun run;
  {
    const tools::StopOnSignals signals(token);
    RunControl control;
    control.stop = &token;
    run.result = run_field(sc, observers, control);
    tools::write_run_outputs(out_dir, options.scenario_label, sc.run.get_int("seed"), run.result);
  }
  run.exit_code = run.result.stop.code == StopCode::kInterrupted ? exit_code_for_interrupt(token)
                  : run.result.metrics.completed                 ? kExitOk
                                                                 : kExitRuntime;
  std::string picture_warnings = imagery.finish();
  if (options.pictures) {
    std::string warning;
    if (!tools::write_run_plots(out_dir, run.result.record, sc.backend_plugin->ground_truth(),
                                EvaluatorOptions{}.cover_radius_m, warning))
      picture_warnings += warning;
  }
  if (!picture_warnings.empty()) {
    std::cerr << "cropnav " << options.command << ": warning: " << picture_warnings << "\n";
  }
  if (!options.quiet) {
    tools::format_run_summary(run.result.metrics, run.result.record.has_truth, std::cout,
                              options.command);
    std::cout << "  results in " << out_dir << "\n";
  }
  return run;
}

}  // namespace cropnav::cli
