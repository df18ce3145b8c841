// See start_views.hpp.
#include "cropnav/tools/start_views.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "cropnav/tools/files.hpp"

namespace cropnav::tools {

void write_png(const ImageView& view, const std::filesystem::path& path) {
  const int type = view.format == PixelFormat::kGray8 ? CV_8UC1 : CV_8UC3;
  const cv::Mat wrapped(view.height, view.width, type, const_cast<std::uint8_t*>(view.data),
                        static_cast<std::size_t>(view.stride_bytes));
  cv::Mat bgr;
  if (view.format == PixelFormat::kRgb8) {
    cv::cvtColor(wrapped, bgr, cv::COLOR_RGB2BGR);
  } else {
    bgr = wrapped;
  }
  write_image_file(path, bgr);
}

StartViews write_start_views(const Scenario& scenario, const std::string& scenario_label,
                             const std::filesystem::path& dir, int topdown_px) {
  Backend& backend = *scenario.backend_plugin;
  try {
    backend.start(*scenario.robot_plugin, scenario.world,
                  static_cast<std::uint64_t>(scenario.run.get_int("seed")));
  } catch (const std::invalid_argument& e) {
    // The backend refuses world values that contradict each other: a configuration error.
    throw ConfigError(scenario_label + ": " + e.what());
  }
  StartViews views;
  const auto write = [&](const ImageView& view, const std::string& name) {
    write_png(view, dir / name);
    views.images.push_back(WrittenImage{dir / name, view.width, view.height});
  };
  for (const CameraId camera : {CameraId::kFront, CameraId::kBack}) {
    ImageView frame;
    if (!backend.grab(camera, frame)) {
      throw std::runtime_error(std::string("backend '") + scenario.backend.plugin + "' gave no " +
                               to_string(camera) + " frame: " + backend.why());
    }
    write(frame, std::string(to_string(camera)) + ".png");
  }
  ImageView overview;
  views.has_top_view = backend.render_overview(topdown_px, overview);
  if (views.has_top_view) write(overview, "topdown.png");
  backend.stop();
  return views;
}

}  // namespace cropnav::tools
