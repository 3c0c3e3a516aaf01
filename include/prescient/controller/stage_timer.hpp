#pragma once
// Per-stage timing statistics without heap: a log-spaced histogram (1% wide
// bins from 0.05 us to 100 ms) gives median and p99 to 1%, plus exact max.
#include <cstdint>

namespace prescient::controller {

class StageTimer {
 public:
  static constexpr int kBins = 1460;  // log(100 ms / 0.05 us) / log(1.01)
  void add(double us) noexcept;
  void reset() noexcept;
  std::uint64_t count() const noexcept { return count_; }
  double max() const noexcept { return max_; }
  double mean() const noexcept { return count_ ? sum_ / static_cast<double>(count_) : 0.0; }
  /// The q-quantile (0..1), to the bin's 1% resolution.
  double quantile(double q) const noexcept;

 private:
  std::uint32_t bins_[kBins] = {};
  std::uint64_t count_ = 0;
  double sum_ = 0, max_ = 0;
};

}  // namespace prescient::controller
