// Joint row model fit. See lattice.hpp.
#include "cropnav/hough/lattice.hpp"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && defined(__GNUC__)
// GCC 12 warns inside its own AVX-512 headers (their "undefined" vector placeholders) when
// the intrinsics are inlined into a target("avx512f") function: a known false positive.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#define CROPNAV_HOUGH_AVX512 1  // a run-time dispatched AVX-512 path (lattice sums)
#endif

namespace cropnav::hough {

namespace {

bool simd_enabled = true;  // set_lattice_simd

#if defined(CROPNAV_HOUGH_AVX512)
bool has_avx512() {
  static const bool cpu = __builtin_cpu_supports("avx512f");
  return cpu && simd_enabled;
}
#endif

constexpr int kN = 7;  // c0, c1, d0, d1, c2, c3, d2
using Vec = std::array<double, kN>;
using Mat = std::array<Vec, kN>;

// Solves the symmetric system A x = b by Gaussian elimination with partial pivoting.
bool solve(Mat a, Vec b, Vec& x) {
  for (int col = 0; col < kN; ++col) {
    int piv = col;
    for (int r = col + 1; r < kN; ++r)
      if (std::abs(a[r][col]) > std::abs(a[piv][col])) piv = r;
    if (std::abs(a[piv][col]) < 1e-12) return false;
    std::swap(a[piv], a[col]);
    std::swap(b[piv], b[col]);
    for (int r = col + 1; r < kN; ++r) {
      const double f = a[r][col] / a[col][col];
      for (int c = col; c < kN; ++c) a[r][c] -= f * a[col][c];
      b[r] -= f * b[col];
    }
  }
  for (int r = kN - 1; r >= 0; --r) {
    double s = b[r];
    for (int c = r + 1; c < kN; ++c) s -= a[r][c] * x[c];
    x[r] = s / a[r][r];
  }
  for (double xi : x)
    if (!std::isfinite(xi)) return false;
  return true;
}

}  // namespace

void set_lattice_simd(bool enabled) { simd_enabled = enabled; }

bool lattice_simd_active() {
#if defined(CROPNAV_HOUGH_AVX512)
  return has_avx512();
#else
  return false;
#endif
}

int Lattice::nearest(double u_px, double v_px, double& residual) const {
  const double d = d_at(v_px);
  const double x = (u_px - c_at(v_px)) / d;
  const double k = std::floor(x + 0.5);
  residual = x - k;
  return static_cast<int>(std::clamp(k, -1e6, 1e6));
}

namespace {

// The usable points of a fit, once per call, as arrays: u, their height fraction t (the same
// expression as Lattice::t, so every value below is bit-identical to evaluating the model per
// point) and weight; and per pass the scratch of its stages. Reused between calls (the fit runs
// a few dozen times a frame).
struct FitScratch {
  std::vector<double> u, t, weight;   // the usable points
  std::vector<double> d, x;           // per point: spacing, position in spacings from row 0
  std::vector<double> r, dd, wt, bw;  // per point near a row: residual, spacing, weight, biweight
  std::vector<int> idx, k;            // ... its point and row
};
thread_local FitScratch fit_scratch;

// Point j near a row (j < near): its features f (the columns of A, kN of them; without the S
// term its feature is 0, c3 and d2 keep their start values, see fit_lattice) and its target
// (u less the fixed terms). One definition for the portable and the AVX-512 sums, which must
// see the same values.
template <bool kS, bool kQ>
inline double point_features(const FitScratch& s, std::size_t j, const Lattice& m, Vec& f) {
  const std::size_t i = static_cast<std::size_t>(s.idx[j]);
  const double t = s.t[i];
  const int k = s.k[j];
  f = {1.0, t, static_cast<double>(k), k * t, t * t, kS ? t * t * t : 0.0, kQ ? k * t * t : 0.0};
  return s.u[i] - (kS ? 0.0 : m.c3 * t * t * t) - (kQ ? 0.0 : k * m.d2 * t * t);
}

#if defined(CROPNAV_HOUGH_AVX512)

// The normal equations' sums of accumulate (below) with one AVX-512 register per row of A^T A
// (lane b of row a: the sum of w f[a] f[b]) and one for A^T b (lane a), so the 49 sums stay in
// registers instead of being loaded and stored per point. Every lane computes the scalar
// loop's products, (w f[a]) f[b] and (w f[a]) target, and adds them in the same point order
// from the same +0 start, with separate multiplies and adds (no FMA: the file is compiled with
// -ffp-contract=off), so the sums are bit-identical to the scalar loop's. The lanes the scalar
// loop does not sum (b >= kLast, a or b = 5 without kS) are not copied out.
template <bool kS, bool kQ>
__attribute__((target("avx512f"))) int sum_normal_avx512(const FitScratch& s, std::size_t near,
                                                         const Lattice& m, Mat& ata, Vec& atb,
                                                         double& used_weight) {
  constexpr int kLast = kQ ? 7 : (kS ? 6 : 5);
  __m512d row[kLast];
  for (int a = 0; a < kLast; ++a) row[a] = _mm512_setzero_pd();
  __m512d rhs = _mm512_setzero_pd();
  int used = 0;
  for (std::size_t j = 0; j < near; ++j) {
    if (s.bw[j] > 1.0) continue;
    const double w = s.wt[j], bw = s.bw[j];
    const std::size_t i = static_cast<std::size_t>(s.idx[j]);
    Vec f;
    const double target_px = point_features<kS, kQ>(s, j, m, f);
    const __m512d fv = _mm512_set_pd(0.0, f[6], f[5], f[4], f[3], f[2], f[1], f[0]);
    const __m512d wf = _mm512_mul_pd(_mm512_set1_pd(w), fv);  // lane a: w f[a]
#pragma GCC unroll 7
    for (int a = 0; a < kLast; ++a) {
      if (!kS && a == 5) continue;
      row[a] = _mm512_add_pd(row[a], _mm512_mul_pd(_mm512_set1_pd(w * f[a]), fv));
    }
    rhs = _mm512_add_pd(rhs, _mm512_mul_pd(wf, _mm512_set1_pd(target_px)));
    ++used;
    used_weight += s.weight[i] * bw;
  }
  alignas(64) double lanes[8];
  for (int a = 0; a < kLast; ++a) {
    if (!kS && a == 5) continue;
    _mm512_store_pd(lanes, row[a]);
    for (int b = 0; b < kLast; ++b)
      if (kS || b != 5) ata[a][b] += lanes[b];
  }
  _mm512_store_pd(lanes, rhs);
  for (int a = 0; a < kLast; ++a)
    if (kS || a != 5) atb[a] += lanes[a];
  return used;
}
#endif

#if defined(CROPNAV_HOUGH_AVX512)
// accumulate's first three stages (below: spacing and position of every point, the points near
// a row packed in order, their biweight) 8 points at a time: the same double operations lane
// by lane (compares that keep NaN where the scalar tests do), so every value is bit-identical.
// Returns the number of points near a row.
__attribute__((target("avx512f"))) std::size_t near_points_avx512(FitScratch& s, const Lattice& m,
                                                                  const LatticeFitOptions& o) {
  const std::size_t n = s.u.size();
  const double* t = s.t.data();
  const double* u = s.u.data();
  const double* weight = s.weight.data();
  const __m512d d0 = _mm512_set1_pd(m.d0), d1 = _mm512_set1_pd(m.d1), d2 = _mm512_set1_pd(m.d2);
  const __m512d c0 = _mm512_set1_pd(m.c0), c1 = _mm512_set1_pd(m.c1), c2 = _mm512_set1_pd(m.c2),
                c3 = _mm512_set1_pd(m.c3);
  const __m512d half = _mm512_set1_pd(0.5), min_d = _mm512_set1_pd(o.min_spacing_px),
                inlier = _mm512_set1_pd(o.inlier_frac), k_lo = _mm512_set1_pd(-1e6),
                k_hi = _mm512_set1_pd(1e6);
  const __m256i lane = _mm256_set_epi32(7, 6, 5, 4, 3, 2, 1, 0);
  std::size_t near = 0, i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m512d ti = _mm512_loadu_pd(t + i);
    const __m512d di =
        _mm512_add_pd(d0, _mm512_mul_pd(_mm512_add_pd(d1, _mm512_mul_pd(d2, ti)), ti));
    const __m512d ci = _mm512_add_pd(
        c0,
        _mm512_mul_pd(
            _mm512_add_pd(c1, _mm512_mul_pd(_mm512_add_pd(c2, _mm512_mul_pd(c3, ti)), ti)), ti));
    const __m512d x = _mm512_div_pd(_mm512_sub_pd(_mm512_loadu_pd(u + i), ci), di);
    const __m512d kf =
        _mm512_roundscale_pd(_mm512_add_pd(x, half), _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
    const __m512d r = _mm512_sub_pd(x, kf);
    // Kept: d > min_spacing_px (false for NaN) and !(|r| > inlier_frac) (true for NaN).
    const __mmask8 keep = _mm512_cmp_pd_mask(di, min_d, _CMP_GT_OQ) &
                          _mm512_cmp_pd_mask(_mm512_abs_pd(r), inlier, _CMP_NGT_UQ);
    if (!keep) continue;
    // std::clamp(kf, -1e6, 1e6): kf < lo ? lo : (hi < kf ? hi : kf).
    __m512d kc = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(kf, k_lo, _CMP_LT_OQ), kf, k_lo);
    kc = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(k_hi, kf, _CMP_LT_OQ), kc, k_hi);
    const __m256i idx = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(i)), lane);
    _mm512_mask_compressstoreu_epi32(s.idx.data() + near, keep, _mm512_castsi256_si512(idx));
    _mm512_mask_compressstoreu_epi32(s.k.data() + near, keep,
                                     _mm512_castsi256_si512(_mm512_cvttpd_epi32(kc)));
    _mm512_mask_compressstoreu_pd(s.r.data() + near, keep, r);
    _mm512_mask_compressstoreu_pd(s.dd.data() + near, keep, di);
    _mm512_mask_compressstoreu_pd(s.wt.data() + near, keep, _mm512_loadu_pd(weight + i));
    near += static_cast<std::size_t>(__builtin_popcount(keep));
  }
  for (; i < n; ++i) {  // the scalar stages' code
    const double ti = t[i];
    const double di = m.d0 + (m.d1 + m.d2 * ti) * ti;
    const double ci = m.c0 + (m.c1 + (m.c2 + m.c3 * ti) * ti) * ti;
    const double xi = (u[i] - ci) / di;
    if (!(di > o.min_spacing_px)) continue;
    const double kf = std::floor(xi + 0.5);
    const double r = xi - kf;
    if (std::abs(r) > o.inlier_frac) continue;
    s.idx[near] = static_cast<int>(i);
    s.k[near] = static_cast<int>(std::clamp(kf, -1e6, 1e6));
    s.r[near] = r;
    s.dd[near] = di;
    s.wt[near] = weight[i];
    ++near;
  }
  const __m512d tukey = _mm512_set1_pd(o.tukey_frac), one = _mm512_set1_pd(1.0),
                two = _mm512_set1_pd(2.0);
  std::size_t j = 0;
  for (; j + 8 <= near; j += 8) {
    const __m512d z = _mm512_div_pd(_mm512_loadu_pd(s.r.data() + j), tukey);
    const __m512d q = _mm512_sub_pd(one, _mm512_mul_pd(z, z));
    const __m512d b = _mm512_mul_pd(q, q);
    const __m512d dd = _mm512_loadu_pd(s.dd.data() + j);
    const __m512d w =
        _mm512_div_pd(_mm512_mul_pd(_mm512_loadu_pd(s.wt.data() + j), b), _mm512_mul_pd(dd, dd));
    const __mmask8 in = _mm512_cmp_pd_mask(_mm512_abs_pd(z), one, _CMP_NGE_UQ);
    _mm512_storeu_pd(s.bw.data() + j, _mm512_mask_blend_pd(in, two, b));
    _mm512_storeu_pd(s.wt.data() + j, _mm512_maskz_mov_pd(in, w));
  }
  for (; j < near; ++j) {
    const double z = s.r[j] / o.tukey_frac;
    const double b = (1.0 - z * z) * (1.0 - z * z);
    const double w = s.wt[j] * b / (s.dd[j] * s.dd[j]);
    const bool in = !(std::abs(z) >= 1.0);
    s.bw[j] = in ? b : 2.0;
    s.wt[j] = in ? w : 0.0;
  }
  return near;
}
#endif

