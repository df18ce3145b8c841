// Strict scenario loading. yaml-cpp's nodes are converted into a small tree that remembers the
// file, line and column of every key and value, so includes and --set overrides can be merged
// while every later error still points at the place the value came from.
#include "cropnav/core/config.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <unordered_set>

#include "cropnav/core/host.hpp"
#include "cropnav/core/source_location.hpp"
#include "cropnav/core/yaml_documents.hpp"
#include "param_yaml.hpp"

namespace cropnav {
namespace {

namespace fs = std::filesystem;

using Location = SourceLocation;  // file or "--set KEY=VALUE", line and column

struct MapEntry;

struct Node {
  enum class Kind { kNull, kScalar, kMap, kSeq } kind = Kind::kNull;
  std::string scalar;
  bool quoted = false;  // a quoted scalar is always a string
  std::vector<MapEntry> map;
  std::vector<Node> seq;
  Location loc;      // of the value
  Location key_loc;  // of the key that holds this value (for maps' children)

  Node* find(const std::string& key);
  const Node* find(const std::string& key) const { return const_cast<Node*>(this)->find(key); }
};

// A map entry as a class of its own, not std::pair<std::string, Node>: clang with libstdc++
// instantiates that pair's constructor traits while Node is still incomplete and fails.
struct MapEntry {
  MapEntry(std::string key, Node value) : first(std::move(key)), second(std::move(value)) {}
  std::string first;
  Node second;
};

Node* Node::find(const std::string& key) {
  for (auto& [k, v] : map) {
    if (k == key) return &v;
  }
  return nullptr;
}

const char* kind_text(const Node& node) {
  switch (node.kind) {
    case Node::Kind::kNull:
      return "nothing (null)";
    case Node::Kind::kScalar:
      return "a scalar";
    case Node::Kind::kMap:
      return "a map";
    case Node::Kind::kSeq:
      return "a list";
  }
  return "?";
}

[[noreturn]] void fail(const Location& loc, const std::string& key_path, const std::string& what) {
  throw_config_error(loc, key_path, what);
}

// Bounds on what one scenario may make the loader do, so a small hostile or mistaken file
// (an alias bomb, a FIFO, an include diamond) fails fast with a message instead of exhausting
// time or memory.
constexpr std::size_t kMaxNodes = 100000;           // after alias expansion, all files together
constexpr int kMaxNesting = 64;                     // maps and lists inside each other
constexpr std::uintmax_t kMaxFileBytes = 4u << 20;  // per scenario or include file
constexpr std::size_t kMaxIncludeDepth = 16;
constexpr std::size_t kMaxIncludeFiles = 256;

struct ConvertBudget {
  std::size_t nodes = 0;
};

// A plain scalar has tag "?", a quoted one "!"; anything else is an explicit tag such as !!str,
// which would let a value skip the strict typing below.
void check_tag(const YAML::Node& yaml, const Location& loc, const std::string& key_path) {
  const std::string& tag = yaml.Tag();
  if (tag.empty() || tag == "?" || tag == "!") return;
  fail(loc, key_path,
       "YAML tags are not supported (found '" + excerpt(tag) + "'); write the plain value");
}

Node convert(const YAML::Node& yaml, const std::string& file, ConvertBudget& budget,
             const std::string& key_path = "", int depth = 0) {
  Node node;
  node.loc = mark_location(file, yaml.Mark());
  if (++budget.nodes > kMaxNodes) {
    fail(node.loc, key_path,
         "more than " + std::to_string(kMaxNodes) +
             " values after expanding aliases (*name); is an anchor referenced in a loop?");
  }
  if (depth > kMaxNesting) {
    fail(node.loc, key_path, "nested deeper than " + std::to_string(kMaxNesting) + " levels");
  }
  if (yaml.IsDefined()) check_tag(yaml, node.loc, key_path);
  switch (yaml.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null:
      node.kind = Node::Kind::kNull;
      break;
    case YAML::NodeType::Scalar:
      node.kind = Node::Kind::kScalar;
      node.scalar = yaml.Scalar();
      node.quoted = yaml.Tag() == "!";
      break;
    case YAML::NodeType::Sequence:
      node.kind = Node::Kind::kSeq;
      for (const auto& item : yaml)
        node.seq.push_back(convert(item, file, budget, key_path, depth + 1));
      break;
    case YAML::NodeType::Map: {
      node.kind = Node::Kind::kMap;
      std::unordered_set<std::string> seen;
      for (const auto& item : yaml) {
        const Location key_loc = mark_location(file, item.first.Mark());
        if (!item.first.IsScalar()) fail(key_loc, key_path, "map keys must be plain names");
        check_tag(item.first, key_loc, key_path);
        const std::string key = item.first.Scalar();
        // Not quoted back: a file that is not a scenario (a password file, say) yields its
        // first line as a key.
        if (key.empty() || !std::all_of(key.begin(), key.end(), [](char c) {
              return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' ||
                     c == '.';
            })) {
          fail(key_loc, key_path,
               "map keys must be plain names (letters, digits, '_', '-', '.'), found one of " +
                   std::to_string(key.size()) + " characters that is not");
        }
        const std::string child_path = key_path.empty() ? key : key_path + "." + key;
        if (!seen.insert(key).second) fail(key_loc, child_path, "duplicate key");
        Node child = convert(item.second, file, budget, child_path, depth + 1);
        child.key_loc = key_loc;
        // yaml-cpp marks an empty value at the next token; the key is where the user looks.
        if (child.kind == Node::Kind::kNull || child.loc.line == 0) child.loc = key_loc;
        node.map.emplace_back(key, std::move(child));
      }
      break;
    }
  }
  return node;
}

// The whole file, refusing anything but a regular file of bounded size: a FIFO or device would
// block or stream forever, and /proc files report no size.
std::string read_scenario_text(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status))
    throw ConfigError(excerpt(path, 300) + ": scenario file not found");
  if (fs::is_directory(status)) {
    throw ConfigError(excerpt(path, 300) + ": is a directory, expected a YAML file");
  }
  if (!fs::is_regular_file(status)) {
    throw ConfigError(excerpt(path, 300) +
                      ": not a regular file (a FIFO, socket or device); expected a YAML file");
  }
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw ConfigError(excerpt(path, 300) + ": can not be read: " + ec.message());
  if (size > kMaxFileBytes) {
    throw ConfigError(excerpt(path, 300) + ": " + std::to_string(size) + " bytes, larger than " +
                      std::to_string(kMaxFileBytes) + " bytes allowed for a scenario file");
  }
  std::string text;
  bool read_error = false;
  try {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      throw ConfigError(excerpt(path, 300) + ": can not be read: " + std::strerror(errno));
    }
    char buffer[65536];
    while (in.read(buffer, sizeof(buffer)) || in.gcount() > 0) {
      text.append(buffer, static_cast<std::size_t>(in.gcount()));
      // The size stat gave may be 0 or wrong (/proc files): bound what is actually read.
      if (text.size() > kMaxFileBytes) {
        throw ConfigError(excerpt(path, 300) + ": larger than " + std::to_string(kMaxFileBytes) +
                          " bytes allowed for a scenario file");
      }
      if (in.eof()) break;
    }
    read_error = in.bad();
  } catch (const std::ios_base::failure&) {
    read_error = true;  // libstdc++'s filebuf throws on a failing read()
  }
  if (read_error) throw ConfigError(excerpt(path, 300) + ": can not be read (I/O error)");
  return text;
}

