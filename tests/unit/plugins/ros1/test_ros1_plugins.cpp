// The ros1 and bag backend plugins load through the host and declare their parameters;
// configure() refuses bad values before anything touches ROS.
#include <algorithm>
#include <catch2/catch.hpp>

#include "cropnav/core/host.hpp"

using namespace cropnav;

namespace {
const ParamSpec* find(const ParamSpecs& specs, const std::string& name) {
  const auto it =
      std::find_if(specs.begin(), specs.end(), [&](const ParamSpec& s) { return s.name == name; });
  return it == specs.end() ? nullptr : &*it;
}
}  // namespace

TEST_CASE("the ros1 backend declares its topics and safety timeouts", "[ros1]") {
  const PluginHost host({CROPNAV_PLUGIN_DIR});
  const auto backend = host.create_backend("ros1");
  const ParamSpecs specs = backend->parameters();
  const ParamSpec* timeout = find(specs, "image_timeout_s");
  REQUIRE(timeout != nullptr);
  CHECK(std::get<double>(*timeout->default_value) == 0.25);
  for (const char* name : {"front_topic", "back_topic", "cmd_vel_topic", "estop_topic",
                           "front_camera_info_topic", "startup_timeout_s", "master_timeout_s"}) {
    CHECK(find(specs, name) != nullptr);
  }
  CHECK(std::get<std::string>(*find(specs, "front_topic")->default_value) == "/front/image_raw");
  CHECK(std::get<std::string>(*find(specs, "cmd_vel_topic")->default_value) == "/cmd_vel");

  ParamSet params = defaults_of(specs);
  backend->configure(params);  // defaults are valid and need no master
  params.set("front_topic", std::string(""));
  CHECK_THROWS_WITH(backend->configure(params), Catch::Contains("topics must not be empty"));
  params = defaults_of(specs);
  params.set("node_name", std::string("a/b"));
  CHECK_THROWS_WITH(backend->configure(params), Catch::Contains("node_name 'a/b'"));
}

TEST_CASE("the bag backend needs a file", "[ros1]") {
  const PluginHost host({CROPNAV_PLUGIN_DIR});
  const auto backend = host.create_backend("bag");
  ParamSet params = defaults_of(backend->parameters());
  CHECK_THROWS_WITH(backend->configure(params), Catch::Contains("file"));
}
