#pragma once
// Jitter buffer for the delayed reference: the operator's samples, in
// timestamp order, played out at operator time t_play = now - L and
// interpolated linearly between packets, as a voice or video jitter buffer
// does. Without it the delayed reference is a staircase (the newest packet,
// several packets at once after a jitter burst).
//
//   L        playout delay: the q-quantile of tau_f over the last packets (S8),
//            so that the packet needed next has arrived with probability ~q;
//   t_play   advances by dt x rate each tick, rate in [1 - r, 1 + r], steering
//            towards now - L (a changing L never makes the reference jump), and
//            never passes the newest sample: within brake_seconds of it the rate
//            falls with the lead, so a gap slows the reference to a stop without
//            a jump; afterwards the rate rises back over resume_seconds and
//            catches up at most r faster than the operator.
//
// Samples older than t_play are of no use here (the ProMP engine still
// conditions on them) and are rejected and counted. Times are int64 ns; every
// difference saturates. Fixed capacity, no heap, O(capacity) per call.
#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "prescient/link/packet.hpp"  // saturatingSub / saturatingAdd

namespace prescient::link {

struct PlayoutSettings {
  double quantile = 0.95;        ///< of tau_f for the playout delay L
  double max_rate_change = 0.1;  ///< r: t_play runs at most 10 % slower or faster than real time
  double steer_seconds = 1.0;    ///< time constant of the steering towards now - L
  double brake_seconds = 0.1;    ///< within this of the newest sample t_play slows down (rate <= lead / this)
  double resume_seconds = 0.2;   ///< after a stop the rate rises to 1 over this (at most dt / this per tick)
};

struct PlayoutCounters {
  std::uint64_t inserted = 0, too_late = 0, duplicate = 0, overflow = 0, starved_ticks = 0, restarts = 0;
};

template <int kChannels, int kCapacity = 128>
class PlayoutBuffer {
 public:
  using Vector = Eigen::Matrix<double, kChannels, 1>;

  explicit PlayoutBuffer(const PlayoutSettings& s = {}) noexcept : settings_(s) {}

  void reset(const PlayoutSettings& s) noexcept {
    settings_ = s;
    count_ = 0;
    started_ = false;
    play_ns_ = 0;
    rate_ = 1.0;
    counters_ = PlayoutCounters{};
  }

  /// A new time line (a link epoch): the samples go and the next one starts
  /// the play-out again; settings and counters are kept.
  void restart() noexcept {
    count_ = 0;
    started_ = false;
    play_ns_ = 0;
    rate_ = 1.0;
    ++counters_.restarts;
  }

  /// A sample stamped with operator time t_ns (any order).
  void insert(std::int64_t t_ns, const Vector& y) noexcept {
    if (started_ && t_ns < play_ns_) {
      ++counters_.too_late;
      return;
    }
    int i = count_;
    while (i > 0 && t_[i - 1] > t_ns) --i;
    if (i > 0 && t_[i - 1] == t_ns) {
      ++counters_.duplicate;
      return;
    }
    if (count_ == kCapacity) {
      // Full: the oldest goes (only after a burst longer than the buffer).
      ++counters_.overflow;
      if (i == 0) return;
      shiftOut(1);
      --i;
    }
    for (int j = count_; j > i; --j) {
      t_[j] = t_[j - 1];
      y_.col(j) = y_.col(j - 1);
    }
    t_[i] = t_ns;
    y_.col(i) = y;
    ++count_;
    ++counters_.inserted;
  }

  /// Moves t_play on by one tick of dt_s towards now_ns - delay_ns.
  void advance(std::int64_t now_ns, std::int64_t delay_ns, double dt_s) noexcept {
    if (count_ == 0) return;
    if (!started_) {
      started_ = true;
      play_ns_ = t_[0];
      rate_ = 1.0;
      return;
    }
    const double err = static_cast<double>(saturatingSub(saturatingSub(now_ns, delay_ns), play_ns_)) * 1e-9;
    double rate = 1.0 + err / settings_.steer_seconds;
    const double r = settings_.max_rate_change;
    if (!(rate <= 1.0 + r)) rate = 1.0 + r;  // also NaN
    if (rate < 1.0 - r) rate = 1.0 - r;
    if (settings_.resume_seconds > 0 && rate > rate_ + dt_s / settings_.resume_seconds) rate = rate_ + dt_s / settings_.resume_seconds;
    std::int64_t next = saturatingAdd(play_ns_, static_cast<std::int64_t>(dt_s * rate * 1e9));
    const std::int64_t newest = t_[count_ - 1];
    // The buffer runs dry: brake smoothly instead of stopping dead at the newest sample.
    const double lead = static_cast<double>(saturatingSub(newest, play_ns_)) * 1e-9;
    if (settings_.brake_seconds > 0 && rate > lead / settings_.brake_seconds) {
      rate = lead / settings_.brake_seconds;
      next = saturatingAdd(play_ns_, static_cast<std::int64_t>(dt_s * rate * 1e9));
    }
    if (next >= newest) {
      if (next > newest) ++counters_.starved_ticks;
      next = newest;
    }
    // The rate actually run (d t_play / dt): the rate of the played-out reference.
    rate_ = dt_s > 0 ? static_cast<double>(saturatingSub(next, play_ns_)) * 1e-9 / dt_s : 0.0;
    play_ns_ = next;
    // Keep one sample at or before t_play (the segment's start).
    int drop = 0;
    while (drop + 1 < count_ && t_[drop + 1] <= play_ns_) ++drop;
    if (drop > 0) shiftOut(drop);
  }

  /// The reference at t_play and its rate d/dt (per second of robot time).
  /// False before the first sample.
  bool sample(Vector& y, Vector& ydot) const noexcept {
    if (!started_ || count_ == 0) return false;
    if (count_ == 1 || play_ns_ <= t_[0]) {
      y = y_.col(0);
      ydot.setZero();
      return true;
    }
    const double span = static_cast<double>(saturatingSub(t_[1], t_[0]));
    const double f = span > 0 ? static_cast<double>(saturatingSub(play_ns_, t_[0])) / span : 1.0;
    y = (1.0 - f) * y_.col(0) + f * y_.col(1);
    ydot = span > 0 ? Vector((y_.col(1) - y_.col(0)) * (rate_ * 1e9 / span)) : Vector::Zero();
    return true;
  }

  bool started() const noexcept { return started_; }
  std::int64_t playTimeNs() const noexcept { return play_ns_; }
  int size() const noexcept { return count_; }
  const PlayoutCounters& counters() const noexcept { return counters_; }

 private:
  void shiftOut(int n) noexcept {
    for (int j = n; j < count_; ++j) {
      t_[j - n] = t_[j];
      y_.col(j - n) = y_.col(j);
    }
    count_ -= n;
  }

  PlayoutSettings settings_;
  PlayoutCounters counters_;
  std::int64_t t_[kCapacity] = {};
  Eigen::Matrix<double, kChannels, kCapacity> y_ = Eigen::Matrix<double, kChannels, kCapacity>::Zero();
  int count_ = 0;
  bool started_ = false;
  std::int64_t play_ns_ = 0;
  double rate_ = 1.0;
};

}  // namespace prescient::link
