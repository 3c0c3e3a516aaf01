#pragma once
// Gaussian conditioning of one 1-D ProMP on one observation (S19-S23).
#include <Eigen/Core>
#include <cmath>
#include <utility>

namespace prescient::promp {

/// A basis value below this (phi sums to 1) changes Sigma phi by less than its
/// own rounding: its column is skipped, which spares the ~third of the columns
/// outside the Gaussian's support.
inline constexpr double kNegligibleBasis = 1e-17;

/// s = Sigma phi as axpys over Sigma's columns (fixed-size, vectorised; Eigen's
/// generic matrix-vector kernel costs ~4x more at m = 25), columns with a
/// negligible basis value skipped. Reads all of Sigma.
template <int M>
inline void sigmaTimesPhi(const Eigen::Matrix<double, M, M>& sigma, const Eigen::Matrix<double, M, 1>& phi,
                          Eigen::Matrix<double, M, 1>& s) noexcept {
  s.setZero();
  for (int j = 0; j < M; ++j)
    if (phi(j) > kNegligibleBasis) s += sigma.col(j) * phi(j);
}

/// Conditions w ~ N(mu, Sigma) on y* = phi' w + e, e ~ N(0, obs_variance):
///   L = Sigma phi (Sigma*_y + phi' Sigma phi)^-1          (S20)
///   mu^ = mu + L (y* - phi' mu)                            (S21)
///   Sigma^ = Sigma - L phi' Sigma                           (S22)
/// The scalar innovation variance is divided, never a matrix inverted. With
/// s = Sigma phi and d = Sigma*_y + phi' s, Sigma^ = Sigma - s s'/d: that is
/// Sigma^(1/2) (I - u u'/(Sigma*_y + u'u)) Sigma^(1/2), u = Sigma^(1/2) phi,
/// whose middle factor has eigenvalues in (0, 1], so Sigma^ is PSD whenever
/// Sigma is; it is written as an exactly symmetric rank-1 downdate (from the
/// products t_i t_j, t = s / sqrt(d)) with the diagonal clamped at 0 against round-off. O(m^2).
/// Returns false (and leaves mu, Sigma unchanged) when d is not positive.
/// The full-matrix form (host tools and tests); the engine keeps one triangle
/// (conditionLower()).
template <int M>
[[nodiscard]] inline bool conditionScalar(Eigen::Matrix<double, M, 1>& mu, Eigen::Matrix<double, M, M>& sigma,
                                          const Eigen::Matrix<double, M, 1>& phi, double y, double obs_variance,
                                          Eigen::Matrix<double, M, 1>& s) noexcept {
  sigmaTimesPhi<M>(sigma, phi, s);
  const double d = obs_variance + phi.dot(s);
  if (!(d > 0.0)) return false;
  const double innovation = y - phi.dot(mu);        // (S21) y* - Phi' mu
  mu += s * (innovation / d);                       // (S21) with L = s / d (S20)
  // (S22) Sigma -= t t' with t = s / sqrt(d), column by column: t_i t_j ==
  // t_j t_i in IEEE arithmetic (also when fused), so the update stays exactly symmetric.
  s *= 1.0 / std::sqrt(d);
  for (int j = 0; j < M; ++j) sigma.col(j) -= s * s(j);
  for (int j = 0; j < M; ++j)
    if (sigma(j, j) < 0.0) sigma(j, j) = 0.0;  // clamp round-off on exhausted directions
  return true;
}

// ---------------------------------------------------------------------------
// One triangle. A symmetric Sigma is held as its lower triangle (column-major,
// rows i >= j of column j; the strict upper triangle is never read, nor
// written). The rank-1 downdate then touches m(m+1)/2 entries instead of m^2;
// Sigma phi reads the triangle twice (axpys down the columns for i >= j, dots
// of the columns' strict parts for i < j). Every column is a fixed-size
// segment (the columns unrolled at compile time), so s stays in registers:
// at m = 25, ~2,560 instead of ~3,180 instructions per trajectory and
// observation (docs/BENCHMARKS.md, "Tick cost").
// ---------------------------------------------------------------------------

namespace detail {
template <int M, int J, class L>
inline void lowerAxpy(const Eigen::MatrixBase<L>& lower, const Eigen::Matrix<double, M, 1>& phi,
                      Eigen::Matrix<double, M, 1>& s) noexcept {
  if (phi(J) > kNegligibleBasis) s.template tail<M - J>() += lower.col(J).template tail<M - J>() * phi(J);
}
template <int M, int J, class L>
inline void lowerDot(const Eigen::MatrixBase<L>& lower, const Eigen::Matrix<double, M, 1>& phi,
                     Eigen::Matrix<double, M, 1>& s, int last) noexcept {
  if constexpr (J + 1 < M)
    if (J < last) s(J) += lower.col(J).template tail<M - J - 1>().dot(phi.template tail<M - J - 1>());
}
template <int M, class L, int... J>
inline void lowerTimesPhi(const Eigen::MatrixBase<L>& lower, const Eigen::Matrix<double, M, 1>& phi,
                          Eigen::Matrix<double, M, 1>& s, std::integer_sequence<int, J...>) noexcept {
  int last = M - 1;  // the last basis function that is not negligible
  while (last > 0 && !(phi(last) > kNegligibleBasis)) --last;
  s.setZero();
  (lowerAxpy<M, J>(lower, phi, s), ...);       // s_i += Sigma(i, j) phi_j, i >= j
  (lowerDot<M, J>(lower, phi, s, last), ...);  // s_j += Sigma(i, j) phi_i, i > j (= Sigma(j, i)); none past `last`
}
template <int M, int J, class L>
inline void lowerDowndateColumn(const Eigen::MatrixBase<L>& from, Eigen::Matrix<double, M, M>& to,
                                const Eigen::Matrix<double, M, 1>& t) noexcept {
  to.col(J).template tail<M - J>() = from.col(J).template tail<M - J>() - t.template tail<M - J>() * t(J);
  if (to(J, J) < 0.0) to(J, J) = 0.0;  // clamp round-off on exhausted directions
}
template <int M, class L, int... J>
inline void lowerDowndate(const Eigen::MatrixBase<L>& from, Eigen::Matrix<double, M, M>& to,
                          const Eigen::Matrix<double, M, 1>& t, std::integer_sequence<int, J...>) noexcept {
  (lowerDowndateColumn<M, J>(from, to, t), ...);
}
}  // namespace detail

/// s = Sigma phi, Sigma read from its lower triangle (`lower`: a matrix or a
/// map of one; columns with a negligible basis value skipped in the axpys).
template <int M, class L>
inline void lowerTimesPhi(const Eigen::MatrixBase<L>& lower, const Eigen::Matrix<double, M, 1>& phi,
                          Eigen::Matrix<double, M, 1>& s) noexcept {
  detail::lowerTimesPhi<M>(lower, phi, s, std::make_integer_sequence<int, M>{});
}

/// The full symmetric matrix of a lower triangle.
template <int M, class L>
inline Eigen::Matrix<double, M, M> symmetricFromLower(const Eigen::MatrixBase<L>& lower) noexcept {
  Eigen::Matrix<double, M, M> full;
  for (int j = 0; j < M; ++j)
    for (int i = 0; i < M; ++i) full(i, j) = i >= j ? lower(i, j) : lower(j, i);
  return full;
}

/// conditionScalar() on a lower triangle: the prior Sigma's triangle is read
/// from `from`, the posterior's written to `to` (the same matrix, or e.g. the
/// generated prior table and the engine's posterior, which spares copying the
/// prior first). The same (S20)-(S22); the triangle's entries get the same
/// bits as conditionScalar()'s would for the same s (t_i t_j, then the clamp),
/// s itself is summed in another order. Returns false when d is not positive:
/// mu unchanged, `to` gets `from`'s triangle.
template <int M, class L>
[[nodiscard]] inline bool conditionLower(Eigen::Matrix<double, M, 1>& mu, const Eigen::MatrixBase<L>& from,
                                         Eigen::Matrix<double, M, M>& to, const Eigen::Matrix<double, M, 1>& phi,
                                         double y, double obs_variance, Eigen::Matrix<double, M, 1>& s) noexcept {
  lowerTimesPhi<M>(from, phi, s);
  const double d = obs_variance + phi.dot(s);
  if (!(d > 0.0)) {
    if (static_cast<const void*>(from.derived().data()) != static_cast<const void*>(to.data()))
      for (int j = 0; j < M; ++j) to.col(j).tail(M - j) = from.col(j).tail(M - j);
    return false;
  }
  const double innovation = y - phi.dot(mu);  // (S21) y* - Phi' mu
  mu += s * (innovation / d);                 // (S21) with L = s / d (S20)
  s *= 1.0 / std::sqrt(d);                    // (S22) Sigma -= t t', t = s / sqrt(d), on the triangle
  detail::lowerDowndate<M>(from, to, s, std::make_integer_sequence<int, M>{});
  return true;
}

}  // namespace prescient::promp
