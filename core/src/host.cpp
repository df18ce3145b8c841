#include "cropnav/core/host.hpp"

#include <algorithm>
#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>

namespace cropnav {
namespace {

namespace fs = std::filesystem;
namespace dll = boost::dll;

using InfoFn = const PluginInfo*();

std::string factory_symbol(PluginKind kind) {
  return std::string("cropnav_create_") + to_string(kind);
}

dll::shared_library open_library(const std::string& path) {
  if (!fs::exists(path)) throw PluginError("plugin library " + path + ": no such file");
  try {
    // Local symbols: two plugins may use the same internal names without clashing.
    return dll::shared_library(path, dll::load_mode::rtld_now | dll::load_mode::rtld_local);
  } catch (const std::exception& e) {
    throw PluginError("plugin library " + path + ": can not be loaded: " + e.what());
  }
}

// Copies the info record (its strings live in the library) and checks it against the host.
PluginListing read_info(const dll::shared_library& library, const std::string& path) {
  if (!library.has("cropnav_plugin_info")) {
    throw PluginError("plugin library " + path +
                      ": expected an exported 'cropnav_plugin_info' function, found none (not a "
                      "cropnav plugin, or built without CROPNAV_EXPORT_PLUGIN)");
  }
  const PluginInfo* info = library.get<InfoFn>("cropnav_plugin_info")();
  if (info == nullptr)
    throw PluginError("plugin library " + path + ": cropnav_plugin_info returned null");
  PluginListing listing;
  listing.path = path;
  listing.abi_version = info->abi_version;
  if (info->abi_version != kAbiVersion) {
    // Nothing else in the record can be trusted when the ABI differs.
    throw PluginError("plugin library " + path + ": ABI version mismatch: expected " +
                      std::to_string(kAbiVersion) + ", found " + std::to_string(info->abi_version));
  }
  listing.kind = info->kind ? info->kind : "";
  listing.name = info->name ? info->name : "";
  listing.fingerprint = info->fingerprint ? info->fingerprint : "";
  listing.summary = info->summary ? info->summary : "";
  return listing;
}

std::string search_dirs_text(const std::vector<std::string>& dirs) {
  std::string text;
  for (const auto& d : dirs) text += (text.empty() ? "" : ", ") + d;
  return text.empty() ? "(no search directories)" : text;
}

}  // namespace

std::string host_fingerprint() { return CROPNAV_BUILD_FINGERPRINT; }

PluginListing inspect_plugin_library(const std::string& path, const PluginKind* expected_kind,
                                     const std::string& expected_name) {
  dll::shared_library library = open_library(path);
  PluginListing listing = read_info(library, path);
  if (listing.fingerprint != host_fingerprint()) {
    throw PluginError("plugin library " + path + ": build fingerprint mismatch: expected '" +
                      host_fingerprint() + "', found '" + listing.fingerprint +
                      "' (rebuild the plugin with the same compiler and core)");
  }
  PluginKind kind;
  if (!parse_plugin_kind(listing.kind, kind)) {
    throw PluginError("plugin library " + path + ": unknown plugin kind '" + listing.kind +
                      "' (expected detector, controller, robot or backend)");
  }
  if (expected_kind && kind != *expected_kind) {
    throw PluginError("plugin library " + path + ": wrong kind: expected " +
                      to_string(*expected_kind) + ", found " + listing.kind + " '" + listing.name +
                      "'");
  }
  if (!expected_name.empty() && listing.name != expected_name) {
    throw PluginError("plugin library " + path + ": wrong name: expected '" + expected_name +
                      "', found '" + listing.name + "'");
  }
  if (!library.has(factory_symbol(kind))) {
    throw PluginError("plugin library " + path + ": missing factory: expected an exported '" +
                      factory_symbol(kind) + "' for a " + listing.kind + ", found none");
  }
  return listing;
}

PluginHost::PluginHost() : PluginHost(default_search_dirs()) {}

PluginHost::PluginHost(std::vector<std::string> search_dirs)
    : search_dirs_(std::move(search_dirs)) {}

std::vector<std::string> PluginHost::default_search_dirs() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("CROPNAV_PLUGIN_PATH")) {
    std::stringstream stream(env);
    std::string dir;
    while (std::getline(stream, dir, ':')) {
      if (!dir.empty()) dirs.push_back(dir);
    }
  }
  // Boost.DLL speaks boost::filesystem; its path is converted at the call.
  boost::system::error_code error;
  const fs::path exe = dll::program_location(error).string();
  if (!error) {
    const fs::path build_tree = exe.parent_path().parent_path() / "lib" / "cropnav";
    dirs.push_back(build_tree.lexically_normal().string());
  }
  dirs.push_back(CROPNAV_INSTALL_PLUGIN_DIR);
  // The same directory can appear twice (an installed binary): keep the first.
  std::vector<std::string> unique;
  for (const auto& d : dirs) {
    if (std::find(unique.begin(), unique.end(), d) == unique.end()) unique.push_back(d);
  }
  return unique;
}

