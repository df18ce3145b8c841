#include "cropnav/simulator/camera_effects.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "cropnav/core/camera_model.hpp"
#include "cropnav/simulator/renderer.hpp"

namespace cropnav::sim {

AutoExposure::AutoExposure(double target_level, double time_constant_s)
    : target_level_(target_level), time_constant_s_(time_constant_s) {
  if (!(target_level > 0.0) || !(time_constant_s > 0.0)) {
    throw std::invalid_argument("auto-exposure: target level and time constant must be > 0");
  }
}

void AutoExposure::observe(double mean_level, double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(mean_level)) return;
  // Half a level keeps a black frame from asking for an infinite gain.
  const double error = std::log(target_level_) - std::log(std::max(mean_level, 0.5));
  const double fraction = 1.0 - std::exp(-dt_s / time_constant_s_);
  gain_ = std::clamp(gain_ * std::exp(fraction * error), kMinGain, kMaxGain);
}

WhiteBalanceDrift::WhiteBalanceDrift(double std, double correlation_time_s, std::uint64_t seed)
    : std_(std), correlation_time_s_(correlation_time_s), rng_(seed) {
  log_red_ = std_ * rng_.normal();
  log_blue_ = std_ * rng_.normal();
}

void WhiteBalanceDrift::advance(double dt_s) {
  if (!(dt_s > 0.0)) return;
  // Exact discretisation of the Ornstein-Uhlenbeck process: the same statistics whatever the
  // frame rate.
  const double keep = std::exp(-dt_s / correlation_time_s_);
  const double kick = std_ * std::sqrt(1.0 - keep * keep);
  log_red_ = keep * log_red_ + kick * rng_.normal();
  log_blue_ = keep * log_blue_ + kick * rng_.normal();
}

double WhiteBalanceDrift::gain(int channel) const {
  if (channel == 0) return std::exp(log_red_);
  if (channel == 2) return std::exp(log_blue_);
  return 1.0;
}

void PoseHistory::push(double t_s, const double T_world_robot[16]) {
  Entry e;
  e.t_s = t_s;
  std::copy(T_world_robot, T_world_robot + 16, e.T);
  entries_.push_back(e);
  // Keep one pose older than the span, so the interval's start can be interpolated.
  while (entries_.size() > 2 && entries_[1].t_s < t_s - span_s_) entries_.pop_front();
}

bool PoseHistory::at(double t_s, double T[16]) const {
  if (entries_.empty()) return false;
  if (t_s <= entries_.front().t_s) {
    std::copy(entries_.front().T, entries_.front().T + 16, T);
    return true;
  }
  if (t_s >= entries_.back().t_s) {
    std::copy(entries_.back().T, entries_.back().T + 16, T);
    return true;
  }
  std::size_t i = 1;
  while (entries_[i].t_s < t_s) ++i;
  const Entry& a = entries_[i - 1];
  const Entry& b = entries_[i];
  const double w = (t_s - a.t_s) / (b.t_s - a.t_s);
  for (int j = 0; j < 16; ++j) T[j] = (1.0 - w) * a.T[j] + w * b.T[j];
  // The blended rotation, made orthonormal again (Gram-Schmidt on its columns): the poses of
  // neighbouring physics steps differ by a small rotation.
  double c[3][3];
  for (int col = 0; col < 3; ++col) {
    for (int r = 0; r < 3; ++r) c[col][r] = T[r * 4 + col];
  }
  auto normalise = [](double* v) {
    const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int r = 0; r < 3; ++r) v[r] /= n;
  };
  normalise(c[0]);
  const double d = c[1][0] * c[0][0] + c[1][1] * c[0][1] + c[1][2] * c[0][2];
  for (int r = 0; r < 3; ++r) c[1][r] -= d * c[0][r];
  normalise(c[1]);
  c[2][0] = c[0][1] * c[1][2] - c[0][2] * c[1][1];
  c[2][1] = c[0][2] * c[1][0] - c[0][0] * c[1][2];
  c[2][2] = c[0][0] * c[1][1] - c[0][1] * c[1][0];
  for (int col = 0; col < 3; ++col) {
    for (int r = 0; r < 3; ++r) T[r * 4 + col] = c[col][r];
  }
  return true;
}

struct LensDistortion::Maps {
  cv::Mat xy;    // CV_16SC2: integer source pixel
  cv::Mat frac;  // CV_16UC1: bilinear sub-pixel index
};

