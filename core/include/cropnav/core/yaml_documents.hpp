// One YAML document out of a stream, for the scenario and sweep loaders: YAML::LoadAll of
// yaml-cpp 0.7 (Debian 12) loops forever, allocating without bound, on streams whose parser
// stops making progress (e.g. "," or ",&N": upstream yaml-cpp issue 1040, fixed after 0.7).
// Needs yaml-cpp in the including target.
#pragma once

#include <yaml-cpp/yaml.h>

#include <optional>
#include <string>

namespace cropnav {

/// The first document of `text` (a null node for an empty stream). `second_document` gets the
/// position of a second document's root node when there is one. Throws YAML::Exception (syntax
/// errors, with their mark), also YAML::ParserException where the parser is stuck on a token.
YAML::Node load_first_yaml_document(const std::string& text,
                                    std::optional<YAML::Mark>& second_document);

}  // namespace cropnav
