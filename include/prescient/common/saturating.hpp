#pragma once
// Overflow-safe arithmetic on int64 clock values (firmware rule: every int64
// time difference is safe for any input, issue 13 F1).
#include <cstdint>
#include <limits>

namespace prescient {

/// a - b, saturated to [INT64_MIN, INT64_MAX] instead of overflowing.
constexpr std::int64_t saturatingSub(std::int64_t a, std::int64_t b) noexcept {
  std::int64_t d = 0;
  if (__builtin_sub_overflow(a, b, &d))
    return a > b ? std::numeric_limits<std::int64_t>::max() : std::numeric_limits<std::int64_t>::min();
  return d;
}

/// a + b, saturated likewise.
constexpr std::int64_t saturatingAdd(std::int64_t a, std::int64_t b) noexcept {
  std::int64_t s = 0;
  if (__builtin_add_overflow(a, b, &s))
    return b > 0 ? std::numeric_limits<std::int64_t>::max() : std::numeric_limits<std::int64_t>::min();
  return s;
}

}  // namespace prescient
