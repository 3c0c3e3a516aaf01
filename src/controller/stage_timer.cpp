#include "prescient/controller/stage_timer.hpp"

#include <cmath>

namespace prescient::controller {
namespace {
constexpr double kMinUs = 0.05;
constexpr double kLogStep = 0.009950330853168083;  // log(1.01)
}  // namespace

void StageTimer::add(double us) noexcept {
  if (!(us >= 0)) us = 0;
  int b = us <= kMinUs ? 0 : static_cast<int>(std::log(us / kMinUs) / kLogStep);
  if (b >= kBins) b = kBins - 1;
  ++bins_[b];
  ++count_;
  sum_ += us;
  if (us > max_) max_ = us;
}

void StageTimer::reset() noexcept { *this = StageTimer{}; }

double StageTimer::quantile(double q) const noexcept {
  if (count_ == 0) return 0.0;
  const double target = q * static_cast<double>(count_);
  std::uint64_t acc = 0;
  for (int b = 0; b < kBins; ++b) {
    acc += bins_[b];
    if (static_cast<double>(acc) >= target && acc > 0) {
      const double upper = kMinUs * std::exp((b + 1) * kLogStep);
      return upper < max_ ? upper : max_;
    }
  }
  return max_;
}

}  // namespace prescient::controller
