#pragma once
// Jump-free reference transitions.
//
// The command the IK tracks is   c(t) = y(t) + e(t),   where y is the current
// reference source (the delayed reference, the ProMP prediction, or a hold
// value) and e a transient offset that decays to zero. Whenever the source
// changes discontinuously — blend-in delayed -> predicted (S27-S28), blend-out
// on a fall-back (S29), a restart of the prediction on a (task, alpha)
// re-selection, a new conditioning that moves the predicted sample, the first
// packet after start-up — the jump dy and the rate jump dv of the source are
// absorbed into e (e <- e - dy, e' <- e' - dv), so c and c' are continuous, and
// e is re-planned as the quintic (minimum-jerk) polynomial from its current
// value, rate and acceleration to (0, 0, 0) over a duration T.
//
// This is the paper's S27 blend y' = (1 - beta) y_from + beta y_to written
// from the command actually sent: with e(0) = c - y_to, the command goes from
// where the robot was told to be to the new source, with beta the quintic
// instead of the sigmoid (S28's sigmoid starts and ends with a step of 0.25 %
// of the difference and cannot match the rate, so a moving source would make
// the command's speed jump). T keeps the paper's S28 rule as a lower bound
// (one tick per mm or per 0.1 deg of difference) and is lengthened until the
// transient's peak acceleration and speed stay within the channel's limits:
//   |e''| <= 5.774 |e0| / T^2 + 3.95 |e0'| / T + |e0''|     (quintic bounds)
//   |e'|  <= 1.875 |e0| / T + |e0'| + 0.25 |e0''| T
// Channels in one group (a hand's x, y, z) share T and are bounded by the
// norm of the group, so a hand's transient is bounded as a 3-D vector.
//
// Fixed size, no heap, bounded work: O(N) per call.
#include <Eigen/Core>
#include <cmath>

namespace prescient::controller {

struct TransitionLimits {
  double acceleration = 0.5;  ///< peak transient acceleration [unit/s^2]
  double speed = 0.2;         ///< peak transient speed [unit/s]
  double s28_seconds_per_unit = 10.0;  ///< S28 lower bound on T: 10 ms per mm = 10 s per m
  double min_seconds = 0.1;   ///< shortest transition
  double max_seconds = 4.0;   ///< longest transition (bounds the transient of any input)
};

template <int N>
class Transition {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;

  /// group[i]: channels with the same id share T and are bounded as a vector (-1: alone).
  void init(const int (&group)[N], const TransitionLimits (&limits)[N]) noexcept {
    for (int i = 0; i < N; ++i) {
      group_[i] = group[i];
      limits_[i] = limits[i];
    }
    reset();
  }
  /// Channel i's group and limits (init() one channel at a time, no arrays on
  /// the caller's stack); call reset() after the last one. Out of range: ignored.
  void configure(int i, int group, const TransitionLimits& limits) noexcept {
    if (i < 0 || i >= N) return;
    group_[i] = group;
    limits_[i] = limits;
  }

  void reset() noexcept {
    c0_.setZero();
    c1_.setZero();
    c2_.setZero();
    c3_.setZero();
    c4_.setZero();
    c5_.setZero();
    T_.setZero();
    t_ = 0.0;
  }

  /// Offset, rate and acceleration now.
  Vector value() const noexcept { return eval(0); }
  Vector rate() const noexcept { return eval(1); }
  Vector acceleration() const noexcept { return eval(2); }
  bool active() const noexcept {
    for (int i = 0; i < N; ++i)
      if (t_ < T_(i)) return true;
    return false;
  }
  /// Longest remaining time [s] of any channel.
  double remaining() const noexcept {
    double r = 0.0;
    for (int i = 0; i < N; ++i) r = T_(i) - t_ > r ? T_(i) - t_ : r;
    return r;
  }
  double duration(int i) const noexcept { return T_(i); }

  /// The source jumped by dy (new - old value now) and its rate by dv: the
  /// command stays where it is and moves on at the same rate. Non-finite
  /// jumps are ignored (the caller validates its sources).
  /// `gentle` in (0, 1] scales the acceleration limit of this plan (a slower, non-urgent transition).
  void absorb(const Vector& dy, const Vector& dv, double gentle = 1.0) noexcept {
    if (!dy.allFinite() || !dv.allFinite()) return;
    const Vector e = value() - dy, v = rate() - dv, a = acceleration();
    plan(e, v, a, gentle > 0.0 && gentle <= 1.0 ? gentle : 1.0);
  }

