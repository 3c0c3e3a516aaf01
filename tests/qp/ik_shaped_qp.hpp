#pragma once
// An IK-shaped QP whose data drift every tick, as in a real IK loop (no robot involved):
//   H = J^T J + 1e-2 I  (J: 24 x n task Jacobian), g = -J^T e (task error),
//   13 equality rows (contacts), n velocity bounds, 40 one- or two-sided general rows
//   (collision dampers, support polygon). Each tick every Jacobian entry, the task error and
//   the bounds move by ~1 % of their scale (a mean-reverting random walk, so the problem stays
//   stationary), which keeps the active set changing slowly, as between IK ticks.
#include <Eigen/Core>

#include <cmath>
#include <random>

#include "prescient/qp/active_set_qp.hpp"

namespace prescient::qp::test {

template <int N>
class DriftingIkQp {
 public:
  static constexpr int kTaskRows = 24;
  static constexpr int kEq = 13;
  static constexpr int kIneq = 40;
  using Qp = ActiveSetQp<N, kEq, kIneq>;

  explicit DriftingIkQp(std::uint64_t seed, double task_error = 0.5) : rng_(seed) {
    fill(j0_);
    fill(aeq0_);
    fill(a0_);
    for (int i = 0; i < kTaskRows; ++i) e0_(i) = task_error * gauss_(rng_);
    for (int i = 0; i < kEq; ++i) beq0_(i) = 0.05 * gauss_(rng_);
    for (int i = 0; i < N; ++i) {
      lb0_(i) = -(0.1 + 0.2 * unit_(rng_));
      ub0_(i) = 0.1 + 0.2 * unit_(rng_);
    }
    for (int i = 0; i < kIneq; ++i) {
      ua0_(i) = 0.1 + 0.3 * unit_(rng_);
      // A quarter of the rows are two-sided, the rest one-sided (upper only).
      la0_(i) = (i % 4 == 0) ? -(0.1 + 0.3 * unit_(rng_)) : -std::numeric_limits<double>::infinity();
    }
    j_ = j0_;
    aeq_ = aeq0_;
    a_ = a0_;
    e_ = e0_;
    beq_ = beq0_;
    lb_ = lb0_;
    ub_ = ub0_;
    la_ = la0_;
    ua_ = ua0_;
  }

  /// Moves every datum by ~1 % of its scale and writes the new problem.
  void tick(typename Qp::Problem& p) {
    drift(j_, j0_, 1.0 / std::sqrt(static_cast<double>(N)));
    drift(aeq_, aeq0_, 1.0 / std::sqrt(static_cast<double>(N)));
    drift(a_, a0_, 1.0 / std::sqrt(static_cast<double>(N)));
    drift(e_, e0_, 0.35);
    drift(beq_, beq0_, 0.05);
    drift(lb_, lb0_, 0.2);
    drift(ub_, ub0_, 0.2);
    drift(ua_, ua0_, 0.25);
    for (int i = 0; i < kIneq; ++i) {
      if (std::isfinite(la0_(i))) la_(i) += 0.0025 * gauss_(rng_) - 0.02 * (la_(i) - la0_(i));
    }
    write(p);
  }

  void write(typename Qp::Problem& p) const {
    p.H.noalias() = j_.transpose() * j_;
    p.H.diagonal().array() += 1e-2;
    p.g.noalias() = -j_.transpose() * e_;
    p.Aeq = aeq_;
    p.beq = beq_;
    p.lb = lb_.cwiseMin(-1e-3);
    p.ub = ub_.cwiseMax(1e-3);
    p.A = a_;
    p.uA = ua_.cwiseMax(1e-3);
    p.lA = la_.cwiseMin(-1e-3);
  }

 private:
  template <class M>
  void fill(M& m) {
    for (int i = 0; i < m.rows(); ++i)
      for (int j = 0; j < m.cols(); ++j) m(i, j) = gauss_(rng_) / std::sqrt(static_cast<double>(N));
  }
  // x <- x + 1% scale * noise - 2% (x - x0): ~1 % per tick, stationary spread ~5 %.
  template <class M>
  void drift(M& m, const M& m0, double scale) {
    for (int i = 0; i < m.rows(); ++i)
      for (int j = 0; j < m.cols(); ++j) m(i, j) += 0.01 * scale * gauss_(rng_) - 0.02 * (m(i, j) - m0(i, j));
  }

  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  std::uniform_real_distribution<double> unit_{0.0, 1.0};
  Eigen::Matrix<double, kTaskRows, N> j0_, j_;
  Eigen::Matrix<double, kEq, N> aeq0_, aeq_;
  Eigen::Matrix<double, kIneq, N> a0_, a_;
  Eigen::Matrix<double, kTaskRows, 1> e0_, e_;
  Eigen::Matrix<double, kEq, 1> beq0_, beq_;
  Eigen::Matrix<double, N, 1> lb0_, lb_, ub0_, ub_;
  Eigen::Matrix<double, kIneq, 1> la0_, la_, ua0_, ua_;
};

}  // namespace prescient::qp::test
