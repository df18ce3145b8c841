#include "cropnav/core/types.hpp"

#include <cmath>

namespace cropnav {

const char* to_string(PixelFormat format) {
  switch (format) {
    case PixelFormat::kRgb8:
      return "rgb8";
    case PixelFormat::kBgr8:
      return "bgr8";
    case PixelFormat::kGray8:
      return "gray8";
  }
  return "unknown";
}

const char* to_string(CameraId camera) { return camera == CameraId::kFront ? "front" : "back"; }

CameraIntrinsics CameraIntrinsics::from_hfov(int width_px, int height_px, double hfov_rad) {
  CameraIntrinsics k;
  k.width_px = width_px;
  k.height_px = height_px;
  k.fx_px = 0.5 * width_px / std::tan(0.5 * hfov_rad);
  k.fy_px = k.fx_px;
  // Pixel centres: pixel i covers [i, i+1), so the optical axis passes through (W-1)/2.
  k.cx_px = 0.5 * (width_px - 1);
  k.cy_px = 0.5 * (height_px - 1);
  return k;
}

}  // namespace cropnav
