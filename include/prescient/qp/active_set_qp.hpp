#pragma once
// Dense dual active-set QP solver with compile-time sizes and one fixed workspace.
//
//   min  1/2 x^T H x + g^T x
//   s.t. Aeq x = beq,   lb <= x <= ub,   lA <= A x <= uA,        H positive definite.
//
// Method (Goldfarb & Idnani 1983; Arnstrom, Bemporad & Axehill 2022, "DAQP"): a primal
// active-set method applied to the dual problem. With H = L L^T (Cholesky) and, for every row
// a_i of the working set W, m_i = L^-1 a_i, the dual of the equality-constrained QP on W is
//
//   (M_W M_W^T) lambda_W = -(b_W + M_W v),  v = L^-1 g                          (D1)
//   x(lambda) = -L^-T (v + M_W^T lambda_W)                                      (D2)
//
// The Gram matrix G_W = M_W M_W^T = A_W H^-1 A_W^T is kept as a unit-lower LDL^T factor that is
// updated when a row enters (one forward solve, O(q n + q^2)) or leaves (a rank-one update of
// the trailing block, O(q^2)). Every iterate is dual feasible (multipliers of the right sign);
// the iteration either steps towards the solution of (D1) and drops the first multiplier that
// would change sign, or, once (D1) is dual feasible, adds the most violated constraint. A row
// that is linearly dependent on W is handled by a step along the dual null direction
// (lambda_W -= t y, lambda_i += t, with G_W y = M_W m_i) until an active multiplier reaches zero;
// if none does, the problem is infeasible (the direction is a Farkas ray) unless the row is a
// consistent combination of W (then it is redundant and set aside).
//
// Degeneracy: equality rows and l = u rows are sign-free members of W that are never dropped;
// duplicate, mirrored and redundant rows enter W only while independent (pivot test); the
// dual objective
//   phi(lambda) = -1/2 |v + M_W^T lambda_W|^2 - b_W^T lambda_W                       (D3)
// never decreases, and when it stalls over three violation scans (degenerate or rounding-level
// cycling) the violation tolerance is relaxed tenfold (at most four times, reported in
// Solution::tolerance_relaxations); Settings::max_iterations bounds everything else.
//
// Warm start: the inequality part of the final working set is kept and, on the next solve,
// re-factored in one batch (one multi-column forward solve, one Gram product) before the
// iteration starts from lambda = 0; a drifting problem typically needs 1-3 steps. resolve()
// additionally keeps the factors when H and the constraint matrices did not change.
//
// Variable ordering (structure of the IK's QP: H = eps I + sum w J^T J + diagonal posture
// weights leaves the legs decoupled, the base is in every equality row): the solver factors
// P H P^T = L L^T with a symmetric permutation P chosen from the exact zero pattern of every
// solve's data: variables whose H row has no off-diagonal entry first, the others by the number
// of equality rows they appear in (fewest first). L then has columns that are zero below the
// diagonal (skipped by the triangular solves) and L^-1 a is short for rows that touch only
// decoupled and late variables (the feet contacts: legs and base), so the equality part of W
// costs a fraction of a dense row. Only the internal factors are permuted; x, the
// multipliers and the constraint numbering are those of the caller.
//
// Constraints are numbered: [0, neq) equality rows, [neq, neq + n) variable bounds,
// [neq + n, neq + n + nineq) general rows. Multipliers follow the convention
//   H x + g + Aeq^T y_eq + z_bound + A^T z_general = 0,
// with z >= 0 on an active upper side, z <= 0 on an active lower side, z = 0 when inactive.
//
// Sizes: all three template arguments are compile-time sizes (the runtime path), or all three
// are Eigen::Dynamic (host tools only: call init(n, neq, nineq) first, which allocates once).
// solve() itself never allocates in either case.
#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <limits>

#include "prescient/qp/status.hpp"

namespace prescient::qp {

namespace detail {
constexpr int addSizes(int a, int b) noexcept {
  return (a == Eigen::Dynamic || b == Eigen::Dynamic) ? Eigen::Dynamic : a + b;
}
}  // namespace detail

template <int N, int NEq, int NIneq>
class ActiveSetQp {
 public:
  static constexpr bool kDynamic = (N == Eigen::Dynamic);
  static_assert(kDynamic == (NEq == Eigen::Dynamic) && kDynamic == (NIneq == Eigen::Dynamic),
                "either all sizes are compile-time or all are Eigen::Dynamic");
  static_assert(kDynamic || (N > 0 && NEq >= 0 && NIneq >= 0), "sizes must be non-negative, n > 0");
  /// Number of constraints (equality rows + bounds + general rows).
  static constexpr int kConstraints = detail::addSizes(NEq, detail::addSizes(N, NIneq));

  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;
  using EqMatrix = Eigen::Matrix<double, NEq, N>;
  using EqVector = Eigen::Matrix<double, NEq, 1>;
  using IneqMatrix = Eigen::Matrix<double, NIneq, N>;
  using IneqVector = Eigen::Matrix<double, NIneq, 1>;
  using IndexVector = Eigen::Matrix<int, N, 1>;
  using ConstraintIntVector = Eigen::Matrix<int, kConstraints, 1>;

