#pragma once
// The RBF basis (S13) by the direct formula, one exp() per centre: the test
// oracle of promp::evaluateBasis (prescient/promp/basis.hpp), which the
// runtime computes by a recurrence. Tests only.
#include <Eigen/Core>
#include <cmath>

#include "prescient/promp/basis.hpp"

namespace prescient::promp {

template <class Derived>
inline void evaluateBasisDirect(double phase, double width, Eigen::MatrixBase<Derived>& out) noexcept {
  const int m = int(out.size());
  double v = phase < 0.0 ? 0.0 : (phase > 1.0 ? 1.0 : phase);
  double sum = 0.0;
  for (int c = 0; c < m; ++c) {
    const double e = v - basisCentre(c, m);
    out(c) = std::exp(-e * e / (2.0 * width * width));
    sum += out(c);
  }
  out /= sum;
}

}  // namespace prescient::promp
