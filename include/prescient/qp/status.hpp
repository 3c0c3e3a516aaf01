#pragma once
// Status and settings of the dense active-set QP solver (see active_set_qp.hpp).
#include <cstdint>

namespace prescient::qp {

/// Outcome of every ActiveSetQp::solve call. The solver never throws.
enum class Status : std::uint8_t {
  kOptimal,           ///< KKT point found within the tolerances.
  kInfeasible,        ///< the constraints admit no point (dual ray found).
  kIterationLimit,    ///< Settings::max_iterations reached; x is the last dual-feasible iterate.
  kNumericalFailure,  ///< a factor lost positive definiteness or produced a non-finite value.
  kInvalidInput,      ///< NaN/Inf in H, g, A, b; NaN bound; l > u; H not positive definite.
};

/// A short lower-case name for a status ("optimal", "infeasible", ...).
const char* toString(Status status) noexcept;

/// Which side of a constraint is in the active set.
enum class ActiveSide : std::uint8_t {
  kInactive = 0,
  kLower,     ///< a x = l, multiplier <= 0
  kUpper,     ///< a x = u, multiplier >= 0
  kEquality,  ///< an equality row or an l = u row, multiplier of either sign
};

/// Tunables of the solver. Plain data; the defaults suit well-scaled problems (|data| ~ 1).
struct Settings {
  /// Add/remove steps allowed per solve (each step costs O(n^2)); the cycling guard.
  int max_iterations = 1000;
  /// A constraint counts as violated when it is off by more than this times (1 + |bound|).
  double primal_tolerance = 1e-10;
  /// A multiplier counts as having the wrong sign when it is beyond -dual_tolerance.
  double dual_tolerance = 1e-12;
  /// A new active row is linearly dependent when its pivot in the Gram factor is below
  /// this times its squared norm (in the H^-1 metric).
  double pivot_tolerance = 1e-11;
  /// Bounds at or beyond +-infinity are absent.
  double infinity = 1e20;
  /// Start from the active set of the previous solve of this solver object.
  bool warm_start = true;
  /// One step of iterative refinement of the multipliers at the optimum.
  bool refine = true;
};

}  // namespace prescient::qp