  /// The QP data. Only the lower triangle of H is read. Bounds at or beyond
  /// +-Settings::infinity (including +-inf) are absent.
  struct Problem {
    Matrix H;
    Vector g;
    EqMatrix Aeq;
    EqVector beq;
    Vector lb, ub;
    IneqMatrix A;
    IneqVector lA, uA;
    /// Sizes every member (host path: allocates for Eigen::Dynamic sizes, so once,
    /// before solving, like init()); for fixed sizes the arguments must match and nothing allocates.
    void resize(int n, int neq, int nineq) {
      H.resize(n, n);
      g.resize(n);
      Aeq.resize(neq, n);
      beq.resize(neq);
      lb.resize(n);
      ub.resize(n);
      A.resize(nineq, n);
      lA.resize(nineq);
      uA.resize(nineq);
    }
  };

  /// The result of a solve. On kIterationLimit x is the last (dual-feasible) iterate; on
  /// kInfeasible it is the iterate at which the Farkas ray was found.
  struct Solution {
    Vector x;
    EqVector y_eq;
    Vector z_bound;
    IneqVector z_general;
    double objective = 0.0;
    /// Largest constraint violation at x.
    double primal_residual = 0.0;
    int iterations = 0;
    /// Times the cycling guard relaxed the violation tolerance tenfold (0 normally).
    int tolerance_relaxations = 0;
    /// Active constraints: active_set(0..active_count-1) are constraint numbers (see header).
    int active_count = 0;
    IndexVector active_set;
    /// Side per constraint number, as ActiveSide cast to int.
    ConstraintIntVector sides;
    ActiveSide side(int constraint) const noexcept { return static_cast<ActiveSide>(sides(constraint)); }
    void resize(int n, int neq, int nineq) {
      x.resize(n);
      y_eq.resize(neq);
      z_bound.resize(n);
      z_general.resize(nineq);
      active_set.resize(n);
      sides.resize(neq + n + nineq);
    }
  };

  ActiveSetQp() noexcept {
    if constexpr (!kDynamic) allocate(N, NEq, NIneq);
  }

  /// Host path only (Eigen::Dynamic sizes): allocates the workspace once.
  void init(int n, int neq, int nineq) { allocate(n, neq, nineq); }

  Settings& settings() noexcept { return settings_; }
  const Settings& settings() const noexcept { return settings_; }

  /// Forget the previous active set (the next solve starts cold).
  void resetWarmStart() noexcept { previous_count_ = 0; }

  int variables() const noexcept { return n_; }
  int equalities() const noexcept { return neq_; }
  int generalRows() const noexcept { return nineq_; }

  /// Solves the problem; bounded work (Settings::max_iterations steps), no allocation.
  [[nodiscard]] Status solve(const Problem& p, Solution& s) noexcept {
    if (!sized(s)) return Status::kInvalidInput;
    s.iterations = 0;
    s.active_count = 0;
    s.sides.setZero();
    factor_valid_ = false;
    Status status = validateAndPrepare(p);
    if (status != Status::kOptimal) {
      clearSolution(s);
      previous_count_ = 0;
      factor_valid_ = false;
      return status;
    }
    status = run(p, s);
    finish(p, s, status);
    return status;
  }

  /// As solve(), for a problem whose H, Aeq and A are those of the previous solve of this
  /// object (only g, beq and the bounds changed, e.g. proximal-point or MPC-style updates):
  /// the Cholesky factor, the rows L^-1 a_i and the Gram factor of the working set are reused,
  /// so a call costs O(n^2) plus the iterations. Falls back to solve() when there is nothing to
  /// reuse or a working-set row lost its side.
  [[nodiscard]] Status resolve(const Problem& p, Solution& s) noexcept {
    if (!sized(s)) return Status::kInvalidInput;
    if (!factor_valid_ || p.g.size() != n_ || !p.g.allFinite() || !p.beq.allFinite() || p.beq.size() != neq_ ||
        p.lb.size() != n_ || p.ub.size() != n_ || p.lA.size() != nineq_ || p.uA.size() != nineq_) {
      return solve(p, s);
    }
    if (prepareBounds(p) != Status::kOptimal) return solve(p, s);
    for (int k = 0; k < q_; ++k) {
      const int c = act_c_(k);
      const int sg = act_sigma_(k);
      if ((equality_type_(c) != 0) != (sg == 0)) return solve(p, s);
      const double b = sg < 0 ? lo_(c) : hi_(c);
      if (!std::isfinite(b)) return solve(p, s);
    }
    s.iterations = 0;
    s.active_count = 0;
    s.sides.setZero();
    for (int i = 0; i < n_; ++i) v_(i) = p.g(perm_(i));
    forwardSolve(0, v_);
    redundant_count_ = 0;
    const int nc = neq_ + n_ + nineq_;
    for (int c = 0; c < nc; ++c) side_(c) = kSideInactive;
    for (int k = 0; k < q_; ++k) {
      const int c = act_c_(k);
      const int sg = act_sigma_(k);
      act_b_(k) = sg < 0 ? lo_(c) : hi_(c);
      act_mv_(k) = m_.col(act_slot_(k)).dot(v_);
      lam_(k) = 0.0;
      side_(c) = sg > 0 ? kSideUpper : (sg < 0 ? kSideLower : kSideEquality);
    }
    const Status status = iterate(p, s);
    finish(p, s, status);
    return status;
  }

 private:
  static constexpr int kSlots = detail::addSizes(N, 1);
  using SlotMatrix = Eigen::Matrix<double, N, kSlots>;
  using SlotIndexVector = Eigen::Matrix<int, kSlots, 1>;
  using ConstraintVector = Eigen::Matrix<double, kConstraints, 1>;

  // kSideRedundant: outside W, linearly dependent on W and consistent with it (skipped by the
  // violation scan until the final check).
  enum : int { kSideInactive = 0, kSideLower = 1, kSideUpper = 2, kSideEquality = 3, kSideRedundant = 4 };