Node parse_file(const std::string& path, ConvertBudget& budget) {
  const std::string text = read_scenario_text(path);
  YAML::Node yaml;
  std::optional<YAML::Mark> second_document;
  try {
    yaml = load_first_yaml_document(text, second_document);
  } catch (const YAML::DeepRecursion& e) {
    fail(mark_location(path, e.mark), "",
         "nested too deeply (more than " + std::to_string(e.depth()) + " levels)");
  } catch (const YAML::Exception& e) {
    fail(mark_location(path, e.mark), "", "YAML syntax error: " + e.msg);
  }
  if (second_document) {
    fail(mark_location(path, *second_document), "",
         "more than one YAML document (a second '---'); a scenario is one document");
  }
  Node root = convert(yaml, path, budget);
  if (root.kind == Node::Kind::kNull) {
    root.kind = Node::Kind::kMap;  // an empty file: every required section will be missing
    root.loc = Location{path, 1, 1};
  }
  if (root.kind != Node::Kind::kMap) {
    fail(root.loc, "",
         std::string("expected a map of sections at the top level, found ") + kind_text(root));
  }
  return root;
}

// Deep merge: maps merge key by key, anything else is replaced by `over`.
void merge_into(Node& base, const Node& over) {
  if (base.kind != Node::Kind::kMap || over.kind != Node::Kind::kMap) {
    const Location key_loc = base.key_loc;
    base = over;
    if (base.key_loc.file.empty()) base.key_loc = key_loc;
    return;
  }
  // Indexed by key so merging large maps stays O(n log n).
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < base.map.size(); ++i) index.emplace(base.map[i].first, i);
  for (const auto& [key, value] : over.map) {
    const auto found = index.find(key);
    if (found != index.end()) {
      merge_into(base.map[found->second].second, value);
    } else {
      index.emplace(key, base.map.size());
      base.map.emplace_back(key, value);
    }
  }
}

