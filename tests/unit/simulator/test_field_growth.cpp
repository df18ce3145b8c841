// Field generator and plant meshes: species, growth stage, per-plant variation, gap runs,
// weed placement (in-row, patches) and weed shapes; the default field stays as it was.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <vector>

#include "cropnav/core/config.hpp"
#include "cropnav/simulator/field.hpp"
#include "cropnav/simulator/world_params.hpp"
#include "plant_mesh.hpp"

using namespace cropnav::sim;

namespace {

Aabb mesh_box(const Plant& p, const FieldConfig& c, std::vector<Vertex>* out = nullptr) {
  std::vector<Vertex> v;
  Aabb box;
  append_plant(v, box, p, 0.0, c);
  if (out) *out = v;
  return box;
}

std::vector<const Plant*> crops(const Field& f) {
  std::vector<const Plant*> out;
  for (const Plant& p : f.plants)
    if (p.row >= 0) out.push_back(&p);
  return out;
}

FieldConfig small_field() {
  FieldConfig c;
  c.rows = 3;
  c.row_length_m = 6.0;
  return c;
}

}  // namespace

TEST_CASE("the default field is the one generated before species and growth existed",
          "[field][growth]") {
  // Values printed by the generator before this work (8 rows of 20 m, seed 42, 2 weeds/m²,
  // missing probability 0.1).
  FieldConfig c;
  c.weed_density_per_m2 = 2.0;
  c.missing_probability = 0.1;
  const Field f = generate_field(c, 42);
  REQUIRE(f.plants.size() == 1604);
  struct Golden {
    std::size_t k;
    double x_m, y_m, radius_m;
    int row, leaves;
  };
  const Golden golden[] = {
      {0, 0.039241500224550183, 0.020505083991717871, 0.058208392714468551, 0, 7},
      {1, 0.221652369019776, -0.00032954071230282823, 0.06076842989575866, 0, 4},
      {100, 11.979606232823777, 0.0013377099360851177, 0.047401213622530178, 0, 5},
      {777, 5.7400549250570618, 1.8393023957155714, 0.058597869924365102, 4, 5},
      {1603, 6.8837932069164527, 0.010451769533981969, 0.017534254158651001, -1, 7},
  };
  for (const Golden& g : golden) {
    const Plant& p = f.plants[g.k];
    CHECK(p.x_m == g.x_m);
    CHECK(p.y_m == g.y_m);
    CHECK(p.radius_m == g.radius_m);
    CHECK(p.row == g.row);
    CHECK(p.leaves == g.leaves);
    CHECK(p.tilt_rad == 0.0);
    CHECK(p.yellowing == 0.0);
  }
  CHECK(f.plants[777].shape == PlantShape::kBeet);
  CHECK(f.plants[1603].shape == PlantShape::kWeedRosette);
  // The meshes of a crop and a weed: vertex count and box as before.
  std::vector<Vertex> v;
  const Aabb crop_box = mesh_box(f.plants[777], c, &v);
  CHECK(v.size() == 144);
  CHECK(crop_box.lo[0] == Approx(5.6864929255076673).margin(1e-12));
  CHECK(crop_box.hi[1] == Approx(1.8935887237534443).margin(1e-12));
  CHECK(crop_box.hi[2] == Approx(0.033532027054097725 - 0.01).margin(1e-12));
  const Aabb weed_box = mesh_box(f.plants[1603], c, &v);
  CHECK(v.size() == 192);
  CHECK(weed_box.hi[0] == Approx(6.9023860257015821).margin(1e-12));
  CHECK(weed_box.hi[2] == Approx(0.017849871235738175 - 0.01).margin(1e-12));
  // The heart the truth detector projects: 0.3 · height_ratio · radius, straight up.
  const PlantHeart heart = plant_heart(f.plants[777], c);
  CHECK(heart.dx_m == 0.0);
  CHECK(heart.dy_m == 0.0);
  CHECK(heart.dz_m == 0.3 * c.height_ratio * f.plants[777].radius_m);
}