  // A Dynamic-size Solution must have been resized to this solver's sizes.
  bool sized(const Solution& s) const noexcept {
    return s.x.size() == n_ && s.y_eq.size() == neq_ && s.z_bound.size() == n_ && s.z_general.size() == nineq_ &&
           s.active_set.size() == n_ && s.sides.size() == neq_ + n_ + nineq_;
  }

  void allocate(int n, int neq, int nineq) {
    n_ = n;
    neq_ = neq;
    nineq_ = nineq;
    const int nc = neq + n + nineq;
    llt_matrix_.resize(n, n);
    v_.resize(n);
    x_.resize(n);
    xi_.resize(n);
    perm_.resize(n);
    key_.resize(n);
    zero_below_.resize(n);
    w_.resize(n);
    ax_.resize(nineq);
    lo_.resize(nc);
    hi_.resize(nc);
    equality_type_.resize(nc);
    side_.resize(nc);
    m_.resize(n, n + 1);
    free_slots_.resize(n + 1);
    ldl_l_.resize(n, n);
    gram_.resize(n, n);
    staged_c_.resize(n);
    staged_side_.resize(n);
    staged_mv_.resize(n);
    ldl_d_.resize(n);
    act_c_.resize(n);
    act_slot_.resize(n);
    act_sigma_.resize(n);
    act_b_.resize(n);
    act_mv_.resize(n);
    lam_.resize(n);
    lam_star_.resize(n);
    work_.resize(n);
    y_.resize(n);
    previous_c_.resize(n);
    previous_side_.resize(n);
    previous_count_ = 0;
  }

  // ---- data access -------------------------------------------------------------------------
  // (Zero-row fixed-size matrices have no rows to address; these guards keep them compiling.)
  static constexpr bool kHasEq = NEq != 0;
  static constexpr bool kHasIneq = NIneq != 0;
  double eqRowNorm(const Problem& p, int c) const noexcept {
    if constexpr (kHasEq) return p.Aeq.row(c).norm();
    return 1.0;
  }
  double generalRowNorm(const Problem& p, int j) const noexcept {
    if constexpr (kHasIneq) return p.A.row(j).norm();
    return 1.0;
  }
  bool isBound(int c) const noexcept { return c >= neq_ && c < neq_ + n_; }
  bool isGeneral(int c) const noexcept { return c >= neq_ + n_; }

  // a_c^T x, with the general rows read from the cached A x when `use_cache`.
  double rowValue(const Problem& p, int c, const Vector& x, bool use_cache) const noexcept {
    if (c < neq_) {
      if constexpr (kHasEq) return p.Aeq.row(c).dot(x);
    }
    if (c < neq_ + n_) return x(c - neq_);
    const int j = c - neq_ - n_;
    if constexpr (kHasIneq) return use_cache ? ax_(j) : p.A.row(j).dot(x);
    return 0.0;
  }

  // All entries finite: the sum of x * 0 is 0 unless some x is inf or NaN (a branch-free,
  // vectorisable loop; Eigen's allFinite() exits early and costs ~4x more here).
  template <class M>
  static bool finite(const M& m) noexcept {
    const double* d = m.data();
    const Eigen::Index size = m.size();
    double acc = 0.0;
    for (Eigen::Index i = 0; i < size; ++i) acc += d[i] * 0.0;
    return acc == 0.0;
  }

  Status validateAndPrepare(const Problem& p) noexcept {
    if (p.H.rows() != n_ || p.H.cols() != n_ || p.g.size() != n_ || p.Aeq.rows() != neq_ ||
        p.Aeq.cols() != n_ || p.beq.size() != neq_ || p.lb.size() != n_ || p.ub.size() != n_ ||
        p.A.rows() != nineq_ || p.A.cols() != n_ || p.lA.size() != nineq_ || p.uA.size() != nineq_) {
      return Status::kInvalidInput;
    }
    if (!finite(p.H) || !finite(p.g) || !finite(p.Aeq) || !finite(p.beq) || !finite(p.A)) return Status::kInvalidInput;
    const Status bounds = prepareBounds(p);
    if (bounds != Status::kOptimal) return bounds;
    // P H P^T = L L^T (lower triangle of H only).
    chooseOrdering(p);
    for (int j = 0; j < n_; ++j) {
      const int pj = perm_(j);
      for (int i = j; i < n_; ++i) {
        const int pi = perm_(i);
        llt_matrix_(i, j) = pi >= pj ? p.H(pi, pj) : p.H(pj, pi);
      }
    }
    if (!choleskyInPlace()) return Status::kInvalidInput;
    factor_valid_ = true;
    // v = L^-1 P g                                                                        (D1)
    for (int i = 0; i < n_; ++i) v_(i) = p.g(perm_(i));
    forwardSolve(0, v_);
    return Status::kOptimal;
  }