// One load's state: the include chain (for cycles), each file parsed once (a diamond of
// includes would otherwise be parsed 2^depth times) and the shared node budget.
struct LoadState {
  std::vector<std::string> chain;
  std::map<std::string, Node> loaded;  // by canonical path, includes already merged
  ConvertBudget budget;
};

Node load_with_includes(const std::string& path, LoadState& state) {
  const std::string canonical = fs::weakly_canonical(path).string();
  auto& chain = state.chain;
  if (std::find(chain.begin(), chain.end(), canonical) != chain.end()) {
    std::string cycle;
    for (auto it = std::find(chain.begin(), chain.end(), canonical); it != chain.end(); ++it) {
      cycle += *it + " -> ";
    }
    throw ConfigError(excerpt(path, 300) + ": include cycle: " + excerpt(cycle + canonical, 1000));
  }
  if (const auto cached = state.loaded.find(canonical); cached != state.loaded.end()) {
    return cached->second;
  }
  chain.push_back(canonical);
  Node own = parse_file(path, state.budget);
  Node merged;
  merged.kind = Node::Kind::kMap;
  merged.loc = own.loc;
  auto include_it = std::find_if(own.map.begin(), own.map.end(),
                                 [](const auto& kv) { return kv.first == "include"; });
  if (include_it != own.map.end()) {
    const Node& include = include_it->second;
    std::vector<const Node*> files;
    if (include.kind == Node::Kind::kScalar) {
      files.push_back(&include);
    } else if (include.kind == Node::Kind::kSeq) {
      for (const auto& item : include.seq) {
        if (item.kind != Node::Kind::kScalar) {
          fail(item.loc, "include", "expected a file name, found " + std::string(kind_text(item)));
        }
        files.push_back(&item);
      }
    } else {
      fail(include.loc, "include", "expected a file name or a list of file names");
    }
    if (!files.empty() && chain.size() > kMaxIncludeDepth) {
      fail(files.front()->loc, "include",
           "includes nested deeper than " + std::to_string(kMaxIncludeDepth) + " files");
    }
    for (const Node* file : files) {
      fs::path included(file->scalar);
      if (included.is_relative()) included = fs::path(path).parent_path() / included;
      std::error_code ec;
      if (!fs::exists(included, ec)) {
        fail(file->loc, "include", "included file '" + excerpt(included.string()) + "' not found");
      }
      if (state.loaded.size() >= kMaxIncludeFiles) {
        fail(file->loc, "include",
             "more than " + std::to_string(kMaxIncludeFiles) + " included files in one scenario");
      }
      merge_into(merged, load_with_includes(included.string(), state));
    }
    own.map.erase(include_it);
  }
  merge_into(merged, own);
  chain.pop_back();
  state.loaded.emplace(canonical, merged);
  return merged;
}

