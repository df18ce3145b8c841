// The `exg` detector plugin: the paper's detector. Excess Green, Otsu, morphology, connected
// components -> plant centres with their areas. Rows are left to the row fit of the caller.
#include "cropnav/core/plugin.hpp"
#include "cropnav/exg/vegetation.hpp"

namespace cropnav::exg {
namespace {

// exg keeps 2 px wide leaves of small seedlings (a 3 px opening erases them at 320x240):
// its single row fit gains from every plant, while the hough comb wants a cleaner mask.
VegetationParams exg_defaults() {
  VegetationParams d;
  d.open_px = 2;
  return d;
}

class ExgDetector final : public Detector {
 public:
  ParamSpecs parameters() const override { return specs_of(exg_defaults()); }

  void configure(const ParamSet& params) override {
    params_ = config_from<VegetationParams>(params);
  }

  void detect(const ImageView& frame, const DetectOptions& options, Detections& out) override {
    out.clear();
    const cv::Mat image = wrap_color_view(frame);  // empty for gray or broken views
    segment_vegetation(image, params_, scratch_, result_, frame.format);
    out.plants = result_.plants;
    if (options.want_mask && !frame.empty())
      export_mask(result_.mask, frame.width, frame.height, out);
  }

 private:
  VegetationParams params_ = exg_defaults();
  VegetationScratch scratch_;
  VegetationResult result_;
};

}  // namespace
}  // namespace cropnav::exg

CROPNAV_EXPORT_PLUGIN(detector, "exg", ::cropnav::exg::ExgDetector,
                      "Excess Green + Otsu + connected components: plant centres")
