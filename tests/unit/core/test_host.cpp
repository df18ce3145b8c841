// The plugin host against real shared libraries: good fixtures and deliberately broken ones
// (tests/plugins).
#include <dlfcn.h>

#include <catch2/catch.hpp>
#include <string>

#include "cropnav/core/host.hpp"

using namespace cropnav;

namespace {
PluginHost test_host() { return PluginHost({CROPNAV_TEST_PLUGIN_DIR}); }
std::string lib(const std::string& kind, const std::string& name) {
  return std::string(CROPNAV_TEST_PLUGIN_DIR) + "/libcropnav_" + kind + "_" + name + ".so";
}
}  // namespace

TEST_CASE("a good plugin of each kind loads, configures and answers", "[host]") {
  const PluginHost host = test_host();

  auto detector = host.create_detector("fixture");
  ParamSet dp = defaults_of(detector->parameters());
  dp.set("threshold", 50.0);
  detector->configure(dp);
  Image image;
  image.width = 5;
  image.height = 3;
  image.format = PixelFormat::kGray8;
  image.pixels.assign(15, 10);
  image.pixels[2 * 5 + 4] = 200;
  Detections out;
  detector->detect(image.view(), {}, out);
  REQUIRE(out.plants.size() == 1);
  CHECK(out.plants[0].u_px == 4.0);
  CHECK(out.plants[0].v_px == 2.0);

  auto controller = host.create_controller("fixture");
  ParamSet cp = defaults_of(controller->parameters());
  cp.set("gain", 2.0);
  controller->configure(cp);
  ControlInput input;
  input.feature.x = 0.1;
  input.v_ref_mps = 0.4;
  const ControlOutput control = controller->compute(input);
  CHECK(control.valid);
  const VelocityCommand& command = control.command;
  CHECK(command.v_mps == 0.4);
  CHECK(command.omega_radps == Approx(-0.2));

  auto robot = host.create_robot("fixture");
  robot->configure(defaults_of(robot->parameters()));
  const WheelCommand wheels = robot->mix({1.0, 0.0});
  CHECK(wheels.left_radps == Approx(10.0));
  CHECK(wheels.right_radps == Approx(10.0));

  auto backend = host.create_backend("fixture");
  backend->configure(defaults_of(backend->parameters()));
  backend->start(*robot, defaults_of(backend->world_parameters()), 1);
  REQUIRE(backend->step(0.05));
  ImageView frame;
  REQUIRE(backend->grab(CameraId::kFront, frame));
  CHECK(frame.width == 8);
  CHECK(frame.stamp_s == Approx(0.05));
}

TEST_CASE("plugin objects keep their library loaded after the host is gone", "[host]") {
  std::shared_ptr<Controller> controller;
  {
    const PluginHost host = test_host();
    controller = host.create_controller("fixture");
  }
  // The library is still mapped (RTLD_NOLOAD only finds loaded libraries)...
  void* handle = dlopen(lib("controller", "fixture").c_str(), RTLD_NOW | RTLD_NOLOAD);
  CHECK(handle != nullptr);
  if (handle) dlclose(handle);
  // ...and calling through the vtable works.
  controller->configure(defaults_of(controller->parameters()));
  ControlInput input;
  input.feature.x = -0.5;
  CHECK(controller->compute(input).command.omega_radps == Approx(0.5));
}

TEST_CASE("broken plugins are refused with the path, the expected and the found value", "[host]") {
  const PluginHost host = test_host();
  SECTION("wrong ABI version") {
    CHECK_THROWS_WITH(
        host.create_detector("wrong_abi"),
        Catch::Contains(lib("detector", "wrong_abi")) &&
            Catch::Contains("ABI version mismatch: expected " + std::to_string(kAbiVersion) +
                            ", found " + std::to_string(kAbiVersion + 41)));
  }
  SECTION("wrong build fingerprint") {
    CHECK_THROWS_WITH(host.create_detector("bad_fingerprint"),
                      Catch::Contains(lib("detector", "bad_fingerprint")) &&
                          Catch::Contains("fingerprint mismatch") &&
                          Catch::Contains(host_fingerprint()) && Catch::Contains("msvc-19"));
  }
  SECTION("missing factory") {
    CHECK_THROWS_WITH(host.create_detector("missing_factory"),
                      Catch::Contains(lib("detector", "missing_factory")) &&
                          Catch::Contains("missing factory") &&
                          Catch::Contains("cropnav_create_detector"));
  }
  SECTION("wrong kind") {
    CHECK_THROWS_WITH(host.create_detector("wrong_kind"),
                      Catch::Contains(lib("detector", "wrong_kind")) &&
                          Catch::Contains("expected detector, found controller"));
  }
  SECTION("not a plugin at all") {
    CHECK_THROWS_WITH(
        host.create_detector("not_a_plugin"),
        Catch::Contains(lib("detector", "not_a_plugin")) && Catch::Contains("cropnav_plugin_info"));
  }
  SECTION("unknown name lists what exists") {
    CHECK_THROWS_WITH(host.create_detector("nope"),
                      Catch::Contains("unknown detector plugin 'nope'") &&
                          Catch::Contains("available: ") && Catch::Contains("fixture"));
  }
  SECTION("explicit library path that does not exist") {
    CHECK_THROWS_WITH(host.create_detector("exg", "/nonexistent/libx.so"),
                      Catch::Contains("/nonexistent/libx.so") && Catch::Contains("no such file"));
  }
  SECTION("an explicit library whose name differs") {
    CHECK_THROWS_WITH(host.create_detector("exg", lib("detector", "fixture")),
                      Catch::Contains("wrong name: expected 'exg', found 'fixture'"));
  }
  SECTION("a configure that throws surfaces as an exception, not a crash") {
    auto detector = host.create_detector("configure_throws");
    CHECK_THROWS_WITH(detector->configure(defaults_of(detector->parameters())),
                      Catch::Contains("can not be used"));
  }
}

TEST_CASE("discover lists good libraries and explains refused ones", "[host]") {
  const PluginHost host = test_host();
  const auto listings = host.discover();
  int good = 0, refused = 0;
  for (const auto& l : listings) {
    if (l.error.empty()) {
      ++good;
      CHECK(l.name == (l.name == "configure_throws" ? "configure_throws" : "fixture"));
    } else {
      ++refused;
      CHECK_THAT(l.error, Catch::Contains(l.path));
    }
  }
  CHECK(good == 5);     // four fixtures + configure_throws (it loads; it fails later)
  CHECK(refused == 5);  // wrong_abi, bad_fingerprint, missing_factory, wrong_kind, not_a_plugin
}

TEST_CASE("CROPNAV_PLUGIN_PATH comes first in the default search order", "[host]") {
  setenv("CROPNAV_PLUGIN_PATH", "/first/dir:/second/dir", 1);
  const auto dirs = PluginHost::default_search_dirs();
  unsetenv("CROPNAV_PLUGIN_PATH");
  REQUIRE(dirs.size() >= 4);
  CHECK(dirs[0] == "/first/dir");
  CHECK(dirs[1] == "/second/dir");
  CHECK(dirs[2] == std::string(CROPNAV_BINARY_DIR) + "/lib/cropnav");  // the build tree
}
