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

/// Direct formula, one exp() per centre: the test oracle and the host trainer's cross-check.
template <class Derived>
inline void evaluateBasisDirect(double phase, double width, Eigen::MatrixBase<Derived>& out) noexcept {
  const int m = int(out.size());
  double v = phase < 0.0 ? 0.0 : (phase > 1.0 ? 1.0 : phase);
  double sum = 0.0;
  for (int c = 0; c < m; ++c) {
    const double e = v - basisCentre(c, m);
    out(c) = std::exp(-e * e / (2.0 * width * width));
    sum += out(c);
  }
  out /= sum;
}

}  // namespace prescient::promp
