#include "cropnav/core/params.hpp"

#include <charconv>
#include <sstream>
#include <stdexcept>

namespace cropnav {

const char* to_string(ParamType type) {
  switch (type) {
    case ParamType::kBool:
      return "bool";
    case ParamType::kInt:
      return "int";
    case ParamType::kDouble:
      return "double";
    case ParamType::kString:
      return "string";
  }
  return "unknown";
}

std::string to_string(const ParamValue& value) {
  struct Visitor {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const {
      // Shortest text that reads back as the same double, so a saved config repeats exactly.
      char buffer[64];
      const auto result = std::to_chars(buffer, buffer + sizeof(buffer), d);
      std::string text(buffer, result.ptr);
      // Keep doubles recognisable as doubles when printed back into YAML.
      if (text.find_first_of(".eEn") == std::string::npos) text += ".0";
      return text;
    }
    std::string operator()(const std::string& s) const { return s; }
  };
  return std::visit(Visitor{}, value);
}

ParamSpec ParamSpec::Double(std::string name, double default_value, std::string unit,
                            std::optional<double> min, std::optional<double> max, std::string doc) {
  ParamSpec spec;
  spec.name = std::move(name);
  spec.type = ParamType::kDouble;
  spec.default_value = default_value;
  spec.unit = std::move(unit);
  spec.min = min;
  spec.max = max;
  spec.doc = std::move(doc);
  return spec;
}

ParamSpec ParamSpec::OptionalDouble(std::string name, std::string unit, std::optional<double> min,
                                    std::optional<double> max, std::string doc) {
  ParamSpec spec = Double(std::move(name), 0.0, std::move(unit), min, max, std::move(doc));
  spec.default_value.reset();
  return spec;
}

ParamSpec ParamSpec::Int(std::string name, std::int64_t default_value, std::optional<double> min,
                         std::optional<double> max, std::string doc) {
  ParamSpec spec;
  spec.name = std::move(name);
  spec.type = ParamType::kInt;
  spec.default_value = default_value;
  spec.min = min;
  spec.max = max;
  spec.doc = std::move(doc);
  return spec;
}

ParamSpec ParamSpec::Bool(std::string name, bool default_value, std::string doc) {
  ParamSpec spec;
  spec.name = std::move(name);
  spec.type = ParamType::kBool;
  spec.default_value = default_value;
  spec.doc = std::move(doc);
  return spec;
}

ParamSpec ParamSpec::String(std::string name, std::string default_value, std::string doc) {
  ParamSpec spec;
  spec.name = std::move(name);
  spec.type = ParamType::kString;
  spec.default_value = std::move(default_value);
  spec.doc = std::move(doc);
  return spec;
}

ParamSpec ParamSpec::Choice(std::string name, std::string default_value,
                            std::vector<std::string> choices, std::string doc) {
  ParamSpec spec = String(std::move(name), std::move(default_value), std::move(doc));
  spec.choices = std::move(choices);
  return spec;
}

const ParamValue& ParamSet::at(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw std::out_of_range("parameter '" + name + "' is not set");
  return it->second;
}

bool ParamSet::get_bool(const std::string& name) const {
  const auto* b = std::get_if<bool>(&at(name));
  if (!b) throw std::out_of_range("parameter '" + name + "' is not a bool");
  return *b;
}

std::int64_t ParamSet::get_int(const std::string& name) const {
  const auto* i = std::get_if<std::int64_t>(&at(name));
  if (!i) throw std::out_of_range("parameter '" + name + "' is not an int");
  return *i;
}

double ParamSet::get_double(const std::string& name) const {
  const ParamValue& value = at(name);
  if (const auto* d = std::get_if<double>(&value)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&value)) return static_cast<double>(*i);
  throw std::out_of_range("parameter '" + name + "' is not a number");
}

const std::string& ParamSet::get_string(const std::string& name) const {
  const auto* s = std::get_if<std::string>(&at(name));
  if (!s) throw std::out_of_range("parameter '" + name + "' is not a string");
  return *s;
}

std::optional<double> ParamSet::get_optional_double(const std::string& name) const {
  if (!has(name)) return std::nullopt;
  return get_double(name);
}

ParamSet defaults_of(const ParamSpecs& specs) {
  ParamSet set;
  for (const auto& spec : specs) {
    if (spec.default_value) set.set(spec.name, *spec.default_value);
  }
  return set;
}

}  // namespace cropnav