// One reweighted least-squares pass of fit_lattice. kS, kQ: the S term c3 and the spacing
// curvature d2 are fitted; without them their features are 0, so their rows and columns of the
// normal equations stay exactly 0 and are not summed (the speed of the starts' fits).
// The divisions (most of a point's cost) are done in branch-free loops over all points, which
// the compiler vectorises (a packed division rounds as a scalar one: the same bits); then the
// points near a row are summed in their order, exactly as one loop over the points would.
template <bool kS, bool kQ>
int accumulate(FitScratch& s, const Lattice& m, const LatticeFitOptions& options, Mat& ata,
               Vec& atb, double& used_weight) {
  constexpr int kLast = kQ ? 7 : (kS ? 6 : 5);  // features 0 .. kLast - 1 (f[5] = 0 without kS)
  const std::size_t n = s.u.size();
  s.d.resize(n);
  s.x.resize(n);
  s.r.resize(n);
  s.dd.resize(n);
  s.wt.resize(n);
  s.bw.resize(n);
  s.idx.resize(n);
  s.k.resize(n);
#if defined(CROPNAV_HOUGH_AVX512)
  if (has_avx512()) {
    const std::size_t near = near_points_avx512(s, m, options);
    return sum_normal_avx512<kS, kQ>(s, near, m, ata, atb, used_weight);
  }
#endif
  {
    const double* t = s.t.data();
    const double* u = s.u.data();
    double* d = s.d.data();
    double* x = s.x.data();
    for (std::size_t i = 0; i < n; ++i) {
      const double ti = t[i];
      const double di = m.d0 + (m.d1 + m.d2 * ti) * ti;                // Lattice::d_at
      const double ci = m.c0 + (m.c1 + (m.c2 + m.c3 * ti) * ti) * ti;  // Lattice::c_at
      d[i] = di;
      x[i] = (u[i] - ci) / di;  // Lattice::nearest
    }
  }
  // The nearest row; points further than inlier_frac are dropped.
  std::size_t near = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = s.d[i];
    if (!(d > options.min_spacing_px)) continue;
    const double kf = std::floor(s.x[i] + 0.5);
    const double r = s.x[i] - kf;
    if (std::abs(r) > options.inlier_frac) continue;
    s.idx[near] = static_cast<int>(i);
    s.k[near] = static_cast<int>(std::clamp(kf, -1e6, 1e6));
    s.r[near] = r;
    s.dd[near] = d;
    s.wt[near] = s.weight[i];
    ++near;
  }
  // Biweight and weight (residuals in spacings: u / d against the features / d); a point with
  // |z| >= 1 gets bw = 2 as a mark (a real biweight is at most 1) and is not summed.
  {
    const double* r = s.r.data();
    const double* dd = s.dd.data();
    double* wt = s.wt.data();
    double* bw = s.bw.data();
    const double tukey = options.tukey_frac;
    for (std::size_t j = 0; j < near; ++j) {
      const double z = r[j] / tukey;
      const double b = (1.0 - z * z) * (1.0 - z * z);
      const double w = wt[j] * b / (dd[j] * dd[j]);
      const bool in = !(std::abs(z) >= 1.0);
      bw[j] = in ? b : 2.0;
      wt[j] = in ? w : 0.0;
    }
  }
  int used = 0;
  for (std::size_t j = 0; j < near; ++j) {
    if (s.bw[j] > 1.0) continue;
    const double w = s.wt[j], bw = s.bw[j];
    const std::size_t i = static_cast<std::size_t>(s.idx[j]);
    Vec f;
    const double target_px = point_features<kS, kQ>(s, j, m, f);
    for (int a = 0; a < kLast; ++a) {
      if (!kS && a == 5) continue;
      const double wa = w * f[a];
      for (int b = 0; b < kLast; ++b) {
        if (!kS && b == 5) continue;
        ata[a][b] += wa * f[b];
      }
      atb[a] += wa * target_px;
    }
    ++used;
    used_weight += s.weight[i] * bw;
  }
  return used;
}

}  // namespace

