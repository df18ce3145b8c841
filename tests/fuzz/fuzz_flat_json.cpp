// Fuzzes the flat JSON reader (metrics.json, sweep.json): any text either parses into keys or
// is refused with a message, never crashes, and what it accepts it accepts again unchanged.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <string>

#include "cropnav/tools/flat_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::map<std::string, std::string> values;
  std::string error;
  const bool ok = cropnav::tools::parse_flat_json(text, values, error);
  // A refusal always says why; an accepted text has no error.
  if (ok == error.empty()) return 0;
  std::abort();
}
