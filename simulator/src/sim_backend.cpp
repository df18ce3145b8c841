// The `sim` backend plugin: procedural field on Bullet terrain, cameras rendered with EGL.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cropnav/core/camera_model.hpp"
#include "cropnav/core/plugin.hpp"
#include "cropnav/simulator/camera_effects.hpp"
#include "cropnav/simulator/field.hpp"
#include "cropnav/simulator/image_noise.hpp"
#include "cropnav/simulator/physics.hpp"
#include "cropnav/simulator/renderer.hpp"
#include "cropnav/simulator/rng.hpp"
#include "cropnav/simulator/terrain.hpp"
#include "cropnav/simulator/world_params.hpp"

namespace {

using namespace cropnav;
using namespace cropnav::sim;

double approach(double current, double target, double max_step) {
  return current + std::clamp(target - current, -max_step, max_step);
}

class SimBackend final : public Backend {
 public:
  ParamSpecs parameters() const override { return backend_parameter_specs(); }
  ParamSpecs world_parameters() const override { return world_parameter_specs(); }

  void configure(const ParamSet& p) override {
    const SimBackendConfig c = sim_backend_config_from(p);
    physics_options_.rate_hz = c.physics_rate_hz;
    physics_options_.solver_iterations = c.solver_iterations;
    settle_time_s_ = c.settle_time_s;
    velocity_feedback_ = c.velocity_feedback;
    egl_platform_ = c.egl_platform;
    exposure_std_ = c.exposure_std;
    image_noise_std_ = c.image_noise_std;
    render_options_.near_clip_m = c.near_clip_m;
    render_options_.far_clip_m = c.far_clip_m;
    render_ = c.render;
    camera_config_ = c.camera;
    if (render_options_.near_clip_m >= render_options_.far_clip_m) {
      throw std::invalid_argument("sim backend: near_clip_m must be below far_clip_m");
    }
  }

  void start(const Robot& robot, const ParamSet& world, std::uint64_t seed) override {
    stop();
    // The old world reads the old terrain in place: drop it before replacing the terrain.
    renderer_.reset();
    physics_.reset();
    stopped_ = false;
    robot_ = &robot;
    description_ = robot.describe();
    const WorldConfig config = world_config_from(world);
    field_ = std::make_unique<Field>(generate_field(config.field, seed));
    ground_truth_ = field_->ground_truth();
    terrain_ = std::make_unique<Terrain>(generate_terrain(config.terrain, *field_, seed));
    physics_options_.plants_collide = config.plants_collide;

    const StartConfig& s = config.start;
    if (s.row >= static_cast<int>(field_->rows.size())) {
      throw std::invalid_argument("world: start.row " + std::to_string(s.row) +
                                  " is not a row of a field with " +
                                  std::to_string(field_->rows.size()) + " rows");
    }
    const FieldRow& row = field_->rows[s.row];
    const double heading = std::atan(field_->shape_slope(0.0));
    Pose2 start;
    start.x_m =
        row.x_m.front() - s.distance_m * std::cos(heading) - s.lateral_offset_m * std::sin(heading);
    start.y_m =
        row.y_m.front() - s.distance_m * std::sin(heading) + s.lateral_offset_m * std::cos(heading);
    start.yaw_rad = heading + s.yaw_deg * M_PI / 180.0;
    if (!terrain_->contains(start.x_m, start.y_m, 1.0)) {
      throw std::invalid_argument(
          "world: start.distance_m and start.lateral_offset_m put the robot outside the terrain "
          "(raise field.headland_m or terrain.margin_m)");
    }
    physics_ =
        std::make_unique<PhysicsWorld>(*terrain_, *field_, description_, start, physics_options_);
    // Let the robot come to rest on its wheels before the clock starts.
    physics_->set_wheel_speeds(WheelCommand{});
    const long settle_steps = std::lround(settle_time_s_ * physics_options_.rate_hz);
    for (long k = 0; k < settle_steps; ++k) physics_->step();
    steps_ = 0;
    time_s_ = 0.0;
    target_ = current_ = VelocityCommand{};
    integral_v_ = integral_w_ = 0.0;
    frame_step_[0] = frame_step_[1] = -1;
    image_rng_ = std::make_unique<Rng>(stream_seed(seed, "image"));
    noise_.reset();
    const SensorNoise sensor{camera_config_.full_well_e, camera_config_.read_noise_levels};
    if (image_noise_std_ > 0.0 || sensor.active()) {
      noise_ = std::make_unique<ImageNoise>(image_noise_std_, sensor);
    }
    start_camera_effects(seed);
    index_plants();

    render_options_.light = config.light;
    render_options_.soil = config.soil;
    render_options_.seed = seed;
    render_options_.robot_box = {description_.chassis_length_m, description_.chassis_width_m,
                                 description_.chassis_height_m, description_.chassis_clearance_m};
    if (render_) {
      if (!egl_) egl_ = std::make_unique<EglContext>(egl_platform_);
      renderer_ = std::make_unique<Renderer>(*egl_, *field_, *terrain_, render_options_);
    } else {
      // Nothing reads the pixels: one uniform frame per camera, made once.
      for (int k = 0; k < 2; ++k) {
        const CameraIntrinsics& in =
            description_.camera(k == 0 ? CameraId::kFront : CameraId::kBack).intrinsics;
        frames_[k].width = in.width_px;
        frames_[k].height = in.height_px;
        frames_[k].format = PixelFormat::kRgb8;
        frames_[k].pixels.assign(static_cast<std::size_t>(in.width_px) * in.height_px * 3, 128);
      }
    }
    why_.clear();
  }