TEST_CASE("growth stage scales every plant's size monotonically and moves none",
          "[field][growth]") {
  for (CropSpecies species : {CropSpecies::kBeet, CropSpecies::kMaize, CropSpecies::kLettuce}) {
    FieldConfig c = small_field();
    c.species = species;
    std::vector<Field> fields;
    for (double g : {0.0, 0.25, 0.5, 0.75, 1.0, 1.25}) {
      c.growth_stage = g;
      fields.push_back(generate_field(c, 7));
    }
    for (std::size_t s = 1; s < fields.size(); ++s) {
      const auto a = crops(fields[s - 1]), b = crops(fields[s]);
      REQUIRE(a.size() == b.size());
      double top_a_m = 0.0, top_b_m = 0.0, wide_a_m = 0.0, wide_b_m = 0.0;
      for (std::size_t k = 0; k < a.size(); ++k) {
        CHECK(a[k]->x_m == b[k]->x_m);
        CHECK(a[k]->y_m == b[k]->y_m);
        CHECK(a[k]->radius_m < b[k]->radius_m);
        CHECK(a[k]->leaves <= b[k]->leaves);
        CHECK(a[k]->height_m <= b[k]->height_m);
        if (k % 10 != 0) continue;  // meshes of a sample
        const Aabb ba = mesh_box(*a[k], c), bb = mesh_box(*b[k], c);
        top_a_m += ba.hi[2];
        top_b_m += bb.hi[2];
        wide_a_m += ba.hi[0] - ba.lo[0] + ba.hi[1] - ba.lo[1];
        wide_b_m += bb.hi[0] - bb.lo[0] + bb.hi[1] - bb.lo[1];
      }
      CHECK(top_a_m < top_b_m);
      CHECK(wide_a_m < wide_b_m);
      const auto mean_leaves = [](const std::vector<const Plant*>& ps) {
        double sum = 0.0;
        for (const Plant* p : ps) sum += p->leaves;
        return sum / ps.size();
      };
      CHECK(mean_leaves(a) < mean_leaves(b));
    }
  }
}

TEST_CASE("a closed canopy overlaps its neighbours in and across rows", "[field][growth]") {
  FieldConfig c = small_field();
  c.growth_stage = 1.0;
  c.lateral_std_m = 0.0;
  const Field f = generate_field(c, 3);
  const auto ps = crops(f);
  double sum_radius_m = 0.0;
  std::size_t in_row_pairs = 0, overlapping = 0;
  for (std::size_t k = 0; k < ps.size(); ++k) {
    sum_radius_m += ps[k]->radius_m;
    if (k + 1 < ps.size() && ps[k + 1]->row == ps[k]->row) {
      ++in_row_pairs;
      if (ps[k]->radius_m + ps[k + 1]->radius_m > ps[k + 1]->x_m - ps[k]->x_m) ++overlapping;
    }
  }
  const double mean_radius_m = sum_radius_m / ps.size();
  CHECK(mean_radius_m > 0.5 * c.row_spacing_m);  // leaves of neighbouring rows cross
  CHECK(overlapping == in_row_pairs);
  // The meshes too: the leaves of row 0 reach past the leaves of row 1 and the other way round.
  double row0_hi_m = -1e9, row1_lo_m = 1e9;
  for (const Plant* p : ps) {
    const Aabb b = mesh_box(*p, c);
    if (p->row == 0) row0_hi_m = std::max(row0_hi_m, b.hi[1]);
    if (p->row == 1) row1_lo_m = std::min(row1_lo_m, b.lo[1]);
  }
  CHECK(row0_hi_m > row1_lo_m + 0.05);
  // At the seedling stage nothing touches across rows.
  c.growth_stage = 0.0;
  const Field seedlings = generate_field(c, 3);
  for (const Plant& p : seedlings.plants) CHECK(p.radius_m < 0.1 * c.row_spacing_m);
}

TEST_CASE("maize stands taller and narrower than beet, and taller than wide when young",
          "[field][growth]") {
  FieldConfig c = small_field();
  c.growth_stage = 0.4;
  double beet_height = 0.0, beet_width = 0.0, maize_height = 0.0, maize_width = 0.0;
  std::size_t young_tall = 0, young = 0;
  for (CropSpecies species : {CropSpecies::kBeet, CropSpecies::kMaize}) {
    c.species = species;
    const Field f = generate_field(c, 5);
    for (const Plant* p : crops(f)) {
      const Aabb b = mesh_box(*p, c);
      const double height = b.hi[2], width = std::max(b.hi[0] - b.lo[0], b.hi[1] - b.lo[1]);
      if (species == CropSpecies::kBeet) {
        beet_height += height;
        beet_width += width;
        CHECK(height < 0.5 * width);  // a flat rosette
      } else {
        maize_height += height;
        maize_width += width;
        ++young;
        if (height > width) ++young_tall;
        CHECK(height == Approx(p->height_m).epsilon(0.25));
        // The leaves grow in one plane: half the box's diagonal is about the reach.
        CHECK(0.5 * std::hypot(b.hi[0] - b.lo[0], b.hi[1] - b.lo[1]) ==
              Approx(p->radius_m).epsilon(0.35));
      }
    }
  }
  CHECK(maize_height > 3.0 * beet_height);
  CHECK(maize_height / maize_width > 4.0 * beet_height / beet_width);
  CHECK(young_tall == young);
}

