// Whole-run benchmark and per-stage tick timings of the simulator pipeline.
//
// BM_WholeRun: `cropnav run` on the default scenario (paper field, Husky, exg, ibvs, 640x480
// cameras at 20 Hz) as a separate process, reporting simulated seconds per wall second from
// its metrics.json; arg 1 runs the render-free mode (truth detector, backend.params.render
// false) instead.
// Both report sim seconds per second of the child's CPU too (user + sys from getrusage), which a
// loaded machine disturbs far less than the wall clock.
// BM_RenderFreeRun: the same render-free run in this process (load_scenario + run_field, no
// observers): sim seconds per wall and per CPU second of the loop, for the default field and,
// limited to 40 s simulated, for 4, 32 and 200 rows.
// BM_RenderFreeTick: one render-free tick of the sim backend and the truth detector (step,
// then grab, true_view and detect of the front camera) on 4, 32 and 200 rows: must not grow.
// BM_TickStages: one control tick taken apart: physics (12 steps at 240 Hz), render (GL calls
// and rasterising; shadow_pass_ms: the GL calls of the sun's depth pass, part of it), readback
// (glReadPixels and RGBA -> RGB), image noise (sigma 5), exg detect.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <time.h>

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
#include "cropnav/core/run_loop.hpp"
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

// User + system CPU of the finished child processes so far.
double children_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

std::vector<Override> sets(const std::vector<std::string>& text) {
  std::vector<Override> out;
  for (const auto& t : text) out.push_back(parse_override(t));
  return out;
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
  const double cpu0_s = children_cpu_s();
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
  // The whole process (start-up, evaluation and outputs too), so below the loop's own rate.
  state.counters["sim_s_per_process_cpu_s"] = sim_s / (children_cpu_s() - cpu0_s);
  state.counters["sim_s"] = sim_s / static_cast<double>(state.iterations());
}
BENCHMARK(BM_WholeRun)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("render_free")
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

// The render-free run in-process: rows 0 is the default field to its end, otherwise that many
// rows for 40 s simulated. Counters per second of the loop (run_field: start, ticks and the
// evaluation; wall from its own clock, CPU of this process).
void BM_RenderFreeRun(benchmark::State& state) {
  const PluginHost host(std::vector<std::string>{CROPNAV_PLUGIN_DIR});
  std::vector<std::string> text = {"detector.plugin=truth", "backend.params.render=false"};
  if (state.range(0) > 0) {
    text.push_back("world.field.rows=" + std::to_string(state.range(0)));
    text.push_back("run.max_sim_time_s=40");
  }
  const Scenario sc = load_scenario(
      std::string(CROPNAV_SOURCE_DIR) + "/worlds/paper_test_field.yaml", sets(text), host);
  double sim_s = 0.0, wall_s = 0.0, cpu_s = 0.0;
  long ticks = 0;
  for (auto _ : state) {
    const double cpu0_s = process_cpu_s();
    const RunResult result = run_field(sc, {}, RunControl{});
    cpu_s += process_cpu_s() - cpu0_s;
    sim_s += result.metrics.sim_time_s;
    wall_s += result.wall_time_s;
    ticks += result.counters.ticks;
    if (result.stop.code != StopCode::kFieldDone && result.stop.code != StopCode::kTimeLimit) {
      state.SkipWithError(("run stopped: " + result.stop.message).c_str());
      return;
    }
  }
  state.counters["sim_s_per_wall_s"] = sim_s / wall_s;
  state.counters["sim_s_per_cpu_s"] = sim_s / cpu_s;
  state.counters["cpu_ms_per_tick"] = 1e3 * cpu_s / static_cast<double>(std::max(1L, ticks));
  state.counters["sim_s"] = sim_s / static_cast<double>(state.iterations());
}
BENCHMARK(BM_RenderFreeRun)
    ->Arg(0)
    ->Arg(4)
    ->Arg(32)
    ->Arg(200)
    ->ArgName("rows")
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// One render-free tick on a field of state.range(0) rows: the backend's step (physics) and the
// front camera's grab + truth detection (true_view's cell lookup and the projection).
void BM_RenderFreeTick(benchmark::State& state) {
  const PluginHost host(std::vector<std::string>{CROPNAV_PLUGIN_DIR});
  auto robot = host.create_robot("husky");
  robot->configure(defaults_of(robot->parameters()));
  auto backend = host.create_backend("sim");
  backend->configure(
      params_from_overrides(backend->parameters(), sets({"render=false"}), "backend.params"));
  auto detector = host.create_detector("truth");
  detector->configure(defaults_of(detector->parameters()));
  detector->attach_simulator(*backend);
  const ParamSet world = params_from_overrides(
      backend->world_parameters(), sets({"field.rows=" + std::to_string(state.range(0))}), "world");
  backend->start(*robot, world, 1);
  Detections detections;
  double step_s = 0.0, view_s = 0.0, seen = 0.0;
  long ticks = 0;
  for (auto _ : state) {
    if (backend->now_s() > 30.0) {  // 15 m along row 0: start over (outside the timing)
      state.PauseTiming();
      backend->start(*robot, world, 1);
      state.ResumeTiming();
    }
    auto t0 = Clock::now();
    backend->command(VelocityCommand{0.5, 0.0});
    if (!backend->step(0.05)) state.SkipWithError(backend->why().c_str());
    step_s += since(t0);
    t0 = Clock::now();
    ImageView front;
    if (!backend->grab(CameraId::kFront, front)) state.SkipWithError("no frame");
    detector->detect(front, DetectOptions{}, detections);
    view_s += since(t0);
    seen += static_cast<double>(detections.plants.size());
    ++ticks;
  }
  const double per_tick = 1.0 / static_cast<double>(std::max(1L, ticks));
  state.counters["step_ms"] = 1e3 * step_s * per_tick;
  state.counters["view_ms"] = 1e3 * view_s * per_tick;
  state.counters["plants_seen"] = seen * per_tick;
  state.counters["plants"] = static_cast<double>(backend->ground_truth()->plants.size());
  state.counters["realtime_factor"] =
      benchmark::Counter(0.05 * static_cast<double>(ticks), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderFreeTick)
    ->Arg(4)
    ->Arg(32)
    ->Arg(200)
    ->ArgName("rows")
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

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
