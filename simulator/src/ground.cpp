#include "ground.hpp"

#include <algorithm>
#include <cmath>

#include "cropnav/simulator/rng.hpp"

namespace cropnav::sim {

namespace {

double clamp01(double v) { return std::min(1.0, std::max(0.0, v)); }

double smoothstep(double e0, double e1, double x) {
  const double t = clamp01((x - e0) / (e1 - e0));
  return t * t * (3.0 - 2.0 * t);
}

double unit_hash(std::uint64_t seed, std::int64_t ix, std::int64_t iy) {
  const std::uint64_t h =
      mix64(seed ^ mix64(static_cast<std::uint64_t>(ix) * 0x9E3779B97F4A7C15ull ^
                         static_cast<std::uint64_t>(iy)));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

// Value noise in [0, 1] with unit lattice spacing, smooth (C1) between lattice points.
double value_noise(std::uint64_t seed, double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double tx = smoothstep(0.0, 1.0, x - fx), ty = smoothstep(0.0, 1.0, y - fy);
  const double a = unit_hash(seed, ix, iy), b = unit_hash(seed, ix + 1, iy);
  const double c = unit_hash(seed, ix, iy + 1), d = unit_hash(seed, ix + 1, iy + 1);
  return (a + (b - a) * tx) * (1.0 - ty) + (c + (d - c) * tx) * ty;
}

// Channel of an sRGB-ish black-body fit (Tanner Helland's curves, 0..255), t = kelvin / 100.
void black_body(double kelvin, double rgb[3]) {
  const double t = kelvin / 100.0;
  rgb[0] = t <= 66.0 ? 255.0 : 329.698727446 * std::pow(t - 60.0, -0.1332047592);
  rgb[1] = t <= 66.0 ? 99.4708025861 * std::log(t) - 161.1195681661
                     : 288.1221695283 * std::pow(t - 60.0, -0.0755148492);
  rgb[2] =
      t >= 66.0 ? 255.0 : (t <= 19.0 ? 0.0 : 138.5177312231 * std::log(t - 10.0) - 305.0447927307);
  for (int k = 0; k < 3; ++k) rgb[k] = std::min(255.0, std::max(0.0, rgb[k]));
}

}  // namespace

void light_color(double kelvin, float rgb[3]) {
  double c[3], white[3];
  black_body(kelvin, c);
  black_body(6500.0, white);
  for (int k = 0; k < 3; ++k) c[k] /= white[k];
  const double luma = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
  for (int k = 0; k < 3; ++k) rgb[k] = static_cast<float>(c[k] / luma);
}

SoilPainter::SoilPainter(const SoilConfig& config, const Field& field, const Terrain& terrain,
                         std::uint64_t seed)
    : config_(config), field_(&field), wet_seed_(stream_seed(seed, "soil.wet")) {
  if (config.wet_fraction >= 1.0) {
    wet_threshold_ = -1.0;
  } else if (config.wet_fraction > 0.0) {
    // The threshold that makes the wanted share of the ground wet: a quantile of the noise
    // over random points of the terrain.
    Rng rng(stream_seed(seed, "soil.wet.sample"));
    std::vector<double> samples(4096);
    for (double& s : samples) {
      s = wet_noise(rng.uniform(terrain.x0_m, terrain.x_max_m()),
                    rng.uniform(terrain.y0_m, terrain.y_max_m()));
    }
    const std::size_t k =
        std::min(samples.size() - 1, static_cast<std::size_t>((1.0 - config.wet_fraction) *
                                                              static_cast<double>(samples.size())));
    std::nth_element(samples.begin(), samples.begin() + static_cast<std::ptrdiff_t>(k),
                     samples.end());
    wet_threshold_ = samples[k];
  }
  const int n = config.tramline_every_rows;
  if (n > 0) {
    for (std::size_t r = 0; r + 1 < field.rows.size(); ++r) {
      if ((r + 1) % static_cast<std::size_t>(n) == 0) {
        tramline_y_.push_back(0.5 * (field.rows[r].lateral_m + field.rows[r + 1].lateral_m));
      }
    }
  }
}

double SoilPainter::wet_noise(double x_m, double y_m) const {
  const double s = 1.0 / config_.wet_patch_size_m;
  return 0.65 * value_noise(wet_seed_, x_m * s, y_m * s) +
         0.35 * value_noise(wet_seed_ ^ 0x5bd1e995ull, 2.3 * x_m * s + 17.1, 2.3 * y_m * s - 5.7);
}

double SoilPainter::tramline_weight(double x_m, double y_m) const {
  if (tramline_y_.empty() || x_m < 0.0 || x_m > field_->config.row_length_m) return 0.0;
  const double lateral = y_m - field_->shape_offset_m(x_m);
  const double half_m = 0.5 * config_.tramline_width_m, edge_m = 0.015;
  double w = 0.0;
  for (double t : tramline_y_) {
    w = std::max(w, clamp01((half_m + edge_m - std::abs(lateral - t)) / (2.0 * edge_m)));
  }
  return w;
}

double SoilPainter::headland_weight(double x_m) const {
  if (config_.headland == HeadlandSurface::kSoil) return 0.0;
  const double edge_m = 0.05;
  return std::max(clamp01(-x_m / edge_m), clamp01((x_m - field_->config.row_length_m) / edge_m));
}

void SoilPainter::paint(double x, double y, int i, int j, float rgb[3],
                        float& texture_weight) const {
  // Large-scale variation of soil moisture and tint plus per-vertex grain (clods), both fixed
  // to the ground; baked into the vertices so they cost nothing per pixel.
  const double v = std::sin(0.9 * x + 1.7 * std::sin(0.35 * y)) *
                   std::cos(0.7 * y + 0.8 * std::sin(0.5 * x));  // -1..1
  const std::uint64_t h =
      mix64((static_cast<std::uint64_t>(i) << 32) ^ static_cast<std::uint64_t>(j));
  const double u = static_cast<double>(h >> 11) * 0x1.0p-53;
  const double base[3] = {config_.color_r, config_.color_g, config_.color_b};
  const double tint = 1.0 + config_.color_variation * v;
  const double grain = 1.0 + config_.grain * (2.0 * u - 1.0);
  double c[3];
  for (int k = 0; k < 3; ++k) c[k] = base[k] * tint * grain;
  double texture = 1.0;

  const double track = tramline_weight(x, y);
  if (track > 0.0) {
    // A wheel track: pressed smooth and darker, almost no grain.
    const double smooth_grain = 1.0 + 0.25 * config_.grain * (2.0 * u - 1.0);
    for (int k = 0; k < 3; ++k) {
      const double pressed = base[k] * tint * smooth_grain * 0.8;
      c[k] += track * (pressed - c[k]);
    }
    texture *= 1.0 - 0.75 * track;
  }
  const double headland = headland_weight(x);
  if (headland > 0.0) {
    double s[3];
    if (config_.headland == HeadlandSurface::kCompacted) {
      // Driven-over ground: darker, greyer, smooth.
      const double luma = 0.3 * base[0] + 0.59 * base[1] + 0.11 * base[2];
      const double g = 1.0 + 0.3 * config_.grain * (2.0 * u - 1.0);
      for (int k = 0; k < 3; ++k) s[k] = (0.7 * base[k] + 0.3 * luma) * 0.82 * g;
    } else {
      // Grass: green clumps of varying shade with some soil showing through.
      const double green[3] = {0.20, 0.36, 0.10};
      const double clump = 1.0 + 0.35 * (2.0 * u - 1.0);
      const double u2 = unit_hash(h, 1, 2);
      const double soil_share = u2 < 0.15 ? 0.6 : 0.0;
      for (int k = 0; k < 3; ++k) s[k] = green[k] * clump + soil_share * (c[k] - green[k] * clump);
    }
    for (int k = 0; k < 3; ++k) c[k] += headland * (s[k] - c[k]);
    texture *= 1.0 - 0.6 * headland;
  }
  if (wet_threshold_ < 1.5) {
    // Wet ground (on top of tracks and headland): darker, a little more saturated, smoother.
    const double wet = smoothstep(wet_threshold_ - 0.02, wet_threshold_ + 0.02, wet_noise(x, y));
    const double dark[3] = {0.60, 0.58, 0.55};
    for (int k = 0; k < 3; ++k) c[k] *= 1.0 - wet * (1.0 - dark[k]);
    texture *= 1.0 - 0.5 * wet;
  }
  for (int k = 0; k < 3; ++k) rgb[k] = static_cast<float>(clamp01(c[k]));
  texture_weight = static_cast<float>(texture);
}

std::vector<std::uint8_t> clod_texture(std::uint64_t seed) {
  constexpr int n = kClodTexturePx;
  Rng rng(stream_seed(seed, "soil.texture"));
  std::vector<double> sum(static_cast<std::size_t>(n) * n, 0.0);
  // Octaves of periodic value noise, coarse clods (16 texels) down to crumbs (2 texels).
  const int cells[] = {4, 8, 16, 32};
  const double weights[] = {0.35, 0.30, 0.20, 0.15};
  for (int o = 0; o < 4; ++o) {
    const int m = cells[o];
    std::vector<double> lattice(static_cast<std::size_t>(m) * m);
    for (double& l : lattice) l = rng.uniform();
    const double texels_per_cell = static_cast<double>(n) / m;
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        const double gx = x / texels_per_cell, gy = y / texels_per_cell;
        const int ix = static_cast<int>(gx), iy = static_cast<int>(gy);
        const double tx = smoothstep(0.0, 1.0, gx - ix), ty = smoothstep(0.0, 1.0, gy - iy);
        auto at = [&](int a, int b) {
          return lattice[static_cast<std::size_t>(b % m) * m + static_cast<std::size_t>(a % m)];
        };
        const double top = at(ix, iy) + (at(ix + 1, iy) - at(ix, iy)) * tx;
        const double bottom = at(ix, iy + 1) + (at(ix + 1, iy + 1) - at(ix, iy + 1)) * tx;
        sum[static_cast<std::size_t>(y) * n + x] += weights[o] * (top + (bottom - top) * ty);
      }
    }
  }
  double mean = 0.0, var = 0.0;
  for (double s : sum) mean += s;
  mean /= static_cast<double>(sum.size());
  for (double s : sum) var += (s - mean) * (s - mean);
  const double sd = std::sqrt(var / static_cast<double>(sum.size())) + 1e-9;
  std::vector<std::uint8_t> texels(sum.size());
  for (std::size_t k = 0; k < sum.size(); ++k) {
    const double z = std::max(-1.0, std::min(1.0, (sum[k] - mean) / (2.5 * sd)));
    const double crumb = 12.0 * (2.0 * rng.uniform() - 1.0);
    texels[k] = static_cast<std::uint8_t>(
        std::lround(std::max(0.0, std::min(255.0, 128.0 + 115.0 * z + crumb))));
  }
  return texels;
}

