// What `cropnav render` writes: the scenario's world at the start pose, seen by each camera
// and from above, as PNG files.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "cropnav/core/config.hpp"

namespace cropnav::tools {

/// Writes an RGB8/BGR8/gray8 image as PNG (gray stays one channel), aside and renamed into
/// place (files.hpp). Throws OutputError "cannot write 'PATH': why" when that fails.
void write_png(const ImageView& view, const std::filesystem::path& path);

struct WrittenImage {
  std::filesystem::path path;
  int width_px = 0, height_px = 0;
};

struct StartViews {
  std::vector<WrittenImage> images;  // front.png, back.png, then topdown.png when written
  bool has_top_view = false;         // false: the backend renders no top view
};

/// Starts the scenario's backend (its seed), writes DIR/front.png and DIR/back.png and, when
/// the backend renders one, DIR/topdown.png (longest side topdown_px), then stops it. DIR must
/// exist. Throws ConfigError "SCENARIO_LABEL: why" when the backend refuses the world, and
/// std::runtime_error for a camera without a frame or a file not written.
StartViews write_start_views(const Scenario& scenario, const std::string& scenario_label,
                             const std::filesystem::path& dir, int topdown_px);

}  // namespace cropnav::tools