  // Effective sides of every constraint (absent sides are +-inf; l = u rows are equalities).
  Status prepareBounds(const Problem& p) noexcept {
    const double inf = settings_.infinity;
    for (int c = 0; c < neq_ + n_ + nineq_; ++c) {
      double l = 0.0;
      double u = 0.0;
      if (c < neq_) {
        l = u = p.beq(c);
      } else if (c < neq_ + n_) {
        l = p.lb(c - neq_);
        u = p.ub(c - neq_);
      } else {
        l = p.lA(c - neq_ - n_);
        u = p.uA(c - neq_ - n_);
      }
      if (std::isnan(l) || std::isnan(u) || l > u || l >= inf || u <= -inf) return Status::kInvalidInput;
      const bool has_l = l > -inf;
      const bool has_u = u < inf;
      // l = u rows (to rounding) are equalities: sign-free multiplier, never dropped.
      const bool eq = (c < neq_) || (has_l && has_u && (u - l) <= 1e-14 * (1.0 + std::fabs(l)));
      equality_type_(c) = eq ? 1 : 0;
      if (eq) {
        const double b = 0.5 * (l + u);
        lo_(c) = b;
        hi_(c) = b;
      } else {
        lo_(c) = has_l ? l : -std::numeric_limits<double>::infinity();
        hi_(c) = has_u ? u : std::numeric_limits<double>::infinity();
      }
    }
    return Status::kOptimal;
  }

  // The symmetric permutation (see the header): key 0 for a variable with no off-diagonal
  // entry in H, else 1 + the number of equality rows it appears in; stable counting sort.
  void chooseOrdering(const Problem& p) noexcept {
    // Off-diagonal mass of every row/column of the (lower) H: column sums plus row sums of
    // |H(i, j)|, i > j (exactly zero iff every off-diagonal entry is zero; H is finite here).
    w_.setZero();
    double* w = w_.data();
    for (int j = 0; j + 1 < n_; ++j) {
      const double* hj = &p.H(0, j);
      double sum = 0.0;
      for (int i = j + 1; i < n_; ++i) {
        const double v = std::fabs(hj[i]);
        sum += v;
        w[i] += v;
      }
      w[j] += sum;
    }
    for (int j = 0; j < n_; ++j) key_(j) = w_(j) != 0.0 ? 1 : 0;
    int max_key = 1;
    if constexpr (kHasEq) {
      for (int j = 0; j < n_; ++j) {
        if (key_(j) == 0) continue;
        for (int r = 0; r < neq_; ++r) key_(j) += p.Aeq(r, j) != 0.0 ? 1 : 0;
        if (key_(j) > max_key) max_key = key_(j);
      }
    }
    int k = 0;
    for (int key = 0; key <= max_key; ++key) {
      for (int j = 0; j < n_; ++j) {
        if (key_(j) == key) perm_(k++) = j;
      }
    }
    for (int i = 0; i < n_; ++i) key_(perm_(i)) = i;  // key_ becomes the inverse permutation
  }

  // In-place lower Cholesky of llt_matrix_ (left-looking, column oriented). False when H is not
  // (numerically) positive definite.
  bool choleskyInPlace() noexcept {
    auto& a = llt_matrix_;
    double max_diag = 0.0;
    for (int j = 0; j < n_; ++j) max_diag = std::fmax(max_diag, std::fabs(a(j, j)));
    const double floor = 1e-14 * (max_diag > 0.0 ? max_diag : 1.0);
    for (int j = 0; j < n_; ++j) {
      const int rest = n_ - j;
      if (j > 0) {
        // a(j:n, j) -= L(j:n, 0:j) * L(j, 0:j)^T
        // (plain loops: the segments are short, Eigen's dynamic-size segment kernels cost more
        // in set-up than in arithmetic here)
        double* cj = &a(j, j);
        for (int k = 0; k < j; ++k) {
          const double ljk = a(j, k);
          if (ljk == 0.0) continue;
          const double* ck = &a(j, k);
          for (int r = 0; r < rest; ++r) cj[r] -= ljk * ck[r];
        }
      }
      const double d = a(j, j);
      if (!(d > floor)) return false;
      const double r = std::sqrt(d);
      a(j, j) = r;
      if (rest > 1) a.col(j).segment(j + 1, rest - 1) /= r;
    }
    for (int j = 0; j < n_; ++j) {
      const int rest = n_ - j - 1;
      zero_below_(j) = (rest == 0 || a.col(j).segment(j + 1, rest).cwiseAbs().maxCoeff() == 0.0) ? 1 : 0;
    }
    return true;
  }

  // Solves L y = rhs in place, rhs(0..start) known to be zero.
  template <typename Vec>
  void forwardSolve(int start, Vec& y) const noexcept {
    const auto& l = llt_matrix_;
    for (int i = start; i < n_; ++i) {
      const double yi = y(i) / l(i, i);
      y(i) = yi;
      const int rest = n_ - i - 1;
      if (yi != 0.0 && rest > 0 && !zero_below_(i)) y.segment(i + 1, rest) -= yi * l.col(i).segment(i + 1, rest);
    }
  }

  void computePrimal() noexcept {
    // w = v + M_W^T lambda_W, x = -L^-T w                                                 (D2)
    w_ = v_;
    for (int k = 0; k < q_; ++k) {
      if (lam_(k) != 0.0) w_.noalias() += lam_(k) * m_.col(act_slot_(k));
    }
    // Solve L^T x' = w; x = -P^T x'.
    const auto& l = llt_matrix_;
    for (int i = n_ - 1; i >= 0; --i) {
      const int rest = n_ - i - 1;
      double acc = w_(i);
      if (rest > 0 && !zero_below_(i)) acc -= l.col(i).segment(i + 1, rest).dot(xi_.segment(i + 1, rest));
      xi_(i) = acc / l(i, i);
    }
    xi_ = -xi_;
    for (int i = 0; i < n_; ++i) x_(perm_(i)) = xi_(i);
  }

