#pragma once
// Test-side oracles for the QP solver: random feasible problems, an independent KKT check from
// the data alone, a dense KKT solve on a given active set and a brute-force active-set
// enumeration. Nothing here calls the solver under test.
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "prescient/qp/active_set_qp.hpp"

namespace prescient::qp::test {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A problem in plain dynamic form: constraint c has row(c), lo(c), hi(c); c < neq are equalities.
struct DenseQp {
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  Eigen::MatrixXd rows;  // all constraints: equalities, bounds (unit rows), general rows
  Eigen::VectorXd lo, hi;
  int n = 0, neq = 0, nineq = 0;
};

template <class Qp>
DenseQp toDense(const typename Qp::Problem& p) {
  DenseQp d;
  d.n = static_cast<int>(p.H.rows());
  d.neq = static_cast<int>(p.Aeq.rows());
  d.nineq = static_cast<int>(p.A.rows());
  const int nc = d.neq + d.n + d.nineq;
  d.H = p.H;
  d.g = p.g;
  d.rows = Eigen::MatrixXd::Zero(nc, d.n);
  d.lo.resize(nc);
  d.hi.resize(nc);
  const Eigen::MatrixXd Aeq = p.Aeq;  // dynamic copies: zero-row fixed matrices have no rows
  const Eigen::MatrixXd A = p.A;
  for (int i = 0; i < d.neq; ++i) {
    d.rows.row(i) = Aeq.row(i);
    d.lo(i) = d.hi(i) = p.beq(i);
  }
  for (int j = 0; j < d.n; ++j) {
    d.rows(d.neq + j, j) = 1.0;
    d.lo(d.neq + j) = p.lb(j) <= -1e20 ? -kInf : p.lb(j);
    d.hi(d.neq + j) = p.ub(j) >= 1e20 ? kInf : p.ub(j);
  }
  for (int j = 0; j < d.nineq; ++j) {
    d.rows.row(d.neq + d.n + j) = A.row(j);
    d.lo(d.neq + d.n + j) = p.lA(j) <= -1e20 ? -kInf : p.lA(j);
    d.hi(d.neq + d.n + j) = p.uA(j) >= 1e20 ? kInf : p.uA(j);
  }
  return d;
}

/// All multipliers of a solution in constraint order.
template <class Qp>
Eigen::VectorXd allMultipliers(const typename Qp::Solution& s) {
  const int neq = static_cast<int>(s.y_eq.size());
  const int n = static_cast<int>(s.z_bound.size());
  const int nineq = static_cast<int>(s.z_general.size());
  Eigen::VectorXd z(neq + n + nineq);
  z << s.y_eq, s.z_bound, s.z_general;
  return z;
}

struct KktResiduals {
  double stationarity = 0.0;    // |H x + g + R^T z|_inf
  double primal = 0.0;          // worst constraint violation
  double complementarity = 0.0; // worst |z_c| * distance of a x to the side z_c points at
  double dual_sign = 0.0;       // worst multiplier on a side that does not exist / wrong sign
};

/// KKT residuals computed from the data alone (no use of the solver's active set).
inline KktResiduals kktResiduals(const DenseQp& d, const Eigen::VectorXd& x, const Eigen::VectorXd& z) {
  KktResiduals r;
  r.stationarity = (d.H * x + d.g + d.rows.transpose() * z).cwiseAbs().maxCoeff();
  const Eigen::VectorXd val = d.rows * x;
  for (int c = 0; c < d.rows.rows(); ++c) {
    r.primal = std::max({r.primal, val(c) - d.hi(c), d.lo(c) - val(c)});
    if (c < d.neq) continue;
    if (z(c) > 0.0) {
      if (!std::isfinite(d.hi(c))) r.dual_sign = std::max(r.dual_sign, z(c));
      else r.complementarity = std::max(r.complementarity, z(c) * std::fabs(d.hi(c) - val(c)));
    } else if (z(c) < 0.0) {
      if (!std::isfinite(d.lo(c))) r.dual_sign = std::max(r.dual_sign, -z(c));
      else r.complementarity = std::max(r.complementarity, -z(c) * std::fabs(val(c) - d.lo(c)));
    }
  }
  return r;
}

inline double objective(const DenseQp& d, const Eigen::VectorXd& x) { return 0.5 * x.dot(d.H * x) + d.g.dot(x); }

/// Dense KKT solve [H R_S^T; R_S 0] [x; z] = [-g; b_S] on active set S (constraint, value).
/// Returns false when the KKT matrix is singular.
inline bool denseKktSolve(const DenseQp& d, const std::vector<std::pair<int, double>>& active, Eigen::VectorXd& x,
                          Eigen::VectorXd* z_active = nullptr) {
  const int n = d.n;
  const int q = static_cast<int>(active.size());
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + q, n + q);
  Eigen::VectorXd rhs(n + q);
  K.topLeftCorner(n, n) = d.H;
  rhs.head(n) = -d.g;
  for (int k = 0; k < q; ++k) {
    K.block(n + k, 0, 1, n) = d.rows.row(active[k].first);
    K.block(0, n + k, n, 1) = d.rows.row(active[k].first).transpose();
    rhs(n + k) = active[k].second;
  }
  Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
  lu.setThreshold(1e-11);
  if (lu.rank() < n + q) return false;
  const Eigen::VectorXd sol = lu.solve(rhs);
  x = sol.head(n);
  if (z_active) *z_active = sol.tail(q);
  return true;
}

