#include "cropnav/tools/run_summary.hpp"

#include <algorithm>
#include <cstring>
#include <iomanip>
#include <vector>

namespace cropnav::tools {

void format_run_summary(const RunMetrics& metrics, bool has_truth, std::ostream& out,
                        const std::string& command) {
  std::vector<const MetricSpec*> shown;
  for (const MetricSpec& spec : run_metric_schema()) {
    switch (spec.summary) {
      case SummaryRow::kNever:
        break;
      case SummaryRow::kWithTruth:
        if (has_truth) shown.push_back(&spec);
        break;
      case SummaryRow::kAlways:
        shown.push_back(&spec);
        break;
      case SummaryRow::kWhenNonZero:
        if (spec.value_text(metrics) != "0") shown.push_back(&spec);
        break;
    }
  }
  size_t label_width = 0;
  for (const MetricSpec* spec : shown)
    label_width = std::max(label_width, std::strlen(spec->label));
  out << "cropnav " << command << ": " << (metrics.completed ? "COMPLETED" : "NOT COMPLETED")
      << " (" << metrics.stop_reason << ")\n";
  for (const MetricSpec* spec : shown) {
    out << "  " << std::left << std::setw(static_cast<int>(label_width)) << spec->label
        << std::right << std::setw(12) << format_metric_value(*spec, spec->value_text(metrics));
    if (*spec->unit != '\0') out << " " << spec->unit;
    out << "\n";
  }
}

}  // namespace cropnav::tools