void append_ground_items(std::vector<Vertex>& out, Aabb& box, const SoilConfig& config,
                         const Terrain& terrain, std::uint64_t seed, double x0_m, double y0_m,
                         double cell_m, int cx, int cy) {
  const std::uint64_t cell_key =
      (static_cast<std::uint64_t>(static_cast<std::uint32_t>(cx)) << 32) |
      static_cast<std::uint32_t>(cy);
  Rng rng(mix64(stream_seed(seed, "soil.items") ^ mix64(cell_key)));
  const double area_m2 = cell_m * cell_m;
  // Both counts first, in a fixed order, so one density never moves the other's items.
  const int stones =
      static_cast<int>(std::floor(config.stone_density_per_m2 * area_m2 + rng.uniform()));
  const int straws =
      static_cast<int>(std::floor(config.straw_density_per_m2 * area_m2 + rng.uniform()));
  const double lo_x = x0_m + cx * cell_m, lo_y = y0_m + cy * cell_m;
  auto inside = [&](double x, double y) { return terrain.contains(x, y); };
  auto push = [&](const double a[3], const double b[3], const double c[3], const float col[3]) {
    push_triangle(out, a, b, c, col);
    for (const double* p : {a, b, c}) box.add(p[0], p[1], p[2]);
  };
  Rng stone_rng(rng.next());
  for (int s = 0; s < stones; ++s) {
    const double x = lo_x + stone_rng.uniform() * cell_m, y = lo_y + stone_rng.uniform() * cell_m;
    const double d = stone_rng.uniform(config.stone_size_min_m, config.stone_size_max_m);
    const double height = d * stone_rng.uniform(0.25, 0.45);
    const double rot = stone_rng.uniform(0.0, 2.0 * M_PI);
    const double grey = stone_rng.uniform(0.42, 0.70);
    const double warm = stone_rng.uniform(-0.04, 0.06);
    constexpr int kSides = 7;
    double radius[kSides];
    for (double& r : radius) r = 0.5 * d * stone_rng.uniform(0.7, 1.0);
    if (!inside(x, y)) continue;
    const double z0 = terrain.height_at(x, y);
    // A low dome: rim sunk into the soil, a shoulder ring, a top point.
    double rim[kSides][3], shoulder[kSides][3];
    for (int k = 0; k < kSides; ++k) {
      const double a = rot + 2.0 * M_PI * k / kSides;
      const double px = x + radius[k] * std::cos(a), py = y + radius[k] * std::sin(a);
      rim[k][0] = px;
      rim[k][1] = py;
      rim[k][2] = z0 - 0.001;
      shoulder[k][0] = x + 0.65 * (px - x);
      shoulder[k][1] = y + 0.65 * (py - y);
      shoulder[k][2] = z0 + 0.75 * height;
    }
    const double top[3] = {x, y, z0 + height};
    for (int k = 0; k < kSides; ++k) {
      const int k1 = (k + 1) % kSides;
      const float side[3] = {static_cast<float>(grey * (1.0 + warm) * 0.92),
                             static_cast<float>(grey * 0.92),
                             static_cast<float>(grey * (1.0 - warm) * 0.92)};
      const float cap[3] = {static_cast<float>(grey * (1.0 + warm)), static_cast<float>(grey),
                            static_cast<float>(grey * (1.0 - warm))};
      push(rim[k], rim[k1], shoulder[k1], side);
      push(rim[k], shoulder[k1], shoulder[k], side);
      push(shoulder[k], shoulder[k1], top, cap);
    }
  }
  Rng straw_rng(rng.next());
  for (int s = 0; s < straws; ++s) {
    const double x = lo_x + straw_rng.uniform() * cell_m, y = lo_y + straw_rng.uniform() * cell_m;
    const double length = config.straw_length_m * straw_rng.uniform(0.5, 1.5);
    const double half_w = 0.5 * straw_rng.uniform(0.003, 0.006);
    const double rot = straw_rng.uniform(0.0, 2.0 * M_PI);
    const double lift = straw_rng.uniform(0.0, 0.006);
    const double shade = straw_rng.uniform(0.85, 1.1);
    if (!inside(x, y)) continue;
    const double dx = std::cos(rot), dy = std::sin(rot);
    const float col[3] = {static_cast<float>(std::min(1.0, 0.80 * shade)),
                          static_cast<float>(std::min(1.0, 0.70 * shade)),
                          static_cast<float>(std::min(1.0, 0.46 * shade))};
    // Two segments with the middle lifted a little (a straw rarely lies quite flat).
    double p[3][2][3];
    for (int k = 0; k < 3; ++k) {
      const double t = (k - 1) * 0.5 * length;
      const double px = x + t * dx, py = y + t * dy;
      const double z = terrain.height_at(px, py) + 0.002 + (k == 1 ? lift : 0.0);
      for (int side = 0; side < 2; ++side) {
        const double o = side == 0 ? -half_w : half_w;
        p[k][side][0] = px - o * dy;
        p[k][side][1] = py + o * dx;
        p[k][side][2] = z;
      }
    }
    for (int k = 0; k < 2; ++k) {
      push(p[k][0], p[k][1], p[k + 1][1], col);
      push(p[k][0], p[k + 1][1], p[k + 1][0], col);
    }
  }
}

}  // namespace cropnav::sim