  double now_s() const override { return time_s_; }

  bool grab(CameraId camera, ImageView& frame) override {
    if (!physics_ || (render_ && !renderer_) || stopped_) return false;
    const int k = camera == CameraId::kFront ? 0 : 1;
    try {
      if (frame_step_[k] != steps_) {
        physics_->robot_transform(frame_T_[k]);
        if (render_) {
          const double gain =
              exposure_std_ > 0.0 ? std::exp(exposure_std_ * image_rng_->normal()) : 1.0;
          CameraEffects* effects = effects_[k].get();
          if (effects) {
            effects->capture(*renderer_, description_.camera(camera), frame_T_[k], poses_.get(),
                             time_s_, gain, frames_[k]);
          } else {
            renderer_->render_camera(description_.camera(camera), frame_T_[k], gain, frames_[k]);
          }
          if (noise_) {
            // A sub-stream per frame: the noise of one frame never shifts another's.
            Rng rng(image_rng_->next());
            noise_->apply(frames_[k], rng, effects ? effects->gain() : 1.0);
          }
          if (effects) effects->finish(frames_[k], time_s_);
        }
        frame_step_[k] = steps_;
      }
      // A step shorter than a physics step leaves the picture as it is, not its time.
      frames_[k].stamp_s = time_s_;
    } catch (const std::exception& e) {
      why_ = std::string("rendering failed: ") + e.what();
      return false;
    }
    frame = frames_[k].view();
    return true;
  }

  void command(const VelocityCommand& command) override {
    // A non-finite command would poison the physics: treat it as "stop".
    if (std::isfinite(command.v_mps) && std::isfinite(command.omega_radps)) {
      target_ = command;
    } else {
      target_ = VelocityCommand{};
    }
  }