std::vector<std::string> split_path(const std::string& key_path) {
  std::vector<std::string> parts;
  std::stringstream stream(key_path);
  std::string part;
  while (std::getline(stream, part, '.')) parts.push_back(part);
  return parts;
}

void apply_override(Node& root, const Override& override_value) {
  const Location loc{"--set " + override_value.key_path + "=" + override_value.value, 0, 0};
  const std::vector<std::string> parts = split_path(override_value.key_path);
  for (const auto& part : parts) {
    if (part.empty())
      fail(loc, "", "empty component in key path '" + excerpt(override_value.key_path) + "'");
  }
  YAML::Node yaml;
  try {
    yaml = YAML::Load(override_value.value);
  } catch (const YAML::Exception& e) {
    fail(loc, override_value.key_path, "value is not valid YAML: " + e.msg);
  }
  ConvertBudget budget;
  Node value = convert(yaml, loc.file, budget);
  value.loc = loc;
  value.key_loc = loc;
  Node* node = &root;
  std::string walked;
  for (size_t i = 0; i < parts.size(); ++i) {
    walked += (walked.empty() ? "" : ".") + parts[i];
    if (node->kind == Node::Kind::kNull) node->kind = Node::Kind::kMap;
    if (node->kind != Node::Kind::kMap) {
      fail(loc, walked,
           std::string("can not set a key inside ") + kind_text(*node) + " (defined at " +
               node->loc.str() + ")");
    }
    Node* child = node->find(parts[i]);
    if (child == nullptr) {
      Node fresh;
      fresh.kind = Node::Kind::kNull;
      fresh.loc = loc;
      fresh.key_loc = loc;
      node->map.emplace_back(parts[i], fresh);
      child = &node->map.back().second;
    }
    if (i + 1 == parts.size()) {
      merge_into(*child, value);
      child->loc = loc;
      child->key_loc = loc;
    }
    node = child;
  }
}

std::string range_text(const ParamSpec& spec) {
  std::string text;
  if (!spec.unit.empty()) text += ", unit " + spec.unit;
  if (spec.min || spec.max) {
    std::ostringstream out;
    // An int's bounds are whole numbers: print them as the user would write them.
    auto bound = [&](double value) {
      return spec.type == ParamType::kInt ? to_string(ParamValue(static_cast<std::int64_t>(value)))
                                          : to_string(ParamValue(value));
    };
    out << ", range [" << (spec.min ? bound(*spec.min) : "-inf") << ", "
        << (spec.max ? bound(*spec.max) : "inf") << "]";
    text += out.str();
  }
  if (!spec.choices.empty()) {
    text += ", one of: ";
    for (size_t i = 0; i < spec.choices.size(); ++i) text += (i ? ", " : "") + spec.choices[i];
  }
  return text;
}

bool parse_bool(const std::string& text, bool& value) {
  static const std::set<std::string> yes = {"true", "True", "TRUE"};
  static const std::set<std::string> no = {"false", "False", "FALSE"};
  if (yes.count(text)) {
    value = true;
    return true;
  }
  if (no.count(text)) {
    value = false;
    return true;
  }
  return false;
}

bool parse_int(const std::string& text, std::int64_t& value) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const long long parsed = std::strtoll(text.c_str(), &end, 10);
  if (errno != 0 || end != text.c_str() + text.size()) return false;
  value = parsed;
  return true;
}

bool parse_double(const std::string& text, double& value) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double parsed = std::strtod(text.c_str(), &end);
  if (errno != 0 || end != text.c_str() + text.size() || !std::isfinite(parsed)) return false;
  value = parsed;
  return true;
}

