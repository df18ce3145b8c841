// Parameters of the scenario sections the core itself owns: `navigation` and `run`. Both are
// declared by their config structs (NavigationConfig::visit, RunConfig::visit).
#include "cropnav/core/config.hpp"
#include "cropnav/core/navigation.hpp"
#include "cropnav/core/run_config.hpp"

namespace cropnav {

const ParamSpecs& navigation_parameters() {
  static const ParamSpecs specs = specs_of(NavigationConfig{});
  return specs;
}

const ParamSpecs& run_parameters() {
  static const ParamSpecs specs = specs_of(RunConfig{});
  return specs;
}

}  // namespace cropnav