  bool step(double dt_s) override {
    if (!physics_ || stopped_) return false;
    if (!(dt_s >= 0.0)) {
      why_ = "step(): negative or NaN dt";
      return false;
    }
    time_s_ += dt_s;
    // Whole physics steps up to the requested time, counted as integers so the clock never
    // drifts.
    const long target_steps =
        static_cast<long>(std::floor(time_s_ * physics_options_.rate_hz + 1e-6));
    const double h = physics_->step_s();
    while (steps_ < target_steps) {
      // The wheel-speed controller: body command ramped within the acceleration limits, then
      // the robot's own mixing, then the motors (torque-limited hinge motors).
      current_.v_mps = approach(current_.v_mps, target_.v_mps, description_.max_accel_mps2 * h);
      current_.omega_radps = approach(current_.omega_radps, target_.omega_radps,
                                      description_.max_yaw_accel_radps2 * h);
      VelocityCommand wheel_command = current_;
      if (velocity_feedback_) {
        // PI on the body velocity: skid-steer slip and soil make the open-loop response
        // weaker than the mixing assumes (Clearpath's own controller corrects the Husky the
        // same way).
        double v_mps = 0.0, omega_radps = 0.0;
        physics_->robot_velocity(v_mps, omega_radps);
        const double e_v = current_.v_mps - v_mps, e_w = current_.omega_radps - omega_radps;
        integral_v_ = std::clamp(integral_v_ + e_v * h, -kMaxIntegralV, kMaxIntegralV);
        integral_w_ = std::clamp(integral_w_ + e_w * h, -kMaxIntegralW, kMaxIntegralW);
        wheel_command.v_mps += kKpV * e_v + kKiV * integral_v_;
        wheel_command.omega_radps += kKpW * e_w + kKiW * integral_w_;
      }
      physics_->set_wheel_speeds(robot_->mix(wheel_command));
      physics_->step();
      ++steps_;
      if (poses_) record_pose();
    }
    const Pose3 p = physics_->robot_pose();
    if (!terrain_->contains(p.x_m, p.y_m, 0.5)) {
      why_ = "the robot left the terrain at (" + std::to_string(p.x_m) + ", " +
             std::to_string(p.y_m) + ") m";
      return false;
    }
    if (std::fabs(p.roll_rad) > 1.0 || std::fabs(p.pitch_rad) > 1.0) {
      why_ = "the robot tipped over";
      return false;
    }
    return true;
  }

  std::string why() const override { return why_; }

  void stop() override {
    target_ = current_ = VelocityCommand{};
    integral_v_ = integral_w_ = 0.0;
    if (physics_) physics_->set_wheel_speeds(WheelCommand{});
    stopped_ = true;
    if (why_.empty()) why_ = "stopped";
  }

  const GroundTruth* ground_truth() const override { return field_ ? &ground_truth_ : nullptr; }

  bool true_pose(Pose3& pose) const override {
    if (!physics_) return false;
    pose = physics_->robot_pose();
    return true;
  }

  bool simulated() const override { return true; }

