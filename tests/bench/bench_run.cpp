// Whole-run benchmark and per-stage tick timings of the simulator pipeline.
//
// BM_WholeRun: `cropnav run` on the default scenario (paper field, Husky, exg, ibvs, 640x480
// cameras at 20 Hz) as a separate process, reporting simulated seconds per wall second from
// its metrics.json; arg 1 runs the render-free mode (truth detector, backend.params.render
// false) instead.
// BM_TickStages: one control tick taken apart: physics (12 steps at 240 Hz), render (GL calls
// and rasterising; shadow_pass_ms: the GL calls of the sun's depth pass, part of it), readback
// (glReadPixels and RGBA -> RGB), image noise (sigma 5), exg detect.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "cropnav/core/config.hpp"
#include "cropnav/core/host.hpp"
#include "cropnav/simulator/field.hpp"
#include "cropnav/simulator/image_noise.hpp"
#include "cropnav/simulator/physics.hpp"
#include "cropnav/simulator/renderer.hpp"
#include "cropnav/simulator/terrain.hpp"

using namespace cropnav;

namespace {

// The number after "key": in a flat JSON file, or NaN.
double json_number(const std::string& text, const std::string& key) {
  const auto at = text.find("\"" + key + "\":");
  if (at == std::string::npos) return std::nan("");
  return std::strtod(text.c_str() + at + key.size() + 3, nullptr);
}

void BM_WholeRun(benchmark::State& state) {
  namespace fs = std::filesystem;
  const bool render_free = state.range(0) != 0;
  const fs::path out = fs::temp_directory_path() /
                       (render_free ? "cropnav-bench-run-truth" : "cropnav-bench-run-default");
  std::string command = std::string(CROPNAV_BIN) + " run " + CROPNAV_SOURCE_DIR +
                        "/worlds/paper_test_field.yaml --quiet --no-pictures --out " + out.string();
  if (render_free) command += " --set detector.plugin=truth --set backend.params.render=false";
  command += " > " + out.string() + ".log 2>&1";
  double sim_s = 0.0, wall_s = 0.0;
  for (auto _ : state) {
    fs::remove_all(out);
    if (std::system(command.c_str()) != 0) {
      state.SkipWithError(("cropnav run failed; see " + out.string() + ".log").c_str());
      return;
    }
    std::ifstream in(out / "metrics.json");
    std::stringstream text;
    text << in.rdbuf();
    sim_s += json_number(text.str(), "sim_time_s");
    wall_s += json_number(text.str(), "wall_time_s");
  }
  state.counters["sim_s_per_wall_s"] = sim_s / wall_s;
  state.counters["sim_s"] = sim_s / static_cast<double>(state.iterations());
}
BENCHMARK(BM_WholeRun)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("render_free")
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void BM_TickStages(benchmark::State& state) {
  PluginHost host(std::vector<std::string>{CROPNAV_PLUGIN_DIR});
  auto robot = host.create_robot("husky");
  robot->configure(defaults_of(robot->parameters()));
  auto detector = host.create_detector("exg");
  detector->configure(defaults_of(detector->parameters()));
  const RobotDescription description = robot->describe();

  sim::FieldConfig config;  // the paper's test field
  const sim::Field field = sim::generate_field(config, 0);
  const sim::Terrain terrain = sim::generate_terrain(sim::TerrainConfig{}, field, 0);
  static std::unique_ptr<sim::EglContext> context = std::make_unique<sim::EglContext>("auto");
  sim::Renderer renderer(*context, field, terrain, sim::RenderOptions{});
  const sim::ImageNoise noise(5.0);
  sim::Rng rng(1);
  Pose2 start;
  start.x_m = -0.5;
  start.y_m = field.rows[0].y_m.front();
  auto physics = std::make_unique<sim::PhysicsWorld>(terrain, field, description, start,
                                                     sim::PhysicsOptions{});
  const WheelCommand wheels = robot->mix(VelocityCommand{0.5, 0.0});
  Image image;
  Detections detections;
  double physics_s = 0, render_s = 0, shadow_s = 0, readback_s = 0, noise_s = 0, detect_s = 0;
  int ticks = 0;
  for (auto _ : state) {
    if (physics->robot_pose().x_m > config.row_length_m - 1.0) {
      state.PauseTiming();
      physics = std::make_unique<sim::PhysicsWorld>(terrain, field, description, start,
                                                    sim::PhysicsOptions{});
      state.ResumeTiming();
    }
    auto t0 = Clock::now();
    physics->set_wheel_speeds(wheels);
    for (int k = 0; k < 12; ++k) physics->step();
    physics_s += since(t0);
    double T[16];
    physics->robot_transform(T);
    renderer.render_camera(description.front_camera, T, 1.0, image);
    const sim::RenderStats& s = renderer.last_stats();
    render_s += s.submit_s + s.raster_s;
    shadow_s += s.shadow_s;
    readback_s += s.readback_s + s.convert_s;
    t0 = Clock::now();
    noise.apply(image, rng);
    noise_s += since(t0);
    t0 = Clock::now();
    detector->detect(image.view(), DetectOptions{}, detections);
    detect_s += since(t0);
    benchmark::DoNotOptimize(detections.plants.data());
    ++ticks;
  }
  const double ms = 1e3 / std::max(1, ticks);
  state.counters["physics_ms"] = physics_s * ms;
  state.counters["render_ms"] = render_s * ms;
  state.counters["shadow_pass_ms"] = shadow_s * ms;
  state.counters["readback_ms"] = readback_s * ms;
  state.counters["noise_ms"] = noise_s * ms;
  state.counters["detect_ms"] = detect_s * ms;
  state.SetLabel(context->description());
}
// CPU: the whole process's (llvmpipe's raster threads included).
BENCHMARK(BM_TickStages)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