ParamValue typed_value(const ParamSpec& spec, const Node& node, const std::string& key_path) {
  const std::string expected = std::string("expected ") +
                               (spec.type == ParamType::kInt ? "an " : "a ") +
                               to_string(spec.type) + range_text(spec);
  if (node.kind != Node::Kind::kScalar)
    fail(node.loc, key_path, expected + ", found " + kind_text(node));
  const std::string& text = node.scalar;
  const std::string found = expected + ", found '" + excerpt(text) + "'";
  switch (spec.type) {
    case ParamType::kBool: {
      bool b = false;
      if (node.quoted || !parse_bool(text, b)) fail(node.loc, key_path, found);
      return b;
    }
    case ParamType::kInt: {
      std::int64_t i = 0;
      if (node.quoted || !parse_int(text, i)) fail(node.loc, key_path, found);
      if ((spec.min && i < *spec.min) || (spec.max && i > *spec.max)) {
        fail(node.loc, key_path,
             "value " + excerpt(text) + " out of range (" + expected.substr(9) + ")");
      }
      return i;
    }
    case ParamType::kDouble: {
      double d = 0.0;
      if (node.quoted || !parse_double(text, d)) fail(node.loc, key_path, found);
      if ((spec.min && d < *spec.min) || (spec.max && d > *spec.max)) {
        fail(node.loc, key_path,
             "value " + excerpt(text) + " out of range (" + expected.substr(9) + ")");
      }
      return d;
    }
    case ParamType::kString: {
      if (!spec.choices.empty() &&
          std::find(spec.choices.begin(), spec.choices.end(), text) == spec.choices.end()) {
        fail(node.loc, key_path,
             "value '" + excerpt(text) + "' not allowed (" + expected.substr(9) + ")");
      }
      return text;
    }
  }
  fail(node.loc, key_path, found);
}

// Walks a params map against dotted spec names, filling `out`.
void validate_params_map(const ParamSpecs& specs, const Node& map, const std::string& prefix,
                         const std::string& key_path, ParamSet& out) {
  if (map.kind == Node::Kind::kNull) return;
  if (map.kind != Node::Kind::kMap) {
    fail(map.loc, key_path, std::string("expected a map of parameters, found ") + kind_text(map));
  }
  for (const auto& [key, value] : map.map) {
    const std::string name = prefix.empty() ? key : prefix + "." + key;
    const std::string path = key_path.empty() ? key : key_path + "." + key;
    auto spec = std::find_if(specs.begin(), specs.end(),
                             [&](const ParamSpec& s) { return s.name == name; });
    if (spec != specs.end()) {
      out.set(name, typed_value(*spec, value, path));
      continue;
    }
    const bool is_group = std::any_of(specs.begin(), specs.end(), [&](const ParamSpec& s) {
      return s.name.rfind(name + ".", 0) == 0;
    });
    if (is_group) {
      validate_params_map(specs, value, name, path, out);
      continue;
    }
    // List the keys allowed at this level.
    std::vector<std::string> allowed;
    for (const auto& s : specs) {
      if (!prefix.empty() && s.name.rfind(prefix + ".", 0) != 0) continue;
      std::string rest = prefix.empty() ? s.name : s.name.substr(prefix.size() + 1);
      rest = rest.substr(0, rest.find('.'));
      if (std::find(allowed.begin(), allowed.end(), rest) == allowed.end()) allowed.push_back(rest);
    }
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    fail(value.key_loc.file.empty() ? value.loc : value.key_loc, path,
         "unknown key; allowed keys: " + (list.empty() ? std::string("none") : list));
  }
}

ParamSet validate_params(const ParamSpecs& specs, const Node* map, const std::string& key_path) {
  ParamSet values = defaults_of(specs);
  if (map) validate_params_map(specs, *map, "", key_path, values);
  return values;
}

struct RawPluginSection {
  std::string plugin;
  std::string library;
  const Node* params = nullptr;
  Location plugin_loc;
  Location params_loc;
};

