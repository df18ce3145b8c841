// Writes the bag fuzzer's seed: a tiny recorded run (scenario string, camera_info, images in
// bgr8, twists, odometry, events) through the same writer `cropnav run --record` uses.
#include <cstdint>
#include <cstdio>
#include <vector>

#include "cropnav/ros1/bag_io.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_bag_seed OUT.bag\n");
    return 2;
  }
  namespace topic = cropnav::ros1::topic;
  auto writer = cropnav::ros1::open_bag_writer(argv[1]);
  writer->write_string(topic::kScenario, "run: {time_limit_s: 1}\n", 0.0);
  cropnav::CameraIntrinsics intrinsics;
  intrinsics.width_px = 6;
  intrinsics.height_px = 4;
  intrinsics.fx_px = intrinsics.fy_px = 5.0;
  intrinsics.cx_px = 2.5;
  intrinsics.cy_px = 1.5;
  std::vector<std::uint8_t> pixels(6 * 4 * 3);
  for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<std::uint8_t>(i * 7);
  for (int tick = 0; tick < 2; ++tick) {
    const double t_s = 0.1 * tick;
    writer->write_camera_info(topic::kFrontCameraInfo, "front_camera_optical", intrinsics, t_s);
    const cropnav::ImageView view{pixels.data(), 6, 4, 18, cropnav::PixelFormat::kBgr8, t_s};
    writer->write_image(topic::kFrontImage, "front_camera_optical", view, t_s);
    writer->write_twist(topic::kRecordedCmdVel, cropnav::VelocityCommand{0.3, 0.1 * tick}, t_s);
    writer->write_odometry(topic::kGroundTruthOdom, cropnav::Pose3{}, 0.3, 0.0, t_s);
  }
  writer->write_string(topic::kEvents, "done", 0.2);
  writer->close();
  return 0;
}
