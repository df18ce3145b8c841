#include <catch2/catch.hpp>

#include "cropnav/core/config.hpp"
#include "cropnav/core/params.hpp"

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