bool fit_lattice(const std::vector<LatticePoint>& points, Lattice& model,
                 const LatticeFitOptions& options, std::vector<int>* row_of) {
  Lattice m = model;
  const double d0_start = m.d0, d1_start = m.d1;
  double total_weight = 0.0;
  for (const LatticePoint& p : points) total_weight += std::max(0.0, p.weight);
  if (points.size() < 3 || total_weight <= 0.0) return false;
  FitScratch& pts = fit_scratch;
  pts.u.clear();
  pts.t.clear();
  pts.weight.clear();
  for (const LatticePoint& p : points)
    if (p.weight > 0.0) {
      pts.u.push_back(p.u_px);
      pts.t.push_back(m.t(p.v_px));
      pts.weight.push_back(p.weight);
    }
  for (int it = 0; it < options.iterations; ++it) {
    Mat ata{};
    Vec atb{};
    double used_weight = 0.0;
    const int used =
        options.s_bend
            ? (options.d_quad ? accumulate<true, true>(pts, m, options, ata, atb, used_weight)
                              : accumulate<true, false>(pts, m, options, ata, atb, used_weight))
            : (options.d_quad ? accumulate<false, true>(pts, m, options, ata, atb, used_weight)
                              : accumulate<false, false>(pts, m, options, ata, atb, used_weight));
    if (used < 3) return false;
    // Weak prior on the spacing terms (in spacings of the bottom row).
    const double lambda = options.prior_weight * used_weight / (d0_start * d0_start);
    ata[2][2] += lambda;
    atb[2] += lambda * d0_start;
    ata[3][3] += lambda;
    atb[3] += lambda * d1_start;
    // The bend, held near 0 by its own prior (a large bend_prior keeps the rows straight).
    const double mu = options.bend_prior * used_weight / (d0_start * d0_start);
    ata[4][4] += mu;
    if (options.s_bend) {
      ata[5][5] += mu;
    } else {
      ata[5][5] = 1.0;
      atb[5] = 0.0;
    }
    if (options.d_quad) {
      ata[6][6] += lambda;
      atb[6] += lambda * m.d2;
    } else {
      ata[6][6] = 1.0;
      atb[6] = 0.0;
    }
    Vec x{};
    if (!solve(ata, atb, x)) return false;
    Lattice next = m;
    next.c0 = x[0];
    next.c1 = x[1];
    next.d0 = x[2];
    next.d1 = x[3];
    next.c2 = x[4];
    if (options.s_bend) next.c3 = x[5];
    if (options.d_quad) next.d2 = x[6];
    if (!(next.d0 > options.min_spacing_px)) return false;
    m = next;
  }
  if (row_of) {
    row_of->assign(points.size(), INT_MIN);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const LatticePoint& p = points[i];
      if (!(p.weight > 0.0) || !(m.d_at(p.v_px) > options.min_spacing_px)) continue;
      double r = 0.0;
      const int k = m.nearest(p.u_px, p.v_px, r);
      if (std::abs(r) <= options.inlier_frac) (*row_of)[i] = k;
    }
  }
  model = m;
  return true;
}

