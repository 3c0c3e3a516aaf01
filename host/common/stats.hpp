#pragma once
// Order statistics of the host tools' reports (replay, plant, UDP session):
// one definition of a quantile, so every tool's "median" and "p99" are the same.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace prescient::tools {

/// The p-quantile (0 <= p <= 1) of `v` by rank: the element of rank
/// min(n - 1, floor(p n)) in ascending order (p = 0.5: the upper median,
/// p = 1: the largest); 0 when `v` is empty.
inline double quantile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(std::floor(p * static_cast<double>(v.size()))));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace prescient::tools
