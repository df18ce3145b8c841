#include "plant_mesh.hpp"

#include <cmath>

#include "cropnav/simulator/rng.hpp"

namespace cropnav::sim {

void push_triangle(std::vector<Vertex>& out, const double a[3], const double b[3],
                   const double c[3], const float color[3]) {
  double u[3], v[3], n[3];
  for (int k = 0; k < 3; ++k) {
    u[k] = b[k] - a[k];
    v[k] = c[k] - a[k];
  }
  n[0] = u[1] * v[2] - u[2] * v[1];
  n[1] = u[2] * v[0] - u[0] * v[2];
  n[2] = u[0] * v[1] - u[1] * v[0];
  double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (len < 1e-15) {
    n[0] = n[1] = 0.0;
    n[2] = len = 1.0;
  }
  if (n[2] < 0) len = -len;  // face up, for consistent two-sided lighting
  for (const double* p : {a, b, c}) {
    Vertex vert{};
    for (int k = 0; k < 3; ++k) {
      vert.pos[k] = static_cast<float>(p[k]);
      vert.normal[k] = static_cast<float>(n[k] / len);
      vert.color[k] = color[k];
    }
    out.push_back(vert);
  }
}

namespace {

constexpr double kLiftM = 0.001;  // keeps flat leaves in front of the soil

// Colour of a leaf of green `base + gain · shade`, turned towards chlorotic yellow by
// `yellowing` (0..1).
void leaf_color(const double base[3], const double gain[3], double shade, double yellowing,
                float out[3]) {
  static const double kYellow[3] = {0.62, 0.56, 0.16};
  for (int k = 0; k < 3; ++k) {
    double c = base[k] + gain[k] * shade;
    if (yellowing > 0.0) c = c * (1.0 - yellowing) + kYellow[k] * yellowing;
    out[k] = static_cast<float>(c);
  }
}

// Yellowing of one leaf: older leaves (age 1) yellow first.
double leaf_yellowing(const Plant& p, double age, Rng& tint_rng) {
  if (p.yellowing <= 0.0) return 0.0;
  return std::clamp(p.yellowing * (0.5 + age) * tint_rng.uniform(0.7, 1.3), 0.0, 1.0);
}

// How a rosette species' leaves look.
struct RosetteStyle {
  double variation;       // relative random variation of leaf length and direction
  double width_ratio;     // leaf width / length
  double width_exponent;  // profile sin(π t)^e: small = broad and round
  double widest_skew;     // profile of t^skew: < 1 moves the widest part towards the tip
  double rise_ratio;      // arch height / leaf length
  double arch;            // z = rise · sin(arch · π t) (0.85: arching, drooping tip)
  double fold_ratio;      // edges sit fold_ratio · half-width below the midrib (< 0: cupped)
  double petiole;         // share of the length before the blade starts
  double inner_ring;      // every second leaf this much shorter (a head's inner leaves); 0: none
  int segments;
  double base[3], gain[3];  // colour: base + gain · shade
  double hub_ratio;         // heart radius / plant radius (0: none)
  float hub_color[3];
};

// A rosette of leaves: each leaf folded along its midrib, rising to rise_ratio · length.
void append_rosette(std::vector<Vertex>& out, Aabb& box, const Plant& p, double ground_z,
                    const RosetteStyle& style, double hub_rise) {
  Rng rng(p.shape_seed);
  Rng tint_rng(mix64(p.shape_seed ^ 0x5DEECE66Dull));
  const double variation = style.variation;
  for (int k = 0; k < p.leaves; ++k) {
    double length = p.radius_m * (1.0 + variation * rng.uniform(-1.0, 1.0) * 0.5);
    const double angle = p.rotation_rad + 2.0 * M_PI * k / p.leaves +
                         variation * rng.uniform(-1.0, 1.0) * (M_PI / p.leaves);
    const double shade = std::clamp(p.shade + 0.25 * variation * rng.uniform(-1.0, 1.0), 0.0, 1.0);
    const bool inner = style.inner_ring > 0.0 && k % 2 == 1;
    if (inner) length *= 1.0 - style.inner_ring;
    double rise = style.rise_ratio * length;
    if (inner) rise *= 1.3;
    const double ca = std::cos(angle), sa = std::sin(angle);
    const double half_width = 0.5 * style.width_ratio * length;
    float color[3];
    leaf_color(style.base, style.gain, shade,
               leaf_yellowing(p, inner ? 0.0 : 0.5 + 0.5 * tint_rng.uniform(), tint_rng), color);
    // A leaf pointed at both ends, arching up along its midrib with the edges folded;
    // `segments` strips along its length.
    // Long leaves (grown plants) get more strips so their outline and arch stay smooth;
    // leaves under 10 cm keep style.segments.
    constexpr int kMaxSegments = 8;
    const int extra = length < 0.1 ? 0 : length < 0.16 ? 1 : length < 0.25 ? 2 : 3;
    const int segments = std::min(style.segments + extra, kMaxSegments);
    double rib[kMaxSegments + 1][3], left[kMaxSegments + 1][3], right[kMaxSegments + 1][3];
    for (int s = 0; s <= segments; ++s) {
      const double t = static_cast<double>(s) / segments;
      const double tw = style.widest_skew == 1.0 ? t : std::pow(t, style.widest_skew);
      const double w = half_width * std::pow(std::sin(M_PI * tw), style.width_exponent);
      const double z = ground_z + kLiftM + rise * std::sin(style.arch * M_PI * t);
      const double fold = style.fold_ratio * w;
      const double along = style.petiole + (1.0 - style.petiole) * t;
      const double cx = p.x_m + length * along * ca, cy = p.y_m + length * along * sa;
      rib[s][0] = cx;
      rib[s][1] = cy;
      rib[s][2] = z;
      left[s][0] = cx - w * sa;
      left[s][1] = cy + w * ca;
      left[s][2] = z - fold;
      right[s][0] = cx + w * sa;
      right[s][1] = cy - w * ca;
      right[s][2] = z - fold;
    }
    for (int s = 0; s < segments; ++s) {
      // Each strip is a quad per side; its outer edge shrinks to a point at base and tip.
      if (s + 1 < segments) {
        push_triangle(out, rib[s], rib[s + 1], left[s + 1], color);
        push_triangle(out, rib[s], right[s + 1], rib[s + 1], color);
      }
      if (s > 0) {
        push_triangle(out, rib[s], left[s + 1], left[s], color);
        push_triangle(out, rib[s], right[s], right[s + 1], color);
      }
    }
    if (style.petiole > 0.0) {
      // A thin stalk from the heart to the blade.
      const double stalk_m = 0.03 * length;
      const double a[3] = {p.x_m - stalk_m * sa, p.y_m + stalk_m * ca, ground_z + kLiftM};
      const double b[3] = {p.x_m + stalk_m * sa, p.y_m - stalk_m * ca, ground_z + kLiftM};
      push_triangle(out, a, b, rib[0], color);
      box.add(a[0], a[1], a[2]);
      box.add(b[0], b[1], b[2]);
    }
    for (int s = 0; s <= segments; ++s) {
      for (const double* q : {rib[s], left[s], right[s]}) box.add(q[0], q[1], q[2]);
    }
  }
  if (style.hub_ratio <= 0.0) return;
  // The heart of the rosette joins the leaves (thin leaf bases alone would meet in a point).
  const double hub_m = style.hub_ratio * p.radius_m;
  const double hub_z = ground_z + kLiftM + hub_rise;
  const double centre[3] = {p.x_m, p.y_m, hub_z};
  constexpr int kHubSides = 8;
  for (int k = 0; k < kHubSides; ++k) {
    const double a0 = p.rotation_rad + 2.0 * M_PI * k / kHubSides;
    const double a1 = p.rotation_rad + 2.0 * M_PI * (k + 1) / kHubSides;
    const double q0[3] = {p.x_m + hub_m * std::cos(a0), p.y_m + hub_m * std::sin(a0),
                          ground_z + kLiftM};
    const double q1[3] = {p.x_m + hub_m * std::cos(a1), p.y_m + hub_m * std::sin(a1),
                          ground_z + kLiftM};
    push_triangle(out, centre, q0, q1, style.hub_color);
  }
  box.add(p.x_m, p.y_m, hub_z);
}

// A strap leaf (maize, grass): leaves its base at elevation `elevation_rad` above horizontal
// and bends down steadily by `droop_rad` along its length, so the tip hangs.
struct StrapLeaf {
  double elevation_rad;
  double droop_rad;
  double azimuth_rad;
  double length_m;
  double width_ratio;  // widest / length
};
constexpr int kStrapSegments = 6;

double strap_angle(const StrapLeaf& leaf, double t) {
  return leaf.elevation_rad - leaf.droop_rad * std::pow(t, 1.5);
}

// Horizontal reach and highest rise of a leaf of unit length (midpoint rule per segment).
void strap_extent(const StrapLeaf& leaf, double& reach, double& rise) {
  double h = 0.0, z = 0.0;
  reach = rise = 0.0;
  for (int s = 0; s < kStrapSegments; ++s) {
    const double a = strap_angle(leaf, (s + 0.5) / kStrapSegments);
    h += std::cos(a) / kStrapSegments;
    z += std::sin(a) / kStrapSegments;
    reach = std::max(reach, h);
    rise = std::max(rise, z);
  }
}

void append_strap(std::vector<Vertex>& out, Aabb& box, const double base[3], const StrapLeaf& leaf,
                  const float color[3]) {
  const double ca = std::cos(leaf.azimuth_rad), sa = std::sin(leaf.azimuth_rad);
  const double half_width_max = 0.5 * leaf.width_ratio * leaf.length_m;
  double rib[kStrapSegments + 1][3], left[kStrapSegments + 1][3], right[kStrapSegments + 1][3];
  double h = 0.0, z = 0.0;
  for (int s = 0; s <= kStrapSegments; ++s) {
    const double t = static_cast<double>(s) / kStrapSegments;
    if (s > 0) {
      const double a = strap_angle(leaf, (s - 0.5) / kStrapSegments);
      h += leaf.length_m * std::cos(a) / kStrapSegments;
      z += leaf.length_m * std::sin(a) / kStrapSegments;
    }
    // Widest a little past the middle, narrowing at the collar, pointed at the tip.
    const double w =
        half_width_max * (t < 0.55 ? 0.5 + 0.5 * t / 0.55 : std::pow((1.0 - t) / 0.45, 0.7));
    const double fold = 0.3 * w;  // midrib raised: the blade's edges hang a little
    const double cx = base[0] + h * ca, cy = base[1] + h * sa, cz = base[2] + z;
    rib[s][0] = cx;
    rib[s][1] = cy;
    rib[s][2] = cz;
    left[s][0] = cx - w * sa;
    left[s][1] = cy + w * ca;
    left[s][2] = cz - fold;
    right[s][0] = cx + w * sa;
    right[s][1] = cy - w * ca;
    right[s][2] = cz - fold;
  }
  for (int s = 0; s < kStrapSegments; ++s) {
    push_triangle(out, rib[s], rib[s + 1], left[s], color);
    push_triangle(out, rib[s], right[s], rib[s + 1], color);
    if (s + 1 < kStrapSegments) {
      push_triangle(out, left[s], rib[s + 1], left[s + 1], color);
      push_triangle(out, right[s], right[s + 1], rib[s + 1], color);
    }
  }
  for (int s = 0; s <= kStrapSegments; ++s) {
    for (const double* q : {rib[s], left[s], right[s]}) box.add(q[0], q[1], q[2]);
  }
}

// Maize: a stem with alternating strap leaves, lower (older) ones longer, flatter and drooping
// more, the youngest nearly upright in the whorl. The leaves are scaled so the widest reaches
// radius_m and the top sits at about height_m.
void append_maize(std::vector<Vertex>& out, Aabb& box, const Plant& p, double ground_z) {
  Rng rng(p.shape_seed);
  Rng tint_rng(mix64(p.shape_seed ^ 0x5DEECE66Dull));
  const int n = std::max(2, p.leaves);
  std::vector<StrapLeaf> leaves(static_cast<std::size_t>(n));
  std::vector<double> shade(leaves.size()), reach(leaves.size()), rise(leaves.size()),
      level(leaves.size());
  double widest = 1e-9;
  for (int i = 0; i < n; ++i) {
    const double f = static_cast<double>(i) / (n - 1);  // 0: oldest, lowest
    StrapLeaf& leaf = leaves[static_cast<std::size_t>(i)];
    leaf.elevation_rad = (35.0 + 45.0 * f + rng.uniform(-8.0, 8.0)) * M_PI / 180.0;
    leaf.droop_rad = (110.0 - 70.0 * f + rng.uniform(-15.0, 15.0)) * M_PI / 180.0;
    leaf.azimuth_rad = p.rotation_rad + M_PI * i + rng.uniform(-0.35, 0.35);
    leaf.length_m = 0.6 + 0.4 * std::sin(M_PI * (0.15 + 0.7 * f)) * rng.uniform(0.85, 1.15);
    leaf.width_ratio = 0.09;
    shade[i] = std::clamp(p.shade + 0.08 * rng.uniform(-1.0, 1.0), 0.0, 1.0);
    strap_extent(leaf, reach[i], rise[i]);
    widest = std::max(widest, leaf.length_m * reach[i]);
    level[i] = 0.03 + 0.97 * f;
  }
  const double scale_m = p.radius_m / widest;
  const double height_m = p.height_m > 0.0 ? p.height_m : 2.7 * p.radius_m;
  // The highest collar such that no leaf rises above the plant's height (at least a fifth
  // of it, for leaves longer than the plant is tall).
  double collar_top_m = height_m;
  for (int i = 0; i < n; ++i) {
    const double top_of_leaf = leaves[i].length_m * scale_m * rise[i];
    collar_top_m = std::min(collar_top_m, (height_m - top_of_leaf) / level[i]);
  }
  collar_top_m = std::max(collar_top_m, 0.2 * height_m);
  static const double kLeafBase[3] = {0.12, 0.40, 0.07}, kLeafGain[3] = {0.10, 0.20, 0.06};
  static const double kStemBase[3] = {0.24, 0.44, 0.13}, kStemGain[3] = {0.06, 0.10, 0.04};
  const double stem_r_m = std::clamp(0.05 * p.radius_m, 0.002, 0.015);
  for (int i = 0; i < n; ++i) {
    StrapLeaf leaf = leaves[i];
    leaf.length_m *= scale_m;
    const double f = static_cast<double>(i) / (n - 1);
    const double a = leaf.azimuth_rad;
    const double base[3] = {p.x_m + stem_r_m * std::cos(a), p.y_m + stem_r_m * std::sin(a),
                            ground_z + kLiftM + level[i] * collar_top_m};
    float color[3];
    leaf_color(kLeafBase, kLeafGain, shade[i], leaf_yellowing(p, 1.0 - f, tint_rng), color);
    append_strap(out, box, base, leaf, color);
  }
  // The stem: a hexagonal prism up to the highest collar.
  float stem_color[3];
  leaf_color(kStemBase, kStemGain, p.shade, 0.0, stem_color);
  constexpr int kStemSides = 6;
  const double z0 = ground_z, z1 = ground_z + kLiftM + collar_top_m;
  for (int k = 0; k < kStemSides; ++k) {
    const double a0 = p.rotation_rad + 2.0 * M_PI * k / kStemSides;
    const double a1 = p.rotation_rad + 2.0 * M_PI * (k + 1) / kStemSides;
    const double x0 = p.x_m + stem_r_m * std::cos(a0), y0 = p.y_m + stem_r_m * std::sin(a0);
    const double x1 = p.x_m + stem_r_m * std::cos(a1), y1 = p.y_m + stem_r_m * std::sin(a1);
    const double q00[3] = {x0, y0, z0}, q10[3] = {x1, y1, z0};
    const double q01[3] = {x0, y0, z1}, q11[3] = {x1, y1, z1};
    push_triangle(out, q00, q10, q11, stem_color);
    push_triangle(out, q00, q11, q01, stem_color);
    box.add(x0, y0, z0);
    box.add(x0, y0, z1);
  }
}

// Grass: a tuft of thin blades from one point, in all directions.
void append_grass(std::vector<Vertex>& out, Aabb& box, const Plant& p, double ground_z) {
  Rng rng(p.shape_seed);
  static const double kBase[3] = {0.26, 0.50, 0.14}, kGain[3] = {0.10, 0.12, 0.06};
  const double height_m = p.height_m > 0.0 ? p.height_m : 1.5 * p.radius_m;
  const double base[3] = {p.x_m, p.y_m, ground_z + kLiftM};
  for (int k = 0; k < p.leaves; ++k) {
    StrapLeaf blade;
    blade.elevation_rad = rng.uniform(55.0, 85.0) * M_PI / 180.0;
    blade.droop_rad = rng.uniform(40.0, 100.0) * M_PI / 180.0;
    blade.azimuth_rad = p.rotation_rad + 2.0 * M_PI * k / p.leaves + rng.uniform(-0.5, 0.5);
    blade.width_ratio = 0.05;
    double reach = 0.0, rise = 0.0;
    strap_extent(blade, reach, rise);
    blade.length_m = std::min(p.radius_m / std::max(reach, 1e-3), height_m / std::max(rise, 1e-3)) *
                     rng.uniform(0.7, 1.0);
    const double shade = std::clamp(p.shade + 0.1 * rng.uniform(-1.0, 1.0), 0.0, 1.0);
    float color[3];
    leaf_color(kBase, kGain, shade, 0.0, color);
    append_strap(out, box, base, blade, color);
  }
}

// Clover: trifoliate leaves on stalks, round leaflets held flat a little above the ground.
void append_clover(std::vector<Vertex>& out, Aabb& box, const Plant& p, double ground_z) {
  Rng rng(p.shape_seed);
  static const double kBase[3] = {0.10, 0.36, 0.10}, kGain[3] = {0.08, 0.14, 0.05};
  const double leaflet_z = ground_z + kLiftM + 0.2 * p.radius_m;
  constexpr int kFan = 7;
  for (int k = 0; k < p.leaves; ++k) {
    const double a = p.rotation_rad + 2.0 * M_PI * k / p.leaves + rng.uniform(-0.4, 0.4);
    const double stalk_m = p.radius_m * rng.uniform(0.4, 0.6);
    const double leaflet_m = 0.25 * p.radius_m;
    const double shade = std::clamp(p.shade + 0.1 * rng.uniform(-1.0, 1.0), 0.0, 1.0);
    float color[3];
    leaf_color(kBase, kGain, shade, 0.0, color);
    const double ca = std::cos(a), sa = std::sin(a);
    const double tip[3] = {p.x_m + stalk_m * ca, p.y_m + stalk_m * sa, leaflet_z};
    const double stalk_w_m = 0.03 * p.radius_m;
    const double s0[3] = {p.x_m - stalk_w_m * sa, p.y_m + stalk_w_m * ca, ground_z + kLiftM};
    const double s1[3] = {p.x_m + stalk_w_m * sa, p.y_m - stalk_w_m * ca, ground_z + kLiftM};
    push_triangle(out, s0, s1, tip, color);
    box.add(s0[0], s0[1], s0[2]);
    box.add(s1[0], s1[1], s1[2]);
    for (int l = 0; l < 3; ++l) {
      const double b = a + 2.0 * M_PI * l / 3.0;
      const double centre[3] = {tip[0] + 0.9 * leaflet_m * std::cos(b),
                                tip[1] + 0.9 * leaflet_m * std::sin(b),
                                leaflet_z + 0.1 * leaflet_m};
      for (int e = 0; e < kFan; ++e) {
        const double e0 = b + 2.0 * M_PI * e / kFan, e1 = b + 2.0 * M_PI * (e + 1) / kFan;
        const double q0[3] = {centre[0] + leaflet_m * std::cos(e0),
                              centre[1] + leaflet_m * std::sin(e0), leaflet_z};
        const double q1[3] = {centre[0] + leaflet_m * std::cos(e1),
                              centre[1] + leaflet_m * std::sin(e1), leaflet_z};
        push_triangle(out, centre, q0, q1, color);
        box.add(q0[0], q0[1], q0[2]);
      }
      box.add(centre[0], centre[1], centre[2]);
    }
  }
}

// Leans the vertices from `first` on by p.tilt_rad about the plant's base, towards
// p.tilt_azimuth_rad, and grows the box to hold them.
void tilt_vertices(std::vector<Vertex>& out, std::size_t first, Aabb& box, const Plant& p,
                   double ground_z) {
  const double k[3] = {-std::sin(p.tilt_azimuth_rad), std::cos(p.tilt_azimuth_rad), 0.0};
  const double c = std::cos(p.tilt_rad), s = std::sin(p.tilt_rad);
  auto rotate = [&](const double v[3], double r[3]) {  // Rodrigues
    const double kxv[3] = {k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2],
                           k[0] * v[1] - k[1] * v[0]};
    const double kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
    for (int i = 0; i < 3; ++i) r[i] = v[i] * c + kxv[i] * s + k[i] * kv * (1.0 - c);
  };
  const double origin[3] = {p.x_m, p.y_m, ground_z};
  for (std::size_t i = first; i < out.size(); ++i) {
    Vertex& vert = out[i];
    double v[3], n[3], r[3], rn[3];
    for (int a = 0; a < 3; ++a) {
      v[a] = vert.pos[a] - origin[a];
      n[a] = vert.normal[a];
    }
    rotate(v, r);
    rotate(n, rn);
    const double flip = rn[2] < 0.0 ? -1.0 : 1.0;  // keep normals facing up
    for (int a = 0; a < 3; ++a) {
      vert.pos[a] = static_cast<float>(origin[a] + r[a]);
      vert.normal[a] = static_cast<float>(flip * rn[a]);
    }
    box.add(origin[0] + r[0], origin[1] + r[1], origin[2] + r[2]);
  }
}

}  // namespace