bool unwrap_lattice_phase(const std::vector<LatticePoint>& points, Lattice& model,
                          const UnwrapOptions& options) {
  if (points.empty()) return false;
  double v_lo = points.front().v_px, v_hi = v_lo;
  for (const LatticePoint& p : points) {
    v_lo = std::min(v_lo, p.v_px);
    v_hi = std::max(v_hi, p.v_px);
  }
  const int y0 = static_cast<int>(std::lround(v_lo));
  const int n = static_cast<int>(std::lround(v_hi)) - y0 + 1;
  if (n < 2 || n > 100000) return false;
  // Per image row: the weighted sum of the points' phase vectors, and their weight.
  std::vector<double> re(static_cast<std::size_t>(n), 0.0), im(re), mass(re);
  for (const LatticePoint& p : points) {
    if (!(p.weight > 0.0) || !(model.d_at(p.v_px) > 0.0)) continue;
    double r = 0.0;
    model.nearest(p.u_px, p.v_px, r);
    const std::size_t i = static_cast<std::size_t>(std::lround(p.v_px) - y0);
    re[i] += p.weight * std::cos(2.0 * M_PI * r);
    im[i] += p.weight * std::sin(2.0 * M_PI * r);
    mass[i] += p.weight;
  }
  // Unwrap from the bottom (largest v) up, over the smoothed phase of each image row.
  const int h = std::max(0, options.smooth_rows);
  std::vector<double> phase(static_cast<std::size_t>(n), 0.0), weight(phase);
  bool have_prev = false, slipped = false;
  double prev = 0.0;
  for (int i = n - 1; i >= 0; --i) {
    double sr = 0.0, si = 0.0, sm = 0.0;
    for (int j = std::max(0, i - h); j <= std::min(n - 1, i + h); ++j) {
      sr += re[j];
      si += im[j];
      sm += mass[j];
    }
    const double resultant = std::hypot(sr, si);
    if (!(mass[i] > 0.0) || resultant < options.min_concentration * sm) continue;
    double f = std::atan2(si, sr) / (2.0 * M_PI);
    if (have_prev) f += std::round(prev - f);
    prev = f;
    have_prev = true;
    slipped = slipped || std::abs(f) > 0.5;
    phase[i] = f;
    weight[i] = resultant;
  }
  if (!slipped) return false;
  // Least squares in spacings: the correction dc(t) = a0 + a1 t + a2 t^2 (+ a3 t^3).
  const int m = options.cubic ? 4 : 3;
  Mat a{};
  Vec b{};
  for (int i = 0; i < n; ++i) {
    if (!(weight[i] > 0.0)) continue;
    const double v = y0 + i, d = model.d_at(v), t = model.t(v);
    const double w = weight[i] / (d * d);
    const double f[4] = {1.0, t, t * t, t * t * t};
    for (int r = 0; r < m; ++r) {
      for (int c = 0; c < m; ++c) a[r][c] += w * f[r] * f[c];
      b[r] += w * f[r] * phase[i] * d;
    }
  }
  for (int r = m; r < kN; ++r) a[r][r] = 1.0;
  Vec x{};
  if (!solve(a, b, x)) return false;
  model.c0 += x[0];
  model.c1 += x[1];
  model.c2 += x[2];
  model.c3 += x[3];
  return true;
}