  // m = L^-1 P a_c into slot `slot`.
  void computeM(const Problem& p, int c, int slot) noexcept {
    auto col = m_.col(slot);
    if (c < neq_) {
      if constexpr (kHasEq) {
        for (int i = 0; i < n_; ++i) col(i) = p.Aeq(c, perm_(i));
      }
      forwardSolve(0, col);
    } else if (c < neq_ + n_) {
      const int j = key_(c - neq_);
      col.setZero();
      col(j) = 1.0;
      forwardSolve(j, col);
    } else {
      if constexpr (kHasIneq) {
        const int r = c - neq_ - n_;
        for (int i = 0; i < n_; ++i) col(i) = p.A(r, perm_(i));
      }
      forwardSolve(0, col);
    }
  }

  // ---- LDL^T of the Gram matrix G_W = M_W M_W^T ------------------------------------------
  // Tries to append the row in `slot`. On success the factor grows by one. On (numerical)
  // linear dependence returns false and leaves y_ = G_W^-1 M_W m (the dependence coefficients).
  bool tryAppend(int slot) noexcept {
    const auto m = m_.col(slot);
    // work = c = M_W m
    for (int j = 0; j < q_; ++j) work_(j) = m_.col(act_slot_(j)).dot(m);
    return appendFromGramRow(m.squaredNorm());
  }

  // As tryAppend, with the new Gram row c = M_W m already in work_(0..q) and s = m^T m.
  bool appendFromGramRow(double s) noexcept {
    // L u = c in place.
    for (int i = 0; i < q_; ++i) {
      const double ui = work_(i);
      const int rest = q_ - i - 1;
      if (ui != 0.0 && rest > 0) work_.segment(i + 1, rest) -= ui * ldl_l_.col(i).segment(i + 1, rest);
    }
    double d = s;
    for (int j = 0; j < q_; ++j) {
      const double uj = work_(j);
      const double lj = uj / ldl_d_(j);
      d -= uj * lj;
      y_(j) = lj;
    }
    if (q_ < n_ && d > settings_.pivot_tolerance * s && s > 0.0) {
      for (int j = 0; j < q_; ++j) ldl_l_(q_, j) = y_(j);
      ldl_l_(q_, q_) = 1.0;
      ldl_d_(q_) = d;
      return true;
    }
    // y = L^-T (D^-1 u): back substitution with the unit upper L^T.
    for (int i = q_ - 1; i >= 0; --i) {
      const int rest = q_ - i - 1;
      if (rest > 0) y_(i) -= ldl_l_.col(i).segment(i + 1, rest).dot(y_.segment(i + 1, rest));
    }
    return false;
  }

  // Solves G_W lambda = rhs (rhs in lam_star_(0..q)) in place.
  void ldlSolveInPlace(Vector& z) const noexcept {
    for (int i = 0; i < q_; ++i) {
      const double zi = z(i);
      const int rest = q_ - i - 1;
      if (zi != 0.0 && rest > 0) z.segment(i + 1, rest) -= zi * ldl_l_.col(i).segment(i + 1, rest);
    }
    for (int i = 0; i < q_; ++i) z(i) /= ldl_d_(i);
    for (int i = q_ - 1; i >= 0; --i) {
      const int rest = q_ - i - 1;
      if (rest > 0) z(i) -= ldl_l_.col(i).segment(i + 1, rest).dot(z.segment(i + 1, rest));
    }
  }

  // Removes position k of W: rows/columns after k shift up, and the trailing block gets the
  // rank-one update L33 D3 L33^T + d_k l32 l32^T (Gill, Golub, Murray & Saunders 1974, C1).
  void removeAt(int k) noexcept {
    const int c = act_c_(k);
    side_(c) = kSideInactive;
    free_slots_(free_count_++) = act_slot_(k);
    const int tail = q_ - k - 1;
    // z = l32 (column k below the diagonal), alpha = d_k.
    for (int r = 0; r < tail; ++r) work_(r) = ldl_l_(k + 1 + r, k);
    double alpha = ldl_d_(k);
    // Shift rows k+1.. up by one; columns k+1.. left by one.
    for (int r = k + 1; r < q_; ++r) {
      for (int j = 0; j < k; ++j) ldl_l_(r - 1, j) = ldl_l_(r, j);
      for (int j = k + 1; j < r; ++j) ldl_l_(r - 1, j - 1) = ldl_l_(r, j);
      ldl_l_(r - 1, r - 1) = 1.0;
      ldl_d_(r - 1) = ldl_d_(r);
      act_c_(r - 1) = act_c_(r);
      act_slot_(r - 1) = act_slot_(r);
      act_sigma_(r - 1) = act_sigma_(r);
      act_b_(r - 1) = act_b_(r);
      act_mv_(r - 1) = act_mv_(r);
      lam_(r - 1) = lam_(r);
    }
    --q_;
    // Rank-one update of the trailing block [k, q) with alpha * z z^T.
    for (int j = 0; j < tail; ++j) {
      const int jj = k + j;
      const double pj = work_(j);
      const double dj = ldl_d_(jj);
      const double dbar = dj + alpha * pj * pj;
      const double beta = pj * alpha / dbar;
      alpha = dj * alpha / dbar;
      ldl_d_(jj) = dbar;
      for (int r = j + 1; r < tail; ++r) {
        work_(r) -= pj * ldl_l_(k + r, jj);
        ldl_l_(k + r, jj) += beta * work_(r);
      }
    }
  }

  void commitAppend(int c, int slot, int sigma, double b, double mv, double lam) noexcept {
    act_c_(q_) = c;
    act_slot_(q_) = slot;
    act_sigma_(q_) = sigma;
    act_b_(q_) = b;
    act_mv_(q_) = mv;
    lam_(q_) = lam;
    side_(c) = sigma > 0 ? kSideUpper : (sigma < 0 ? kSideLower : kSideEquality);
    ++q_;
  }

