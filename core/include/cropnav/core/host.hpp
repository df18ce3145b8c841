// The plugin host: finds plugin libraries, checks their info record, creates plugin objects
// that keep their library loaded for as long as they live.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cropnav/core/plugin.hpp"

namespace cropnav {

/// A plugin library was refused or could not be loaded. The message names the library path,
/// what was expected and what was found.
class PluginError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One library found on the search path, good or refused.
struct PluginListing {
  std::string path;
  std::string kind;
  std::string name;
  std::string summary;
  std::string fingerprint;
  std::uint32_t abi_version = 0;
  std::string error;  // empty when the library is usable
};

class PluginHost {
 public:
  /// Uses default_search_dirs().
  PluginHost();
  explicit PluginHost(std::vector<std::string> search_dirs);

  /// Discovery order after an explicit `library:` path: CROPNAV_PLUGIN_PATH (':'-separated),
  /// then the build tree (<dir of the executable>/../lib/cropnav), then the install prefix.
  static std::vector<std::string> default_search_dirs();
  const std::vector<std::string>& search_dirs() const { return search_dirs_; }

  /// Every plugin library (lib*.so with a cropnav_plugin_info export) on the search path.
  /// A library is listed once, from the first directory that has it.
  std::vector<PluginListing> discover() const;

  /// The path of the library providing plugin NAME of KIND: `library` when given, else
  /// libcropnav_<kind>_<name>.so from the first search dir that has it. Throws PluginError.
  std::string find_library(PluginKind kind, const std::string& name,
                           const std::string& library = {}) const;

  std::shared_ptr<Detector> create_detector(const std::string& name,
                                            const std::string& library = {}) const;
  std::shared_ptr<Controller> create_controller(const std::string& name,
                                                const std::string& library = {}) const;
  std::shared_ptr<Robot> create_robot(const std::string& name,
                                      const std::string& library = {}) const;
  std::shared_ptr<Backend> create_backend(const std::string& name,
                                          const std::string& library = {}) const;
  /// Any kind, as the common base.
  std::shared_ptr<Plugin> create(PluginKind kind, const std::string& name,
                                 const std::string& library = {}) const;

 private:
  std::vector<std::string> search_dirs_;
};

/// Reads and checks the info record of one library without creating anything.
/// Throws PluginError when the file is not a loadable cropnav plugin, or when its ABI version,
/// fingerprint, kind (if `expected_kind` is given) or name (if `expected_name` is non-empty)
/// differ from what is expected.
PluginListing inspect_plugin_library(const std::string& path, const PluginKind* expected_kind,
                                     const std::string& expected_name);

/// The info-record values this host expects.
std::string host_fingerprint();

}  // namespace cropnav
