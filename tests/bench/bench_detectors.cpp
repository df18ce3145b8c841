// Per-frame latency of the detector plugins (one thread) on a real field photograph (CRBD
// crop_row_001) resized to 320x240, 640x480 and 1280x720. Run:
//   build/tests/bench/cropnav_bench_detectors
#include <benchmark/benchmark.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "cropnav/core/config.hpp"
#include "cropnav/core/host.hpp"

namespace {

cv::Mat frame_at(int width, int height) {
  const std::string path =
      std::string(CROPNAV_SHARED_DATA_DIR) + "/real_rows/crbd/images/crop_row_001.JPG";
  const cv::Mat src = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (src.empty()) throw std::runtime_error("cannot read " + path);
  cv::Mat out;
  cv::resize(src, out, cv::Size(width, height), 0, 0, cv::INTER_LINEAR);
  return out;
}

void bench_detector(benchmark::State& state, const char* name) {
  cv::setNumThreads(1);  // one core, as the goal is stated
  const int width = static_cast<int>(state.range(0)), height = static_cast<int>(state.range(1));
  const cv::Mat img = frame_at(width, height);
  cropnav::PluginHost host(std::vector<std::string>{CROPNAV_PLUGIN_DIR});
  std::shared_ptr<cropnav::Detector> det = host.create_detector(name);
  det->configure(cropnav::params_from_overrides(det->parameters(), {}, "bench"));
  const cropnav::ImageView view{
      img.data, img.cols, img.rows, static_cast<int>(img.step[0]), cropnav::PixelFormat::kBgr8,
      0.0};
  cropnav::Detections out;
  for (auto _ : state) {
    det->detect(view, {}, out);
    benchmark::DoNotOptimize(out.plants.data());
  }
  state.counters["plants"] = static_cast<double>(out.plants.size());
  state.counters["rows"] = static_cast<double>(out.rows.size());
}

}  // namespace

BENCHMARK_CAPTURE(bench_detector, exg, "exg")
    ->Args({320, 240})
    ->Args({640, 480})
    ->Args({1280, 720})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(bench_detector, hough, "hough")
    ->Args({320, 240})
    ->Args({640, 480})
    ->Args({1280, 720})
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