/// Minimum objective over all primal-feasible equality-constrained solutions of independent
/// active sets (each inequality inactive / at lower / at upper). For a strictly convex QP this
/// is the optimum. Exponential: small sizes only. Returns +inf when nothing is feasible.
inline double bruteForceOptimum(const DenseQp& d, Eigen::VectorXd* best_x = nullptr) {
  const int nc = static_cast<int>(d.rows.rows());
  std::vector<int> state(nc, 0);
  double best = kInf;
  for (;;) {
    std::vector<std::pair<int, double>> active;
    bool ok = true;
    for (int c = 0; c < nc && ok; ++c) {
      if (c < d.neq) {
        active.emplace_back(c, d.lo(c));
      } else if (state[c] == 1) {
        if (!std::isfinite(d.lo(c))) ok = false;
        else active.emplace_back(c, d.lo(c));
      } else if (state[c] == 2) {
        if (!std::isfinite(d.hi(c)) || d.hi(c) == d.lo(c)) ok = false;
        else active.emplace_back(c, d.hi(c));
      }
    }
    if (ok && static_cast<int>(active.size()) <= d.n) {
      Eigen::VectorXd x;
      if (denseKktSolve(d, active, x)) {
        const Eigen::VectorXd val = d.rows * x;
        bool feasible = true;
        for (int c = 0; c < nc; ++c) {
          const double tol = 1e-9 * (1.0 + std::fabs(val(c)));
          if (val(c) > d.hi(c) + tol || val(c) < d.lo(c) - tol) feasible = false;
        }
        if (feasible) {
          const double f = objective(d, x);
          if (f < best) {
            best = f;
            if (best_x) *best_x = x;
          }
        }
      }
    }
    int c = d.neq;
    while (c < nc && state[c] == 2) state[c++] = 0;
    if (c == nc) break;
    ++state[c];
  }
  return best;
}

/// A random feasible strictly convex QP: a random point x0 satisfies every constraint, the
/// gradient pushes the optimum onto the boundary. `inf_fraction` of the sides are absent.
template <class Qp>
void randomFeasibleQp(std::mt19937_64& rng, typename Qp::Problem& p, double inf_fraction = 0.15,
                      double gradient_scale = 4.0) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int n = static_cast<int>(p.H.rows());
  const int neq = static_cast<int>(p.Aeq.rows());
  const int nineq = static_cast<int>(p.A.rows());
  Eigen::MatrixXd B(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) B(i, j) = gauss(rng) / std::sqrt(static_cast<double>(n));
  const Eigen::MatrixXd H = B.transpose() * B + 0.05 * Eigen::MatrixXd::Identity(n, n);
  p.H = H;
  Eigen::VectorXd x0(n);
  for (int i = 0; i < n; ++i) x0(i) = 2.0 * unit(rng) - 1.0;
  // The unconstrained minimiser is x0 plus a random offset of size ~gradient_scale.
  Eigen::VectorXd x_unconstrained = x0;
  for (int i = 0; i < n; ++i) x_unconstrained(i) += gradient_scale * gauss(rng);
  p.g = -H * x_unconstrained;
  Eigen::MatrixXd Aeq(neq, n);
  Eigen::VectorXd beq(neq);
  for (int i = 0; i < neq; ++i) {
    for (int j = 0; j < n; ++j) Aeq(i, j) = gauss(rng);
    beq(i) = Aeq.row(i).dot(x0);
  }
  p.Aeq = Aeq;
  p.beq = beq;
  for (int j = 0; j < n; ++j) {
    p.lb(j) = unit(rng) < inf_fraction ? -kInf : x0(j) - (0.05 + unit(rng));
    p.ub(j) = unit(rng) < inf_fraction ? kInf : x0(j) + (0.05 + unit(rng));
  }
  Eigen::MatrixXd A(nineq, n);
  Eigen::VectorXd lA(nineq), uA(nineq);
  for (int i = 0; i < nineq; ++i) {
    for (int j = 0; j < n; ++j) A(i, j) = gauss(rng);
    const double ax = A.row(i).dot(x0);
    lA(i) = unit(rng) < inf_fraction ? -kInf : ax - (0.05 + 2.0 * unit(rng));
    uA(i) = unit(rng) < inf_fraction ? kInf : ax + (0.05 + 2.0 * unit(rng));
  }
  p.A = A;
  p.lA = lA;
  p.uA = uA;
}

/// The solver's reported active set as (constraint, value at its side).
template <class Qp>
std::vector<std::pair<int, double>> reportedActiveSet(const DenseQp& d, const typename Qp::Solution& s) {
  std::vector<std::pair<int, double>> active;
  for (int k = 0; k < s.active_count; ++k) {
    const int c = s.active_set(k);
    const ActiveSide side = s.side(c);
    active.emplace_back(c, side == ActiveSide::kUpper ? d.hi(c) : d.lo(c));
  }
  return active;
}

}  // namespace prescient::qp::test
