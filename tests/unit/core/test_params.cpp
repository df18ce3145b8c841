#include <catch2/catch.hpp>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "cropnav/core/config.hpp"
#include "cropnav/core/navigation.hpp"
#include "cropnav/core/param_binding.hpp"
#include "cropnav/core/params.hpp"
#include "cropnav/core/run_config.hpp"

using namespace cropnav;

TEST_CASE("defaults_of fills declared defaults and leaves optional parameters unset", "[params]") {
  const ParamSpecs specs = {ParamSpec::Double("a_m", 1.5, "m", 0.0, 2.0, ""),
                            ParamSpec::Int("n", 3, 0, 10, ""), ParamSpec::Bool("flag", true, ""),
                            ParamSpec::Choice("mode", "x", {"x", "y"}, ""),
                            ParamSpec::OptionalDouble("opt", "", {}, {}, "")};
  const ParamSet set = defaults_of(specs);
  CHECK(set.get_double("a_m") == 1.5);
  CHECK(set.get_int("n") == 3);
  CHECK(set.get_double("n") == 3.0);  // ints widen to doubles
  CHECK(set.get_bool("flag"));
  CHECK(set.get_string("mode") == "x");
  CHECK_FALSE(set.has("opt"));
  CHECK_FALSE(set.get_optional_double("opt").has_value());
  CHECK_THROWS_WITH(set.get_bool("a_m"), Catch::Contains("a_m"));
  CHECK_THROWS_WITH(set.get_double("nope"), Catch::Contains("nope"));
}

TEST_CASE("params_from_overrides validates names, types and ranges", "[params]") {
  const ParamSpecs specs = {ParamSpec::Double("threshold", 10, "", 0.0, 255.0, ""),
                            ParamSpec::Int("k", 1, 1, 9, ""),
                            ParamSpec::Double("group.x_m", 0.0, "m", {}, {}, "")};
  const ParamSet ok = params_from_overrides(
      specs, {parse_override("threshold=12.5"), parse_override("group.x_m=-3")}, "test");
  CHECK(ok.get_double("threshold") == 12.5);
  CHECK(ok.get_double("group.x_m") == -3.0);
  CHECK(ok.get_int("k") == 1);
  CHECK_THROWS_WITH(
      params_from_overrides(specs, {parse_override("thresh=1")}, "test"),
      Catch::Contains("thresh") && Catch::Contains("allowed keys: threshold, k, group"));
  CHECK_THROWS_WITH(params_from_overrides(specs, {parse_override("k=2.5")}, "test"),
                    Catch::Contains("expected an int"));
  CHECK_THROWS_WITH(params_from_overrides(specs, {parse_override("k=10")}, "test"),
                    Catch::Contains("out of range"));
  CHECK_THROWS_AS(parse_override("novalue"), ConfigError);
  CHECK_THROWS_AS(parse_override("=3"), ConfigError);
}

TEST_CASE("parameter values print back as reloadable YAML scalars", "[params]") {
  CHECK(to_string(ParamValue(2.0)) == "2.0");
  CHECK(to_string(ParamValue(0.25)) == "0.25");
  CHECK(to_string(ParamValue(std::int64_t{-4})) == "-4");
  CHECK(to_string(ParamValue(true)) == "true");
}

namespace {

enum class Mode { kFast, kSlow, kStop };

struct Camera {
  double z_m = 1.0;
  std::optional<int> width_px;
  template <class V>
  void visit(V& v) {
    v.field("z_m", z_m, Unit{"m"}, Range{0.05, 5.0}, "height");
    v.field("width_px", width_px, Unit{"px"}, Range{16, 8192}, "image width");
  }
};

struct Bound {
  double gain_per_s = 2.5;
  int frames = 3;
  std::int64_t seed = -1;
  bool verbose = true;
  std::string topic = "/cmd_vel";
  Mode mode = Mode::kSlow;
  double side = -1.0;
  std::optional<double> tilt_rad;
  Camera camera;

  template <class V>
  void visit(V& v) {
    v.field("gain_per_s", gain_per_s, Unit{"1/s"}, Range{0.0, 10.0}, "the gain");
    v.field("frames", frames, Unit{}, Range{1, 100}, "frames to wait");
    v.field("seed", seed, Unit{}, Range{-1, {}}, "seed; -1: derived");
    v.field("verbose", verbose, "talk");
    v.field("topic", topic, "output topic");
    v.choice("mode", mode, {{"fast", Mode::kFast}, {"slow", Mode::kSlow}, {"stop", Mode::kStop}},
             "how fast");
    v.choice("side", side, {{"left", 1.0}, {"right", -1.0}}, "side");
    v.field("tilt_deg", tilt_rad, Unit{"deg"}, Range{1.0, 90.0}, "tilt", kDegreesAsRadians);
    v.group("camera", camera);
  }
  bool operator==(const Bound&) const = default;
};
bool operator==(const Camera& a, const Camera& b) {
  return a.z_m == b.z_m && a.width_px == b.width_px;
}

const ParamSpec& spec_named(const ParamSpecs& specs, const std::string& name) {
  for (const auto& spec : specs) {
    if (spec.name == name) return spec;
  }
  throw std::out_of_range("no spec " + name);
}

}  // namespace

