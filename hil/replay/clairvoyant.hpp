#pragma once
// The clairvoyant smooth floor (issue 10 part 5): the lowest scored error any
// command can reach that is the delayed reference until the onset is detected
// and from then on knows the operator's whole future, subject to a relaxation
// of part 1's smoothness bounds. Per axis of a hand, on the 10 ms tick grid:
//
//   min_x  sum_i (w0_i x_{j0_i} + w1_i x_{j1_i} - b_i)^2          (the scored samples, as rmsSeen)
//   s.t.   x_j = fixed_j                               j < first  (the delayed command before detection)
//          |x_j - x_{j-1}| <= max_step                 j >= first (part 1: 5 mm per tick, of the 3-D step)
//          |x_{k+h} - 2 x_k + x_{k-h}| <= max_second_difference     (part 1's accel over h ticks, x (h dt)^2)
//                                                      accel_from <= k, k + h in [first, last]
//
// Each bound holds for every axis of a 3-D series that meets it as a vector
// norm, so the feasible set contains every command that meets part 1, and the
// optimum is a true lower bound on its error. A convex QP with a banded
// structure, solved by ADMM (OSQP's iteration) on an Eigen sparse LDL^T of the
// banded matrix P + sigma I + rho A^T A, then polished by a primal-dual
// active-set iteration on the KKT system of the active rows; `lower_bound` is
// the Lagrange dual function at the final multipliers (weak duality: a bound
// whatever the convergence). Host code (may throw).
#include <vector>

namespace prescient::hil {

struct ClairvoyantAxis {
  struct Sample {
    int j0 = 0, j1 = 0;
    double w0 = 1, w1 = 0, b = 0;
  };
  std::vector<double> fixed;    // x_0 .. x_{first-1}
  std::vector<Sample> samples;  // indices in [0, last] (j1 unused where w1 == 0)
  int last = 0;                 // last tick optimised (inclusive), >= first
  double max_step = 0.005;
  int h = 5;
  double max_second_difference = 0;
  int accel_from = 0;  // smallest centre k of an acceleration row
  int first() const { return static_cast<int>(fixed.size()); }
};

struct ClairvoyantSettings {
  int max_iterations = 20000;  // ADMM
  double eps = 1e-6;           // ADMM stop: residuals relative to the data's scale (the polish makes it exact)
  bool polish = true;
  int polish_iterations = 60;
};

struct ClairvoyantResult {
  std::vector<double> x;         // x_0 .. x_last (fixed part included)
  std::vector<double> y;         // the rows' multipliers (step rows first, then acceleration rows)
  double cost = 0;               // the objective at x (sum of squares)
  double lower_bound = 0;        // the dual function at y: <= the optimum
  double primal_residual = 0;    // largest constraint violation at x
  double dual_residual = 0;      // |P x + q + A^T y|_inf (stationarity)
  int iterations = 0;            // ADMM iterations
  int polish_iterations = 0;
  bool polished = false;         // the active-set polish converged (x, y satisfy the KKT conditions)
  int rows = 0, active_rows = 0;
};

ClairvoyantResult solveClairvoyant(const ClairvoyantAxis& p, const ClairvoyantSettings& s = {});

}  // namespace prescient::hil
