#pragma once
// Blending between two references (S27-S29): from the delayed reference to the
// prediction when a prediction starts (S27-S28), and from the last predicted
// sample back to the delayed reference on a fall-back (S29). Plain vectors
// only: nothing here knows where the references come from.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>

namespace prescient::blend {

enum class Status : std::uint8_t {
  kOk = 0,
  kInvalidArgument,  ///< non-finite input or non-positive scale
  kNotStarted,       ///< step() before start()
};
const char* toString(Status s) noexcept;

/// beta(i) = 1 / (1 + exp(-12 (i / dy - 1/2))) (S28) for i = 0 .. dy; 1 when dy == 0.
double sigmoidWeight(int i, int dy) noexcept;

/// Per-dimension sigmoid blend y' = (1 - beta_n) from + beta_n to (S27), where
/// dimension n lasts dy_n = round(|to_n - from_n| x ticksPerUnit_n) ticks, the
/// initial difference in mm (Cartesian, ticks_per_unit = 1000 for metres) or in
/// tenths of a degree (postural, ticks_per_unit = 10 for degrees) (S28).
/// `max_ticks` caps dy_n (0: no cap).
template <int N>
class Blender {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;

  /// Starts a blend from `from` to `to` (their difference now fixes dy_n).
  [[nodiscard]] Status start(const Vector& from, const Vector& to, const Vector& ticks_per_unit,
                             int max_ticks = 0) noexcept {
    if (!from.allFinite() || !to.allFinite() || !ticks_per_unit.allFinite() || max_ticks < 0 ||
        !(ticks_per_unit.array() > 0.0).all()) {
      return Status::kInvalidArgument;
    }
    for (int n = 0; n < N; ++n) {
      const double ticks = std::round(std::abs(to(n) - from(n)) * ticks_per_unit(n));
      long dy = ticks > 2.0e9 ? 2000000000L : long(ticks);
      if (max_ticks > 0 && dy > max_ticks) dy = max_ticks;
      dy_[n] = int(dy);
    }
    tick_ = 0;
    started_ = true;
    return Status::kOk;
  }

  /// One tick: out = (1 - beta) from + beta to, with the current `from` and `to`
  /// (both references keep moving during the blend). Advances the tick.
  [[nodiscard]] Status step(const Vector& from, const Vector& to, Vector& out) noexcept {
    if (!started_) return Status::kNotStarted;
    if (!from.allFinite() || !to.allFinite()) return Status::kInvalidArgument;
    for (int n = 0; n < N; ++n) {
      const double beta = sigmoidWeight(tick_ < dy_[n] ? tick_ : dy_[n], dy_[n]);  // (S28)
      out(n) = (1.0 - beta) * from(n) + beta * to(n);                               // (S27)
    }
    if (!done()) ++tick_;
    return Status::kOk;
  }

  /// True once every dimension has reached i = dy_n (the output is `to`).
  bool done() const noexcept {
    if (!started_) return true;
    for (int n = 0; n < N; ++n)
      if (tick_ < dy_[n]) return false;
    return true;
  }
  int ticks(int n) const noexcept { return dy_[n]; }
  int tick() const noexcept { return tick_; }

 private:
  int dy_[N] = {};
  int tick_ = 0;
  bool started_ = false;
};

}  // namespace prescient::blend
