#pragma once
// Tick-time statistics for the benchmarks. The same deterministic tick
// sequence is run R times (re-initialised in between); for every tick index
// the minimum over the repetitions is that tick's own cost with (most of) the
// shared machine's preemption and steal removed, and the maximum over tick
// indices of those minima — the "robust max" — is the sequence's worst tick.
// The raw median / p99 / max are over all R x ticks samples.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace prescient::test {

inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1)))];
}

class TickSeries {
 public:
  /// `ticks` per repetition; samples are added repetition by repetition.
  explicit TickSeries(std::size_t ticks = 0) { reset(ticks); }
  void reset(std::size_t ticks) {
    ticks_ = ticks;
    all_.clear();
    min_.assign(ticks, 1e300);
  }
  void reserve(std::size_t repetitions) { all_.reserve(repetitions * ticks_); }
  /// Sample of tick `i` (0 <= i < ticks) of the current repetition.
  void add(std::size_t i, double value) {
    all_.push_back(value);
    if (i < min_.size()) min_[i] = std::min(min_[i], value);
  }

  double median() const { return quantile(all_, 0.5); }
  double p99() const { return quantile(all_, 0.99); }
  double max() const { return all_.empty() ? 0.0 : *std::max_element(all_.begin(), all_.end()); }
  /// Tick index (within a repetition) of the raw maximum.
  std::size_t maxTick() const {
    return ticks_ == 0 || all_.empty() ? 0 : static_cast<std::size_t>(std::max_element(all_.begin(), all_.end()) - all_.begin()) % ticks_;
  }
  /// max over tick indices of (min over repetitions).
  double robustMax() const { return min_.empty() ? 0.0 : *std::max_element(min_.begin(), min_.end()); }
  std::size_t robustMaxTick() const {
    return min_.empty() ? 0 : static_cast<std::size_t>(std::max_element(min_.begin(), min_.end()) - min_.begin());
  }
  /// Median over tick indices of the per-tick minimum.
  double robustMedian() const { return quantile(min_, 0.5); }
  double robustP99() const { return quantile(min_, 0.99); }
  const std::vector<double>& perTickMin() const { return min_; }

 private:
  std::size_t ticks_ = 0;
  std::vector<double> all_, min_;
};

}  // namespace prescient::test