namespace {

constexpr int kPhases = 512;  // profile phase table steps over one spacing (see for_each_window)

#if defined(CROPNAV_HOUGH_AVX512)
// One image row of for_each_window, the pixels x0, x0 + col_step, ... up to x1 (col_step 1, 2
// or 4): for each pixel above the lower level (g > 0), in order, its clipped index g, its phase
// step and its window k (floor(f + 0.5)), computed as the scalar loop does (the same double
// operations, 8 lanes at a time) and packed into g_out, phase_out, k_out. Returns the count.
// Pixels at or below the level add nothing to any sum, so skipping them here is exact.
__attribute__((target("avx512f"))) int scan_row_avx512(const std::uint8_t* row, int x0, int x1,
                                                       int col_step, int lo, int span, double c,
                                                       double inv_d, int* g_out, int* phase_out,
                                                       int* k_out) {
  int n = 0;
  auto scalar = [&](int x) {
    const int g = std::min(static_cast<int>(row[x]) - lo, span);
    if (g <= 0) return;
    const double f = (x - c) * inv_d;
    const double kf = std::floor(f + 0.5);
    g_out[n] = g;
    phase_out[n] = std::clamp(static_cast<int>((f - kf + 0.5) * kPhases + 0.5), 0, kPhases);
    k_out[n] = static_cast<int>(kf);
    ++n;
  };
  const __m512i lane =
      _mm512_mullo_epi32(_mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0),
                         _mm512_set1_epi32(col_step));
  const __m512i lo_v = _mm512_set1_epi32(lo), span_v = _mm512_set1_epi32(span);
  const __m512d c_v = _mm512_set1_pd(c), inv_v = _mm512_set1_pd(inv_d);
  const __m512d half = _mm512_set1_pd(0.5), steps = _mm512_set1_pd(kPhases);
  const __m256i zero8 = _mm256_setzero_si256(), top8 = _mm256_set1_epi32(kPhases);
  int x = x0;
  // 16 pixels a block; the last byte read (x + 15 col_step + col_step - 1) stays <= x1.
  for (; x + 16 * col_step - 1 <= x1; x += 16 * col_step) {
    __m512i bytes;
    if (col_step == 1) {
      bytes = _mm512_cvtepu8_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x)));
    } else if (col_step == 2) {  // the even bytes of 32
      bytes = _mm512_and_si512(
          _mm512_cvtepu16_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + x))),
          _mm512_set1_epi32(0xFF));
    } else {  // every 4th byte of 64
      bytes = _mm512_and_si512(_mm512_loadu_si512(row + x), _mm512_set1_epi32(0xFF));
    }
    const __m512i g = _mm512_min_epi32(_mm512_sub_epi32(bytes, lo_v), span_v);
    const __mmask16 above = _mm512_cmpgt_epi32_mask(g, _mm512_setzero_si512());
    if (!above) continue;
    const __m512i xs = _mm512_add_epi32(_mm512_set1_epi32(x), lane);
    __m256i phase[2], k[2];
    for (int h = 0; h < 2; ++h) {
      const __m512d xd =
          _mm512_cvtepi32_pd(h ? _mm512_extracti64x4_epi64(xs, 1) : _mm512_castsi512_si256(xs));
      const __m512d f = _mm512_mul_pd(_mm512_sub_pd(xd, c_v), inv_v);
      const __m512d kf =
          _mm512_roundscale_pd(_mm512_add_pd(f, half), _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
      const __m512d ph =
          _mm512_add_pd(_mm512_mul_pd(_mm512_add_pd(_mm512_sub_pd(f, kf), half), steps), half);
      phase[h] = _mm256_min_epi32(_mm256_max_epi32(_mm512_cvttpd_epi32(ph), zero8), top8);
      k[h] = _mm512_cvttpd_epi32(kf);
    }
    const __m512i phase16 = _mm512_inserti64x4(_mm512_castsi256_si512(phase[0]), phase[1], 1);
    const __m512i k16 = _mm512_inserti64x4(_mm512_castsi256_si512(k[0]), k[1], 1);
    _mm512_mask_compressstoreu_epi32(g_out + n, above, g);
    _mm512_mask_compressstoreu_epi32(phase_out + n, above, phase16);
    _mm512_mask_compressstoreu_epi32(k_out + n, above, k16);
    n += __builtin_popcount(static_cast<unsigned>(above));
  }
  for (; x <= x1; x += col_step) scalar(x);
  return n;
}
#endif