TEST_CASE("specs derived from a struct carry its initialisers, units, ranges and docs",
          "[params][binding]") {
  const ParamSpecs specs = specs_of(Bound{});
  std::vector<std::string> names;
  for (const auto& spec : specs) names.push_back(spec.name);
  CHECK(names == std::vector<std::string>{"gain_per_s", "frames", "seed", "verbose", "topic",
                                          "mode", "side", "tilt_deg", "camera.z_m",
                                          "camera.width_px"});
  const ParamSpec& gain = spec_named(specs, "gain_per_s");
  CHECK(gain.type == ParamType::kDouble);
  CHECK(std::get<double>(*gain.default_value) == 2.5);
  CHECK(gain.unit == "1/s");
  CHECK(gain.min == 0.0);
  CHECK(gain.max == 10.0);
  CHECK(gain.doc == "the gain");
  const ParamSpec& frames = spec_named(specs, "frames");
  CHECK(frames.type == ParamType::kInt);
  CHECK(std::get<std::int64_t>(*frames.default_value) == 3);
  const ParamSpec& seed = spec_named(specs, "seed");
  CHECK(seed.min == -1.0);
  CHECK_FALSE(seed.max.has_value());
  CHECK(std::get<bool>(*spec_named(specs, "verbose").default_value));
  CHECK(std::get<std::string>(*spec_named(specs, "topic").default_value) == "/cmd_vel");
  const ParamSpec& mode = spec_named(specs, "mode");
  CHECK(mode.type == ParamType::kString);
  CHECK(std::get<std::string>(*mode.default_value) == "slow");
  CHECK(mode.choices == std::vector<std::string>{"fast", "slow", "stop"});
  CHECK(std::get<std::string>(*spec_named(specs, "side").default_value) == "right");
  const ParamSpec& tilt = spec_named(specs, "tilt_deg");
  CHECK_FALSE(tilt.default_value.has_value());  // nullopt initialiser: optional parameter
  CHECK(tilt.unit == "deg");
  CHECK(std::get<double>(*spec_named(specs, "camera.z_m").default_value) == 1.0);
  CHECK(spec_named(specs, "camera.width_px").type == ParamType::kInt);

  // Another instance supplies other defaults (a robot's table), the binding stays the same.
  Bound table;
  table.gain_per_s = 4.0;
  table.tilt_rad = 60.0 * M_PI / 180.0;
  const ParamSpecs from_table = specs_of(table);
  CHECK(std::get<double>(*spec_named(from_table, "gain_per_s").default_value) == 4.0);
  CHECK(std::get<double>(*spec_named(from_table, "tilt_deg").default_value) ==
        Approx(60.0).epsilon(1e-15));
}

TEST_CASE("a struct filled from its parameters round-trips", "[params][binding]") {
  const Bound defaults = config_from<Bound>(defaults_of(specs_of(Bound{})));
  CHECK(defaults == Bound{});

  Bound changed;
  changed.gain_per_s = 7.25;
  changed.frames = 42;
  changed.seed = 123456789012;
  changed.verbose = false;
  changed.topic = "/robot/cmd_vel";
  changed.mode = Mode::kStop;
  changed.side = 1.0;
  changed.tilt_rad = 0.5;
  changed.camera.width_px = 320;
  const ParamSet params = params_of(changed);
  CHECK(params.get_string("mode") == "stop");
  CHECK(params.get_string("side") == "left");
  CHECK(params.get_int("camera.width_px") == 320);
  CHECK(params.get_double("tilt_deg") == Approx(0.5 * 180.0 / M_PI));
  const Bound back = config_from<Bound>(params);
  CHECK(back.tilt_rad.has_value());
  CHECK(*back.tilt_rad == Approx(0.5).epsilon(1e-15));
  Bound expected = changed;
  expected.tilt_rad = back.tilt_rad;  // degrees and back may differ in the last bit
  CHECK(back == expected);

  // Degrees become radians exactly as deg * M_PI / 180.0.
  ParamSet tilt = params_of(Bound{});
  tilt.set("tilt_deg", 75.0);
  CHECK(*config_from<Bound>(tilt).tilt_rad == 75.0 * M_PI / 180.0);

  // Validation and binding together: an override of a bound struct's parameter.
  const ParamSet overridden =
      params_from_overrides(specs_of(Bound{}), {parse_override("camera.z_m=2.5")}, "test");
  CHECK(config_from<Bound>(overridden).camera.z_m == 2.5);
  CHECK_FALSE(config_from<Bound>(overridden).camera.width_px.has_value());
}

