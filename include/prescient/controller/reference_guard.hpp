#pragma once
// Plausibility checks of the operator's references (issue 13, F4/F5): a
// CRC-valid packet is not a plausible one. Every delivered packet passes here
// before it becomes the delayed reference or a ProMP observation.
//
// Ranges, built once at init() from the channel table and the robot tables:
//  - postural channel c (a joint angle): the joint's limits [lower, upper] of
//    the generated joint table. Up to `posture_margin` beyond a limit (the
//    operator's joint exceeds the robot's range: retargeting) the value is
//    CLAMPED onto the limit; further out the packet is DROPPED.
//  - Cartesian channels: a workspace box (world frame = the robot's root frame
//    at init; DROPPED outside it):
//      hands    root(init) +- (chain length root -> hand + workspace_margin), per axis;
//      CoM x,y  the soles' support rectangles (Robot::soles(), from the
//               collision meshes) at init, both feet's corners, +- (foot_extent
//               + workspace_margin);
//      waist z  [lowest sole - margin, highest sole + chain length sole -> root + margin].
//    Chain length = sum of the body origins' and the frame offset's
//    translation norms along the kinematic chain: no posture reaches further.
//  - rate: against the last ACCEPTED packet, |y_c - y_c,last| <= v_max,c *
//    max(t - t_last, min_packet_interval_s) (operator time, in double: any
//    int64 time stamps). A faster jump DROPS the packet; the allowance grows
//    with the time since the last accepted packet, so a genuine stream that
//    outran the limit (or follows a forged outlier) is accepted again.
//  - non-finite values: DROPPED (the decoder already refuses them; kept here
//    so the controller never depends on it).
// A run of `hold_after_drops` consecutive dropped packets requests the HOLD
// (frozen command) until the next accepted packet; a link that delivers only
// implausible packets also goes stale and holds. Every class is counted, in
// total and per channel. Bounded work: O(channels) per packet, no heap.
#include <cmath>
#include <cstdint>

#include "prescient/controller/reference_channels.hpp"

