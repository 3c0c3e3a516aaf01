#pragma once
// Gaussian conditioning of one 1-D ProMP on one observation (S19-S23).
#include <Eigen/Core>
#include <cmath>

namespace prescient::promp {

/// s = Sigma phi as axpys over Sigma's columns (fixed-size, vectorised; Eigen's
/// generic matrix-vector kernel costs ~4x more at m = 25). A basis value below
/// 1e-17 (phi sums to 1) changes s by less than its own rounding: skipped, which
/// spares the ~third of the columns outside the Gaussian's support.
template <int M>
inline void sigmaTimesPhi(const Eigen::Matrix<double, M, M>& sigma, const Eigen::Matrix<double, M, 1>& phi,
                          Eigen::Matrix<double, M, 1>& s) noexcept {
  s.setZero();
  for (int j = 0; j < M; ++j)
    if (phi(j) > 1e-17) s += sigma.col(j) * phi(j);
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

}  // namespace prescient::promp