LensDistortion::LensDistortion(const CameraIntrinsics& lens)
    : lens_(lens), maps_(std::make_unique<Maps>()) {
  std::string why;
  if (!distortion_invertible(lens, &why)) throw std::invalid_argument("camera lens: " + why);
  const int w = lens.width_px, h = lens.height_px;
  // Where each output pixel's ray is, in normalised pinhole coordinates.
  std::vector<float> xs(static_cast<std::size_t>(w) * h), ys(xs.size());
  double x_lo = 1e9, x_hi = -1e9, y_lo = 1e9, y_hi = -1e9;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      double x, y;
      if (!undistort_normalised(lens, (u - lens.cx_px) / lens.fx_px, (v - lens.cy_px) / lens.fy_px,
                                x, y)) {
        throw std::invalid_argument("camera lens: the distortion cannot be inverted at pixel (" +
                                    std::to_string(u) + ", " + std::to_string(v) + ")");
      }
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      xs[i] = static_cast<float>(x);
      ys[i] = static_cast<float>(y);
      x_lo = std::min(x_lo, x);
      x_hi = std::max(x_hi, x);
      y_lo = std::min(y_lo, y);
      y_hi = std::max(y_hi, y);
    }
  }
  // The render keeps the lens's resolution at the centre unless it would exceed twice the
  // output size (a strong fisheye): then it is coarser everywhere.
  constexpr double kMarginPx = 2.0;
  double scale = 1.0;
  scale = std::min(scale, (2.0 * w - 2 * kMarginPx) / ((x_hi - x_lo) * lens.fx_px));
  scale = std::min(scale, (2.0 * h - 2 * kMarginPx) / ((y_hi - y_lo) * lens.fy_px));
  render_ = lens.rectified();
  render_.fx_px = scale * lens.fx_px;
  render_.fy_px = scale * lens.fy_px;
  render_.cx_px = kMarginPx - x_lo * render_.fx_px;
  render_.cy_px = kMarginPx - y_lo * render_.fy_px;
  render_.width_px = static_cast<int>(std::ceil((x_hi - x_lo) * render_.fx_px + 2 * kMarginPx));
  render_.height_px = static_cast<int>(std::ceil((y_hi - y_lo) * render_.fy_px + 2 * kMarginPx));
  cv::Mat map_x(h, w, CV_32FC1), map_y(h, w, CV_32FC1);
  for (int v = 0; v < h; ++v) {
    float* mx = map_x.ptr<float>(v);
    float* my = map_y.ptr<float>(v);
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      mx[u] = static_cast<float>(render_.cx_px + render_.fx_px * xs[i]);
      my[u] = static_cast<float>(render_.cy_px + render_.fy_px * ys[i]);
    }
  }
  // Fixed-point maps: OpenCV's fast integer bilinear path.
  cv::convertMaps(map_x, map_y, maps_->xy, maps_->frac, CV_16SC2);
}

LensDistortion::~LensDistortion() = default;

void LensDistortion::apply(const Image& pinhole, Image& out) const {
  if (pinhole.width != render_.width_px || pinhole.height != render_.height_px ||
      pinhole.format != PixelFormat::kRgb8) {
    throw std::invalid_argument("camera lens: the render does not have render_intrinsics()");
  }
  out.width = lens_.width_px;
  out.height = lens_.height_px;
  out.format = PixelFormat::kRgb8;
  out.pixels.resize(static_cast<std::size_t>(out.width) * out.height * 3);
  const cv::Mat src(pinhole.height, pinhole.width, CV_8UC3,
                    const_cast<std::uint8_t*>(pinhole.pixels.data()));
  cv::Mat dst(out.height, out.width, CV_8UC3, out.pixels.data());
  cv::remap(src, dst, maps_->xy, maps_->frac, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
}

void jpeg_roundtrip(Image& image, int quality) {
  if (image.format != PixelFormat::kRgb8) {
    throw std::invalid_argument("jpeg: only kRgb8 frames are compressed");
  }
  cv::Mat rgb(image.height, image.width, CV_8UC3, image.pixels.data());
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);  // the encoder's colour transform expects BGR
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".jpg", bgr, bytes, {cv::IMWRITE_JPEG_QUALITY, quality})) {
    throw std::runtime_error("jpeg: encoding failed");
  }
  const cv::Mat decoded = cv::imdecode(bytes, cv::IMREAD_COLOR);
  if (decoded.rows != image.height || decoded.cols != image.width) {
    throw std::runtime_error("jpeg: decoding failed");
  }
  cv::cvtColor(decoded, rgb, cv::COLOR_BGR2RGB);
}