TEST_CASE("tilt leans the plant and its heart; yellowing turns the leaves yellow",
          "[field][growth]") {
  FieldConfig c = small_field();
  c.species = CropSpecies::kMaize;
  c.growth_stage = 0.6;
  const Field young = generate_field(c, 2);
  Plant p = *crops(young).front();
  std::vector<Vertex> upright_v, leaning_v;
  const Aabb upright = mesh_box(p, c, &upright_v);
  p.tilt_rad = 20.0 * M_PI / 180.0;
  p.tilt_azimuth_rad = 0.5 * M_PI;  // towards +y
  const Aabb leaning = mesh_box(p, c, &leaning_v);
  CHECK(leaning.hi[2] < upright.hi[2]);
  // Every vertex turns about the base: the mesh's centroid moves towards +y by its mean
  // height · sin(tilt), less what the lean lowers.
  REQUIRE(upright_v.size() == leaning_v.size());
  double mean_z = 0.0, shift_x = 0.0, shift_y = 0.0;
  for (std::size_t k = 0; k < upright_v.size(); ++k) {
    mean_z += upright_v[k].pos[2];
    shift_x += leaning_v[k].pos[0] - upright_v[k].pos[0];
    shift_y += leaning_v[k].pos[1] - upright_v[k].pos[1];
  }
  const double nv = static_cast<double>(upright_v.size());
  CHECK(shift_y / nv > 0.8 * (mean_z / nv) * std::sin(p.tilt_rad));
  CHECK(std::fabs(shift_x / nv) < 0.1 * shift_y / nv);
  const PlantHeart heart = plant_heart(p, c);
  CHECK(heart.dx_m == Approx(0.0).margin(1e-12));
  CHECK(heart.dy_m == Approx(0.5 * p.height_m * std::sin(p.tilt_rad)));
  CHECK(heart.dz_m == Approx(0.5 * p.height_m * std::cos(p.tilt_rad)));

  // The field draws tilts with the configured spread and yellowing around its mean.
  c.tilt_std_rad = 10.0 * M_PI / 180.0;
  c.yellowing = 0.4;
  const Field f = generate_field(c, 2);
  double tilt2 = 0.0, yellow = 0.0;
  for (const Plant* q : crops(f)) {
    tilt2 += q->tilt_rad * q->tilt_rad;
    yellow += q->yellowing;
  }
  const double n = static_cast<double>(crops(f).size());
  CHECK(std::sqrt(tilt2 / n) == Approx(c.tilt_std_rad).epsilon(0.15));
  CHECK(yellow / n == Approx(0.4).epsilon(0.1));
  // Yellower leaves: more red relative to green in the vertex colours.
  auto red_per_green = [&](double yellowing) {
    Plant q = *crops(f).front();
    q.yellowing = yellowing;
    std::vector<Vertex> v;
    mesh_box(q, c, &v);
    double r = 0.0, g = 0.0;
    for (const Vertex& x : v) {
      r += x.color[0];
      g += x.color[1];
    }
    return r / g;
  };
  CHECK(red_per_green(0.0) < red_per_green(0.3));
  CHECK(red_per_green(0.3) < red_per_green(0.8));
}