namespace prescient::controller {

struct ReferenceGuardSettings {
  bool enabled = true;
  double posture_margin = 0.35;          // [rad] beyond a joint limit that is still clamped (20 deg)
  double workspace_margin = 0.10;        // [m] added to every Cartesian box
  double foot_extent = 0.15;             // [m] CoM box beyond the soles' support rectangles (robot-independent allowance)
  double max_hand_speed = 3.0;           // [m/s] per axis (human reaching peaks at ~1-2 m/s)
  double max_body_speed = 1.0;           // [m/s] per axis, CoM x/y and waist z
  double max_joint_speed = 10.0;         // [rad/s] postural channels
  double min_packet_interval_s = 0.02;   // the rate allowance covers at least one 50 Hz packet period
  int hold_after_drops = 5;              // consecutive dropped packets (0.1 s at 50 Hz) -> hold
};

enum class GuardResult : std::uint8_t {
  kAccepted = 0,
  kClamped,            // accepted, >= 1 postural channel clamped onto its joint limit
  kDroppedNonFinite,
  kDroppedOutOfRange,  // outside the channel's plausible range
  kDroppedRate,        // jumped faster than the channel's rate limit
};
const char* toString(GuardResult r) noexcept;
inline bool dropped(GuardResult r) noexcept { return r >= GuardResult::kDroppedNonFinite; }

template <int kN>
struct ReferenceGuardCountersT {
  std::uint64_t checked = 0, accepted = 0, clamped = 0;           // packets (clamped ones are also accepted)
  std::uint64_t non_finite = 0, out_of_range = 0, rate = 0;       // dropped packets, by their first failing class
  std::uint64_t holds = 0;                                        // runs of dropped packets that requested the hold
  std::uint64_t channel_clamped[kN] = {}, channel_out_of_range[kN] = {}, channel_rate[kN] = {};
  std::uint64_t dropped() const noexcept { return non_finite + out_of_range + rate; }
};

/// The guard of a robot with kN channels (ReferenceGuard: iCubNancy01's).
template <int kN>
class ReferenceGuardT {
 public:
  using Vector = Eigen::Matrix<double, kN, 1>;
  using Counters = ReferenceGuardCountersT<kN>;
  /// Ranges from the channel table, the robot tables and the robot's state
  /// at init (`k`: its kinematics). False on bad settings.
  template <class Robot>
  [[nodiscard]] bool init(const ReferenceGuardSettings& s, const kinematics::Kinematics<Robot>& k,
                          const int (&joint_of)[kN]) noexcept {
    const bool ok = s.posture_margin >= 0 && std::isfinite(s.posture_margin) && s.workspace_margin >= 0 &&
                    std::isfinite(s.workspace_margin) && s.foot_extent >= 0 && std::isfinite(s.foot_extent) &&
                    s.max_hand_speed > 0 && s.max_body_speed > 0 && s.max_joint_speed > 0 &&
                    std::isfinite(s.max_hand_speed + s.max_body_speed + s.max_joint_speed) &&
                    s.min_packet_interval_s >= 0 && s.min_packet_interval_s <= 1.0 && s.hold_after_drops >= 1;
    if (!ok || Robot::kChannels != kN || !validChannelTable<Robot>()) return false;
    settings_ = s;
    const Eigen::Vector3d root = k.framePose(Robot::kFrameRoot).p;
    static_assert(Robot::kHasSoles, "the guard's CoM box needs the robot's sole rectangles (LeftSole, RightSole frames)");
    const int sole_frame[2] = {Robot::kFrameLeftSole, Robot::kFrameRightSole};
    const Eigen::Vector3d sole[2] = {k.framePose(sole_frame[0]).p, k.framePose(sole_frame[1]).p};
    const double m = s.workspace_margin;
    for (int c = 0; c < kN; ++c) {
      if (Robot::channels()[c].kind == ChannelKind::kPostural) {
        if (joint_of[c] < 0 || joint_of[c] >= Robot::kDofs) return false;
        const model::Joint& j = Robot::joints()[joint_of[c]];
        lo_[c] = j.lower;
        hi_[c] = j.upper;
        soft_[c] = s.posture_margin;
        speed_[c] = s.max_joint_speed;
      } else {
        soft_[c] = 0;
        speed_[c] = s.max_body_speed;
      }
    }
    for (int h = 0; h < 2; ++h) {
      const int first = h == 0 ? kLHandX : kRHandX;
      const double reach = chainLength<Robot>(h == 0 ? Robot::kFrameLeftHand : Robot::kFrameRightHand, Robot::kFrameRoot);
      for (int a = 0; a < 3; ++a) {
        lo_[first + a] = root[a] - reach - m;
        hi_[first + a] = root[a] + reach + m;
        speed_[first + a] = s.max_hand_speed;
      }
    }
    for (int a = 0; a < 2; ++a) {
      lo_[kComX + a] = std::fmin(sole[0][a], sole[1][a]);
      hi_[kComX + a] = std::fmax(sole[0][a], sole[1][a]);
    }
    for (int f = 0; f < 2; ++f) {  // every corner of both support rectangles, in the world
      const model::SoleRectangle& r = Robot::soles()[f];
      const kinematics::Pose& P = k.framePose(sole_frame[f]);
      for (int corner = 0; corner < 4; ++corner) {
        const Eigen::Vector3d c = P.p + P.R * Eigen::Vector3d(corner & 1 ? r.x_max : r.x_min, corner & 2 ? r.y_max : r.y_min, 0.0);
        for (int a = 0; a < 2; ++a) {
          lo_[kComX + a] = std::fmin(lo_[kComX + a], c[a]);
          hi_[kComX + a] = std::fmax(hi_[kComX + a], c[a]);
        }
      }
    }
    for (int a = 0; a < 2; ++a) {
      lo_[kComX + a] -= s.foot_extent + m;
      hi_[kComX + a] += s.foot_extent + m;
    }
    const double leg = std::fmax(chainLength<Robot>(Robot::kFrameRoot, Robot::kFrameLeftSole),
                                 chainLength<Robot>(Robot::kFrameRoot, Robot::kFrameRightSole));
    lo_[kWaistZ] = std::fmin(sole[0].z(), sole[1].z()) - m;
    hi_[kWaistZ] = std::fmax(sole[0].z(), sole[1].z()) + leg + m;
    reset();
    initialised_ = true;
    return true;
  }

  /// Forgets the last accepted packet and the counters (keeps the ranges).
  void reset() noexcept {
    has_last_ = false;
    consecutive_drops_ = 0;
    hold_ = false;
    counters_ = Counters{};
  }

