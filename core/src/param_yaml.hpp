// Private to the core library: writing validated parameter values back as scenario YAML.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

#include "cropnav/core/params.hpp"

namespace cropnav {

/// Emits `values` as a YAML map in declaration order; dotted names become nested maps and
/// strings are double-quoted, as load_scenario writes the effective configuration. `prefix`
/// selects the specs below one dotted group ("" for all).
void emit_params(YAML::Emitter& out, const ParamSpecs& specs, const ParamSet& values,
                 const std::string& prefix);

}  // namespace cropnav
