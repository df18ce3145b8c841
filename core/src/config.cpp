// Strict scenario loading. yaml-cpp's nodes are converted into a small tree that remembers the
// file, line and column of every key and value, so includes and --set overrides can be merged
// while every later error still points at the place the value came from.
#include "cropnav/core/config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>

#include "cropnav/core/host.hpp"
#include "cropnav/core/source_location.hpp"

namespace cropnav {
namespace {

namespace fs = std::filesystem;

using Location = SourceLocation;  // file or "--set KEY=VALUE", line and column

struct Node {
  enum class Kind { kNull, kScalar, kMap, kSeq } kind = Kind::kNull;
  std::string scalar;
  bool quoted = false;  // a quoted scalar is always a string
  std::vector<std::pair<std::string, Node>> map;
  std::vector<Node> seq;
  Location loc;      // of the value
  Location key_loc;  // of the key that holds this value (for maps' children)

  Node* find(const std::string& key) {
    for (auto& [k, v] : map) {
      if (k == key) return &v;
    }
    return nullptr;
  }
  const Node* find(const std::string& key) const { return const_cast<Node*>(this)->find(key); }
};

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

Node convert(const YAML::Node& yaml, const std::string& file) {
  Node node;
  node.loc = mark_location(file, yaml.Mark());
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
      for (const auto& item : yaml) node.seq.push_back(convert(item, file));
      break;
    case YAML::NodeType::Map:
      node.kind = Node::Kind::kMap;
      for (const auto& item : yaml) {
        const Location key_loc = mark_location(file, item.first.Mark());
        if (!item.first.IsScalar()) fail(key_loc, "", "map keys must be plain names");
        const std::string key = item.first.Scalar();
        if (node.find(key)) fail(key_loc, key, "duplicate key");
        Node child = convert(item.second, file);
        child.key_loc = key_loc;
        // yaml-cpp marks an empty value at the next token; the key is where the user looks.
        if (child.kind == Node::Kind::kNull || child.loc.line == 0) child.loc = key_loc;
        node.map.emplace_back(key, std::move(child));
      }
      break;
  }
  return node;
}

Node parse_file(const std::string& path) {
  if (!fs::exists(path)) throw ConfigError(path + ": scenario file not found");
  if (fs::is_directory(path)) throw ConfigError(path + ": is a directory, expected a YAML file");
  YAML::Node yaml;
  try {
    yaml = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": can not be read");
  } catch (const YAML::Exception& e) {
    fail(mark_location(path, e.mark), "", "YAML syntax error: " + e.msg);
  }
  Node root = convert(yaml, path);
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
  for (const auto& [key, value] : over.map) {
    if (Node* existing = base.find(key)) {
      merge_into(*existing, value);
    } else {
      base.map.emplace_back(key, value);
    }
  }
}

Node load_with_includes(const std::string& path, std::vector<std::string>& chain) {
  const std::string canonical = fs::weakly_canonical(path).string();
  if (std::find(chain.begin(), chain.end(), canonical) != chain.end()) {
    std::string cycle;
    for (auto it = std::find(chain.begin(), chain.end(), canonical); it != chain.end(); ++it) {
      cycle += *it + " -> ";
    }
    throw ConfigError(path + ": include cycle: " + cycle + canonical);
  }
  chain.push_back(canonical);
  Node own = parse_file(path);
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
    for (const Node* file : files) {
      fs::path included(file->scalar);
      if (included.is_relative()) included = fs::path(path).parent_path() / included;
      if (!fs::exists(included)) {
        fail(file->loc, "include", "included file " + included.string() + " not found");
      }
      merge_into(merged, load_with_includes(included.string(), chain));
    }
    own.map.erase(include_it);
  }
  merge_into(merged, own);
  chain.pop_back();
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
      fail(loc, "", "empty component in key path '" + override_value.key_path + "'");
  }
  YAML::Node yaml;
  try {
    yaml = YAML::Load(override_value.value);
  } catch (const YAML::Exception& e) {
    fail(loc, override_value.key_path, "value is not valid YAML: " + e.msg);
  }
  Node value = convert(yaml, loc.file);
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
    out << ", range [" << (spec.min ? to_string(ParamValue(*spec.min)) : "-inf") << ", "
        << (spec.max ? to_string(ParamValue(*spec.max)) : "inf") << "]";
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
  const std::string found = expected + ", found '" + text + "'";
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
        fail(node.loc, key_path, "value " + text + " out of range (" + expected.substr(9) + ")");
      }
      return i;
    }
    case ParamType::kDouble: {
      double d = 0.0;
      if (node.quoted || !parse_double(text, d)) fail(node.loc, key_path, found);
      if ((spec.min && d < *spec.min) || (spec.max && d > *spec.max)) {
        fail(node.loc, key_path, "value " + text + " out of range (" + expected.substr(9) + ")");
      }
      return d;
    }
    case ParamType::kString: {
      if (!spec.choices.empty() &&
          std::find(spec.choices.begin(), spec.choices.end(), text) == spec.choices.end()) {
        fail(node.loc, key_path, "value '" + text + "' not allowed (" + expected.substr(9) + ")");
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

// Emits values with dotted names as nested maps, in declaration order.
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
    throw ConfigError("--set " + text + ": expected KEY=VALUE (e.g. --set detector.params.x=1)");
  }
  Override result{text.substr(0, eq), text.substr(eq + 1)};
  if (result.key_path.empty()) throw ConfigError("--set " + text + ": missing key before '='");
  return result;
}

Scenario load_scenario(const std::string& path, const std::vector<Override>& overrides,
                       const PluginHost& host) {
  std::vector<std::string> chain;
  Node root = load_with_includes(path, chain);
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

}  // namespace cropnav