std::vector<PluginListing> PluginHost::discover() const {
  std::vector<PluginListing> found;
  std::set<std::string> seen_files;
  for (const auto& dir : search_dirs_) {
    std::error_code error;
    if (!fs::is_directory(dir, error)) continue;
    std::vector<fs::path> files;
    for (fs::directory_iterator it(dir, error), end; !error && it != end; it.increment(error)) {
      const fs::path& p = it->path();
      if (p.extension() == ".so" && p.filename().string().rfind("lib", 0) == 0) files.push_back(p);
    }
    std::sort(files.begin(), files.end());
    for (const auto& file : files) {
      if (!seen_files.insert(file.filename().string()).second) continue;
      try {
        found.push_back(inspect_plugin_library(file.string(), nullptr, ""));
      } catch (const PluginError& e) {
        PluginListing refused;
        refused.path = file.string();
        refused.error = e.what();
        found.push_back(refused);
      }
    }
  }
  return found;
}

std::string PluginHost::find_library(PluginKind kind, const std::string& name,
                                     const std::string& library) const {
  if (!library.empty()) {
    if (!fs::exists(library)) {
      throw PluginError(std::string("plugin library ") + library + " (given for " +
                        to_string(kind) + " '" + name + "'): no such file");
    }
    return library;
  }
  const std::string file = std::string("libcropnav_") + to_string(kind) + "_" + name + ".so";
  for (const auto& dir : search_dirs_) {
    const fs::path candidate = fs::path(dir) / file;
    std::error_code error;
    if (fs::exists(candidate, error)) return candidate.string();
  }
  // Say which plugins of this kind do exist, so a typo is easy to fix.
  std::string known;
  for (const auto& listing : discover()) {
    if (listing.error.empty() && listing.kind == to_string(kind)) {
      known += (known.empty() ? "" : ", ") + listing.name;
    }
  }
  throw PluginError(std::string("unknown ") + to_string(kind) + " plugin '" + name + "': no " +
                    file + " in " + search_dirs_text(search_dirs_) +
                    "; available: " + (known.empty() ? "none" : known));
}

std::shared_ptr<Plugin> PluginHost::create(PluginKind kind, const std::string& name,
                                           const std::string& library) const {
  const std::string path = find_library(kind, name, library);
  inspect_plugin_library(path, &kind, name);
  dll::shared_library lib = open_library(path);
  Plugin* raw = nullptr;
  // Each factory returns a pointer to its kind's interface; convert to the common base with
  // the static type the factory really returns.
  try {
    switch (kind) {
      case PluginKind::kDetector:
        raw = lib.get<Detector*()>(factory_symbol(kind))();
        break;
      case PluginKind::kController:
        raw = lib.get<Controller*()>(factory_symbol(kind))();
        break;
      case PluginKind::kRobot:
        raw = lib.get<Robot*()>(factory_symbol(kind))();
        break;
      case PluginKind::kBackend:
        raw = lib.get<Backend*()>(factory_symbol(kind))();
        break;
    }
  } catch (const std::exception& e) {
    throw PluginError("plugin library " + path + ": factory " + factory_symbol(kind) +
                      " threw: " + e.what());
  }
  if (raw == nullptr) {
    throw PluginError("plugin library " + path + ": factory " + factory_symbol(kind) +
                      " returned null");
  }
  // The deleter owns a handle on the library: it is unloaded only after the object is gone.
  return std::shared_ptr<Plugin>(raw, [lib](Plugin* p) { delete p; });
}

namespace {
template <class T>
std::shared_ptr<T> create_as(const PluginHost& host, PluginKind kind, const std::string& name,
                             const std::string& library) {
  std::shared_ptr<Plugin> base = host.create(kind, name, library);
  std::shared_ptr<T> typed = std::dynamic_pointer_cast<T>(base);
  if (!typed) {
    throw PluginError(std::string("plugin '") + name + "': object is not a " + to_string(kind));
  }
  return typed;
}
}  // namespace

std::shared_ptr<Detector> PluginHost::create_detector(const std::string& name,
                                                      const std::string& library) const {
  return create_as<Detector>(*this, PluginKind::kDetector, name, library);
}
std::shared_ptr<Controller> PluginHost::create_controller(const std::string& name,
                                                          const std::string& library) const {
  return create_as<Controller>(*this, PluginKind::kController, name, library);
}
std::shared_ptr<Robot> PluginHost::create_robot(const std::string& name,
                                                const std::string& library) const {
  return create_as<Robot>(*this, PluginKind::kRobot, name, library);
}
std::shared_ptr<Backend> PluginHost::create_backend(const std::string& name,
                                                    const std::string& library) const {
  return create_as<Backend>(*this, PluginKind::kBackend, name, library);
}

}  // namespace cropnav