TEST_CASE("an unknown choice is an error, not a fallback", "[params][binding]") {
  ParamSet params = params_of(Bound{});
  params.set("mode", std::string("fastest"));
  CHECK_THROWS_AS(config_from<Bound>(params), std::invalid_argument);
  CHECK_THROWS_WITH(config_from<Bound>(params), Catch::Contains("mode") &&
                                                    Catch::Contains("fastest") &&
                                                    Catch::Contains("fast, slow, stop"));
  // Validation against the derived specs already refuses it, naming the choices.
  CHECK_THROWS_WITH(
      params_from_overrides(specs_of(Bound{}), {parse_override("mode=fastest")}, "test"),
      Catch::Contains("one of: fast, slow, stop"));
  // A parameter the struct binds but the set lacks.
  CHECK_THROWS_WITH(config_from<Bound>(ParamSet{}), Catch::Contains("gain_per_s"));
}

namespace {

// Its table forgets kStop.
struct Incomplete {
  Mode mode = Mode::kFast;
  template <class V>
  void visit(V& v) {
    v.choice("mode", mode, {{"fast", Mode::kFast}, {"slow", Mode::kSlow}}, "");
  }
};

struct Repeated {
  Mode mode = Mode::kFast;
  template <class V>
  void visit(V& v) {
    v.choice("mode", mode, {{"fast", Mode::kFast}, {"quick", Mode::kFast}}, "");
  }
};

struct Twice {
  double a = 1.0, b = 2.0;
  template <class V>
  void visit(V& v) {
    v.field("a", a, Unit{}, Range{}, "");
    v.field("a", b, Unit{}, Range{}, "");
  }
};

struct OutOfRange {
  double a_m = 5.0;
  template <class V>
  void visit(V& v) {
    v.field("a_m", a_m, Unit{"m"}, Range{0.0, 1.0}, "");
  }
};

}  // namespace

TEST_CASE("an inconsistent binding is caught", "[params][binding]") {
  // A table missing a value: found when that value is the default ...
  Incomplete stop_default;
  stop_default.mode = Mode::kStop;
  CHECK_THROWS_AS(specs_of(stop_default), ParamBindingError);
  CHECK_THROWS_WITH(specs_of(stop_default),
                    Catch::Contains("mode") && Catch::Contains("missing from its choice table"));
  // ... and when a struct holding it is written back (e.g. into a saved configuration).
  CHECK_NOTHROW(specs_of(Incomplete{}));
  CHECK_THROWS_AS(params_of(stop_default), ParamBindingError);
  CHECK_THROWS_AS(specs_of(Repeated{}), ParamBindingError);
  CHECK_THROWS_WITH(specs_of(Twice{}), Catch::Contains("'a' is declared twice"));
  CHECK_THROWS_WITH(specs_of(OutOfRange{}), Catch::Contains("a_m") && Catch::Contains("range"));
}

TEST_CASE("the core's sections are declared by their structs", "[params][binding]") {
  const NavigationConfig nav = NavigationConfig::from_params(defaults_of(navigation_parameters()));
  CHECK(nav.row_spacing_m == NavigationConfig{}.row_spacing_m);
  CHECK(nav.exit_steering == NavigationConfig::ExitSteering::kHeading);
  CHECK_FALSE(nav.tilt_rad.has_value());
  const ParamSet set = params_from_overrides(
      navigation_parameters(),
      {parse_override("exit_steering=straight"), parse_override("next_row_side=right"),
       parse_override("row_spacing=estimate"), parse_override("blind_steering=straight"),
       parse_override("camera_tilt_deg=60")},
      "navigation");
  const NavigationConfig changed = NavigationConfig::from_params(set);
  CHECK(changed.exit_steering == NavigationConfig::ExitSteering::kStraight);
  CHECK(changed.next_row_side == -1.0);
  CHECK(changed.estimate_row_spacing);
  CHECK_FALSE(changed.steer_blind_to_window);
  CHECK(*changed.tilt_rad == 60.0 * M_PI / 180.0);

  const RunConfig run = RunConfig::from_params(
      params_from_overrides(run_parameters(), {parse_override("seed=4294967295")}, "run"));
  CHECK(run.seed == 4294967295);
  CHECK(run.control_rate_hz == RunConfig{}.control_rate_hz);
}