double mean_level(const Image& image) {
  const int channels = static_cast<int>(bytes_per_pixel(image.format));
  const std::size_t row_bytes = static_cast<std::size_t>(image.width) * channels;
  std::uint64_t sum = 0, n = 0;
  for (int v = 0; v < image.height; v += 4) {
    const std::uint8_t* row = image.pixels.data() + v * row_bytes;
    for (int u = 0; u < image.width; u += 4) {
      for (int c = 0; c < channels; ++c) sum += row[u * channels + c];
      n += channels;
    }
  }
  return n ? static_cast<double>(sum) / n : 0.0;
}

bool CameraEffects::needed(const CameraEffectsConfig& c, const CameraIntrinsics& lens) {
  return lens.distorted() || c.exposure_time_s > 0.0 || c.ae_target_level > 0.0 ||
         c.wb_drift_std > 0.0 || c.jpeg_quality > 0;
}

CameraEffects::CameraEffects(const CameraEffectsConfig& config, const CameraIntrinsics& lens,
                             std::uint64_t seed)
    : config_(config) {
  if (lens.distorted()) lens_ = std::make_unique<LensDistortion>(lens);
  if (config.ae_target_level > 0.0) {
    ae_ = std::make_unique<AutoExposure>(config.ae_target_level, config.ae_time_constant_s);
  }
  if (config.wb_drift_std > 0.0) {
    wb_ = std::make_unique<WhiteBalanceDrift>(config.wb_drift_std, config.wb_drift_time_s,
                                              stream_seed(seed, "white_balance"));
  }
}

CameraEffects::~CameraEffects() = default;

void CameraEffects::capture(Renderer& renderer, const CameraSetup& camera,
                            const double T_world_robot[16], const PoseHistory* poses, double t_s,
                            double exposure_gain, Image& out) {
  CameraSetup pinhole = camera;
  pinhole.intrinsics = lens_ ? lens_->render_intrinsics() : camera.intrinsics.rectified();
  const double gain = exposure_gain * this->gain();
  Image& target = lens_ ? render_ : out;
  double T[16];
  if (config_.exposure_time_s > 0.0 && poses && poses->at(t_s, T)) {
    // The shutter is open over [t - exposure, t]: sub-frames at the middles of K equal slices,
    // averaged (what the sensor integrates, sampled).
    const int k = config_.blur_samples;
    for (int i = 0; i < k; ++i) {
      poses->at(t_s - config_.exposure_time_s * (1.0 - (i + 0.5) / k), T);
      renderer.render_camera(pinhole, T, gain, sub_frame_);
      if (i == 0) sum_.assign(sub_frame_.pixels.size(), 0);
      for (std::size_t j = 0; j < sum_.size(); ++j) sum_[j] += sub_frame_.pixels[j];
    }
    target.width = sub_frame_.width;
    target.height = sub_frame_.height;
    target.format = sub_frame_.format;
    target.pixels.resize(sum_.size());
    for (std::size_t j = 0; j < sum_.size(); ++j) {
      target.pixels[j] = static_cast<std::uint8_t>((sum_[j] + k / 2) / k);
    }
  } else {
    renderer.render_camera(pinhole, T_world_robot, gain, target);
  }
  if (lens_) lens_->apply(render_, out);
  if (wb_) {
    wb_->advance(last_capture_s_ >= 0.0 ? t_s - last_capture_s_ : 0.0);
    std::uint8_t lut[3][256];
    for (int c = 0; c < 3; ++c) {
      const double g = wb_->gain(c);
      for (int level = 0; level < 256; ++level) {
        lut[c][level] = static_cast<std::uint8_t>(std::clamp(std::lround(g * level), 0L, 255L));
      }
    }
    std::uint8_t* px = out.pixels.data();
    const std::size_t n = out.pixels.size();
    for (std::size_t j = 0; j + 2 < n; j += 3) {
      px[j] = lut[0][px[j]];
      px[j + 1] = lut[1][px[j + 1]];
      px[j + 2] = lut[2][px[j + 2]];
    }
  }
  last_capture_s_ = t_s;
}

void CameraEffects::finish(Image& frame, double t_s) {
  if (config_.jpeg_quality > 0) jpeg_roundtrip(frame, config_.jpeg_quality);
  if (ae_) {
    ae_->observe(mean_level(frame), last_meter_s_ >= 0.0 ? t_s - last_meter_s_ : 0.0);
  }
  last_meter_s_ = t_s;
}

}  // namespace cropnav::sim
