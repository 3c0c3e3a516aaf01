#pragma once
// Normalised radial basis functions of the phase (S13), shared by the trainer
// and the runtime so both evaluate exactly the same numbers.
#include <Eigen/Core>
#include <cmath>

namespace prescient::promp {

/// Centre of basis function c of m, evenly spread over [0, 1].
inline double basisCentre(int c, int m) noexcept { return m > 1 ? double(c) / double(m - 1) : 0.5; }

/// Default RBF width (standard deviation in phase units): the centre spacing
/// 1/(m-1). Narrower leaves ripples between centres, much wider makes the
/// regression ill-conditioned (tests/promp/test_training.cpp measures both).
inline double defaultBasisWidth(int m) noexcept { return m > 1 ? 1.0 / double(m - 1) : 1.0; }

/// phi_c(v) = b_c(v) / sum_c' b_c'(v), b_c(v) = exp(-(v - c_c)^2 / (2 w^2)) (S13),
/// for v clamped to [0, 1]. `out` has m entries.
///
/// Cost: two exp() and O(m) multiplications: the Gaussians of evenly spaced
/// centres follow b_{c+1} = b_c r_c with r_{c+1} = r_c q, q = exp(-d^2/w^2),
/// d the spacing; it runs outward from the nearest centre so the factors only
/// shrink (no overflow) and stops at underflow (no subnormal arithmetic).
template <class Derived>
inline void evaluateBasis(double phase, double width, Eigen::MatrixBase<Derived>& out) noexcept {
  const int m = int(out.size());
  double v = phase;
  if (!(v >= 0.0)) v = 0.0;  // also catches NaN
  if (v > 1.0) v = 1.0;
  if (m == 1) {
    out(0) = 1.0;
    return;
  }
  const double d = 1.0 / double(m - 1);
  const double inv2w2 = 1.0 / (2.0 * width * width);
  int j = int(std::lround(v / d));
  if (j < 0) j = 0;
  if (j > m - 1) j = m - 1;
  const double dj = v - double(j) * d;
  const double q = std::exp(-2.0 * d * d * inv2w2);
  const double bj = std::exp(-dj * dj * inv2w2);
  constexpr double kTiny = 1e-290;
  out(j) = bj;
  double sum = bj;
  // right: b_{c+1} = b_c * exp((2 d (v - c_c) - d^2) / (2 w^2))
  double r = std::exp((2.0 * d * dj - d * d) * inv2w2);
  double b = bj;
  int c = j + 1;
  for (; c < m; ++c) {
    b *= r;
    r *= q;
    if (b < kTiny) break;
    out(c) = b;
    sum += b;
  }
  for (; c < m; ++c) out(c) = 0.0;
  // left: b_{c-1} = b_c * exp((-2 d (v - c_c) - d^2) / (2 w^2)) = b_c * q / r_c
  double l = std::exp((-2.0 * d * dj - d * d) * inv2w2);
  b = bj;
  c = j - 1;
  for (; c >= 0; --c) {
    b *= l;
    l *= q;
    if (b < kTiny) break;
    out(c) = b;
    sum += b;
  }
  for (; c >= 0; --c) out(c) = 0.0;
  out *= 1.0 / sum;
}

/// The W (odd) basis functions nearest phase v, c = lo .. lo + W - 1 (lo
/// returned; the window is shifted inside [0, m) at the ends, m >= W),
/// normalised over the window only: the S17/S18 residuals' basis, for
/// width <= the centre spacing 1/(m-1), when every function left out is at
/// least (W - 1)/2 + 1/2 spacings from v, i.e. below exp(-((W - 1)/2 + 1/2)^2 / 2)
/// x the nearest one (2.1e-16 for W = 17): they move the result by rounding
/// only. The same recurrences as evaluateBasis(), on W terms instead of m.
template <int W>
inline int evaluateBasisWindow(double phase, double width, int m, Eigen::Matrix<double, W, 1>& out) noexcept {
  static_assert(W % 2 == 1, "odd window");
  double v = phase;
  if (!(v >= 0.0)) v = 0.0;  // also catches NaN
  if (v > 1.0) v = 1.0;
  const double d = 1.0 / double(m - 1);
  const double inv2w2 = 1.0 / (2.0 * width * width);
  int j = int(std::lround(v / d));
  if (j < 0) j = 0;
  if (j > m - 1) j = m - 1;
  int lo = j - (W - 1) / 2;
  if (lo > m - W) lo = m - W;
  if (lo < 0) lo = 0;
  const double dj = v - double(j) * d;
  const double q = std::exp(-2.0 * d * d * inv2w2);
  const double bj = std::exp(-dj * dj * inv2w2);
  constexpr double kTiny = 1e-290;
  out(j - lo) = bj;
  double sum = bj;
  double r = std::exp((2.0 * d * dj - d * d) * inv2w2);
  double b = bj;
  int c = j + 1;
  for (; c < lo + W; ++c) {
    b *= r;
    r *= q;
    if (b < kTiny) break;
    out(c - lo) = b;
    sum += b;
  }
  for (; c < lo + W; ++c) out(c - lo) = 0.0;
  double l = std::exp((-2.0 * d * dj - d * d) * inv2w2);
  b = bj;
  c = j - 1;
  for (; c >= lo; --c) {
    b *= l;
    l *= q;
    if (b < kTiny) break;
    out(c - lo) = b;
    sum += b;
  }
  for (; c >= lo; --c) out(c - lo) = 0.0;
  out *= 1.0 / sum;
  return lo;
}

/// phi(v0 + h delta) for h = 0 .. cols-1 into the columns of `out` (m x cols),
/// the same values as evaluateBasis() (to ~1e-13) at a fraction of the cost:
/// along evenly spaced phases each Gaussian follows a constant-ratio
/// recurrence, b_c(v + delta) = b_c(v) rho_c, rho_c <- rho_c exp(-delta^2/w^2),
/// rho_c = exp(-(2 (v - c_c) delta + delta^2) / (2 w^2)), so a column costs one
/// vectorised product and a renormalisation, no exp(). The recurrence restarts
/// from an exact column whenever any factor could have grown by e^40 (so a
/// Gaussian flushed to zero stays negligible). Phases past 1 are clamped: the
/// remaining columns repeat phi(1). At most 64 basis functions for the fast path.
template <class Derived>
inline void evaluateBasisSeries(double v0, double delta, double width, Eigen::MatrixBase<Derived>& out) noexcept {
  constexpr int kRows = Derived::RowsAtCompileTime;
  constexpr int kMaxRows = kRows == Eigen::Dynamic ? 64 : kRows;
  const int m = int(out.rows());
  const int cols = int(out.cols());
  if (cols == 0) return;
  if (m == 1 || m > kMaxRows || !(delta >= 0.0) || !(v0 >= 0.0)) {  // rare cases: column by column
    for (int h = 0; h < cols; ++h) {
      auto col = out.col(h);
      evaluateBasis(v0 + double(h) * (delta >= 0.0 ? delta : 0.0), width, col);
    }
    return;
  }
  const double d = 1.0 / double(m - 1);
  const double inv2w2 = 1.0 / (2.0 * width * width);
  const double growth = 2.0 * delta * inv2w2;  // log-growth bound of any rho_c per column
  int block = growth > 0.0 ? int(40.0 / growth) : cols;
  if (block < 1) block = 1;
  const double kappa = std::exp(-2.0 * delta * delta * inv2w2);
  const double sigma = std::exp(2.0 * d * delta * inv2w2);
  Eigen::Matrix<double, kRows, 1, Eigen::ColMajor, kMaxRows, 1> rho(m);
  int h = 0;
  while (h < cols) {
    const double v = v0 + double(h) * delta;
    if (v > 1.0) break;
    auto anchor = out.col(h);
    evaluateBasis(v, width, anchor);
    const int end = h + block < cols ? h + block : cols;
    if (end > h + 1) {
      double r = std::exp(-(2.0 * v * delta + delta * delta) * inv2w2);
      for (int c = 0; c < m; ++c, r *= sigma) rho(c) = r;
    }
    int k = h + 1;
    for (; k < end; ++k) {
      if (v0 + double(k) * delta > 1.0) break;
      out.col(k) = out.col(k - 1).cwiseProduct(rho);
      rho *= kappa;
      out.col(k) *= 1.0 / out.col(k).sum();
    }
    h = k;
    if (k < end) break;  // phase passed 1 inside the block
  }
  if (h < cols) {  // past phase 1: phi(1) for the rest
    auto col = out.col(h);
    evaluateBasis(1.0, width, col);
    for (int k = h + 1; k < cols; ++k) out.col(k) = out.col(h);
  }
}

}  // namespace prescient::promp
