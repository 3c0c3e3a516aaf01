#pragma once
// Host side: solves a dense QP read from a QPS file with the runtime's active-set solver,
// instantiated on Eigen::Dynamic sizes (host only; the runtime path is fixed-size). A positive
// semidefinite Q is handled by proximal-point outer iterations
//   x_{k+1} = argmin  c^T x + 1/2 x^T Q x + rho/2 |x - x_k|^2   s.t. the constraints,
// each a strictly convex QP (H = Q + rho I, g = c - rho x_k) re-solved with the factors of
// the previous one (ActiveSetQp::resolve); the iteration stops when x stops moving.
#include <Eigen/Core>

#include "prescient/qp/active_set_qp.hpp"
#include "qps_reader.hpp"

namespace prescient::qp::host {

struct HostSettings {
  /// Proximal weight relative to max(1, max |Q_ii|); 0 lets the driver choose.
  double rho = 0.0;
  /// Outer (proximal) iterations allowed.
  int max_outer = 20000;
  /// Active-set steps allowed per inner solve.
  int max_inner = 100000;
  /// Stop when |x_{k+1} - x_k|_inf <= step_tolerance (1 + |x|_inf).
  double step_tolerance = 1e-11;
  /// ... or when the original problem's stationarity residual rho |x_{k+1} - x_k|_inf is at
  /// most this times max(1, |c|_inf).
  double stationarity_tolerance = 1e-9;
};

struct HostResult {
  Status status = Status::kInvalidInput;
  double objective = 0.0;      // including the constant c0
  long iterations = 0;         // active-set steps, summed over the outer iterations
  int outer = 0;               // inner solves (1 when Q is positive definite)
  double rho = 0.0;            // the absolute proximal weight used (0: none)
  int retries = 0;             // outer steps re-solved from scratch after a numerical failure
  double primal_residual = 0.0;
  double stationarity = 0.0;   // |Q x + c + A^T z|_inf for the original problem
  Eigen::VectorXd x;
};

/// Solves the problem; never throws for numerical reasons (the status says what happened).
HostResult solveQps(const QpsProblem& problem, const HostSettings& settings = {});

}  // namespace prescient::qp::host