// Per image row of `model` (every row_step-th) and per row k whose one-spacing window lies
// inside the image: the clipped index's mass and its first Fourier coefficient at the model's
// row frequency, phase 0 at u_k (re: in phase with the row, im: a quarter spacing right).
// fn(v_frame_px, d_image_px, u_k_image_px, mass, re, im) is called for every window with mass.
template <class Fn>
void for_each_window(const std::uint8_t* image, int cols, int rows, std::size_t stride,
                     double scale, const Lattice& model, const ProfileOptions& options, Fn&& fn) {
  if (image == nullptr || cols < 4 || rows < 1 || !(scale > 0.0)) return;
  // Phase lookup: cos and sin of 2 pi f for f in [-0.5, 0.5] in kPhases steps (1/512 of a
  // spacing: below a pixel at every spacing CRBD shows, where 64 steps were 1.6 px at 100 px).
  static const auto table = [] {
    std::array<std::array<double, 2>, kPhases + 1> t{};
    for (int i = 0; i <= kPhases; ++i) {
      const double a = 2.0 * M_PI * (static_cast<double>(i) / kPhases - 0.5);
      t[static_cast<std::size_t>(i)] = {std::cos(a), std::sin(a)};
    }
    return t;
  }();
  const int span = std::max(1, options.level_hi - options.level_lo);
  std::vector<double> mass, re, im;
  std::vector<int> scan_g, scan_phase, scan_k;  // scan_row_avx512's packed pixels of a row
  const int col_step = std::max(1, options.col_step);
  for (int y = 0; y < rows; y += std::max(1, options.row_step)) {
    const double v = (y + 0.5) * scale - 0.5;
    if (v < options.v_min_px) continue;
    const double d = model.d_at(v) / scale;  // image px
    if (!(d >= options.min_spacing_px)) continue;
    const double c = (model.c_at(v) + 0.5) / scale - 0.5;
    // Rows whose whole window [u_k - d/2, u_k + d/2] is inside the image.
    const int k_lo = static_cast<int>(std::ceil((0.5 * d - c) / d));
    const int k_hi = static_cast<int>(std::floor((cols - 1 - 0.5 * d - c) / d));
    if (k_hi < k_lo || k_hi - k_lo > 4096) continue;
    const std::size_t n = static_cast<std::size_t>(k_hi - k_lo + 1);
    mass.assign(n, 0.0);
    re.assign(n, 0.0);
    im.assign(n, 0.0);
    const std::uint8_t* row = image + static_cast<std::size_t>(y) * stride;
    const int x0 = std::max(0, static_cast<int>(std::floor(c + (k_lo - 0.5) * d)));
    const int x1 = std::min(cols - 1, static_cast<int>(std::ceil(c + (k_hi + 0.5) * d)));
    const double inv_d = 1.0 / d;
    int lo = options.level_lo;
    if (options.row_mean_frac > 0.0) {
      // An integer sum: any order gives the same; the constant strides let it vectorise.
      long sum = 0;
      const int count = x1 >= x0 ? (x1 - x0) / col_step + 1 : 0;
      if (col_step == 1 || col_step == 2) {
        int x = x0;
#if defined(__SSE2__)
        // 16 bytes a step (psadbw: the sums of two groups of 8 against 0); col_step 2 keeps
        // the even bytes (x - x0 stays even).
        const __m128i keep =
            col_step == 1 ? _mm_set1_epi8(static_cast<char>(0xFF)) : _mm_set1_epi16(0x00FF);
        __m128i acc = _mm_setzero_si128();
        for (; x + 15 <= x1; x += 16) {
          const __m128i bytes = _mm_and_si128(
              _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + static_cast<std::size_t>(x))),
              keep);
          acc = _mm_add_epi64(acc, _mm_sad_epu8(bytes, _mm_setzero_si128()));
        }
        sum += _mm_cvtsi128_si64(acc) + _mm_cvtsi128_si64(_mm_unpackhi_epi64(acc, acc));
#endif
        for (; x <= x1; x += col_step) sum += row[x];
      } else {
        for (int x = x0; x <= x1; x += col_step) sum += row[x];
      }
      const double mean = static_cast<double>(sum) / std::max(1, count);
      lo += static_cast<int>(std::lround(options.row_mean_frac * std::max(0.0, mean - lo)));
    }
    // The window of the pixel: kf = floor(f + 0.5), looked up again only when f + 0.5 leaves
    // [kf, kf + 1) (f grows with x, so once a window), which is exactly floor's answer.
    // The window's sums are kept in registers and stored when the window changes (a window is
    // met once: the same additions in the same order as summing into the arrays).
    double kf = -1e9;  // no window yet: -1e9 <= f + 0.5 < -1e9 + 1 fails for every pixel
    bool in_range = false;
    std::size_t i = 0;
    double m_sum = 0.0, re_sum = 0.0, im_sum = 0.0;
    auto store = [&] {
      if (!in_range) return;
      mass[i] += m_sum;
      re[i] += re_sum;
      im[i] += im_sum;
    };
    // One pixel above the lower level (g > 0).
    auto add = [&](int x, int g) {
      const double f = (x - c) * inv_d;
      const double y_half = f + 0.5;
      if (!(y_half >= kf && y_half < kf + 1.0)) {
        store();
        m_sum = re_sum = im_sum = 0.0;
        kf = std::floor(y_half);
        const int k = static_cast<int>(kf);
        in_range = k >= k_lo && k <= k_hi;
        i = static_cast<std::size_t>(k - k_lo);
      }
      if (!in_range) return;
      const int phase = std::clamp(static_cast<int>((f - kf + 0.5) * kPhases + 0.5), 0, kPhases);
      m_sum += g;
      re_sum += g * table[static_cast<std::size_t>(phase)][0];
      im_sum += g * table[static_cast<std::size_t>(phase)][1];
    };
    int x = x0;
