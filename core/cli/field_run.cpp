// See field_run.hpp.
#include "field_run.hpp"

#include <filesystem>
#include <iomanip>
#include <iostream>

#include "command.hpp"
#include "cropnav/core/evaluator.hpp"
#include "cropnav/core/trajectory.hpp"
#include "cropnav/tools/nav_overlay.hpp"
#include "cropnav/tools/progress_line.hpp"
#include "cropnav/tools/run_plots.hpp"
#include "cropnav/tools/run_summary.hpp"

namespace fs = std::filesystem;

namespace cropnav::cli {
namespace {

/// metrics.json, trajectory.csv and events.log of a finished run.
void write_run_outputs(const std::string& out_dir, const std::string& scenario_label,
                       const Scenario& sc, const RunResult& result) {
  const fs::path dir(out_dir);
  write_output_file((dir / "metrics.json").string(),
                    [&](std::ostream& out) { out << metrics_to_json(result.metrics); });
  write_output_file((dir / "trajectory.csv").string(),
                    [&](std::ostream& out) { write_trajectory_csv(result.record, out); });
  write_output_file((dir / "events.log").string(), [&](std::ostream& out) {
    out << "# " << scenario_label << " seed " << sc.run.get_int("seed") << "\n";
    write_event_log(result.record, out);
    const auto& samples = result.record.samples;
    const double t_end = samples.empty() ? 0.0 : samples.back().t_s;
    out << std::fixed << std::setprecision(2) << "t=" << t_end << "s stop: " << result.stop.message
        << "\n";
  });
}

}  // namespace

FieldRun run_field_with_outputs(const Scenario& sc, const FieldRunOptions& options) {
  const std::string& out_dir = options.out_dir;
  create_output_folder(out_dir);
  write_output_file((fs::path(out_dir) / "config.yaml").string(),
                    [&](std::ostream& out) { out << sc.effective_yaml; });

  tools::RunImagery imagery(out_dir, options.pictures, options.video_path,
                            sc.run.get_double("control_rate_hz"));
  tools::ProgressLine progress(std::cerr, "cropnav " + options.command,
                               !options.quiet && tools::ProgressLine::enabled_for_stderr());
  std::vector<RunObserver*> observers{&imagery, &progress};
  observers.insert(observers.end(), options.observers.begin(), options.observers.end());

  StopToken token;
  FieldRun run;
  {
    const StopOnSignals signals(token);
    RunControl control;
    control.stop = &token;
    run.result = run_field(sc, observers, control);
    write_run_outputs(out_dir, options.scenario_label, sc, run.result);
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