RawPluginSection read_plugin_section(const Node& root, const std::string& section,
                                     const std::string& scenario_file) {
  const Node* node = root.find(section);
  if (node == nullptr) {
    fail(Location{scenario_file, 1, 1}, section,
         "missing required section (expected '" + section + ": {plugin: NAME, params: {...}}')");
  }
  if (node->kind != Node::Kind::kMap) {
    fail(node->loc, section,
         std::string("expected a map {plugin: NAME, params: {...}}, found ") + kind_text(*node));
  }
  RawPluginSection raw;
  for (const auto& [key, value] : node->map) {
    if (key != "plugin" && key != "params" && key != "library") {
      fail(value.key_loc, section + "." + key,
           "unknown key; allowed keys: plugin, params, library");
    }
  }
  const Node* plugin = node->find("plugin");
  if (plugin == nullptr) fail(node->loc, section + ".plugin", "missing (the plugin's name)");
  if (plugin->kind != Node::Kind::kScalar || plugin->scalar.empty()) {
    fail(plugin->loc, section + ".plugin",
         std::string("expected a plugin name, found ") + kind_text(*plugin));
  }
  raw.plugin = plugin->scalar;
  raw.plugin_loc = plugin->loc;
  // Names go into messages and library file names; a long or odd one is a mistake.
  const bool plain_name =
      raw.plugin.size() <= 64 && std::all_of(raw.plugin.begin(), raw.plugin.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
      });
  if (!plain_name) {
    fail(plugin->loc, section + ".plugin",
         "'" + excerpt(raw.plugin) +
             "' is not a plugin name (up to 64 letters, digits, '_', '-' or '.')");
  }
  if (const Node* library = node->find("library")) {
    if (library->kind != Node::Kind::kScalar) {
      fail(library->loc, section + ".library", "expected a path to a plugin library");
    }
    fs::path path(library->scalar);
    // Relative to the file that named it.
    if (path.is_relative() && library->loc.line > 0) {
      path = fs::path(library->loc.file).parent_path() / path;
    }
    // Absolute, so the effective configuration saved next to a run still finds it.
    raw.library = fs::absolute(path).lexically_normal().string();
  }
  raw.params = node->find("params");
  raw.params_loc = raw.params ? raw.params->loc : node->loc;
  return raw;
}

template <class T>
std::shared_ptr<T> create_for_section(const PluginHost& host, PluginKind kind,
                                      const RawPluginSection& raw, const std::string& section) {
  try {
    host.find_library(kind, raw.plugin, raw.library);
  } catch (const PluginError& e) {
    fail(raw.plugin_loc, section + ".plugin", e.what());
  }
  std::shared_ptr<Plugin> base = host.create(kind, raw.plugin, raw.library);
  auto typed = std::dynamic_pointer_cast<T>(base);
  if (!typed) fail(raw.plugin_loc, section + ".plugin", "plugin object has the wrong type");
  return typed;
}

void configure_checked(Plugin& plugin, const ParamSet& params, const RawPluginSection& raw,
                       const std::string& section) {
  try {
    plugin.configure(params);
  } catch (const std::exception& e) {
    fail(raw.params_loc, section + ".params",
         "plugin '" + raw.plugin + "' refused its configuration: " + e.what());
  } catch (...) {
    fail(raw.params_loc, section + ".params",
         "plugin '" + raw.plugin + "' refused its configuration (unknown exception)");
  }
}

ParamSpecs specs_checked(const Plugin& plugin, const RawPluginSection& raw,
                         const std::string& section) {
  try {
    return plugin.parameters();
  } catch (const std::exception& e) {
    fail(raw.plugin_loc, section,
         "plugin '" + raw.plugin + "' failed to declare its parameters: " + e.what());
  }
}

// Where `world.KEY` was set: the value's location in the file, include or --set that gave it;
// null when the scenario leaves it at its default.
const Node* find_world_key(const Node& root, const std::string& key) {
  const Node* node = root.find("world");
  for (const std::string& part : split_path(key)) {
    if (node == nullptr || node->kind != Node::Kind::kMap) return nullptr;
    node = node->find(part);
  }
  return node;
}