TEST_CASE("runs of missing plants appear with the configured frequency and length",
          "[field][gaps]") {
  FieldConfig c;
  c.rows = 1;
  c.row_length_m = 2000.0;
  c.gap_min_m = c.gap_max_m = 0.1;
  c.lateral_std_m = 0.0;
  const std::size_t all = generate_field(c, 4).plants.size();
  c.gap_run_probability = 0.01;
  c.gap_run_min_m = 0.4;
  c.gap_run_max_m = 1.0;
  const Field f = generate_field(c, 4);
  // A gap between neighbours longer than the plant spacing is a run (two runs may chain: a
  // new one can start right where the last ended, at p = 0.01 per run).
  std::vector<double> runs_m;
  for (std::size_t k = 1; k < f.plants.size(); ++k) {
    const double gap_m = f.plants[k].x_m - f.plants[k - 1].x_m;
    if (gap_m > 0.15) runs_m.push_back(gap_m - 0.1);
  }
  // Positions: 20000; a run starts at a free one with p = 0.01 and empties ceil(L / 0.1)
  // positions (L ~ U(0.4, 1.0), mean 7.5 positions): expected runs 20000 / (100 + 7.5) = 186
  // (Poisson sd 14); tolerance 20 %.
  CHECK(static_cast<double>(runs_m.size()) == Approx(186.0).epsilon(0.2));
  double sum_m = 0.0;
  for (double r : runs_m) {
    CHECK(r >= 0.4 - 1e-6);
    sum_m += r;
  }
  // Each run spans its length rounded up to whole plant spacings: mean about 0.75 m.
  CHECK(sum_m / runs_m.size() == Approx(0.75).margin(0.08));
  // Plants lost: runs times positions per run, here about 7 %.
  const double lost = 1.0 - static_cast<double>(f.plants.size()) / all;
  CHECK(lost == Approx(186.0 * 7.5 / 20000.0).epsilon(0.25));
  // The surviving plants stand where they stood.
  const Field plain = [&] {
    FieldConfig d = c;
    d.gap_run_probability = 0.0;
    return generate_field(d, 4);
  }();
  std::map<double, double> by_x;
  for (const Plant& p : plain.plants) by_x[p.x_m] = p.radius_m;
  for (const Plant& p : f.plants) {
    REQUIRE(by_x.count(p.x_m) == 1);
    CHECK(by_x[p.x_m] == p.radius_m);
  }
}

namespace {

// Variance / mean of weed counts in 1 m cells over the rows' band.
double weed_dispersion(const Field& f, std::size_t& weeds) {
  std::map<std::pair<int, int>, int> cells;
  const int nx = static_cast<int>(f.config.row_length_m);
  const int ny = static_cast<int>(std::floor(f.max_y_m - f.min_y_m));
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) cells[{i, j}] = 0;
  weeds = 0;
  for (const Plant& p : f.plants) {
    if (p.row >= 0) continue;
    ++weeds;
    const std::pair<int, int> cell{static_cast<int>(std::floor(p.x_m)),
                                   static_cast<int>(std::floor(p.y_m - f.min_y_m))};
    auto it = cells.find(cell);
    if (it != cells.end()) ++it->second;
  }
  double sum = 0.0, sum2 = 0.0;
  for (const auto& [cell, n] : cells) {
    sum += n;
    sum2 += static_cast<double>(n) * n;
  }
  const double mean = sum / cells.size();
  return (sum2 / cells.size() - mean * mean) / mean;
}

}  // namespace

TEST_CASE("weed patches are clustered, uniform weeds are not", "[field][weeds]") {
  FieldConfig c;
  c.rows = 12;
  c.row_length_m = 40.0;
  c.row_spacing_std_m = 0.0;
  std::size_t uniform_weeds = 0, patch_weeds = 0;
  c.weed_density_per_m2 = 3.0;
  const double uniform_vmr = weed_dispersion(generate_field(c, 8), uniform_weeds);
  c.weed_density_per_m2 = 0.0;
  c.weed_patch_density_per_m2 = 0.2;
  c.weed_patch_mean_weeds = 15.0;
  c.weed_patch_radius_m = 0.3;
  const Field patchy = generate_field(c, 8);
  const double patch_vmr = weed_dispersion(patchy, patch_weeds);
  // Poisson scatter: variance = mean (tolerance for 240 cells: ±0.3). A Thomas process with 15
  // weeds per patch of 0.3 m: several times that.
  CHECK(uniform_vmr == Approx(1.0).margin(0.3));
  CHECK(patch_vmr > 4.0);
  // Patches keep about their expected count (0.2/m² · 240 m² · 15, some fall off the band).
  CHECK(static_cast<double>(patch_weeds) == Approx(0.2 * 40.0 * 6.0 * 15.0).epsilon(0.3));
  // Adding patches moves no crop.
  c.weed_patch_density_per_m2 = 0.0;
  const Field bare = generate_field(c, 8);
  const auto without = crops(bare), with = crops(patchy);
  REQUIRE(without.size() == with.size());
  for (std::size_t k = 0; k < with.size(); k += 97) CHECK(without[k]->x_m == with[k]->x_m);
}