  // The initial working set (equality-type rows, then the warm-start set) in one batch: one
  // triangular solve for all m_i, one Gram product, then the LDL^T built row by row, skipping
  // rows that are linearly dependent on the rows before them (they stay inactive, lambda = 0).
  void buildInitial(const Problem& p) noexcept {
    const int nc = neq_ + n_ + nineq_;
    int k = 0;
    bool overflow = false;
    auto candidate = [&](int c, int side) {
      if (k >= n_) {
        overflow = true;
        return;
      }
      act_c_(k) = c;           // staging: candidate constraint
      act_sigma_(k) = side;    // staging: its side code
      side_(c) = side;         // marks it taken during staging
      ++k;
    };
    for (int c = 0; c < nc; ++c) {
      if (equality_type_(c)) candidate(c, kSideEquality);
    }
    if (settings_.warm_start) {
      for (int i = 0; i < previous_count_; ++i) {
        const int c = previous_c_(i);
        const int side = previous_side_(i);
        if (c >= nc || equality_type_(c) || side_(c) != kSideInactive) continue;
        if ((side == kSideLower && !std::isfinite(lo_(c))) || (side == kSideUpper && !std::isfinite(hi_(c)))) continue;
        candidate(c, side);
      }
    }
    if (overflow) {
      // More candidates than variables (degenerate data): one at a time.
      for (int i = 0; i < nc; ++i) side_(i) = kSideInactive;
      for (int c = 0; c < nc; ++c) {
        if (equality_type_(c)) addInitial(p, c, kSideEquality);
      }
      if (settings_.warm_start) {
        for (int i = 0; i < previous_count_; ++i) {
          const int c = previous_c_(i);
          const int side = previous_side_(i);
          if (c >= nc || equality_type_(c) || side_(c) != kSideInactive) continue;
          if ((side == kSideLower && !std::isfinite(lo_(c))) || (side == kSideUpper && !std::isfinite(hi_(c)))) continue;
          addInitial(p, c, side);
        }
      }
      return;
    }
    if (k == 0) return;
    for (int j = 0; j < k; ++j) {
      staged_c_(j) = act_c_(j);
      staged_side_(j) = act_sigma_(j);
      side_(act_c_(j)) = kSideInactive;
      // M_k = L^-1 P [a_c ...], column by column: the solves skip the zeros of the row and
      // the columns of L that are zero below the diagonal (see the header).
      computeM(p, act_c_(j), j);
    }
    auto mk = m_.leftCols(k);
    // Gram G = M_k^T M_k (lower triangle) and M_k^T v.
    for (int j = 0; j < k; ++j) {
      for (int i = j; i < k; ++i) gram_(i, j) = mk.col(i).dot(mk.col(j));
      staged_mv_(j) = mk.col(j).dot(v_);
    }
    // Slots 0..k-1 are taken; k..n are free.
    free_count_ = 0;
    for (int i = n_; i >= k; --i) free_slots_(free_count_++) = i;
    for (int j = 0; j < k; ++j) {
      for (int i = 0; i < q_; ++i) work_(i) = gram_(j, act_slot_(i));
      if (!appendFromGramRow(gram_(j, j))) {
        free_slots_(free_count_++) = j;
        continue;
      }
      const int side = staged_side_(j);
      const int c = staged_c_(j);
      const int sigma = side == kSideUpper ? 1 : (side == kSideLower ? -1 : 0);
      const double b = side == kSideLower ? lo_(c) : hi_(c);
      commitAppend(c, j, sigma, b, staged_mv_(j), 0.0);
    }
  }

  // Adds constraint c at `side` to W with lambda_c = 0 when it is independent of W (setup).
  void addInitial(const Problem& p, int c, int side) noexcept {
    const int slot = free_slots_(--free_count_);
    computeM(p, c, slot);
    if (!tryAppend(slot)) {
      free_slots_(free_count_++) = slot;
      return;
    }
    const int sigma = side == kSideUpper ? 1 : (side == kSideLower ? -1 : 0);
    const double b = side == kSideLower ? lo_(c) : hi_(c);
    commitAppend(c, slot, sigma, b, m_.col(slot).dot(v_), 0.0);
  }

  // ---- the iteration -----------------------------------------------------------------------
  Status run(const Problem& p, Solution& s) noexcept {
    q_ = 0;
    redundant_count_ = 0;
    free_count_ = n_ + 1;
    for (int i = 0; i <= n_; ++i) free_slots_(i) = n_ - i;
    side_.setZero();
    buildInitial(p);
    return iterate(p, s);
  }

