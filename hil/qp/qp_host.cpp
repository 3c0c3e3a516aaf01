#include "qp_host.hpp"

#include <algorithm>
#include <cmath>

namespace prescient::qp::host {

HostResult solveQps(const QpsProblem& q, const HostSettings& hs) {
  using Dyn = ActiveSetQp<Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>;
  const int n = q.n();
  const int neq = static_cast<int>(q.Aeq.rows());
  const int nineq = static_cast<int>(q.A.rows());
  Dyn solver;
  solver.init(n, neq, nineq);
  solver.settings().max_iterations = hs.max_inner;
  Dyn::Problem p;
  p.resize(n, neq, nineq);
  p.H = q.Q;
  p.g = q.c;
  p.Aeq = q.Aeq;
  p.beq = q.beq;
  p.lb = q.lb;
  p.ub = q.ub;
  p.A = q.A;
  p.lA = q.lA;
  p.uA = q.uA;
  Dyn::Solution s;
  s.resize(n, neq, nineq);

  HostResult r;
  Status st = solver.solve(p, s);  // Q positive definite: one solve
  r.outer = 1;
  r.iterations = s.iterations;
  if (st == Status::kInvalidInput) {
    // Q only positive semidefinite: proximal-point outer iterations.
    double scale = 1.0;
    for (int j = 0; j < n; ++j) scale = std::max(scale, std::fabs(q.Q(j, j)));
    r.rho = (hs.rho > 0.0 ? hs.rho : 1e-6) * scale;
    p.H = q.Q;
    p.H.diagonal().array() += r.rho;
    Eigen::VectorXd xk = Eigen::VectorXd::Zero(n).cwiseMax(q.lb).cwiseMin(q.ub);
    r.iterations = 0;
    bool converged = false;
    const double c_scale = std::max(1.0, q.c.lpNorm<Eigen::Infinity>());
    for (int outer = 1; outer <= hs.max_outer; ++outer) {
      p.g = q.c - r.rho * xk;
      st = (outer == 1) ? solver.solve(p, s) : solver.resolve(p, s);
      r.iterations += s.iterations;
      if (outer > 1 && st != Status::kOptimal) {
        // Only g moved since the last (feasible) subproblem, so a failure here is numerical:
        // refactor from scratch, then also without the warm-start set.
        ++r.retries;
        st = solver.solve(p, s);
        r.iterations += s.iterations;
        if (st != Status::kOptimal) {
          solver.resetWarmStart();
          st = solver.solve(p, s);
          r.iterations += s.iterations;
        }
      }
      r.outer = outer;
      if (st != Status::kOptimal) break;
      const double dx = (s.x - xk).lpNorm<Eigen::Infinity>();
      xk = s.x;
      // Q x + c + A^T z = -rho (x_{k+1} - x_k): the step measures the original KKT residual.
      if (dx <= hs.step_tolerance * (1.0 + xk.lpNorm<Eigen::Infinity>()) ||
          r.rho * dx <= hs.stationarity_tolerance * c_scale) {
        converged = true;
        break;
      }
    }
    if (st == Status::kOptimal && !converged) st = Status::kIterationLimit;
  }
  r.status = st;
  r.x = s.x;
  if (st == Status::kInvalidInput) return r;
  r.objective = q.c0 + q.c.dot(r.x) + 0.5 * r.x.dot(q.Q * r.x);
  r.primal_residual = s.primal_residual;
  Eigen::VectorXd grad = q.Q * r.x + q.c + s.z_bound;
  if (neq > 0) grad += q.Aeq.transpose() * s.y_eq;
  if (nineq > 0) grad += q.A.transpose() * s.z_general;
  r.stationarity = grad.lpNorm<Eigen::Infinity>();
  return r;
}

}  // namespace prescient::qp::host