#if defined(CROPNAV_HOUGH_AVX512)
    if ((col_step == 1 || col_step == 2 || col_step == 4) && has_avx512()) {
      // The pixels above the level, packed, then summed per window in order, as add() does.
      const std::size_t most = static_cast<std::size_t>(std::max(0, x1 - x0) / col_step + 1);
      if (scan_g.size() < most) {
        scan_g.resize(most);
        scan_phase.resize(most);
        scan_k.resize(most);
      }
      const int count = scan_row_avx512(row, x0, x1, col_step, lo, span, c, inv_d, scan_g.data(),
                                        scan_phase.data(), scan_k.data());
      int k_now = INT_MIN;
      for (int e = 0; e < count; ++e) {
        const int k = scan_k[static_cast<std::size_t>(e)];
        if (k != k_now) {
          store();
          m_sum = re_sum = im_sum = 0.0;
          k_now = k;
          in_range = k >= k_lo && k <= k_hi;
          i = static_cast<std::size_t>(k - k_lo);
        }
        if (!in_range) continue;
        const int g = scan_g[static_cast<std::size_t>(e)];
        const std::size_t phase = static_cast<std::size_t>(scan_phase[static_cast<std::size_t>(e)]);
        m_sum += g;
        re_sum += g * table[phase][0];
        im_sum += g * table[phase][1];
      }
      x = x1 + 1;  // done
    }
