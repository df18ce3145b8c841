// Binds a plain config struct to declared parameters, so each parameter is written once: its
// name, unit, range and doc in one `visit` line, its default in the struct's member initialiser.
//
//   struct PdConfig {
//     double kp_x = 1.5;
//     Mode mode = Mode::kFast;
//     std::optional<double> tilt_rad;  // optional: absent unless set
//     template <class V> void visit(V& v) {
//       v.field("kp_x", kp_x, Unit{"rad/s"}, Range{0.0, 100.0}, "ω per unit of X");
//       v.choice("mode", mode, {{"fast", Mode::kFast}, {"slow", Mode::kSlow}}, "how fast");
//       v.field("tilt_deg", tilt_rad, Unit{"deg"}, Range{1.0, 90.0}, "tilt", kDegreesAsRadians);
//     }
//   };
//   ParamSpecs specs = specs_of(PdConfig{});          // parameters()
//   PdConfig config = config_from<PdConfig>(params);  // configure()
//
// The visitor calls:
//   field(name, number, Unit, Range, doc [, Scale])   int or floating member; a
//                                                      std::optional one is optional (no default
//                                                      when it is nullopt)
//   field(name, bool_or_string, doc)
//   field(name, string, {"a", "b"}, doc)            a string restricted to the listed texts
//   choice(name, member, Choices<T>, doc)             a string parameter whose choices map to
//                                                      values of T (an enum, bool, double ...)
//   group(prefix, nested)                             a nested struct's fields as "prefix.name"
// A struct that cannot have a member `visit` (it belongs to another header) gets a free
// function `visit_params(Struct&, V&)` found by argument-dependent lookup instead.
//
// A binding that contradicts itself (two parameters of one name, a default outside its range, a
// value missing from its choice table) throws ParamBindingError on first use: the plugin's
// parameters() then fails, which every plugin's test exercises. Parsing a ParamSet that was not
// validated against these specs throws std::out_of_range (absent key) or std::invalid_argument
// (a choice that is not in the table); nothing falls back silently.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "cropnav/core/params.hpp"

namespace cropnav {

/// The unit a parameter is declared in: "m", "rad/s", "deg", "" (dimensionless) ...
struct Unit {
  std::string_view text;
};

/// Inclusive bounds of a number; either may be absent.
struct Range {
  std::optional<double> min;
  std::optional<double> max;
};

/// A member stored in another unit than the parameter is declared in:
/// stored = declared · numerator / denominator (in that order, so degrees become exactly the
/// radians of `deg * M_PI / 180.0`).
struct Scale {
  double numerator = 1.0;
  double denominator = 1.0;
  double to_stored(double declared) const { return declared * numerator / denominator; }
  double to_declared(double stored) const { return stored * denominator / numerator; }
  bool is_identity() const { return numerator == denominator; }
};
/// Declared in degrees, stored in radians.
inline constexpr Scale kDegreesAsRadians{M_PI, 180.0};

/// One allowed text of a choice parameter and the value it stands for.
template <class T>
struct Choice {
  std::string name;
  T value;
};
template <class T>
using Choices = std::vector<Choice<T>>;

/// A binding is inconsistent: a programming error in a plugin or the core, not bad input.
class ParamBindingError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// The choices' names, in table order.
template <class T>
std::vector<std::string> choice_names(const Choices<T>& table) {
  std::vector<std::string> names;
  names.reserve(table.size());
  for (const auto& choice : table) names.push_back(choice.name);
  return names;
}

/// The name of `value` in the table; ParamBindingError naming `param` when it has none.
template <class T>
const std::string& choice_name(const Choices<T>& table, const T& value, std::string_view param) {
  for (const auto& choice : table) {
    if (choice.value == value) return choice.name;
  }
  throw ParamBindingError("parameter '" + std::string(param) +
                          "': value missing from its choice table");
}

/// The value named `text`; std::invalid_argument listing the choices when there is none.
template <class T>
T parse_choice(const Choices<T>& table, const std::string& text, std::string_view param) {
  for (const auto& choice : table) {
    if (choice.name == text) return choice.value;
  }
  std::string list;
  for (const auto& choice : table) list += (list.empty() ? "" : ", ") + choice.name;
  throw std::invalid_argument("parameter '" + std::string(param) + "': '" + text +
                              "' is not one of: " + list);
}

namespace param_binding_detail {

// C++17 on purpose: plugins built against ROS 1 compile this header as C++17.
template <class T>
inline constexpr bool kIsNumber = std::is_arithmetic_v<T> && !std::is_same_v<T, bool>;
template <class T>
using EnableIfNumber = std::enable_if_t<kIsNumber<T>, int>;
// Keeps a choice table's value type from taking part in template argument deduction.
template <class T>
struct NonDeduced {
  using type = T;
};
template <class T>
using TableOf = Choices<typename NonDeduced<T>::type>;

template <class Config, class Visitor, class = void>
struct HasMemberVisit : std::false_type {};
template <class Config, class Visitor>
struct HasMemberVisit<
    Config, Visitor, std::void_t<decltype(std::declval<Config&>().visit(std::declval<Visitor&>()))>>
    : std::true_type {};

template <class Config, class Visitor>
void visit_config(Config& config, Visitor& visitor) {
  if constexpr (HasMemberVisit<Config, Visitor>::value) {
    config.visit(visitor);
  } else {
    visit_params(config, visitor);
  }
}

inline Choices<std::string> identity_table(const std::vector<std::string>& names) {
  Choices<std::string> table;
  for (const auto& name : names) table.push_back({name, name});
  return table;
}

// Keeps the dotted prefix of nested groups; Derived is the concrete visitor.
template <class Derived>
class VisitorBase {
 public:
  template <class Nested>
  void group(std::string_view name, Nested& nested) {
    const std::string saved = prefix_;
    prefix_ = key(name);
    visit_config(nested, static_cast<Derived&>(*this));
    prefix_ = saved;
  }

