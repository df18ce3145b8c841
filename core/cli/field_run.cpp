// See field_run.hpp.
#include "field_run.hpp"

#include <filesystem>
#include <iostream>
#include <sstream>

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

namespace {

/// write_run_plots joins one message per picture with "; ". "cannot write 'FILE': ..." is a
/// picture lost (gnuplot's file cut off by a full disk): into `lost`. The others (no gnuplot,
/// no samples, gnuplot refused the data) are warnings, as the plots are optional.
void sort_plot_messages(const std::string& text, std::vector<std::string>& lost,
                        std::string& warnings) {
  std::vector<size_t> starts{0};
  for (size_t at = text.find("; "); at != std::string::npos; at = text.find("; ", at + 2)) {
    // Only where a picture's message begins: gnuplot's own text may hold "; " too.
    if (text.compare(at + 2, 14, "cannot write '") == 0 ||
        text.compare(at + 2, 13, "signals.png: ") == 0)
      starts.push_back(at + 2);
  }
  for (size_t i = 0; i < starts.size(); ++i) {
    const size_t end = i + 1 < starts.size() ? starts[i + 1] - 2 : text.size();
    std::string piece = text.substr(starts[i], end - starts[i]);
    piece.erase(piece.find_last_not_of("; ") + 1);
    if (piece.empty()) continue;
    if (piece.rfind("cannot write '", 0) == 0)
      lost.push_back(piece);
    else
      warnings += (warnings.empty() ? "" : "; ") + piece;
  }
}

}  // namespace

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
  std::vector<std::string> lost;  // "cannot write 'FILE': why" of each output lost
  std::string warnings;
  {
    const tools::StopOnSignals signals(token);
    RunControl control;
    control.stop = &token;
    run.result = run_field(sc, observers, control);
    std::string imagery_errors = imagery.finish();
    if (!imagery_errors.empty())
      lost.push_back(imagery_errors.substr(0, imagery_errors.size() - 1));
    if (options.pictures) {
      std::string why;
      if (!tools::write_run_plots(out_dir, run.result.record, sc.backend_plugin->ground_truth(),
                                  EvaluatorOptions{}.cover_radius_m, why))
        sort_plot_messages(why, lost, warnings);
    }
    try {
      tools::write_run_outputs(out_dir, options.scenario_label, sc.run.get_int("seed"), run.result,
                               lost);
    } catch (const tools::OutputError& e) {
      run.outputs_lost = e.what();
    }
  }
  run.exit_code = !run.outputs_lost.empty()                        ? kExitOutputLost
                  : run.result.stop.code == StopCode::kInterrupted ? exit_code_for_interrupt(token)
                  : run.result.metrics.completed                   ? kExitOk
                                                                   : kExitRuntime;
  if (!warnings.empty())
    std::cerr << "cropnav " << options.command << ": warning: " << warnings << "\n";
  if (!run.outputs_lost.empty()) {
    std::istringstream lines(run.outputs_lost);
    for (std::string line; std::getline(lines, line);)
      std::cerr << "cropnav " << options.command << ": error: " << line << "\n";
  }
  if (!options.quiet) {
    tools::format_run_summary(run.result.metrics, run.result.record.has_truth, std::cout,
                              options.command);
    if (run.outputs_lost.empty()) std::cout << "  results in " << out_dir << "\n";
  }
  return run;
}

}  // namespace cropnav::cli