  bool true_view(const ImageView& frame, TrueView& view) const override {
    int k = -1;
    for (int c = 0; c < 2; ++c) {
      if (frame_step_[c] >= 0 && frame.data == frames_[c].pixels.data()) k = c;
    }
    if (k < 0 || !field_) return false;
    view.camera = description_.camera(k == 0 ? CameraId::kFront : CameraId::kBack);
    std::copy(frame_T_[k], frame_T_[k] + 16, view.T_world_robot);
    view.near_clip_m = render_options_.near_clip_m;
    view.far_clip_m = render_options_.far_clip_m;
    view.plants.clear();
    // The cells under the camera's view: the bounding box of the camera and of where its
    // image corners meet the ground, no further than the far clip.
    const CameraInRobot rc = camera_in_robot(view.camera.mount);
    const double* T = frame_T_[k];
    double o[3];
    for (int r = 0; r < 3; ++r) {
      o[r] = T[r * 4 + 3] + T[r * 4 + 0] * rc.t_robot_camera.x +
             T[r * 4 + 1] * rc.t_robot_camera.y + T[r * 4 + 2] * rc.t_robot_camera.z;
    }
    const double reach_m = render_options_.far_clip_m;
    double lo[2] = {o[0], o[1]}, hi[2] = {o[0], o[1]};
    const CameraIntrinsics& in = view.camera.intrinsics;
    const double corners[4][2] = {{0, 0},
                                  {in.width_px - 1.0, 0},
                                  {0, in.height_px - 1.0},
                                  {in.width_px - 1.0, in.height_px - 1.0}};
    for (const auto& c : corners) {
      // Ray of the corner in W; where it meets the ground plane under the camera (or the far
      // clip when it points above the horizon).
      double ray_c[3] = {(c[0] - in.cx_px) / in.fx_px, (c[1] - in.cy_px) / in.fy_px, 1.0};
      // A barrel lens sees beyond the pinhole corners.
      if (in.distorted()) undistort_normalised(in, ray_c[0], ray_c[1], ray_c[0], ray_c[1]);
      double ray_r[3], ray_w[3];
      for (int r = 0; r < 3; ++r) {
        ray_r[r] = 0.0;
        for (int j = 0; j < 3; ++j) ray_r[r] += rc.R_robot_camera[r * 3 + j] * ray_c[j];
      }
      for (int r = 0; r < 3; ++r) {
        ray_w[r] = 0.0;
        for (int j = 0; j < 3; ++j) ray_w[r] += T[r * 4 + j] * ray_r[j];
      }
      const double len = std::sqrt(ray_w[0] * ray_w[0] + ray_w[1] * ray_w[1] + ray_w[2] * ray_w[2]);
      const double ground_z = terrain_->height_at(o[0], o[1]) - terrain_max_rise_m_;
      double t = reach_m / len;
      if (ray_w[2] < 0.0) {
        t = std::min(t, (ground_z - o[2]) / ray_w[2]);
      } else {
        // Above the horizon: everything within reach may be in view.
        for (int j = 0; j < 2; ++j) {
          lo[j] = std::min(lo[j], o[j] - reach_m);
          hi[j] = std::max(hi[j], o[j] + reach_m);
        }
      }
      for (int j = 0; j < 2; ++j) {
        lo[j] = std::min(lo[j], o[j] + t * ray_w[j]);
        hi[j] = std::max(hi[j], o[j] + t * ray_w[j]);
      }
    }
    const double pad_m = max_plant_radius_m_ + 0.05;
    const int i0 = std::max(0, static_cast<int>(std::floor((lo[0] - pad_m - grid_x0_m_) / kCellM)));
    const int i1 =
        std::min(grid_nx_ - 1, static_cast<int>(std::floor((hi[0] + pad_m - grid_x0_m_) / kCellM)));
    const int j0 = std::max(0, static_cast<int>(std::floor((lo[1] - pad_m - grid_y0_m_) / kCellM)));
    const int j1 =
        std::min(grid_ny_ - 1, static_cast<int>(std::floor((hi[1] + pad_m - grid_y0_m_) / kCellM)));
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        const std::size_t cell = static_cast<std::size_t>(j) * grid_nx_ + i;
        for (std::uint32_t p = cell_start_[cell]; p < cell_start_[cell + 1]; ++p) {
          view.plants.push_back(true_plants_[p]);
        }
      }
    }
    return true;
  }

  bool render_overview(int max_side_px, ImageView& image) override {
    if (!renderer_) return false;
    try {
      double T[16];
      physics_->robot_transform(T);
      renderer_->render_topdown(description_, T, std::max(64, max_side_px), overview_);
    } catch (const std::exception& e) {
      why_ = std::string("rendering failed: ") + e.what();
      return false;
    }
    overview_.stamp_s = time_s_;
    image = overview_.view();
    return true;
  }

 private:
  // Image formation beyond the plain render (camera_effects.hpp), per camera, and the pose
  // history motion blur reads.
  void start_camera_effects(std::uint64_t seed) {
    poses_.reset();
    for (int k = 0; k < 2; ++k) {
      effects_[k].reset();
      const CameraIntrinsics& lens =
          description_.camera(k == 0 ? CameraId::kFront : CameraId::kBack).intrinsics;
      if (render_ && CameraEffects::needed(camera_config_, lens)) {
        effects_[k] = std::make_unique<CameraEffects>(
            camera_config_, lens, stream_seed(seed, k == 0 ? "camera_front" : "camera_back"));
      }
    }
    if (render_ && camera_config_.exposure_time_s > 0.0) {
      poses_ = std::make_unique<PoseHistory>(camera_config_.exposure_time_s);
      record_pose();
    }
  }
  void record_pose() {
    double T[16];
    physics_->robot_transform(T);
    poses_->push(steps_ / physics_options_.rate_hz, T);
  }

  // The plants with their height, sorted into square cells (for true_view), once per start.
  void index_plants() {
    true_plants_.clear();
    cell_start_.clear();
    max_plant_radius_m_ = 0.0;
    grid_x0_m_ = terrain_->x0_m;
    grid_y0_m_ = terrain_->y0_m;
    grid_nx_ =
        std::max(1, static_cast<int>(std::ceil((terrain_->x_max_m() - grid_x0_m_) / kCellM)));
    grid_ny_ =
        std::max(1, static_cast<int>(std::ceil((terrain_->y_max_m() - grid_y0_m_) / kCellM)));
    auto cell_of = [&](const Plant& p) {
      const int i = std::clamp(static_cast<int>((p.x_m - grid_x0_m_) / kCellM), 0, grid_nx_ - 1);
      const int j = std::clamp(static_cast<int>((p.y_m - grid_y0_m_) / kCellM), 0, grid_ny_ - 1);
      return static_cast<std::size_t>(j) * grid_nx_ + i;
    };
    cell_start_.assign(static_cast<std::size_t>(grid_nx_) * grid_ny_ + 1, 0);
    for (const Plant& p : field_->plants) ++cell_start_[cell_of(p) + 1];
    for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    true_plants_.resize(field_->plants.size());
    terrain_max_rise_m_ = 0.0;
    for (int j = 0; j < terrain_->ny; ++j) {
      for (int i = 0; i < terrain_->nx; ++i) {
        terrain_max_rise_m_ =
            std::max(terrain_max_rise_m_, std::fabs(static_cast<double>(terrain_->at(i, j))));
      }
    }
    terrain_max_rise_m_ *= 2.0;
    for (const Plant& p : field_->plants) {
      TruePlant t;
      // The plant's heart, where a camera sees the middle of the plant.
      const PlantHeart heart = plant_heart(p, field_->config);
      t.x_m = p.x_m + heart.dx_m;
      t.y_m = p.y_m + heart.dy_m;
      t.z_m = terrain_->height_at(p.x_m, p.y_m) + heart.dz_m;
      t.radius_m = p.radius_m;
      t.row = p.row;
      max_plant_radius_m_ = std::max(max_plant_radius_m_, p.radius_m);
      true_plants_[fill[cell_of(p)]++] = t;
    }
  }

  // Gains of the body-velocity PI (per unit error: m/s per m/s, rad/s per rad/s, and per
  // second for the integral terms); integral limits in m and rad.
  static constexpr double kKpV = 0.3, kKiV = 2.0, kMaxIntegralV = 0.3;
  static constexpr double kKpW = 0.5, kKiW = 4.0, kMaxIntegralW = 0.5;

  PhysicsOptions physics_options_;
  bool velocity_feedback_ = true;
  double integral_v_ = 0.0, integral_w_ = 0.0;
  RenderOptions render_options_;
  double settle_time_s_ = 0.5;
  std::string egl_platform_ = "auto";
  double exposure_std_ = 0.0;
  double image_noise_std_ = 0.0;
  bool render_ = true;

  const Robot* robot_ = nullptr;
  RobotDescription description_;
  std::unique_ptr<Field> field_;
  GroundTruth ground_truth_;
  std::unique_ptr<Terrain> terrain_;
  std::unique_ptr<PhysicsWorld> physics_;
  std::unique_ptr<EglContext> egl_;
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<Rng> image_rng_;
  std::unique_ptr<ImageNoise> noise_;
  CameraEffectsConfig camera_config_;
  std::unique_ptr<CameraEffects> effects_[2];
  std::unique_ptr<PoseHistory> poses_;
  // Plants sorted by cell of kCellM (for true_view): cell c holds [cell_start_[c],
  // cell_start_[c + 1]) of true_plants_.
  static constexpr double kCellM = 1.0;
  std::vector<TruePlant> true_plants_;
  std::vector<std::uint32_t> cell_start_;
  double grid_x0_m_ = 0.0, grid_y0_m_ = 0.0;
  int grid_nx_ = 1, grid_ny_ = 1;
  double max_plant_radius_m_ = 0.0;
  double terrain_max_rise_m_ = 0.0;
  double frame_T_[2][16] = {};
  long steps_ = 0;
  double time_s_ = 0.0;
  VelocityCommand target_, current_;
  Image frames_[2], overview_;
  long frame_step_[2] = {-1, -1};
  std::string why_;
  bool stopped_ = true;
};

}  // namespace

CROPNAV_EXPORT_PLUGIN(backend, "sim", SimBackend,
                      "simulator: procedural crop field, Bullet terrain, EGL-rendered cameras")
