// The simulation-only `truth` detector and the sim backend's render-free mode: detections land
// on the plants the renderer draws, noise and dropout are seeded, a hardware-like backend
// refuses the detector, and a whole run on the tiny field completes without rendering.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cropnav/core/config.hpp"
#include "cropnav/core/host.hpp"
#include "files.hpp"
#include "sim_rig.hpp"

using namespace cropnav;
using cropnav::test::overrides;
using cropnav::test::SimRig;

namespace {

using cropnav::test::slurp;

std::shared_ptr<Detector> truth_detector(const PluginHost& host, const Backend& backend,
                                         const std::vector<std::string>& sets = {}) {
  auto detector = host.create_detector("truth");
  detector->configure(params_from_overrides(detector->parameters(), overrides(sets), "detector"));
  REQUIRE(detector->simulation_only());
  detector->attach_simulator(backend);
  return detector;
}

std::vector<std::string> mid_row_world() {
  auto world = cropnav::test::tiny_world();
  world.push_back("start.distance_m=-1.5");  // inside the first row, plants all around
  return world;
}

}  // namespace

TEST_CASE("truth detector (sim): detections lie on the plants the renderer draws", "[sim][truth]") {
  SimRig rig("husky", mid_row_world(), 3);
  auto detector = truth_detector(rig.host, *rig.backend, {"weeds=false"});
  for (CameraId camera : {CameraId::kFront, CameraId::kBack}) {
    ImageView frame;
    REQUIRE(rig.backend->grab(camera, frame));
    Detections detections;
    detector->detect(frame, DetectOptions{}, detections);
    INFO(to_string(camera));
    REQUIRE(detections.plants.size() >= 10);
    int green = 0;
    for (const PlantDetection& d : detections.plants) {
      CHECK(d.u_px >= -0.5);
      CHECK(d.u_px < frame.width - 0.5);
      CHECK(d.v_px >= -0.5);
      CHECK(d.v_px < frame.height - 0.5);
      CHECK(d.area_px > 20.0);
      const int u = static_cast<int>(std::lround(d.u_px)),
                v = static_cast<int>(std::lround(d.v_px));
      const std::uint8_t* px =
          frame.data + static_cast<std::size_t>(v) * frame.stride_bytes + 3 * u;
      if (2 * px[1] - px[0] - px[2] > 30) ++green;
    }
    // The centre of a rosette is its green heart; a few may sit between two leaves.
    CHECK(green >= 0.9 * static_cast<double>(detections.plants.size()));
  }
}

TEST_CASE("truth detector (sim): a frame that is not the backend's gives nothing", "[sim][truth]") {
  SimRig rig("husky", mid_row_world(), 3);
  auto detector = truth_detector(rig.host, *rig.backend);
  Image foreign;
  foreign.width = 640;
  foreign.height = 480;
  foreign.pixels.assign(640 * 480 * 3, 100);
  Detections detections;
  detector->detect(foreign.view(), DetectOptions{}, detections);
  CHECK(detections.plants.empty());
}

TEST_CASE("truth detector (sim): noise and dropout are seeded", "[sim][truth]") {
  SimRig rig("husky", mid_row_world(), 3);
  ImageView frame;
  REQUIRE(rig.backend->grab(CameraId::kFront, frame));
  auto run = [&](const std::vector<std::string>& sets) {
    auto detector = truth_detector(rig.host, *rig.backend, sets);
    Detections d;
    detector->detect(frame, DetectOptions{}, d);
    std::vector<double> uv;
    for (const auto& p : d.plants) uv.insert(uv.end(), {p.u_px, p.v_px});
    return uv;
  };
  const auto clean = run({});
  const auto noisy_a = run({"position_noise_px=2", "dropout_probability=0.3", "seed=1"});
  const auto noisy_b = run({"position_noise_px=2", "dropout_probability=0.3", "seed=1"});
  const auto noisy_c = run({"position_noise_px=2", "dropout_probability=0.3", "seed=2"});
  CHECK(noisy_a == noisy_b);
  CHECK(noisy_a != noisy_c);
  CHECK(noisy_a.size() < clean.size());
  CHECK(noisy_a.size() > clean.size() / 4);
  CHECK(run({"dropout_probability=1"}).empty());
}

TEST_CASE("render-free sim: render=false gives uniform frames and the same truth", "[sim][truth]") {
  SimRig rendered("husky", mid_row_world(), 3);
  SimRig blind("husky", mid_row_world(), 3, {}, {"render=false"});
  ImageView a, b;
  REQUIRE(rendered.backend->grab(CameraId::kFront, a));
  REQUIRE(blind.backend->grab(CameraId::kFront, b));
  CHECK(b.width == a.width);
  CHECK(b.height == a.height);
  CHECK(std::all_of(b.data, b.data + static_cast<std::size_t>(b.height) * b.stride_bytes,
                    [](std::uint8_t v) { return v == 128; }));
  Detections da, db;
  truth_detector(rendered.host, *rendered.backend)->detect(a, DetectOptions{}, da);
  truth_detector(blind.host, *blind.backend)->detect(b, DetectOptions{}, db);
  REQUIRE(da.plants.size() == db.plants.size());
  for (std::size_t k = 0; k < da.plants.size(); ++k) {
    CHECK(da.plants[k].u_px == db.plants[k].u_px);
    CHECK(da.plants[k].v_px == db.plants[k].v_px);
  }
}

TEST_CASE("truth detector (sim): refused on a backend that is not a simulator", "[sim][truth]") {
  namespace fs = std::filesystem;
  const fs::path tmp = fs::temp_directory_path() / "cropnav-truth-on-hardware.yaml";
  {
    std::ofstream out(tmp);
    out << "backend: {plugin: fixture}\nrobot: {plugin: fixture}\ncontroller: {plugin: fixture}\n"
           "detector: {plugin: truth}\n";
  }
  const PluginHost host({CROPNAV_PLUGIN_DIR, CROPNAV_TEST_PLUGIN_DIR});
  try {
    load_scenario(tmp.string(), {}, host);
    FAIL("the truth detector was accepted on the fixture backend");
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    INFO(what);
    CHECK(what.find("detector.plugin") != std::string::npos);
    CHECK(what.find("simulation-only") != std::string::npos);
    CHECK(what.find("'fixture' is not a simulator") != std::string::npos);
  }
  fs::remove(tmp);
}

TEST_CASE("render-free sim: cropnav run completes the tiny field with the truth detector",
          "[sim][truth][integration]") {
  namespace fs = std::filesystem;
  const fs::path out = fs::path(CROPNAV_BINARY_DIR) / "tests" / "out-run-tiny-truth";
  fs::remove_all(out);
  const std::string command = std::string("CROPNAV_PLUGIN_PATH=") + CROPNAV_PLUGIN_DIR + " " +
                              CROPNAV_BIN + " run " + CROPNAV_SOURCE_DIR +
                              "/worlds/tiny.yaml --set detector.plugin=truth"
                              " --set backend.params.render=false --no-pictures --quiet --out " +
                              out.string() + " > " + out.string() + ".log 2>&1";
  const int status = std::system(command.c_str());
  INFO(slurp(out.string() + ".log"));
  const std::string metrics = slurp(out / "metrics.json");
  INFO(metrics);
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  CHECK(metrics.find("\"completed\": true") != std::string::npos);
  CHECK(metrics.find("\"rows_visited\": 3") != std::string::npos);
}
