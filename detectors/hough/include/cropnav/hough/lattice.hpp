// The joint row model of a crop field in a camera image: every row shares one vanishing point
// and the rows are evenly spaced on the ground, so row k crosses image row v at
//   u_k(v) = c(v) + k d(v),  c(v) = c0 + c1 t + c2 t^2 + c3 t^3,  d(v) = d0 + d1 t,
//   t = (v_bottom - v) / v_bottom
// (a flat field seen by a pinhole camera without roll: the spacing d is linear in v and
// vanishes at the horizon; c is the row k = 0, and c2 (c3: an S) lets all rows bend
// together, as rows that curve on the ground do). Five or six numbers describe all rows, so a
// row with few plants or a weedy gap is held by its neighbours.
//
// fit_lattice refines a model on mask points (run centres): each point joins its nearest row,
// and iteratively reweighted least squares on the residual in row spacings (Tukey's biweight)
// updates the four numbers; points further than inlier_frac of the spacing from every row
// (weeds between the rows) are ignored. The spacing terms are held near the start by a weak
// prior, so a single visible row does not leave them undetermined. Deterministic; never throws.
//
// profile_points reads the rows off a vegetation-index image instead (every image row up to
// where the model's spacing is a few pixels): per image row and per row k of the model, the
// circular centroid of the index over one spacing around u_k(v) (the phase of the first
// Fourier coefficient at the model's row frequency). Unlike mask runs, it still locates rows
// whose vegetation has merged into one band near the horizon, as long as the index is
// modulated with the row spacing there.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cropnav::hough {

struct Lattice {
  double v_bottom_px = 0.0;  // image row where t = 0
  double c0 = 0.0, c1 = 0.0, d0 = 1.0, d1 = 0.0, c2 = 0.0, c3 = 0.0;
  double d2 = 0.0;  // spacing curvature (ground not flat, lens distortion); 0 for a flat field
  double t(double v_px) const { return (v_bottom_px - v_px) / v_bottom_px; }
  double c_at(double v_px) const {
    const double tv = t(v_px);
    return c0 + (c1 + (c2 + c3 * tv) * tv) * tv;
  }
  double d_at(double v_px) const {
    const double tv = t(v_px);
    return d0 + (d1 + d2 * tv) * tv;
  }
  double u(int k, double v_px) const { return c_at(v_px) + k * d_at(v_px); }
  /// Nearest row index at (u, v), and the signed residual in spacings (|r| <= 0.5).
  int nearest(double u_px, double v_px, double& residual) const;
};

struct LatticePoint {
  double u_px = 0.0, v_px = 0.0;
  double weight = 1.0;
};

struct LatticeFitOptions {
  int iterations = 6;
  double inlier_frac = 0.3;     // points further from every row (in spacings) are ignored
  double tukey_frac = 0.2;      // biweight scale, in spacings
  double prior_weight = 0.05;   // of the total weight, pulling d0 and d1 to their start
  double min_spacing_px = 2.0;  // d(v) must stay above this where points are
  double bend_prior = 0.0;      // of the total weight, pulling c2 (and c3) to 0 (large: straight)
  bool s_bend = false;          // fit c3 too (else c3 stays at its start value)
  bool d_quad = false;          // fit d2 too (else d2 stays at its start value)
};

struct ProfileOptions {
  double min_spacing_px = 3.0;  // image rows where the spacing (image px) is below this: none
  int row_step = 1;             // every row_step-th image row
  int col_step = 1;             // every col_step-th pixel of a row
  double v_min_px = 0.0;        // frame rows above this are not read
  int level_lo = 128;           // index codes at or below level_lo count 0 ...
  int level_hi = 160;           // ... and from level_hi up count level_hi - level_lo
  // Per image row, the levels move up by the row's mean code above level_lo (0: fixed): rows
  // merged into one green band near the horizon still vary about their own mean.
  double row_mean_frac = 0.0;
  double min_concentration = 0.2;  // a row's resultant over its mass below this: no point
};

/// Points of every row k of `model` from an 8-bit vegetation-index image (rows x cols, stride
/// bytes a row; scale: frame pixels per image pixel, the model is in frame pixels): one point
/// per image row and row k whose spacing window lies inside the image, at the circular
/// centroid of the clipped index over that window, weighted by its resultant length divided
/// by the spacing (a row of the same look counts the same at every height, in spacings).
/// `coherence` (optional): set to profile_coherence of the same call, from the same pass.
void profile_points(const std::uint8_t* image, int cols, int rows, std::size_t stride, double scale,
                    const Lattice& model, const ProfileOptions& options,
                    std::vector<LatticePoint>& points, double* coherence = nullptr);

/// How much of the clipped index lies on the model's rows: over every window profile_points
/// reads, the in-phase part of the first Fourier coefficient at the model's row frequency
/// (sum of g cos(2 pi (u - u_k) / d)) over the index mass (sum of g). Near 1: all the index on
/// the rows; about 0 for a lattice of half or twice the rows' spacing (the index then sits as
/// much at the windows' edges as at their centres); 0 without any window.
double profile_coherence(const std::uint8_t* image, int cols, int rows, std::size_t stride,
                         double scale, const Lattice& model, const ProfileOptions& options);

struct UnwrapOptions {
  double min_concentration = 0.3;  // image rows whose points' phases agree less: skipped
  int smooth_rows = 2;             // phase vectors summed over this many image rows each side
  bool cubic = true;               // the correction of c(v) has a cubic term too
};

/// Corrects a lattice that slipped by whole rows toward the top. Per image row (points binned
/// by their rounded v), the lattice's phase is the circular mean of the points' residuals (in
/// spacings, each weighted); unwrapped from the bottom up it follows rows that drift through
/// the model by more than half a spacing, which the nearest-row assignment of fit_lattice
/// cannot see (it takes every row to be the nearest model row). When the unwrapped phase
/// leaves (-0.5, 0.5] somewhere, c(v) is moved by the weighted least-squares cubic
/// (quadratic) in t through the unwrapped phase times d(v), and true is returned; else the
/// model is unchanged (false).
bool unwrap_lattice_phase(const std::vector<LatticePoint>& points, Lattice& model,
                          const UnwrapOptions& options = {});

/// The AVX-512 paths of fit_lattice and profile_points (x86-64, chosen at run time where the CPU
/// has AVX-512F) give bit-identical results to the portable code; false here keeps the portable
/// code (the tests compare both). Default: true. Not for use while another thread fits.
void set_lattice_simd(bool enabled);
/// Whether the AVX-512 paths are in use (enabled and the CPU has them).
bool lattice_simd_active();

/// Refines `model` in place on `points`. False (model unchanged) when fewer than 3 points are
/// usable or the refined model is degenerate (spacing below min_spacing_px at a point).
/// `row_of` (optional): per point the row index it joined, or INT_MIN for an outlier.
bool fit_lattice(const std::vector<LatticePoint>& points, Lattice& model,
                 const LatticeFitOptions& options = {}, std::vector<int>* row_of = nullptr);

}  // namespace cropnav::hough
