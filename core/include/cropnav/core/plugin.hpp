// The plugin SDK: the four plugin interfaces, the C-shaped info record every plugin library
// exports, and CROPNAV_EXPORT_PLUGIN, which writes both exports.
#pragma once

#include <boost/config.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "cropnav/core/params.hpp"
#include "cropnav/core/types.hpp"

namespace cropnav {

class StopToken;  // cropnav/core/run_loop.hpp

/// Bumped whenever an interface below or a type in types.hpp/params.hpp changes layout.
constexpr std::uint32_t kAbiVersion = 5;
#define CROPNAV_CORE_VERSION "0.1.0"

#define CROPNAV_STRINGIFY_(x) #x
#define CROPNAV_STRINGIFY(x) CROPNAV_STRINGIFY_(x)
#if defined(__clang__)
#define CROPNAV_COMPILER_ID "clang-" __clang_version__
#elif defined(__GNUC__)
#define CROPNAV_COMPILER_ID "gcc-" __VERSION__
#else
#define CROPNAV_COMPILER_ID "unknown"
#endif
/// What must match between the host and a plugin for C++ types to cross safely.
#define CROPNAV_BUILD_FINGERPRINT \
  "compiler=" CROPNAV_COMPILER_ID \
  ";cxx11abi=" CROPNAV_STRINGIFY(_GLIBCXX_USE_CXX11_ABI) ";core=" CROPNAV_CORE_VERSION

enum class PluginKind : int { kDetector = 0, kController = 1, kRobot = 2, kBackend = 3 };
const char* to_string(PluginKind kind);
/// Parses "detector", "controller", "robot", "backend"; returns false otherwise.
bool parse_plugin_kind(const std::string& text, PluginKind& kind);

/// Exported by every plugin library as `cropnav_plugin_info`. Plain C layout so the host can
/// read it before trusting anything else in the library.
extern "C" struct PluginInfo {
  std::uint32_t abi_version;
  const char* kind;         // "detector", "controller", "robot" or "backend"
  const char* name;         // the name scenarios use, e.g. "exg"
  const char* fingerprint;  // CROPNAV_BUILD_FINGERPRINT of the plugin's build
  const char* summary;      // one line for `cropnav plugins`
};

/// Base of every plugin. Plugins may throw (std::exception) only from configure(); the host
/// catches at the boundary either way.
class BOOST_SYMBOL_VISIBLE Plugin {
 public:
  virtual ~Plugin();
  /// The parameters this plugin accepts, with defaults, units and ranges.
  virtual ParamSpecs parameters() const = 0;
  /// Called once, with values the host validated against parameters() (defaults filled in).
  virtual void configure(const ParamSet& params) = 0;
};

class Backend;

struct DetectOptions {
  bool want_mask = false;  // fill Detections::mask (for overlays)
};

/// Camera frame -> plant centres (and, for multi-row detectors, row lines).
class BOOST_SYMBOL_VISIBLE Detector : public Plugin {
 public:
  ~Detector() override;
  /// Must accept kRgb8, kBgr8 and kGray8 frames of any size; a frame it cannot use gives
  /// empty detections, never an exception.
  virtual void detect(const ImageView& frame, const DetectOptions& options, Detections& out) = 0;