  /// Checks one delivered packet (operator time stamp, channel values) and
  /// writes the reference to use into `y` (clamped channels clamped); on a
  /// dropped packet `y` is unspecified and must not be used.
  [[nodiscard]] GuardResult check(std::int64_t operator_time_ns, const double (&channels)[kN],
                                  Vector& y) noexcept {
    ++counters_.checked;
    for (int c = 0; c < kN; ++c) y[c] = channels[c];
    if (!initialised_ || !settings_.enabled) return accept(operator_time_ns, y, GuardResult::kAccepted);
    for (int c = 0; c < kN; ++c)
      if (!std::isfinite(y[c])) return drop(GuardResult::kDroppedNonFinite);
    bool out = false, clamped = false;
    for (int c = 0; c < kN; ++c) {
      if (!(y[c] >= lo_[c] - soft_[c] && y[c] <= hi_[c] + soft_[c])) {
        ++counters_.channel_out_of_range[c];
        out = true;
      } else if (y[c] < lo_[c] || y[c] > hi_[c]) {
        y[c] = y[c] < lo_[c] ? lo_[c] : hi_[c];
        ++counters_.channel_clamped[c];
        clamped = true;
      }
    }
    if (out) return drop(GuardResult::kDroppedOutOfRange);
    if (has_last_) {
      // Operator time between this and the newest accepted packet (either
      // way: a late packet is compared with the newest), in double: no int64 overflow.
      double dt = std::abs(static_cast<double>(operator_time_ns) - static_cast<double>(last_time_ns_)) * 1e-9;
      if (!(dt >= settings_.min_packet_interval_s)) dt = settings_.min_packet_interval_s;
      bool fast = false;
      for (int c = 0; c < kN; ++c)
        if (!(std::abs(y[c] - last_[c]) <= speed_[c] * dt)) {
          ++counters_.channel_rate[c];
          fast = true;
        }
      if (fast) return drop(GuardResult::kDroppedRate);
    }
    return accept(operator_time_ns, y, clamped ? GuardResult::kClamped : GuardResult::kAccepted);
  }

  /// True after hold_after_drops consecutive dropped packets, until one is accepted.
  bool holdRequested() const noexcept { return hold_; }
  const Counters& counters() const noexcept { return counters_; }
  const ReferenceGuardSettings& settings() const noexcept { return settings_; }
  /// The plausible range of channel c: [lower(c) - margin(c), upper(c) + margin(c)]
  /// is accepted, [lower, upper] is what a clamped value lands in.
  double lower(int c) const noexcept { return lo_[c]; }
  double upper(int c) const noexcept { return hi_[c]; }
  double clampMargin(int c) const noexcept { return soft_[c]; }
  double maxSpeed(int c) const noexcept { return speed_[c]; }

 private:
  /// Upper bound of the distance between two frames over all postures: the
  /// chain's link lengths from frame a up to the common ancestor and down to b.
  template <class Robot>
  static double chainLength(int frame_a, int frame_b) noexcept {
    const model::Frame& fa = Robot::frames()[frame_a];
    const model::Frame& fb = Robot::frames()[frame_b];
    // Length from frame a up to each of its body's ancestors (bounded walks:
    // at most kBodies steps each, whatever the table holds).
    double up_a[Robot::kBodies];
    bool ancestor[Robot::kBodies] = {};
    double len = norm3(fa.offset.translation);
    for (int x = fa.body, steps = 0; x >= 0 && x < Robot::kBodies && steps < Robot::kBodies; ++steps) {
      ancestor[x] = true;
      up_a[x] = len;
      len += norm3(Robot::bodies()[x].origin.translation);
      x = Robot::bodies()[x].parent;
    }
    len = norm3(fb.offset.translation);
    for (int x = fb.body, steps = 0; x >= 0 && x < Robot::kBodies && steps < Robot::kBodies; ++steps) {
      if (ancestor[x]) return len + up_a[x];
      len += norm3(Robot::bodies()[x].origin.translation);
      x = Robot::bodies()[x].parent;
    }
    return len;  // no common ancestor (not a tree): b's chain to its root
  }
  static double norm3(const double (&t)[3]) noexcept { return std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]); }

  GuardResult accept(std::int64_t t, const Vector& y, GuardResult r) noexcept {
    ++counters_.accepted;
    if (r == GuardResult::kClamped) ++counters_.clamped;
    if (!has_last_ || t > last_time_ns_) {  // the newest stays the reference of the rate check
      last_ = y;
      last_time_ns_ = t;
    }
    has_last_ = true;
    consecutive_drops_ = 0;
    hold_ = false;
    return r;
  }
  GuardResult drop(GuardResult r) noexcept {
    switch (r) {
      case GuardResult::kDroppedNonFinite: ++counters_.non_finite; break;
      case GuardResult::kDroppedOutOfRange: ++counters_.out_of_range; break;
      default: ++counters_.rate; break;
    }
    if (consecutive_drops_ < settings_.hold_after_drops) ++consecutive_drops_;
    if (consecutive_drops_ >= settings_.hold_after_drops && !hold_) {
      hold_ = true;
      ++counters_.holds;
    }
    return r;
  }

  ReferenceGuardSettings settings_;
  bool initialised_ = false;
  double lo_[kN] = {}, hi_[kN] = {}, soft_[kN] = {}, speed_[kN] = {};
  Vector last_ = Vector::Zero();
  std::int64_t last_time_ns_ = 0;
  bool has_last_ = false;
  int consecutive_drops_ = 0;
  bool hold_ = false;
  Counters counters_;
};

using ReferenceGuardCounters = ReferenceGuardCountersT<kChannels>;
using ReferenceGuard = ReferenceGuardT<kChannels>;

}  // namespace prescient::controller
