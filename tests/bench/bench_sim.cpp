// Simulator benchmarks: real-time factor of driving along a row with both cameras rendered
// at 20 Hz (640x480), with and without cast shadows, and the render time of one frame for a
// 4-, 32- and 200-row field (which must not grow with the field, thanks to frustum culling),
// with shadows and soil features on and off.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "cropnav/core/config.hpp"
#include "cropnav/core/host.hpp"
#include "cropnav/simulator/field.hpp"
#include "cropnav/simulator/renderer.hpp"
#include "cropnav/simulator/terrain.hpp"

using namespace cropnav;

namespace {

std::vector<Override> sets(const std::vector<std::string>& text) {
  std::vector<Override> out;
  for (const auto& t : text) out.push_back(parse_override(t));
  return out;
}

// One 50 ms control tick: physics, then the front and the back camera.
void BM_SimDriveRowBothCameras(benchmark::State& state) {
  PluginHost host(std::vector<std::string>{CROPNAV_PLUGIN_DIR});
  auto robot = host.create_robot("husky");
  robot->configure(defaults_of(robot->parameters()));
  auto backend = host.create_backend("sim");
  backend->configure(defaults_of(backend->parameters()));
  const bool rough = state.range(0) != 0;
  const bool shadows = state.range(1) != 0;
  const ParamSet world =
      params_from_overrides(backend->world_parameters(),
                            sets({"field.rows=8", "field.row_length_m=20",
                                  std::string("terrain.amplitude_m=") + (rough ? "0.03" : "0"),
                                  std::string("light.shadows=") + (shadows ? "true" : "false")}),
                            "world");
  backend->start(*robot, world, 1);
  const double dt_s = 0.05;
  double sim_s = 0.0;
  for (auto _ : state) {
    if (backend->now_s() > 30.0) {  // 15 m driven: start over (outside the timing)
      state.PauseTiming();
      backend->start(*robot, world, 1);
      state.ResumeTiming();
    }
    backend->command(VelocityCommand{0.5, 0.0});
    if (!backend->step(dt_s)) state.SkipWithError(backend->why().c_str());
    ImageView front, back;
    backend->grab(CameraId::kFront, front);
    backend->grab(CameraId::kBack, back);
    benchmark::DoNotOptimize(front.data[front.width * 3 * (front.height / 2)]);
    benchmark::DoNotOptimize(back.data[0]);
    sim_s += dt_s;
  }
  state.counters["realtime_factor"] = benchmark::Counter(sim_s, benchmark::Counter::kIsRate);
  backend.reset();
}
BENCHMARK(BM_SimDriveRowBothCameras)
    ->Args({0, 0})
    ->Args({0, 1})
    ->Args({1, 1})
    ->ArgNames({"rough", "shadows"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Physics only: one 50 ms tick (12 steps at 240 Hz) without rendering.
void BM_SimPhysicsTick(benchmark::State& state) {
  PluginHost host(std::vector<std::string>{CROPNAV_PLUGIN_DIR});
  auto robot = host.create_robot(state.range(0) == 0 ? "husky" : "bonnbot");
  robot->configure(defaults_of(robot->parameters()));
  auto backend = host.create_backend("sim");
  backend->configure(defaults_of(backend->parameters()));
  const std::string amplitude_m = state.range(1) != 0 ? "0.03" : "0";
  const ParamSet world =
      params_from_overrides(backend->world_parameters(),
                            sets({"field.rows=4", "terrain.amplitude_m=" + amplitude_m}), "world");
  backend->start(*robot, world, 1);
  double sim_s = 0.0;
  for (auto _ : state) {
    if (backend->now_s() > 30.0) {
      state.PauseTiming();
      backend->start(*robot, world, 1);
      state.ResumeTiming();
    }
    backend->command(VelocityCommand{0.5, 0.0});
    if (!backend->step(0.05)) state.SkipWithError(backend->why().c_str());
    sim_s += 0.05;
  }
  state.counters["realtime_factor"] = benchmark::Counter(sim_s, benchmark::Counter::kIsRate);
  backend.reset();
}
BENCHMARK(BM_SimPhysicsTick)
    ->Args({0, 0})
    ->Args({0, 1})
    ->Args({1, 0})
    ->Args({1, 1})
    ->ArgNames({"bonnbot", "rough"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// One 640x480 frame from the front camera in the middle of the field's middle row, for 4, 32
// and 200 rows: the frame must not cost more on a larger field.
void BM_RenderFrame(benchmark::State& state) {
  sim::FieldConfig config;
  config.rows = static_cast<int>(state.range(0));
  config.row_length_m = 20.0;
  const sim::Field field = sim::generate_field(config, 1);
  const sim::Terrain terrain = sim::generate_terrain(sim::TerrainConfig{}, field, 1);
  static std::unique_ptr<sim::EglContext> context = std::make_unique<sim::EglContext>("auto");
  sim::RenderOptions options;
  options.light.shadows = state.range(1) != 0;
  options.robot_box = {0.99, 0.57, 0.25, 0.13};  // the Husky's chassis
  if (state.range(2) != 0) {                     // every soil feature on
    options.soil.texture = 0.3;
    options.soil.stone_density_per_m2 = 20.0;
    options.soil.straw_density_per_m2 = 30.0;
    options.soil.wet_fraction = 0.2;
    options.soil.tramline_every_rows = 4;
  }
  sim::Renderer renderer(*context, field, terrain, options);
  CameraSetup camera;
  camera.intrinsics = CameraIntrinsics::from_hfov(640, 480, 70.0 * M_PI / 180.0);
  const double y = field.rows[field.rows.size() / 2].lateral_m;
  const double T[16] = {1, 0, 0, 10.0, 0, 1, 0, y, 0, 0, 1, 0, 0, 0, 0, 1};
  Image image;
  double submit_s = 0, raster_s = 0, readback_s = 0, convert_s = 0, shadow_s = 0;
  for (auto _ : state) {
    renderer.render_camera(camera, T, 1.0, image);
    benchmark::DoNotOptimize(image.pixels.data());
    const sim::RenderStats& s = renderer.last_stats();
    shadow_s += s.shadow_s;
    submit_s += s.submit_s;
    raster_s += s.raster_s;
    readback_s += s.readback_s;
    convert_s += s.convert_s;
  }
  const double per_frame_ms =
      1e3 / static_cast<double>(std::max<std::int64_t>(1, state.iterations()));
  state.counters["shadow_ms"] = shadow_s * per_frame_ms;
  state.counters["submit_ms"] = submit_s * per_frame_ms;
  state.counters["raster_ms"] = raster_s * per_frame_ms;
  state.counters["readback_ms"] = readback_s * per_frame_ms;
  state.counters["convert_ms"] = convert_s * per_frame_ms;
  state.counters["chunks_drawn"] = renderer.last_stats().chunks_drawn;
  state.counters["chunks_total"] = renderer.last_stats().chunks_total;
  state.counters["chunks_tested"] = renderer.last_stats().chunks_tested;
  state.counters["triangles"] = static_cast<double>(renderer.last_stats().triangles_drawn);
  state.counters["plants"] = static_cast<double>(field.plants.size());
}
// rows, shadows (the shadow map's depth pass and lookup), soil (texture, stones, straw, wet
// patches, tramlines). The CPU column is the whole process's: llvmpipe rasterises on its own
// threads, so the calling thread's time alone hides most of a frame's cost.
BENCHMARK(BM_RenderFrame)
    ->Args({4, 0, 0})
    ->Args({4, 1, 0})
    ->Args({4, 0, 1})
    ->Args({4, 1, 1})
    ->Args({32, 1, 0})
    ->Args({200, 1, 0})
    ->ArgNames({"rows", "shadows", "soil"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// The same frame on the default 8-row field with its crop at a growth stage (stage·100; -1:
// unset, today's small rosettes), beet (maize = 0) or maize (1), default in-row gaps (gap_cm 0)
// or wider ones: a closed canopy costs triangles and overdraw.
void BM_RenderFrameCanopy(benchmark::State& state) {
  sim::FieldConfig config;
  if (state.range(0) >= 0) config.growth_stage = static_cast<double>(state.range(0)) / 100.0;
  if (state.range(1) == 1) config.species = sim::CropSpecies::kMaize;
  if (state.range(2) > 0) {  // in-row gaps from gap_cm to gap_cm + 4 cm (default 5-15 cm)
    config.gap_min_m = static_cast<double>(state.range(2)) / 100.0;
    config.gap_max_m = config.gap_min_m + 0.04;
  }
  const sim::Field field = sim::generate_field(config, 1);
  const sim::Terrain terrain = sim::generate_terrain(sim::TerrainConfig{}, field, 1);
  static std::unique_ptr<sim::EglContext> context = std::make_unique<sim::EglContext>("auto");
  const auto setup_start = std::chrono::steady_clock::now();
  sim::Renderer renderer(*context, field, terrain, sim::RenderOptions{});
  const double setup_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - setup_start).count();
  CameraSetup camera;
  camera.intrinsics = CameraIntrinsics::from_hfov(640, 480, 70.0 * M_PI / 180.0);
  // The default mount (0.7 m up, tilted 75 degrees from the vertical), along row 3.
  const double y = field.rows[3].lateral_m;
  const double T[16] = {1, 0, 0, 10.0, 0, 1, 0, y, 0, 0, 1, 0, 0, 0, 0, 1};
  Image image;
  for (auto _ : state) {
    renderer.render_camera(camera, T, 1.0, image);
    benchmark::DoNotOptimize(image.pixels.data());
  }
  state.counters["setup_ms"] = setup_s * 1e3;
  state.counters["chunks_drawn"] = renderer.last_stats().chunks_drawn;
  state.counters["triangles"] = static_cast<double>(renderer.last_stats().triangles_drawn);
  state.counters["plants"] = static_cast<double>(field.plants.size());
}
BENCHMARK(BM_RenderFrameCanopy)
    ->Args({-1, 0, 0})
    ->Args({30, 0, 0})
    ->Args({100, 0, 0})
    ->Args({100, 0, 18})
    ->Args({50, 1, 0})
    ->Args({100, 1, 0})
    ->Args({100, 1, 16})
    ->ArgNames({"stage", "maize", "gap_cm"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