// The backend's cross-key rules on the world, each reported where the user can fix it: at the
// blamed key if the scenario sets it, else at the first related key it sets, else at the
// scenario file (every key involved left at its default).
void check_world(const Backend& backend, const RobotDescription& robot, const ParamSet& world,
                 const Node& root, const RawPluginSection& raw, const std::string& scenario_file) {
  std::vector<ParamIssue> issues;
  try {
    issues = backend.validate_world(world, robot);
  } catch (const std::exception& e) {
    fail(raw.plugin_loc, "backend",
         "plugin '" + raw.plugin + "' failed to check the world: " + e.what());
  }
  if (issues.empty()) return;
  std::string message;
  for (const ParamIssue& issue : issues) {
    const Node* where = find_world_key(root, issue.key);
    for (std::size_t i = 0; where == nullptr && i < issue.related_keys.size(); ++i) {
      where = find_world_key(root, issue.related_keys[i]);
    }
    const Location loc = where ? where->loc : Location{scenario_file, 0, 0};
    if (!message.empty()) message += "\n";
    message += located_message(loc, "world." + issue.key, issue.what);
  }
  throw ConfigError(message);
}

void emit_plugin_section(YAML::Emitter& out, const std::string& name, const PluginSection& section,
                         const ParamSpecs& specs) {
  out << YAML::Key << name << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "plugin" << YAML::Value << section.plugin;
  if (!section.library.empty()) out << YAML::Key << "library" << YAML::Value << section.library;
  out << YAML::Key << "params" << YAML::Value;
  emit_params(out, specs, section.params, "");
  out << YAML::EndMap;
}

}  // namespace

Override parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos) {
    throw ConfigError("--set " + excerpt(text, 200) +
                      ": expected KEY=VALUE (e.g. --set detector.params.x=1)");
  }
  Override result{text.substr(0, eq), text.substr(eq + 1)};
  if (result.key_path.empty())
    throw ConfigError("--set " + excerpt(text, 200) + ": missing key before '='");
  return result;
}

Scenario load_scenario(const std::string& path, const std::vector<Override>& overrides,
                       const PluginHost& host) {
  LoadState state;
  Node root = load_with_includes(path, state);
  for (const auto& override_value : overrides) apply_override(root, override_value);

  static const std::vector<std::string> kSections = {
      "world", "backend", "robot", "detector", "controller", "navigation", "run"};
  for (const auto& [key, value] : root.map) {
    if (std::find(kSections.begin(), kSections.end(), key) == kSections.end()) {
      fail(value.key_loc, key,
           "unknown section; allowed: world, backend, robot, detector, controller, navigation, "
           "run, include");
    }
  }

  Scenario scenario;
  scenario.source_file = path;
  const RawPluginSection robot = read_plugin_section(root, "robot", path);
  const RawPluginSection backend = read_plugin_section(root, "backend", path);
  const RawPluginSection detector = read_plugin_section(root, "detector", path);
  const RawPluginSection controller = read_plugin_section(root, "controller", path);

  scenario.robot_plugin = create_for_section<Robot>(host, PluginKind::kRobot, robot, "robot");
  scenario.backend_plugin =
      create_for_section<Backend>(host, PluginKind::kBackend, backend, "backend");
  scenario.detector_plugin =
      create_for_section<Detector>(host, PluginKind::kDetector, detector, "detector");
  scenario.controller_plugin =
      create_for_section<Controller>(host, PluginKind::kController, controller, "controller");

  const ParamSpecs robot_specs = specs_checked(*scenario.robot_plugin, robot, "robot");
  const ParamSpecs backend_specs = specs_checked(*scenario.backend_plugin, backend, "backend");
  const ParamSpecs detector_specs = specs_checked(*scenario.detector_plugin, detector, "detector");
  const ParamSpecs controller_specs =
      specs_checked(*scenario.controller_plugin, controller, "controller");
  ParamSpecs world_specs;
  try {
    world_specs = scenario.backend_plugin->world_parameters();
  } catch (const std::exception& e) {
    fail(backend.plugin_loc, "backend",
         std::string("failed to declare world parameters: ") + e.what());
  }

  auto fill = [](PluginSection& section, const RawPluginSection& raw, const ParamSpecs& specs,
                 const std::string& name) {
    section.plugin = raw.plugin;
    section.library = raw.library;
    section.params = validate_params(specs, raw.params, name + ".params");
  };
  fill(scenario.robot, robot, robot_specs, "robot");
  fill(scenario.backend, backend, backend_specs, "backend");
  fill(scenario.detector, detector, detector_specs, "detector");
  fill(scenario.controller, controller, controller_specs, "controller");
  scenario.world = validate_params(world_specs, root.find("world"), "world");
  scenario.navigation =
      validate_params(navigation_parameters(), root.find("navigation"), "navigation");
  scenario.run = validate_params(run_parameters(), root.find("run"), "run");

  configure_checked(*scenario.robot_plugin, scenario.robot.params, robot, "robot");
  configure_checked(*scenario.backend_plugin, scenario.backend.params, backend, "backend");
  configure_checked(*scenario.detector_plugin, scenario.detector.params, detector, "detector");
  configure_checked(*scenario.controller_plugin, scenario.controller.params, controller,
                    "controller");
  // A simulation-only detector reads the simulator's ground truth: never on hardware.
  if (scenario.detector_plugin->simulation_only()) {
    if (!scenario.backend_plugin->simulated()) {
      fail(detector.plugin_loc, "detector.plugin",
           "detector '" + detector.plugin +
               "' is simulation-only (it reads the simulator's ground truth, not the camera) "
               "and backend '" +
               backend.plugin + "' is not a simulator; use a camera detector such as exg");
    }
    scenario.detector_plugin->attach_simulator(*scenario.backend_plugin);
  }
  RobotDescription robot_description;
  try {
    robot_description = scenario.robot_plugin->describe();
  } catch (const std::exception& e) {
    fail(robot.plugin_loc, "robot",
         "plugin '" + robot.plugin + "' failed to describe the robot: " + e.what());
  }
  check_world(*scenario.backend_plugin, robot_description, scenario.world, root, backend, path);

  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "world" << YAML::Value;
  emit_params(out, world_specs, scenario.world, "");
  emit_plugin_section(out, "backend", scenario.backend, backend_specs);
  emit_plugin_section(out, "robot", scenario.robot, robot_specs);
  emit_plugin_section(out, "detector", scenario.detector, detector_specs);
  emit_plugin_section(out, "controller", scenario.controller, controller_specs);
  out << YAML::Key << "navigation" << YAML::Value;
  emit_params(out, navigation_parameters(), scenario.navigation, "");
  out << YAML::Key << "run" << YAML::Value;
  emit_params(out, run_parameters(), scenario.run, "");
  out << YAML::EndMap;
  scenario.effective_yaml = std::string(out.c_str()) + "\n";
  return scenario;
}

