// See image_conversion.hpp.
#include "cropnav/ros1/image_conversion.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace cropnav::ros1 {

const std::string& supported_encodings() {
  static const std::string list =
      "bgr8, rgb8, mono8, 8UC1, bgra8, rgba8, bayer_rggb8, bayer_bggr8, bayer_gbrg8, bayer_grbg8";
  return list;
}

namespace {

struct EncodingInfo {
  int channels_in = 0;       // bytes per pixel in the message
  PixelFormat format_out{};  // what the detectors get
  int cv_code = -1;          // cv::cvtColor code, -1 to copy the bytes as they are
};

bool lookup_encoding(const std::string& encoding, EncodingInfo& info) {
  // OpenCV names Bayer patterns by the second row's 2x2 block, hence the shifted names
  // (the same table cv_bridge uses).
  if (encoding == "bgr8")
    info = {3, PixelFormat::kBgr8, -1};
  else if (encoding == "rgb8")
    info = {3, PixelFormat::kRgb8, -1};
  else if (encoding == "mono8" || encoding == "8UC1")
    info = {1, PixelFormat::kGray8, -1};
  else if (encoding == "bgra8")
    info = {4, PixelFormat::kBgr8, cv::COLOR_BGRA2BGR};
  else if (encoding == "rgba8")
    info = {4, PixelFormat::kRgb8, cv::COLOR_RGBA2RGB};
  else if (encoding == "bayer_rggb8")
    info = {1, PixelFormat::kBgr8, cv::COLOR_BayerBG2BGR};
  else if (encoding == "bayer_bggr8")
    info = {1, PixelFormat::kBgr8, cv::COLOR_BayerRG2BGR};
  else if (encoding == "bayer_gbrg8")
    info = {1, PixelFormat::kBgr8, cv::COLOR_BayerGR2BGR};
  else if (encoding == "bayer_grbg8")
    info = {1, PixelFormat::kBgr8, cv::COLOR_BayerGB2BGR};
  else
    return false;
  return true;
}

int cv_type_of(PixelFormat format) { return format == PixelFormat::kGray8 ? CV_8UC1 : CV_8UC3; }

}  // namespace

std::string convert_image(const RawImage& in, Image& out) {
  EncodingInfo info;
  if (!lookup_encoding(in.encoding, info)) {
    return "image encoding '" + in.encoding +
           "' is not supported (supported: " + supported_encodings() +
           "); republish the camera as bgr8 or rgb8";
  }
  std::ostringstream why;
  if (in.width <= 0 || in.height <= 0) {
    why << "image size " << in.width << "x" << in.height << " is empty";
    return why.str();
  }
  const std::size_t row_bytes = static_cast<std::size_t>(in.width) * info.channels_in;
  if (in.step_bytes < 0 || static_cast<std::size_t>(in.step_bytes) < row_bytes) {
    why << "image step " << in.step_bytes
        << " bytes is less than width x bytes per pixel = " << row_bytes << " for " << in.encoding;
    return why.str();
  }
  const std::size_t needed = static_cast<std::size_t>(in.step_bytes) * (in.height - 1) + row_bytes;
  if (in.data == nullptr || in.size_bytes < needed) {
    why << "image data has " << in.size_bytes << " bytes, " << in.width << "x" << in.height << " "
        << in.encoding << " with step " << in.step_bytes << " needs " << needed;
    return why.str();
  }
  Image result;
  result.width = in.width;
  result.height = in.height;
  result.format = info.format_out;
  result.pixels.resize(static_cast<std::size_t>(in.width) * in.height *
                       bytes_per_pixel(info.format_out));
  // The message's rows may be padded: wrap them with their step, convert into packed rows.
  const cv::Mat src(in.height, in.width, CV_MAKETYPE(CV_8U, info.channels_in),
                    const_cast<std::uint8_t*>(in.data), static_cast<std::size_t>(in.step_bytes));
  cv::Mat dst(in.height, in.width, cv_type_of(info.format_out), result.pixels.data());
  if (info.cv_code < 0) {
    src.copyTo(dst);
  } else {
    cv::cvtColor(src, dst, info.cv_code);
  }
  result.stamp_s = out.stamp_s;
  out = std::move(result);
  return {};
}

struct IntrinsicsMapper::Maps {
  RawCameraInfo info;
  bool identity = false;  // the calibration equals the target: copy
  cv::Mat map1, map2;
};

