// Geometry shared by the renderer and the plant builder: the vertex layout the shaders read,
// axis-aligned boxes for culling, and the triangle soup of one plant or weed.
#pragma once

#include <algorithm>
#include <vector>

#include "cropnav/simulator/field.hpp"

namespace cropnav::sim {

struct Vertex {
  float pos[3];
  float normal[3];
  float color[3];
};

struct Aabb {
  double lo[3] = {1e300, 1e300, 1e300};
  double hi[3] = {-1e300, -1e300, -1e300};
  void add(double x, double y, double z) {
    const double p[3] = {x, y, z};
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  }
  bool empty() const { return lo[0] > hi[0]; }
};

/// One flat-shaded triangle; its normal faces up (two-sided lighting of thin leaves).
void push_triangle(std::vector<Vertex>& out, const double a[3], const double b[3],
                   const double c[3], const float color[3]);

/// The triangles of plant (or weed, row < 0) `p` standing on ground height `ground_z`;
/// grows `box` to hold them.
void append_plant(std::vector<Vertex>& out, Aabb& box, const Plant& p, double ground_z,
                  const FieldConfig& config);

}  // namespace cropnav::sim
