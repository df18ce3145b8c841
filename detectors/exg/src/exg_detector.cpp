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
  // One row of large plants near the camera, wider than max_blob_width_frac, gives centres
  // (closed_canopy.yaml at stage 0.8); chosen on CRBD dev (0.8 keeps 56/60, 0.7 and below
  // lose 062: a net of weeds) and one rendered start view, not on the runs.
  d.canopy.solid_min_fill = 0.8;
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