IntrinsicsMapper::IntrinsicsMapper(const CameraIntrinsics& target) : target_(target) {}
IntrinsicsMapper::~IntrinsicsMapper() = default;

bool IntrinsicsMapper::has_camera_info() const { return maps_ != nullptr; }

std::string IntrinsicsMapper::set_camera_info(const RawCameraInfo& info) {
  if (info.width <= 0 || info.height <= 0 || info.K[0] <= 0.0 || info.K[4] <= 0.0) {
    std::ostringstream why;
    why << "camera_info is not calibrated (size " << info.width << "x" << info.height << ", fx "
        << info.K[0] << ", fy " << info.K[4] << ")";
    return why.str();
  }
  const bool no_distortion =
      std::all_of(info.D.begin(), info.D.end(), [](double d) { return d == 0.0; });
  if (!no_distortion && info.distortion_model != "plumb_bob" &&
      info.distortion_model != "rational_polynomial") {
    return "camera_info distortion model '" + info.distortion_model +
           "' is not supported (plumb_bob, rational_polynomial); rectify the images first "
           "(image_proc) and publish the rectified camera_info";
  }
  if (!no_distortion && info.D.size() != 4 && info.D.size() != 5 && info.D.size() != 8 &&
      info.D.size() != 12 && info.D.size() != 14) {
    return "camera_info has " + std::to_string(info.D.size()) +
           " distortion coefficients; OpenCV takes 4, 5, 8, 12 or 14";
  }
  // Skip the work when the camera already is the target model (the common simulated case).
  if (maps_ && maps_->info.width == info.width && maps_->info.height == info.height &&
      maps_->info.D == info.D && std::equal(info.K, info.K + 9, maps_->info.K)) {
    return {};
  }
  auto maps = std::make_unique<Maps>();
  maps->info = info;
  const double tol_px = 1e-6;
  maps->identity = no_distortion && info.width == target_.width_px &&
                   info.height == target_.height_px &&
                   std::abs(info.K[0] - target_.fx_px) < tol_px &&
                   std::abs(info.K[4] - target_.fy_px) < tol_px &&
                   std::abs(info.K[2] - target_.cx_px) < tol_px &&
                   std::abs(info.K[5] - target_.cy_px) < tol_px && std::abs(info.K[1]) < tol_px;
  if (!maps->identity) {
    const cv::Mat K(3, 3, CV_64F, const_cast<double*>(info.K));
    const cv::Mat D = no_distortion ? cv::Mat() : cv::Mat(info.D, true).reshape(1, 1);
    const cv::Matx33d K_target(target_.fx_px, 0, target_.cx_px, 0, target_.fy_px, target_.cy_px, 0,
                               0, 1);
    cv::initUndistortRectifyMap(K, D, cv::noArray(), K_target,
                                cv::Size(target_.width_px, target_.height_px), CV_16SC2, maps->map1,
                                maps->map2);
  }
  maps_ = std::move(maps);
  return {};
}

std::string IntrinsicsMapper::map(const Image& in, Image& out) {
  std::ostringstream why;
  if (!maps_) {
    if (in.width != target_.width_px || in.height != target_.height_px) {
      why << "image is " << in.width << "x" << in.height << " but the robot's camera is "
          << target_.width_px << "x" << target_.height_px
          << " and no camera_info was received to map one onto the other (publish camera_info "
             "or set the robot's camera intrinsics)";
      return why.str();
    }
    out = in;
    return {};
  }
  if (in.width != maps_->info.width || in.height != maps_->info.height) {
    why << "image is " << in.width << "x" << in.height << " but its camera_info says "
        << maps_->info.width << "x" << maps_->info.height;
    return why.str();
  }
  if (maps_->identity) {
    out = in;
    return {};
  }
  const int type = cv_type_of(in.format);
  const cv::Mat src(in.height, in.width, type, const_cast<std::uint8_t*>(in.pixels.data()));
  out.width = target_.width_px;
  out.height = target_.height_px;
  out.format = in.format;
  out.stamp_s = in.stamp_s;
  out.pixels.resize(static_cast<std::size_t>(out.width) * out.height * bytes_per_pixel(in.format));
  cv::Mat dst(out.height, out.width, type, out.pixels.data());
  cv::remap(src, dst, maps_->map1, maps_->map2, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  return {};
}

}  // namespace cropnav::ros1
