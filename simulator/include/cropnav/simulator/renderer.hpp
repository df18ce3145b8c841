// Headless OpenGL rendering of the field through EGL: no window, no X server. Mesa's software
// renderer (surfaceless platform) on CPU-only machines, the NVIDIA EGL device when present.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "cropnav/core/types.hpp"
#include "cropnav/simulator/field.hpp"
#include "cropnav/simulator/terrain.hpp"
#include "cropnav/simulator/world_params.hpp"

namespace cropnav::sim {

/// An OpenGL 3.3 core context with no surface. Throws std::runtime_error naming each platform
/// tried and why it failed.
class EglContext {
 public:
  /// platform: "auto", "device", "surfaceless" or "default"; the environment variable
  /// CROPNAV_EGL_PLATFORM, when set, takes its place. Sets LP_NUM_THREADS for Mesa's llvmpipe
  /// (twice the usable CPUs) unless it is set already, and turns Mesa's on-disk shader cache off
  /// (MESA_SHADER_CACHE_DISABLE=true) unless a MESA_SHADER_CACHE_* variable is set.
  explicit EglContext(const std::string& platform = "auto");
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;
  void make_current() const;
  /// "platform=...; GL_VENDOR / GL_RENDERER / GL_VERSION".
  const std::string& description() const { return description_; }

 private:
  void* display_ = nullptr;
  void* context_ = nullptr;
  std::string description_;
};

/// The robot's chassis as a box in the robot frame (origin on the ground between the wheels):
/// the cameras do not draw the robot, but it casts a shadow into their view.
struct RobotBox {
  double length_m = 0.0;  // 0: no robot shadow
  double width_m = 0.0;
  double height_m = 0.0;
  double clearance_m = 0.0;
};

struct RenderOptions {
  LightConfig light;
  SoilConfig soil;
  std::uint64_t seed = 1;  // run seed: clod texture, wet patches, stones and straw
  RobotBox robot_box;
  double near_clip_m = 0.03;
  double far_clip_m = 30.0;
};

struct RenderStats {
  int chunks_total = 0;
  int chunks_tested = 0;  // chunks under the view's ground box, tested against the frustum
  int chunks_drawn = 0;
  long triangles_drawn = 0;
  // Wall time of the last frame's stages, seconds: GL calls, rasterising (glFinish), pixel
  // read-back, RGBA -> RGB.
  double submit_s = 0.0;
  double raster_s = 0.0;
  double readback_s = 0.0;
  double convert_s = 0.0;
  double shadow_s = 0.0;  // GL calls of the shadow map's depth pass (included in submit_s)
  int shadow_chunks_drawn = 0;
};

/// Draws terrain, plants and weeds. Geometry lives in GPU buffers split into square chunks,
/// culled against the view frustum, so a frame costs what the camera sees, not the field size.
class Renderer {
 public:
  /// Needs `context`, which must outlive the renderer. Uploads the whole field once.
  Renderer(const EglContext& context, const Field& field, const Terrain& terrain,
           const RenderOptions& options);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Renders what `camera` sees with the robot at T_world_robot (row-major 4x4) into `out`
  /// (kRgb8, row 0 = top). exposure_gain scales the shading.
  void render_camera(const CameraSetup& camera, const double T_world_robot[16],
                     double exposure_gain, Image& out);
  /// A top view of the whole field (orthographic) with the robot footprint, longest side
  /// max_side_px.
  void render_topdown(const RobotDescription& robot, const double T_world_robot[16],
                      int max_side_px, Image& out);
  const RenderStats& last_stats() const { return stats_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  RenderStats stats_;
};

}  // namespace cropnav::sim
