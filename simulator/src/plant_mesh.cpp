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

// A rosette of leaves: each leaf a diamond folded along its midrib, rising to
// height_ratio * length at its widest part.
void append_plant(std::vector<Vertex>& out, Aabb& box, const Plant& p, double ground_z,
                  const FieldConfig& config) {
  const bool weed = p.row < 0;
  Rng rng(p.shape_seed);
  const double variation = weed ? 0.3 : config.leaf_variation;
  const double width_ratio = weed ? 0.18 : 0.42;
  const double lift_m = 0.001;  // keeps flat leaves in front of the soil
  for (int k = 0; k < p.leaves; ++k) {
    const double length = p.radius_m * (1.0 + variation * rng.uniform(-1.0, 1.0) * 0.5);
    const double angle = p.rotation_rad + 2.0 * M_PI * k / p.leaves +
                         variation * rng.uniform(-1.0, 1.0) * (M_PI / p.leaves);
    const double shade = std::clamp(p.shade + 0.25 * variation * rng.uniform(-1.0, 1.0), 0.0, 1.0);
    const double rise = config.height_ratio * length;
    const double ca = std::cos(angle), sa = std::sin(angle);
    const double half_width = 0.5 * width_ratio * length;
    float color[3];
    if (weed) {
      color[0] = static_cast<float>(0.30 + 0.12 * shade);
      color[1] = static_cast<float>(0.50 + 0.12 * shade);
      color[2] = static_cast<float>(0.10 + 0.05 * shade);
    } else {
      color[0] = static_cast<float>(0.10 + 0.12 * shade);
      color[1] = static_cast<float>(0.38 + 0.22 * shade);
      color[2] = static_cast<float>(0.06 + 0.08 * shade);
    }
    // A lanceolate leaf: pointed at both ends, widest in the middle, arching up along its
    // midrib with the edges folded down; kSegments strips along its length.
    constexpr int kSegments = 3;
    double rib[kSegments + 1][3], left[kSegments + 1][3], right[kSegments + 1][3];
    for (int s = 0; s <= kSegments; ++s) {
      const double t = static_cast<double>(s) / kSegments;
      const double w = half_width * std::pow(std::sin(M_PI * t), 0.7);
      const double z = ground_z + lift_m + rise * std::sin(0.85 * M_PI * t);
      const double fold = 0.5 * config.height_ratio * w;
      const double cx = p.x_m + length * t * ca, cy = p.y_m + length * t * sa;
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
    for (int s = 0; s < kSegments; ++s) {
      // Each strip is a quad per side; its outer edge shrinks to a point at base and tip.
      if (s + 1 < kSegments) {
        push_triangle(out, rib[s], rib[s + 1], left[s + 1], color);
        push_triangle(out, rib[s], right[s + 1], rib[s + 1], color);
      }
      if (s > 0) {
        push_triangle(out, rib[s], left[s + 1], left[s], color);
        push_triangle(out, rib[s], right[s], right[s + 1], color);
      }
    }
    for (int s = 0; s <= kSegments; ++s) {
      for (const double* q : {rib[s], left[s], right[s]}) box.add(q[0], q[1], q[2]);
    }
  }
  // The heart of the rosette joins the leaves (thin leaf bases alone would meet in a point).
  const double hub_m = 0.22 * p.radius_m;
  const double hub_z = ground_z + lift_m + 0.3 * config.height_ratio * p.radius_m;
  const float hub_color[3] = {weed ? 0.36f : 0.14f, weed ? 0.55f : 0.46f, weed ? 0.12f : 0.09f};
  const double centre[3] = {p.x_m, p.y_m, hub_z};
  constexpr int kHubSides = 8;
  for (int k = 0; k < kHubSides; ++k) {
    const double a0 = p.rotation_rad + 2.0 * M_PI * k / kHubSides;
    const double a1 = p.rotation_rad + 2.0 * M_PI * (k + 1) / kHubSides;
    const double q0[3] = {p.x_m + hub_m * std::cos(a0), p.y_m + hub_m * std::sin(a0),
                          ground_z + lift_m};
    const double q1[3] = {p.x_m + hub_m * std::cos(a1), p.y_m + hub_m * std::sin(a1),
                          ground_z + lift_m};
    push_triangle(out, centre, q0, q1, hub_color);
  }
  box.add(p.x_m, p.y_m, hub_z);
}

}  // namespace cropnav::sim