#endif
#if defined(__SSE2__)
    // Most pixels of a row are soil (at or below lo): 16 of them are tested at once and only
    // those above lo visited, in the same order as the plain loop below.
    if ((col_step == 1 || col_step == 2) && lo >= 0) {
      const int keep = col_step == 1 ? 0xFFFF : 0x5555;  // the sampled pixels of 16 bytes
      const __m128i bias = _mm_set1_epi8(static_cast<char>(0x80));
      const __m128i level = _mm_set1_epi8(static_cast<char>(std::min(lo, 255) ^ 0x80));
      for (; lo < 255 && x + 15 <= x1; x += 16) {
        const __m128i bytes =
            _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + static_cast<std::size_t>(x)));
        // Unsigned bytes > lo, as a signed compare of both with their top bit flipped.
        int above = _mm_movemask_epi8(_mm_cmpgt_epi8(_mm_xor_si128(bytes, bias), level)) & keep;
        while (above) {
          const int b = __builtin_ctz(static_cast<unsigned>(above));
          above &= above - 1;
          add(x + b, std::min(static_cast<int>(row[x + b]) - lo, span));
        }
      }
      if (lo >= 255) x = x1 + 1;  // no byte is above lo
    }
#endif
    for (; x <= x1; x += col_step) {
      const int g = std::min(static_cast<int>(row[x]) - lo, span);
      if (g <= 0) continue;
      add(x, g);
    }
    store();
    for (std::size_t i = 0; i < n; ++i)
      if (mass[i] > 0.0) fn(v, d, c + (k_lo + static_cast<int>(i)) * d, mass[i], re[i], im[i]);
  }
}

}  // namespace

void profile_points(const std::uint8_t* image, int cols, int rows, std::size_t stride, double scale,
                    const Lattice& model, const ProfileOptions& options,
                    std::vector<LatticePoint>& points, double* coherence) {
  points.clear();
  const int span = std::max(1, options.level_hi - options.level_lo);
  // The same sums, in the same order, as profile_coherence.
  double in_phase = 0.0, total = 0.0;
  for_each_window(image, cols, rows, stride, scale, model, options,
                  [&](double v, double d, double u_k, double mass, double re, double im) {
                    in_phase += re;
                    total += mass;
                    const double r = std::hypot(re, im);
                    if (r < options.min_concentration * mass) return;
                    // The window's phase 0 is its centre u_k (the table's angle is 2 pi (f - k)).
                    const double offset = std::atan2(im, re) / (2.0 * M_PI);
                    const double u_img = u_k + offset * d;
                    points.push_back({(u_img + 0.5) * scale - 0.5, v, r / (d * span)});
                  });
  if (coherence) *coherence = total > 0.0 ? in_phase / total : 0.0;
}

double profile_coherence(const std::uint8_t* image, int cols, int rows, std::size_t stride,
                         double scale, const Lattice& model, const ProfileOptions& options) {
  double in_phase = 0.0, total = 0.0;
  for_each_window(image, cols, rows, stride, scale, model, options,
                  [&](double, double, double, double mass, double re, double) {
                    in_phase += re;
                    total += mass;
                  });
  return total > 0.0 ? in_phase / total : 0.0;
}

}  // namespace cropnav::hough