  // The main loop from the current working set (lambda_W = 0).
  Status iterate(const Problem& p, Solution& s) noexcept {
    const int nc = neq_ + n_ + nineq_;
    // Cycling guard: the dual objective phi(lambda) = -1/2 |v + M_W^T lambda|^2 - b_W^T lambda
    // never decreases, and rises at every non-degenerate step. When it stalls over
    // kStallChecks consecutive violation scans (degenerate or rounding-level cycling), the
    // violation tolerance is relaxed tenfold, at most kMaxRelaxations times.
    constexpr int kStallChecks = 3;
    constexpr int kMaxRelaxations = 4;
    double tol_p = settings_.primal_tolerance;
    double best_dual = -std::numeric_limits<double>::infinity();
    int stalls = 0;
    relaxations_ = 0;
    const double tol_d = settings_.dual_tolerance;
    int iter = 0;
    for (;;) {
      if (iter >= settings_.max_iterations) {
        computePrimal();
        s.iterations = iter;
        return Status::kIterationLimit;
      }
      ++iter;
      // (D1): G_W lambda* = -(b_W + M_W v)
      for (int k = 0; k < q_; ++k) lam_star_(k) = -(act_b_(k) + act_mv_(k));
      ldlSolveInPlace(lam_star_);
      // Step from lambda towards lambda*; the first multiplier to change sign blocks.
      double t_min = 1.0;
      int blocking = -1;
      for (int k = 0; k < q_; ++k) {
        const int sg = act_sigma_(k);
        if (sg == 0) continue;
        const double ls = lam_star_(k) * sg;
        if (ls < -tol_d) {
          const double l0 = std::fmax(lam_(k) * sg, 0.0);
          const double t = l0 / (l0 - ls);
          if (t < t_min || blocking < 0) {
            t_min = t;
            blocking = k;
          }
        }
      }
      if (blocking >= 0) {
        for (int k = 0; k < q_; ++k) lam_(k) += t_min * (lam_star_(k) - lam_(k));
        lam_(blocking) = 0.0;
        removeAt(blocking);
        continue;
      }
      for (int k = 0; k < q_; ++k) {
        const int sg = act_sigma_(k);
        const double l = lam_star_(k);
        lam_(k) = (sg != 0 && l * sg < 0.0) ? 0.0 : l;
      }
      computePrimal();
      if (!std::isfinite(x_(0)) || !x_.allFinite()) {
        s.iterations = iter;
        return Status::kNumericalFailure;
      }
      double dual = -0.5 * w_.squaredNorm();  // (D3)
      for (int k = 0; k < q_; ++k) dual -= lam_(k) * act_b_(k);
      if (dual > best_dual + 1e-13 * (1.0 + std::fabs(dual))) {
        best_dual = dual;
        stalls = 0;
      } else if (++stalls >= kStallChecks && relaxations_ < kMaxRelaxations) {
        tol_p *= 10.0;
        ++relaxations_;
        stalls = 0;
      }
      // Most violated constraint outside W (score normalised by the row norm).
      if constexpr (kHasIneq) {
        if (nineq_ > 0) ax_.noalias() = p.A * x_;
      }
      int worst = -1;
      int worst_sigma = 0;
      double worst_score = 0.0;
      for (int c = 0; c < nc; ++c) {
        if (side_(c) != kSideInactive) continue;
        const bool general = isGeneral(c);
        const double val = rowValue(p, c, x_, true);
        double viol = 0.0;
        int sigma = 0;
        if (val > hi_(c)) {
          viol = val - hi_(c);
          sigma = 1;
          if (viol <= tol_p * (1.0 + std::fabs(hi_(c)))) continue;
        } else if (val < lo_(c)) {
          viol = lo_(c) - val;
          sigma = -1;
          if (viol <= tol_p * (1.0 + std::fabs(lo_(c)))) continue;
        } else {
          continue;
        }
        double norm = 1.0;
        if (general) norm = generalRowNorm(p, c - neq_ - n_);
        else if (c < neq_) norm = eqRowNorm(p, c);
        const double score = viol / (norm > 0.0 ? norm : 1.0);
        if (score > worst_score) {
          worst_score = score;
          worst = c;
          worst_sigma = sigma;
        }
      }
      if (worst < 0) {
        if (settings_.refine) refine(p);
        if (redundant_count_ > 0 && redundantRowsViolated(p)) continue;
        s.iterations = iter;
        return Status::kOptimal;
      }
      const Status add = addViolated(p, worst, worst_sigma, iter);
      if (add != Status::kOptimal) {
        computePrimal();
        s.iterations = iter;
        return add;
      }
    }
  }

  // Adds violated constraint c (sigma = +1: above its upper side, -1: below its lower side).
  Status addViolated(const Problem& p, int c, int sigma, int& iter) noexcept {
    const int slot = free_slots_(--free_count_);
    computeM(p, c, slot);
    const double mv = m_.col(slot).dot(v_);
    const bool eq = equality_type_(c) != 0;
    const double b = sigma > 0 ? hi_(c) : lo_(c);
    double lam_c = 0.0;
    for (;;) {
      if (tryAppend(slot)) {
        commitAppend(c, slot, eq ? 0 : sigma, b, mv, lam_c);
        return Status::kOptimal;
      }
      if (iter >= settings_.max_iterations) {  // checked before the step: never more than max_iterations steps
        free_slots_(free_count_++) = slot;
        return Status::kIterationLimit;
      }
      // Linearly dependent: move along lambda_W -= sigma t y, lambda_c += sigma t (x fixed).
      double t_min = 0.0;
      int blocking = -1;
      for (int k = 0; k < q_; ++k) {
        const int sg = act_sigma_(k);
        if (sg == 0) continue;
        const double dl = -sigma * y_(k) * sg;  // rate of change of sg * lambda_k
        if (dl < -1e-14) {
          const double t = std::fmax(lam_(k) * sg, 0.0) / (-dl);
          if (blocking < 0 || t < t_min) {
            t_min = t;
            blocking = k;
          }
        }
      }
      if (blocking < 0) {
        free_slots_(free_count_++) = slot;
        // No multiplier blocks: the ray (lambda_W, lambda_c) += t (-sigma y, sigma) keeps
        // M^T lambda fixed and raises the dual objective at the rate
        // sigma (y^T b_W - b_c). A positive rate is a Farkas certificate; a rate at rounding
        // level means row c is a consistent combination of W (redundant), so it is skipped.
        double combo = 0.0;
        double scale = 1.0 + std::fabs(b);
        for (int k = 0; k < q_; ++k) {
          combo += y_(k) * act_b_(k);
          scale += std::fabs(y_(k) * act_b_(k));
        }
        if (sigma * (combo - b) > settings_.primal_tolerance * scale) return Status::kInfeasible;
        side_(c) = kSideRedundant;
        ++redundant_count_;
        return Status::kOptimal;
      }
      for (int k = 0; k < q_; ++k) lam_(k) -= sigma * t_min * y_(k);
      lam_c += sigma * t_min;
      lam_(blocking) = 0.0;
      removeAt(blocking);
      ++iter;
    }
  }

