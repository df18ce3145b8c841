// Fuzzes the sweep-file loader and what `cropnav sweep` does with an accepted file before any
// run starts: the grid expansion, each run's command line and sweep.json. ConfigError is the
// expected refusal; any other exception or a crash is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "cropnav/core/config.hpp"
#include "cropnav/tools/sweep.hpp"
#include "fuzz_support.hpp"

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fs::path dir = cropnav::fuzz::temp_dir();
  const fs::path file = dir / "sweep.yaml";
  cropnav::fuzz::write_file(file, std::string(reinterpret_cast<const char*>(data), size));
  try {
    const cropnav::tools::SweepSpec spec = cropnav::tools::load_sweep(file);
    const auto runs = cropnav::tools::expand_sweep(spec, dir / "out");
    if (runs.empty()) std::abort();  // an accepted sweep has at least one run
    cropnav::tools::run_arguments(spec, runs.front());
    cropnav::tools::run_arguments(spec, runs.back());
    cropnav::tools::sweep_info_json(spec);
    spec.x_axis();
  } catch (const cropnav::ConfigError&) {
  }
  return 0;
}