TEST_CASE("in-row weeds stay in their band; weed shapes follow their shares", "[field][weeds]") {
  FieldConfig c = small_field();
  c.row_spacing_std_m = 0.0;
  c.weed_in_row_density_per_m2 = 200.0;
  c.weed_in_row_band_m = 0.04;
  c.weed_share_rosette = 1.0;
  c.weed_share_grass = 1.0;
  c.weed_share_broadleaf = 1.0;
  c.weed_share_clover = 1.0;
  const Field f = generate_field(c, 6);
  std::map<PlantShape, int> shapes;
  int weeds = 0;
  for (const Plant& p : f.plants) {
    if (p.row >= 0) continue;
    ++weeds;
    ++shapes[p.shape];
    CHECK(std::fabs(f.distance_to_nearest_row_m(p.x_m, p.y_m)) <= c.weed_in_row_band_m + 1e-9);
  }
  CHECK(weeds == std::lround(200.0 * 0.08 * 6.0 * 3));
  for (PlantShape s : {PlantShape::kWeedRosette, PlantShape::kWeedGrass, PlantShape::kWeedBroadleaf,
                       PlantShape::kWeedClover}) {
    CHECK(shapes[s] == Approx(weeds / 4.0).epsilon(0.3));
  }
  // The shapes' meshes differ: grass stands up, clover lies flat, broadleaf leaves are wider
  // than the rosette's (more area per leaf length).
  double grass_rise = 0.0, clover_rise = 0.0;
  int grass = 0, clover = 0;
  for (const Plant& p : f.plants) {
    if (p.shape == PlantShape::kWeedGrass) {
      grass_rise += mesh_box(p, c).hi[2] / p.radius_m;
      ++grass;
    } else if (p.shape == PlantShape::kWeedClover) {
      clover_rise += mesh_box(p, c).hi[2] / p.radius_m;
      ++clover;
    }
  }
  CHECK(grass_rise / grass > 0.9);
  CHECK(clover_rise / clover < 0.5);
  auto leaf_area_per_r2 = [&](PlantShape shape) {
    Plant p;
    p.radius_m = 0.05;
    p.leaves = 4;
    p.row = -1;
    p.shape = shape;
    std::vector<Vertex> v;
    mesh_box(p, c, &v);
    double area = 0.0;
    for (std::size_t k = 0; k + 2 < v.size(); k += 3) {
      const double u[2] = {v[k + 1].pos[0] - v[k].pos[0], v[k + 1].pos[1] - v[k].pos[1]};
      const double w[2] = {v[k + 2].pos[0] - v[k].pos[0], v[k + 2].pos[1] - v[k].pos[1]};
      area += 0.5 * std::fabs(u[0] * w[1] - u[1] * w[0]);
    }
    return area / (p.radius_m * p.radius_m);
  };
  CHECK(leaf_area_per_r2(PlantShape::kWeedBroadleaf) >
        2.0 * leaf_area_per_r2(PlantShape::kWeedRosette));
  CHECK(leaf_area_per_r2(PlantShape::kLettuce) > leaf_area_per_r2(PlantShape::kBeet));
}

TEST_CASE("bad plant, crop and weed values are refused with the key and its range",
          "[field][growth]") {
  const auto& specs = world_parameter_specs();
  auto world = [&](const std::string& set) {
    return cropnav::params_from_overrides(specs, {cropnav::parse_override(set)}, "world");
  };
  CHECK_THROWS_WITH(world("crop.growth_stage=2"),
                    Catch::Contains("crop.growth_stage") && Catch::Contains("1.5"));
  CHECK_THROWS_WITH(world("crop.species=potato"),
                    Catch::Contains("crop.species") && Catch::Contains("maize"));
  CHECK_THROWS_WITH(world("plants.yellowing=-0.1"), Catch::Contains("plants.yellowing"));
  CHECK_THROWS_WITH(world("plants.tilt_std_deg=60"), Catch::Contains("plants.tilt_std_deg"));
  CHECK_THROWS_WITH(world("weeds.patch_radius_m=0"), Catch::Contains("weeds.patch_radius_m"));
  FieldConfig c = small_field();
  c.gap_run_min_m = 2.0;
  c.gap_run_max_m = 1.0;
  CHECK_THROWS_WITH(generate_field(c, 1), Catch::Contains("plants.gap_run_min_m"));
  c = small_field();
  c.weed_patch_density_per_m2 = 0.1;
  c.weed_share_rosette = 0.0;
  CHECK_THROWS_WITH(generate_field(c, 1), Catch::Contains("weeds.share_"));
  // A scenario's values reach the field config.
  const FieldConfig parsed = field_config_from(world("crop.growth_stage=0.7"));
  REQUIRE(parsed.growth_stage.has_value());
  CHECK(*parsed.growth_stage == 0.7);
  CHECK_FALSE(field_config_from(world("crop.species=maize")).growth_stage.has_value());
}