 protected:
  std::string key(std::string_view name) const {
    return prefix_.empty() ? std::string(name) : prefix_ + "." + std::string(name);
  }

 private:
  std::string prefix_;
};

// Collects the specs; the defaults are the visited struct's current values.
class SpecCollector : public VisitorBase<SpecCollector> {
 public:
  template <class T, EnableIfNumber<T> = 0>
  void field(std::string_view name, T& value, Unit unit, Range range, std::string_view doc,
             Scale scale = {}) {
    add(number_spec<T>(name, unit, range, doc, scale, value));
  }
  template <class T, EnableIfNumber<T> = 0>
  void field(std::string_view name, std::optional<T>& value, Unit unit, Range range,
             std::string_view doc, Scale scale = {}) {
    add(number_spec<T>(name, unit, range, doc, scale, value));
  }
  void field(std::string_view name, bool& value, std::string_view doc) {
    add(ParamSpec::Bool(key(name), value, std::string(doc)));
  }
  void field(std::string_view name, std::string& value, std::string_view doc) {
    add(ParamSpec::String(key(name), value, std::string(doc)));
  }
  void field(std::string_view name, std::string& value, const std::vector<std::string>& allowed,
             std::string_view doc) {
    choice(name, value, identity_table(allowed), doc);
  }
  template <class T>
  void choice(std::string_view name, T& value, const TableOf<T>& table, std::string_view doc) {
    const std::string full = key(name);
    check_table(table, full);
    add(ParamSpec::Choice(full, choice_name(table, value, full), choice_names(table),
                          std::string(doc)));
  }

  ParamSpecs take() { return std::move(specs_); }

 private:
  template <class T>
  ParamSpec number_spec(std::string_view name, Unit unit, Range range, std::string_view doc,
                        Scale scale, std::optional<T> value) const {
    ParamSpec spec;
    spec.name = key(name);
    spec.unit = std::string(unit.text);
    spec.min = range.min;
    spec.max = range.max;
    spec.doc = std::string(doc);
    if constexpr (std::is_integral_v<T>) {
      if (!scale.is_identity()) {
        throw ParamBindingError("parameter '" + spec.name + "': an int can not be scaled");
      }
      spec.type = ParamType::kInt;
      if (value) spec.default_value = static_cast<std::int64_t>(*value);
    } else {
      spec.type = ParamType::kDouble;
      if (value) spec.default_value = scale.to_declared(static_cast<double>(*value));
    }
    if (spec.default_value) {
      const double declared =
          std::holds_alternative<double>(*spec.default_value)
              ? std::get<double>(*spec.default_value)
              : static_cast<double>(std::get<std::int64_t>(*spec.default_value));
      if ((spec.min && declared < *spec.min) || (spec.max && declared > *spec.max)) {
        throw ParamBindingError("parameter '" + spec.name + "': default " +
                                to_string(*spec.default_value) + " is outside its range");
      }
    }
    return spec;
  }

  template <class T>
  static void check_table(const Choices<T>& table, const std::string& name) {
    if (table.empty()) throw ParamBindingError("parameter '" + name + "': empty choice table");
    for (size_t i = 0; i < table.size(); ++i) {
      for (size_t j = i + 1; j < table.size(); ++j) {
        if (table[i].name == table[j].name || table[i].value == table[j].value) {
          throw ParamBindingError("parameter '" + name + "': choice '" + table[j].name +
                                  "' repeats a name or value of '" + table[i].name + "'");
        }
      }
    }
  }