  /// Moves time on by dt [s].
  void advance(double dt) noexcept {
    if (!(dt > 0.0)) return;
    t_ += dt;
    if (!active()) {
      reset();  // all channels done: exactly zero offset from now on
    }
  }

 private:
  Vector eval(int derivative) const noexcept {
    Vector out;
    for (int i = 0; i < N; ++i) {
      if (!(t_ < T_(i))) {
        out(i) = 0.0;
        continue;
      }
      const double t = t_;
      switch (derivative) {
        case 0: out(i) = c0_(i) + t * (c1_(i) + t * (c2_(i) + t * (c3_(i) + t * (c4_(i) + t * c5_(i))))); break;
        case 1: out(i) = c1_(i) + t * (2 * c2_(i) + t * (3 * c3_(i) + t * (4 * c4_(i) + t * 5 * c5_(i)))); break;
        default: out(i) = 2 * c2_(i) + t * (6 * c3_(i) + t * (12 * c4_(i) + t * 20 * c5_(i)));
      }
    }
    return out;
  }

  /// T for a transient starting at (|e|, |v|, |a|) within `l`.
  static double durationFor(double e, double v, double a, const TransitionLimits& limits, double gentle) noexcept {
    TransitionLimits l = limits;
    l.acceleration *= gentle;
    if (!(e > 0.0) && !(v > 0.0) && !(a > 0.0)) return 0.0;
    double T = l.min_seconds;
    const double s28 = e * l.s28_seconds_per_unit;
    if (s28 > T) T = s28;
    // Acceleration: 5.774 e u^2 + 3.95 v u <= a_avail, u = 1 / T.
    double avail = l.acceleration - a;
    if (avail < 0.5 * l.acceleration) avail = 0.5 * l.acceleration;
    const double A = 5.774 * e, B = 3.95 * v;
    double u;
    if (A > 0.0) u = (-B + std::sqrt(B * B + 4.0 * A * avail)) / (2.0 * A);
    else u = B > 0.0 ? avail / B : 1e9;
    if (u > 0.0 && 1.0 / u > T) T = 1.0 / u;
    // Speed: 1.875 e / T <= the speed left after the initial rate.
    double savail = l.speed - v;
    if (savail < 0.5 * l.speed) savail = 0.5 * l.speed;
    const double ts = 1.875 * e / savail;
    if (ts > T) T = ts;
    if (!(T <= l.max_seconds)) T = l.max_seconds;
    return T;
  }

  void plan(const Vector& e, const Vector& v, const Vector& a, double gentle) noexcept {
    // Per group: the norms of (e, v, a) over its channels decide one T.
    for (int i = 0; i < N; ++i) {
      double ne = 0, nv = 0, na = 0;
      const TransitionLimits* l = &limits_[i];
      for (int j = 0; j < N; ++j) {
        if (j != i && (group_[i] < 0 || group_[j] != group_[i])) continue;
        ne += e(j) * e(j);
        nv += v(j) * v(j);
        na += a(j) * a(j);
      }
      T_(i) = durationFor(std::sqrt(ne), std::sqrt(nv), std::sqrt(na), *l, gentle);
    }
    for (int i = 0; i < N; ++i) {
      const double T = T_(i);
      c0_(i) = e(i);
      c1_(i) = v(i);
      c2_(i) = 0.5 * a(i);
      if (!(T > 0.0)) {
        c0_(i) = c1_(i) = c2_(i) = c3_(i) = c4_(i) = c5_(i) = 0.0;
        continue;
      }
      const double T2 = T * T, T3 = T2 * T;
      // Quintic from (e, v, a) at 0 to (0, 0, 0) at T.
      c3_(i) = (-20.0 * e(i) - 12.0 * v(i) * T - 3.0 * a(i) * T2) / (2.0 * T3);
      c4_(i) = (30.0 * e(i) + 16.0 * v(i) * T + 3.0 * a(i) * T2) / (2.0 * T3 * T);
      c5_(i) = (-12.0 * e(i) - 6.0 * v(i) * T - a(i) * T2) / (2.0 * T3 * T2);
    }
    t_ = 0.0;
  }

  int group_[N] = {};
  TransitionLimits limits_[N] = {};
  Vector c0_ = Vector::Zero(), c1_ = Vector::Zero(), c2_ = Vector::Zero(), c3_ = Vector::Zero(), c4_ = Vector::Zero(),
         c5_ = Vector::Zero();
  Vector T_ = Vector::Zero();
  double t_ = 0.0;
};

}  // namespace prescient::controller