  // Simulation only: a detector that reads the simulator's ground truth instead of pixels
  // (Backend::true_view). The host refuses it on a backend that is not simulated() and hands
  // it the backend, which outlives the detector, before the run.
  virtual bool simulation_only() const { return false; }
  virtual void attach_simulator(const Backend& /*backend*/) {}
};

/// What the controller sees each tick.
struct ControlInput {
  RowFeature feature;
  CameraId camera = CameraId::kFront;
  CameraSetup camera_setup;  // the mount and intrinsics the robot describes
  double v_ref_mps = 0.5;    // signed forward speed in R: negative drives backwards
  double max_yaw_rate_radps = 1.0;
  double stamp_s = 0.0;
};

/// What the controller answers each tick. valid = false says "no valid control" (a singular
/// law, a non-finite feature); the host then holds a safe command (no turning at the current
/// speed) and counts the tick, so `command` is ignored.
struct ControlOutput {
  VelocityCommand command;
  bool valid = true;
  std::string reason;  // why there is no valid control, e.g. "singular: J_omega = 0"
};

/// Row feature -> velocity command.
class BOOST_SYMBOL_VISIBLE Controller : public Plugin {
 public:
  ~Controller() override;
  /// Forget any state (called when the camera or the tracked row changes).
  virtual void reset() = 0;
  virtual ControlOutput compute(const ControlInput& input) = 0;
};

/// Geometry, masses, wheels, camera mounts, limits and drive mixing of one robot.
class BOOST_SYMBOL_VISIBLE Robot : public Plugin {
 public:
  ~Robot() override;
  virtual RobotDescription describe() const = 0;
  /// Body command -> wheel speeds.
  virtual WheelCommand mix(const VelocityCommand& command) const = 0;
};

/// Simulation only: a plant where the simulator placed it, world frame W.
struct TruePlant {
  double x_m = 0.0, y_m = 0.0;
  double z_m = 0.0;  // height of the plant's centre (the ground under it plus the rosette)
  double radius_m = 0.0;
  int row = -1;  // -1: weed
};

/// Simulation only: the truth behind one frame that grab() returned.
struct TrueView {
  CameraSetup camera;             // mount and intrinsics of the camera that took it
  double T_world_robot[16] = {};  // true robot pose at capture, row-major 4x4
  double near_clip_m = 0.03;      // the simulated camera's clipping distances
  double far_clip_m = 30.0;
  std::vector<TruePlant> plants;  // at least every plant the camera can see (a superset)
};

/// A world that its keys' own ranges allow but that the backend could not build or drive: two
/// keys that contradict each other, a robot that does not fit the rows, too much memory.
struct ParamIssue {
  /// The `world` key to blame, dotted as in world_parameters() ("plants.gap_min_m").
  std::string key;
  /// What is wrong, with the numbers, e.g. "0.2 m exceeds plants.gap_max_m (0.15 m)".
  std::string what;
  /// Other keys the rule reads: the host points at the first of `key`, then these, that the
  /// scenario sets (a rule broken by a default is located where the user changed something).
  std::vector<std::string> related_keys;
};

/// Produces camera frames and consumes velocity commands: a simulator or real hardware.
class BOOST_SYMBOL_VISIBLE Backend : public Plugin {
 public:
  ~Backend() override;
  /// Keys of the scenario's `world` section this backend understands (none by default).
  virtual ParamSpecs world_parameters() const { return {}; }
  /// The rules across keys (and against the robot that will drive) that start() would enforce,
  /// so loading a scenario (`cropnav check` as much as `run`) refuses what start() would.
  /// Called after configure() with the validated world (defaults filled in); empty: none.
  virtual std::vector<ParamIssue> validate_world(const ParamSet& /*world*/,
                                                 const RobotDescription& /*robot*/) const {
    return {};
  }
  /// Called once after configure(). `robot` is the robot plugin itself (for its description
  /// and drive mixing); it outlives the backend.
  virtual void start(const Robot& robot, const ParamSet& world, std::uint64_t seed) = 0;
  /// The host's stop request (SIGINT/SIGTERM), for backends that wait inside start(), grab()
  /// or step() (hardware held by an e-stop or a silent camera): they poll it and return early,
  /// so the loop sees the request within a tick. Plugins never install signal handlers.
  /// Called before start(); the token outlives the backend's run. Null: none.
  virtual void set_stop_token(const StopToken* /*token*/) {}
  /// Current time on the backend's clock (simulated or wall), seconds.
  virtual double now_s() const = 0;
  /// Capture one camera now. The view stays valid until the next grab() or step().
  /// Returns false when no frame is available (a hardware camera that stopped, say).
  virtual bool grab(CameraId camera, ImageView& frame) = 0;
  /// Command to apply from now on (the host has clamped it to the robot's limits).
  virtual void command(const VelocityCommand& command) = 0;
  /// Advance the clock by dt_s (a simulator integrates, hardware waits). Returns false when the
  /// backend can not go on (shutdown requested, connection lost); then why() says why.
  virtual bool step(double dt_s) = 0;
  virtual std::string why() const { return {}; }
  /// Bring the robot to a stop (zero velocity) and release resources. Safe to call twice.
  virtual void stop() {}

  // Simulation only: ground truth for the evaluator. The host never passes these to plugins.
  virtual const GroundTruth* ground_truth() const { return nullptr; }
  virtual bool true_pose(Pose3& /*pose*/) const { return false; }
  /// Simulation only (`cropnav render`): a top view of the whole world with the robot, longest
  /// side max_side_px. The view stays valid until the next call. False when there is none.
  virtual bool render_overview(int /*max_side_px*/, ImageView& /*image*/) { return false; }
  /// Simulation only: true for a simulator that answers true_view().
  virtual bool simulated() const { return false; }
  /// Simulation only: the camera, true pose and nearby plants behind `frame`, a view grab()
  /// returned that is still valid. False when the frame is not one of this backend's.
  virtual bool true_view(const ImageView& /*frame*/, TrueView& /*view*/) const { return false; }
};

}  // namespace cropnav

// Per-kind interface class used by CROPNAV_EXPORT_PLUGIN.
#define CROPNAV_KIND_CLASS_detector ::cropnav::Detector
#define CROPNAV_KIND_CLASS_controller ::cropnav::Controller
#define CROPNAV_KIND_CLASS_robot ::cropnav::Robot
#define CROPNAV_KIND_CLASS_backend ::cropnav::Backend

/// Exports the info record and the factory `cropnav_create_<KIND>` of one plugin.
/// KIND is one of detector, controller, robot, backend (unquoted); NAME and SUMMARY are strings.
#define CROPNAV_EXPORT_PLUGIN(KIND, NAME, CLASS, SUMMARY)                             \
  extern "C" BOOST_SYMBOL_EXPORT const ::cropnav::PluginInfo* cropnav_plugin_info() { \
    static const ::cropnav::PluginInfo info{::cropnav::kAbiVersion, #KIND, NAME,      \
                                            CROPNAV_BUILD_FINGERPRINT, SUMMARY};      \
    return &info;                                                                     \
  }                                                                                   \
  extern "C" BOOST_SYMBOL_EXPORT CROPNAV_KIND_CLASS_##KIND* cropnav_create_##KIND() { \
    return new CLASS();                                                               \
  }