  void add(ParamSpec spec) {
    for (const auto& existing : specs_) {
      if (existing.name == spec.name) {
        throw ParamBindingError("parameter '" + spec.name + "' is declared twice");
      }
    }
    specs_.push_back(std::move(spec));
  }

  ParamSpecs specs_;
};

// Fills the visited struct from a ParamSet.
class ParamReader : public VisitorBase<ParamReader> {
 public:
  explicit ParamReader(const ParamSet& params) : params_(params) {}

  template <class T, EnableIfNumber<T> = 0>
  void field(std::string_view name, T& value, Unit, Range, std::string_view, Scale scale = {}) {
    value = read<T>(key(name), scale);
  }
  template <class T, EnableIfNumber<T> = 0>
  void field(std::string_view name, std::optional<T>& value, Unit, Range, std::string_view,
             Scale scale = {}) {
    const std::string full = key(name);
    value = params_.has(full) ? std::optional<T>(read<T>(full, scale)) : std::nullopt;
  }
  void field(std::string_view name, bool& value, std::string_view) {
    value = params_.get_bool(key(name));
  }
  void field(std::string_view name, std::string& value, std::string_view) {
    value = params_.get_string(key(name));
  }
  void field(std::string_view name, std::string& value, const std::vector<std::string>& allowed,
             std::string_view doc) {
    choice(name, value, identity_table(allowed), doc);
  }
  template <class T>
  void choice(std::string_view name, T& value, const TableOf<T>& table, std::string_view) {
    const std::string full = key(name);
    value = parse_choice(table, params_.get_string(full), full);
  }

 private:
  template <class T>
  T read(const std::string& full, Scale scale) const {
    if constexpr (std::is_integral_v<T>) {
      return static_cast<T>(params_.get_int(full));
    } else {
      return static_cast<T>(scale.to_stored(params_.get_double(full)));
    }
  }

  const ParamSet& params_;
};

// Writes the visited struct's values into a ParamSet (absent optionals stay absent).
class ParamWriter : public VisitorBase<ParamWriter> {
 public:
  template <class T, EnableIfNumber<T> = 0>
  void field(std::string_view name, T& value, Unit, Range, std::string_view, Scale scale = {}) {
    set_number(key(name), value, scale);
  }
  template <class T, EnableIfNumber<T> = 0>
  void field(std::string_view name, std::optional<T>& value, Unit, Range, std::string_view,
             Scale scale = {}) {
    if (value) set_number(key(name), *value, scale);
  }
  void field(std::string_view name, bool& value, std::string_view) {
    params_.set(key(name), value);
  }
  void field(std::string_view name, std::string& value, std::string_view) {
    params_.set(key(name), value);
  }
  void field(std::string_view name, std::string& value, const std::vector<std::string>& allowed,
             std::string_view doc) {
    choice(name, value, identity_table(allowed), doc);
  }
  template <class T>
  void choice(std::string_view name, T& value, const TableOf<T>& table, std::string_view) {
    const std::string full = key(name);
    params_.set(full, choice_name(table, value, full));
  }

  ParamSet take() { return std::move(params_); }

 private:
  template <class T>
  void set_number(const std::string& full, T value, Scale scale) {
    if constexpr (std::is_integral_v<T>) {
      params_.set(full, static_cast<std::int64_t>(value));
    } else {
      params_.set(full, scale.to_declared(static_cast<double>(value)));
    }
  }

  ParamSet params_;
};

}  // namespace param_binding_detail

/// The parameters `Config` declares, with the defaults taken from `defaults` (by default the
/// struct's member initialisers). Throws ParamBindingError when the binding is inconsistent.
template <class Config>
ParamSpecs specs_of(Config defaults = Config{}) {
  param_binding_detail::SpecCollector collector;
  param_binding_detail::visit_config(defaults, collector);
  return collector.take();
}

/// Sets every bound member of `config` from `params`, which was validated against
/// specs_of(config): absent optional parameters become nullopt.
template <class Config>
void fill_from(const ParamSet& params, Config& config) {
  param_binding_detail::ParamReader reader(params);
  param_binding_detail::visit_config(config, reader);
}

/// `base` (by default a value-initialised Config) with every bound member read from `params`.
template <class Config>
Config config_from(const ParamSet& params, Config base = Config{}) {
  fill_from(params, base);
  return base;
}

/// The bound members of `config` as parameter values: the inverse of config_from.
template <class Config>
ParamSet params_of(Config config) {
  param_binding_detail::ParamWriter writer;
  param_binding_detail::visit_config(config, writer);
  return writer.take();
}

}  // namespace cropnav
