#pragma once
// Synthetic primitive sets with known weight distributions, for tests and benchmarks.
#include <Eigen/Dense>
#include <cmath>
#include <memory>
#include <random>

#include "basis_oracle.hpp"
#include "prescient/promp/basis.hpp"
#include "prescient/promp/primitive_set.hpp"

namespace prescient::promp::test {

/// K tasks; trajectory n of task k: a ramp of random slope plus random bumps,
/// all hands' coordinates. Sigma_w = s^2 (0.3 I + 0.7 low-rank).
template <class Sizes>
std::unique_ptr<PrimitiveSet<Sizes>> makeSyntheticSet(unsigned seed, double weightStd = 0.01, int alpha_count = 9,
                                                      double alphaStep = 0.05) {
  constexpr int K = Sizes::kTasks, N = Sizes::kTrajectories, M = Sizes::kBasis, S = Sizes::kStdSamples;
  auto set = std::make_unique<PrimitiveSet<Sizes>>();
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  set->basis_width = defaultBasisWidth(M);
  set->hand_count = N >= 6 ? 2 : (N >= 3 ? 1 : 0);
  for (int i = 0; i < 3 * set->hand_count; ++i) set->hand_dims[i] = i;
  for (int k = 0; k < K; ++k) {
    set->mean_duration[k] = 2.0 + 0.25 * k / double(K);
    const int na = alpha_count < Sizes::kMaxAlphas ? alpha_count : Sizes::kMaxAlphas;
    set->alpha_count[k] = na;
    for (int a = 0; a < na; ++a) set->alphas[k][a] = 1.0 + alphaStep * (a - (na - 1) / 2.0);
    for (int n = 0; n < N; ++n) {
      const double slope = (0.4 + 0.3 * std::abs(u(rng))) * (u(rng) < 0 ? -1.0 : 1.0);
      const double offset = 0.5 * u(rng);
      for (int c = 0; c < M; ++c) {
        const double v = basisCentre(c, M);
        set->mean_weights[k][n][c] = offset + slope * v + 0.08 * u(rng);
      }
      Eigen::Matrix<double, M, 3> low;
      for (int c = 0; c < M; ++c)
        for (int j = 0; j < 3; ++j) low(c, j) = g(rng);
      Eigen::Matrix<double, M, M> cov =
          weightStd * weightStd * (0.3 * Eigen::Matrix<double, M, M>::Identity() + 0.7 / 3.0 * low * low.transpose());
      cov = (0.5 * (cov + cov.transpose())).eval();  // bitwise symmetric, as the trainer writes it
      for (int r = 0; r < M; ++r)
        for (int c = 0; c < M; ++c) set->cov_weights[k][n][r * M + c] = cov(r, c);
      Eigen::Matrix<double, M, 1> phi;
      for (int j = 0; j < S; ++j) {
        evaluateBasis(double(j) / (S - 1), set->basis_width, phi);
        set->phase_std[k][n][j] = std::sqrt(phi.dot(cov * phi));
      }
    }
  }
  return set;
}

/// A weight sample w ~ N(mu_k,n, Sigma_k,n) per trajectory (M x N).
template <class Sizes>
Eigen::Matrix<double, Sizes::kBasis, Sizes::kTrajectories> sampleWeights(const PrimitiveSet<Sizes>& set, int k,
                                                                        std::mt19937& rng) {
  constexpr int N = Sizes::kTrajectories, M = Sizes::kBasis;
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Matrix<double, M, N> w;
  for (int n = 0; n < N; ++n) {
    Eigen::Matrix<double, M, M> cov;
    for (int r = 0; r < M; ++r)
      for (int c = 0; c < M; ++c) cov(r, c) = set.cov_weights[k][n][r * M + c];
    const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(cov);
    Eigen::Matrix<double, M, 1> z;
    for (int c = 0; c < M; ++c) z(c) = g(rng);
    Eigen::Matrix<double, M, 1> mu;
    for (int c = 0; c < M; ++c) mu(c) = set.mean_weights[k][n][c];
    w.col(n) = mu + llt.matrixL() * z;
  }
  return w;
}

/// y(t) of weights w for a motion of `duration` seconds started at t0 (held before/after).
template <class Sizes>
Eigen::Matrix<double, Sizes::kTrajectories, 1> evaluate(const PrimitiveSet<Sizes>& set,
                                                        const Eigen::Matrix<double, Sizes::kBasis, Sizes::kTrajectories>& w,
                                                        double t, double t0, double duration) {
  Eigen::Matrix<double, Sizes::kBasis, 1> phi;
  evaluateBasisDirect((t - t0) / duration, set.basis_width, phi);
  return w.transpose() * phi;
}

}  // namespace prescient::promp::test