  // Final check of the rows set aside as redundant: when W changed since, one may now be
  // violated; then all of them go back to the scan.
  bool redundantRowsViolated(const Problem& p) noexcept {
    const int nc = neq_ + n_ + nineq_;
    bool violated = false;
    for (int c = 0; c < nc && !violated; ++c) {
      if (side_(c) != kSideRedundant) continue;
      const double val = rowValue(p, c, x_, false);
      const double tol = settings_.primal_tolerance;
      violated = (val - hi_(c) > tol * (1.0 + std::fabs(hi_(c)))) || (lo_(c) - val > tol * (1.0 + std::fabs(lo_(c))));
    }
    if (violated) {
      for (int c = 0; c < nc; ++c) {
        if (side_(c) == kSideRedundant) side_(c) = kSideInactive;
      }
      redundant_count_ = 0;
    }
    return violated;
  }

  // One step of iterative refinement of (D1): G_W dlambda = A_W x - b_W.
  void refine(const Problem& p) noexcept {
    if (q_ == 0) return;
    for (int k = 0; k < q_; ++k) lam_star_(k) = rowValue(p, act_c_(k), x_, false) - act_b_(k);
    ldlSolveInPlace(lam_star_);
    for (int k = 0; k < q_; ++k) lam_(k) += lam_star_(k);
    computePrimal();
  }

  void clearSolution(Solution& s) const noexcept {
    s.x.setZero();
    s.y_eq.setZero();
    s.z_bound.setZero();
    s.z_general.setZero();
    s.objective = std::numeric_limits<double>::quiet_NaN();
    s.primal_residual = std::numeric_limits<double>::quiet_NaN();
  }

  void finish(const Problem& p, Solution& s, Status status) noexcept {
    s.x = x_;
    s.y_eq.setZero();
    s.z_bound.setZero();
    s.z_general.setZero();
    s.active_count = q_;
    s.tolerance_relaxations = relaxations_;
    previous_count_ = 0;
    for (int k = 0; k < q_; ++k) {
      const int c = act_c_(k);
      s.active_set(k) = c;
      s.sides(c) = side_(c);
      if (c < neq_) {
        s.y_eq(c) = lam_(k);
      } else if (c < neq_ + n_) {
        s.z_bound(c - neq_) = lam_(k);
      } else {
        s.z_general(c - neq_ - n_) = lam_(k);
      }
      if (status != Status::kInfeasible && !equality_type_(c)) {
        previous_c_(previous_count_) = c;
        previous_side_(previous_count_) = side_(c);
        ++previous_count_;
      }
    }
    // objective = 1/2 |L^T P x|^2 + g^T x
    w_.noalias() = llt_matrix_.template triangularView<Eigen::Lower>().transpose() * xi_;
    s.objective = 0.5 * w_.squaredNorm() + p.g.dot(x_);
    double worst = 0.0;
    if constexpr (kHasIneq) {
      if (nineq_ > 0) ax_.noalias() = p.A * x_;
    }
    for (int c = 0; c < neq_ + n_ + nineq_; ++c) {
      const double val = rowValue(p, c, x_, true);
      worst = std::fmax(worst, std::fmax(val - hi_(c), lo_(c) - val));
    }
    s.primal_residual = worst;
    if (status == Status::kOptimal && !x_.allFinite()) previous_count_ = 0;
  }

  Settings settings_{};
  int n_ = 0;
  int neq_ = 0;
  int nineq_ = 0;
  int q_ = 0;
  int free_count_ = 0;
  int previous_count_ = 0;
  int redundant_count_ = 0;
  int relaxations_ = 0;
  bool factor_valid_ = false;

  Matrix llt_matrix_;  // lower triangle: L with H = L L^T
  Vector v_, x_, w_;
  Vector xi_;                       // P x (the factor's order)
  IndexVector perm_;                // internal position -> variable
  IndexVector key_;                 // variable -> internal position (an ordering key while choosing)
  IndexVector zero_below_;          // column j of L is zero below the diagonal
  IneqVector ax_;
  ConstraintVector lo_, hi_;
  ConstraintIntVector equality_type_, side_;
  SlotMatrix m_;  // columns m_i = L^-1 a_i, addressed by slot
  SlotIndexVector free_slots_;
  Matrix ldl_l_;  // unit lower factor of G_W (q x q used)
  Matrix gram_;   // Gram matrix of the initial working set (lower triangle)
  IndexVector staged_c_, staged_side_;
  Vector staged_mv_;
  Vector ldl_d_;
  IndexVector act_c_, act_slot_, act_sigma_;
  Vector act_b_, act_mv_, lam_, lam_star_, work_, y_;
  IndexVector previous_c_, previous_side_;
};

}  // namespace prescient::qp