void append_plant(std::vector<Vertex>& out, Aabb& plant_box, const Plant& p, double ground_z,
                  const FieldConfig& config) {
  const std::size_t first = out.size();
  // A leaning plant's box holds its vertices after the lean, not the upright ones.
  Aabb upright_box;
  const bool tilted = p.tilt_rad != 0.0;
  Aabb& box = tilted ? upright_box : plant_box;
  switch (p.shape) {
    case PlantShape::kBeet:
    case PlantShape::kWeedRosette: {
      const bool weed = p.shape == PlantShape::kWeedRosette;
      RosetteStyle style{};
      style.variation = weed ? 0.3 : config.leaf_variation;
      style.width_ratio = weed ? 0.18 : 0.42;
      style.width_exponent = 0.7;
      style.widest_skew = 1.0;
      style.rise_ratio = config.height_ratio;
      style.arch = 0.85;
      style.fold_ratio = 0.5 * config.height_ratio;
      style.segments = 3;
      const double crop_base[3] = {0.10, 0.38, 0.06}, crop_gain[3] = {0.12, 0.22, 0.08};
      const double weed_base[3] = {0.30, 0.50, 0.10}, weed_gain[3] = {0.12, 0.12, 0.05};
      for (int k = 0; k < 3; ++k) {
        style.base[k] = weed ? weed_base[k] : crop_base[k];
        style.gain[k] = weed ? weed_gain[k] : crop_gain[k];
      }
      style.hub_ratio = 0.22;
      style.hub_color[0] = weed ? 0.36f : 0.14f;
      style.hub_color[1] = weed ? 0.55f : 0.46f;
      style.hub_color[2] = weed ? 0.12f : 0.09f;
      append_rosette(out, box, p, ground_z, style, 0.3 * config.height_ratio * p.radius_m);
      break;
    }
    case PlantShape::kLettuce: {
      // Broad, round, cupped leaves in two rings, a light green head.
      const RosetteStyle style{0.25,
                               0.95,
                               0.45,
                               0.7,
                               0.45,
                               0.5,
                               -0.25,
                               0.0,
                               0.35,
                               4,
                               {0.26, 0.56, 0.14},
                               {0.12, 0.16, 0.06},
                               0.3,
                               {0.40f, 0.66f, 0.22f}};
      append_rosette(out, box, p, ground_z, style, 0.3 * p.radius_m);
      break;
    }
    case PlantShape::kWeedBroadleaf: {
      // Few broad ovate leaves on short stalks, darker than the grass.
      const RosetteStyle style{0.3,
                               0.7,
                               0.6,
                               0.8,
                               0.6 * config.height_ratio,
                               0.85,
                               0.15,
                               0.2,
                               0.0,
                               3,
                               {0.18, 0.42, 0.10},
                               {0.10, 0.16, 0.05},
                               0.0,
                               {0.0f, 0.0f, 0.0f}};
      append_rosette(out, box, p, ground_z, style, 0.0);
      break;
    }
    case PlantShape::kMaize:
      append_maize(out, box, p, ground_z);
      break;
    case PlantShape::kWeedGrass:
      append_grass(out, box, p, ground_z);
      break;
    case PlantShape::kWeedClover:
      append_clover(out, box, p, ground_z);
      break;
  }
  if (tilted) tilt_vertices(out, first, plant_box, p, ground_z);
}

}  // namespace cropnav::sim
