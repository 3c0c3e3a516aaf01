#pragma once
// Compensation only where it pays: the predicted source is used while its
// measured error is below the delayed reference's (issue 10 part 5).
//
// Every tick with a prediction, the controller records what it would send for
// operator time s = now + tau_b: the predicted hands (S24-S26) and the delayed
// hands (the jitter buffer's y(now - L)). When the operator's packet for s
// arrives (tau_f later), both are scored against it:
//   e_p = |y_pred(s) - y(s)|^2,   e_d = |y_delayed(s) - y(s)|^2   (both hands, 6-D)
// and averaged exponentially per matched packet (weight w). The gate closes
// (the controller blends back to the delayed reference, as on S29) when
//   ms_p > close_ratio ms_d + floor   after min_samples matches,
// and opens again when ms_p < open_ratio ms_d (hysteresis). The delayed
// reference's error is the delay-induced error the compensation must beat
// (speed x delay, measured, not modelled); at short delays it is small and a
// prediction for a motion unlike the learned ones loses against it.
// Reset at every new motion (the engine's motion counter).
//
// Fixed capacity (a ring of Capacity ticks, sorted by s), no heap, bounded
// work: record O(1), observe O(log Capacity).
#include <Eigen/Core>
#include <cstdint>

namespace prescient::controller {

struct BenefitGateSettings {
  bool enabled = true;
  double close_ratio = 1.0;   ///< close when ms_pred > close_ratio * ms_delayed + floor
  double open_ratio = 0.0;    ///< open again when ms_pred < open_ratio * ms_delayed (0: a closed gate stays closed for the motion;
                              ///< the replay measured re-opening to cost smoothness and RMS on Goals and Obstacles)
  double floor_m2 = 2.5e-5;   ///< (5 mm)^2: differences below this never close the gate
  int min_samples = 10;       ///< matched packets before the gate may close
  double weight = 0.05;       ///< exponential average weight per matched packet (50 Hz: ~0.4 s)
  std::int64_t match_ns = 6000000;  ///< |s_entry - s_packet| within this (ticks 10 ms apart)
  /// A motion starts with the gate closed (the prediction must first show, on
  /// min_samples packets, that it beats the delayed reference) when the
  /// evidence comes this soon: tau_f + tau_b <= this [s]. With longer delays
  /// waiting costs more than it can save and the gate starts open.
  double evidence_first_s = 0.0;
  /// The blend back on a closing is not urgent: its transition's acceleration limit x this.
  double closing_acceleration_scale = 0.5;
};

struct BenefitGateCounters {
  std::uint64_t recorded = 0, matched = 0, unmatched = 0, out_of_order = 0, closings = 0, openings = 0;
};

template <int Capacity>
class BenefitGate {
 public:
  using Hands = Eigen::Matrix<double, 6, 1>;
  static_assert(Capacity >= 2, "capacity");

  void init(const BenefitGateSettings& s) noexcept {
    settings_ = s;
    counters_ = {};
    reset();
  }
  /// A new motion: no evidence yet; `evidence_delay_s` = tau_f + tau_b (see evidence_first_s).
  void reset(double evidence_delay_s = 1e9) noexcept {
    head_ = count_ = 0;
    ms_pred_ = ms_delayed_ = 0;
    n_ = 0;
    open_ = !(evidence_delay_s <= settings_.evidence_first_s);
  }
  bool open() const noexcept { return !settings_.enabled || open_; }
  double closingAccelerationScale() const noexcept { return settings_.closing_acceleration_scale; }
  double msPredicted() const noexcept { return ms_pred_; }
  double msDelayed() const noexcept { return ms_delayed_; }
  int samples() const noexcept { return n_; }
  const BenefitGateCounters& counters() const noexcept { return counters_; }

  /// What the controller would send for operator time `s_ns` (predicted and delayed hands).
  void record(std::int64_t s_ns, const Hands& predicted, const Hands& delayed) noexcept {
    if (!predicted.allFinite() || !delayed.allFinite()) return;
    if (count_ > 0 && !(s_ns > at(count_ - 1).s_ns)) {  // kept sorted (tau_b in use may step back)
      ++counters_.out_of_order;
      return;
    }
    if (count_ == Capacity) {
      head_ = (head_ + 1) % Capacity;
      --count_;
    }
    Entry& e = ring_[(head_ + count_) % Capacity];
    e.s_ns = s_ns;
    e.predicted = predicted;
    e.delayed = delayed;
    e.used = false;
    ++count_;
    ++counters_.recorded;
  }

  /// The operator's hands at operator time `s_ns` arrived: score the entry for s.
  void observe(std::int64_t s_ns, const Hands& y) noexcept {
    if (count_ == 0 || !y.allFinite()) return;
    int lo = 0, hi = count_ - 1;  // nearest entry by binary search
    while (lo < hi) {
      const int mid = (lo + hi) / 2;
      if (at(mid).s_ns < s_ns) lo = mid + 1;
      else hi = mid;
    }
    int best = lo;
    if (lo > 0 && distance(at(lo - 1).s_ns, s_ns) < distance(at(lo).s_ns, s_ns)) best = lo - 1;
    Entry& e = at(best);
    if (e.used || distance(e.s_ns, s_ns) > static_cast<std::uint64_t>(settings_.match_ns)) {
      ++counters_.unmatched;
      return;
    }
    e.used = true;
    ++counters_.matched;
    const double ep = (e.predicted - y).squaredNorm(), ed = (e.delayed - y).squaredNorm();
    const double w = n_ == 0 ? 1.0 : settings_.weight;
    ms_pred_ += w * (ep - ms_pred_);
    ms_delayed_ += w * (ed - ms_delayed_);
    if (n_ < 1000000) ++n_;
    if (open_ && n_ >= settings_.min_samples && ms_pred_ > settings_.close_ratio * ms_delayed_ + settings_.floor_m2) {
      open_ = false;
      ++counters_.closings;
    } else if (!open_ && n_ >= settings_.min_samples && ms_pred_ < settings_.open_ratio * ms_delayed_) {
      open_ = true;
      ++counters_.openings;
    }
  }

 private:
  struct Entry {
    std::int64_t s_ns = 0;
    Hands predicted = Hands::Zero(), delayed = Hands::Zero();
    bool used = false;
  };
  Entry& at(int i) noexcept { return ring_[(head_ + i) % Capacity]; }
  const Entry& at(int i) const noexcept { return ring_[(head_ + i) % Capacity]; }
  static std::uint64_t distance(std::int64_t a, std::int64_t b) noexcept {  // |a - b| without overflow
    return a > b ? static_cast<std::uint64_t>(a) - static_cast<std::uint64_t>(b) : static_cast<std::uint64_t>(b) - static_cast<std::uint64_t>(a);
  }

  BenefitGateSettings settings_{};
  BenefitGateCounters counters_{};
  Entry ring_[Capacity];
  int head_ = 0, count_ = 0;
  double ms_pred_ = 0, ms_delayed_ = 0;
  int n_ = 0;
  bool open_ = true;
};

}  // namespace prescient::controller
