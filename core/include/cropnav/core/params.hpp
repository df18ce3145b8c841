// Declared plugin parameters and the validated values a plugin is configured with.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace cropnav {

enum class ParamType : int { kBool = 0, kInt = 1, kDouble = 2, kString = 3 };
const char* to_string(ParamType type);

using ParamValue = std::variant<bool, std::int64_t, double, std::string>;
std::string to_string(const ParamValue& value);

/// One declared parameter. Names may contain dots: "terrain.amplitude_m" is the key
/// `amplitude_m` inside the map `terrain` in YAML.
struct ParamSpec {
  std::string name;
  ParamType type = ParamType::kDouble;
  std::optional<ParamValue> default_value;  // nullopt: optional, absent unless set
  std::string unit;                         // "m", "rad", "deg", "px", "" ...
  std::optional<double> min;                // inclusive, for int and double
  std::optional<double> max;                // inclusive, for int and double
  std::vector<std::string> choices;         // for strings: allowed values (empty = any)
  std::string doc;

  // Builders, so declarations read as one line each.
  static ParamSpec Double(std::string name, double default_value, std::string unit,
                          std::optional<double> min, std::optional<double> max, std::string doc);
  static ParamSpec OptionalDouble(std::string name, std::string unit, std::optional<double> min,
                                  std::optional<double> max, std::string doc);
  static ParamSpec Int(std::string name, std::int64_t default_value, std::optional<double> min,
                       std::optional<double> max, std::string doc);
  static ParamSpec Bool(std::string name, bool default_value, std::string doc);
  static ParamSpec String(std::string name, std::string default_value, std::string doc);
  static ParamSpec Choice(std::string name, std::string default_value,
                          std::vector<std::string> choices, std::string doc);
};

using ParamSpecs = std::vector<ParamSpec>;

/// Validated parameter values: every declared parameter with a default is present.
/// Accessors throw std::out_of_range naming the parameter when it is absent or of another type,
/// which only happens when a plugin reads a parameter it did not declare.
class ParamSet {
 public:
  ParamSet() = default;
  explicit ParamSet(std::map<std::string, ParamValue> values) : values_(std::move(values)) {}

  bool has(const std::string& name) const { return values_.count(name) != 0; }
  bool get_bool(const std::string& name) const;
  std::int64_t get_int(const std::string& name) const;
  double get_double(const std::string& name) const;  // ints are widened
  const std::string& get_string(const std::string& name) const;
  std::optional<double> get_optional_double(const std::string& name) const;

  void set(const std::string& name, ParamValue value) { values_[name] = std::move(value); }
  const std::map<std::string, ParamValue>& values() const { return values_; }

 private:
  const ParamValue& at(const std::string& name) const;
  std::map<std::string, ParamValue> values_;
};

/// The ParamSet of a list of specs with only the defaults filled in.
ParamSet defaults_of(const ParamSpecs& specs);

}  // namespace cropnav
