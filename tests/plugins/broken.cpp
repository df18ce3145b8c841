// Deliberately broken plugin libraries: the host must refuse each one cleanly, with a message
// naming the file, what it expected and what it found. One library per BROKEN_* define.
#include <stdexcept>

#include "cropnav/core/plugin.hpp"

namespace {

class ThrowingDetector final : public cropnav::Detector {
 public:
  cropnav::ParamSpecs parameters() const override {
    return {cropnav::ParamSpec::Double("threshold", 1.0, "", 0.0, 10.0, "anything")};
  }
  void configure(const cropnav::ParamSet&) override {
    throw std::invalid_argument("threshold can not be used with this camera");
  }
  void detect(const cropnav::ImageView&, const cropnav::DetectOptions&,
              cropnav::Detections& out) override {
    out.clear();
  }
};

}  // namespace

#if defined(BROKEN_WRONG_ABI)
extern "C" BOOST_SYMBOL_EXPORT const cropnav::PluginInfo* cropnav_plugin_info() {
  static const cropnav::PluginInfo info{cropnav::kAbiVersion + 41, "detector", "wrong_abi",
                                        CROPNAV_BUILD_FINGERPRINT, "ABI from the future"};
  return &info;
}
extern "C" BOOST_SYMBOL_EXPORT cropnav::Detector* cropnav_create_detector() {
  return new ThrowingDetector();
}
#elif defined(BROKEN_BAD_FINGERPRINT)
extern "C" BOOST_SYMBOL_EXPORT const cropnav::PluginInfo* cropnav_plugin_info() {
  static const cropnav::PluginInfo info{cropnav::kAbiVersion, "detector", "bad_fingerprint",
                                        "compiler=msvc-19;cxx11abi=0;core=0.0.1",
                                        "built by another toolchain"};
  return &info;
}
extern "C" BOOST_SYMBOL_EXPORT cropnav::Detector* cropnav_create_detector() {
  return new ThrowingDetector();
}
#elif defined(BROKEN_MISSING_FACTORY)
extern "C" BOOST_SYMBOL_EXPORT const cropnav::PluginInfo* cropnav_plugin_info() {
  static const cropnav::PluginInfo info{cropnav::kAbiVersion, "detector", "missing_factory",
                                        CROPNAV_BUILD_FINGERPRINT, "forgot its factory"};
  return &info;
}
#elif defined(BROKEN_WRONG_KIND)
// Installed as libcropnav_detector_wrong_kind.so, but says it is a controller.
extern "C" BOOST_SYMBOL_EXPORT const cropnav::PluginInfo* cropnav_plugin_info() {
  static const cropnav::PluginInfo info{cropnav::kAbiVersion, "controller", "wrong_kind",
                                        CROPNAV_BUILD_FINGERPRINT, "a controller in disguise"};
  return &info;
}
extern "C" BOOST_SYMBOL_EXPORT cropnav::Detector* cropnav_create_detector() {
  return new ThrowingDetector();
}
#elif defined(BROKEN_CONFIGURE_THROWS)
CROPNAV_EXPORT_PLUGIN(detector, "configure_throws", ThrowingDetector, "throws from configure()")
#elif defined(BROKEN_NOT_A_PLUGIN)
// A shared library with no cropnav exports at all.
extern "C" BOOST_SYMBOL_EXPORT int some_unrelated_function() { return 42; }
#endif
