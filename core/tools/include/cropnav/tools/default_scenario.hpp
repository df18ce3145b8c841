// Where `cropnav run` without a SCENARIO finds the paper's test field.
#pragma once

#include <filesystem>

namespace cropnav::tools {

/// The scenario file used when none is given.
inline constexpr const char* kDefaultScenarioFile = "paper_test_field.yaml";

/// kDefaultScenarioFile in the first worlds/ folder that has it: $CROPNAV_WORLDS_DIR, the
/// source tree next to the build tree (<build>/bin/cropnav -> <source>/worlds), the install
/// prefix's share/cropnav/worlds, then ./worlds. Throws ConfigError listing the folders tried.
std::filesystem::path find_default_scenario();

}  // namespace cropnav::tools
