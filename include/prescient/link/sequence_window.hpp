#pragma once
// The sequence-number window of the link's replay protection, shared by the
// operator -> robot receiver (receiver.hpp: duplicate / replayed packets) and
// the tau_b estimator (feedback.hpp: repeated / old echoes).
//
// It remembers which of the last kSize sequence numbers up to the highest one
// marked have been marked. Serial-number arithmetic (RFC 1982), so the uint32
// sequence may wrap. Marking a number ahead of the highest clears the bits it
// skips (or the whole window, when kSize or more ahead). No allocation,
// bounded work: classify() O(1), mark() O(kSize).
#include <cstdint>

namespace prescient::link {

namespace detail {
/// a - b of two sequence numbers (serial number arithmetic, RFC 1982): in [-2^31, 2^31).
constexpr std::int64_t serialDiff(std::uint32_t a, std::uint32_t b) noexcept {
  const std::uint32_t u = a - b;
  return u < 0x80000000u ? static_cast<std::int64_t>(u) : static_cast<std::int64_t>(u) - 0x100000000LL;
}
}  // namespace detail

template <int kSize>
class SequenceWindow {
 public:
  static_assert(kSize > 0 && kSize % 64 == 0, "the window is whole 64-bit words");

  enum class Class {
    kNew,     // not seen (ahead of the highest, or in the window and not marked; always before the first mark)
    kSeen,    // in the window and marked
    kBehind,  // kSize or more behind the highest: the window no longer knows
  };

  /// Where `seq` stands against the window.
  Class classify(std::uint32_t seq) const noexcept {
    if (!started_) return Class::kNew;
    const std::int64_t behind = detail::serialDiff(highest_, seq);
    if (behind < 0) return Class::kNew;
    if (behind >= kSize) return Class::kBehind;
    return bit(seq) ? Class::kSeen : Class::kNew;
  }

  /// Marks `seq` as seen; a number ahead of the highest becomes the highest,
  /// one kSize or more behind it is not marked (classify() says kBehind).
  void mark(std::uint32_t seq) noexcept {
    if (!started_) {
      for (auto& w : bits_) w = 0;
      highest_ = seq;
      started_ = true;
    }
    const std::int64_t ahead = detail::serialDiff(seq, highest_);
    if (ahead <= -kSize) return;  // behind the window: its bit is a newer number's (the callers never mark these)
    if (ahead > 0) {
      if (ahead >= kSize) {
        for (auto& w : bits_) w = 0;
      } else {
        for (std::int64_t k = 1; k <= ahead; ++k) setBit(highest_ + static_cast<std::uint32_t>(k), false);  // bounded: < kSize
      }
      highest_ = seq;
    }
    setBit(seq, true);
  }

  /// Forgets every number: the next mark() starts the window anew.
  void reset() noexcept { started_ = false; }

  bool started() const noexcept { return started_; }
  std::uint32_t highest() const noexcept { return highest_; }

 private:
  bool bit(std::uint32_t seq) const noexcept { return (bits_[(seq % kSize) / 64] >> (seq % 64)) & 1u; }
  void setBit(std::uint32_t seq, bool v) noexcept {
    const std::uint64_t m = std::uint64_t{1} << (seq % 64);
    std::uint64_t& w = bits_[(seq % kSize) / 64];
    w = v ? (w | m) : (w & ~m);
  }

  std::uint64_t bits_[kSize / 64] = {};
  std::uint32_t highest_ = 0;
  bool started_ = false;
};

}  // namespace prescient::link