ParamSet params_from_overrides(const ParamSpecs& specs, const std::vector<Override>& overrides,
                               const std::string& context) {
  Node root;
  root.kind = Node::Kind::kMap;
  root.loc = Location{context, 0, 0};
  for (const auto& override_value : overrides) apply_override(root, override_value);
  return validate_params(specs, &root, "");
}

void emit_params(YAML::Emitter& out, const ParamSpecs& specs, const ParamSet& values,
                 const std::string& prefix) {
  out << YAML::BeginMap;
  std::vector<std::string> groups_done;
  for (const auto& spec : specs) {
    if (!prefix.empty() && spec.name.rfind(prefix + ".", 0) != 0) continue;
    const std::string rest = prefix.empty() ? spec.name : spec.name.substr(prefix.size() + 1);
    const auto dot = rest.find('.');
    if (dot == std::string::npos) {
      if (!values.has(spec.name)) continue;
      const ParamValue& value = values.values().at(spec.name);
      out << YAML::Key << rest << YAML::Value;
      if (std::holds_alternative<std::string>(value)) {
        out << YAML::DoubleQuoted << std::get<std::string>(value);
      } else {
        out << to_string(value);
      }
      continue;
    }
    const std::string group = rest.substr(0, dot);
    if (std::find(groups_done.begin(), groups_done.end(), group) != groups_done.end()) continue;
    groups_done.push_back(group);
    out << YAML::Key << group << YAML::Value;
    emit_params(out, specs, values, prefix.empty() ? group : prefix + "." + group);
  }
  out << YAML::EndMap;
}

}  // namespace cropnav
