#include "prescient/blend/blend.hpp"

#include <cmath>

namespace prescient::blend {

double sigmoidWeight(int i, int dy) noexcept {
  if (dy <= 0) return 1.0;
  if (i >= dy) return 1.0;  // the blend ends exactly on the target
  if (i <= 0) i = 0;
  return 1.0 / (1.0 + std::exp(-12.0 * (double(i) / double(dy) - 0.5)));  // (S28)
}

}  // namespace prescient::blend
