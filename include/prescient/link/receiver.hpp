#pragma once
// Robot side of the operator link: validation, a fixed-capacity reorder
// buffer by operator timestamp, and the forward delay of every packet
// (S8: tau_f = robot clock at arrival - operator timestamp; the clocks are
// assumed synchronised, as with NTP in the paper).
//
// A packet is held `hold_ns` after its arrival so that packets overtaken by
// jitter can be put back in order, then delivered in timestamp order.
// Dropped and counted, never delivered: undecodable packets (truncated, bad
// magic/version/CRC, wrong channel count, non-finite channel), duplicates
// (a sequence number seen among the held or the last 64 delivered packets),
// packets from the future (operator timestamp beyond robot time + tolerance),
// and late ones (older than a packet already delivered: the ProMP engine
// conditions in time order and would ignore them anyway).
#include <algorithm>
#include <cstdint>

#include "prescient/link/packet.hpp"

namespace prescient::link {

struct ReceiverSettings {
  std::int64_t hold_ns = 30'000'000;              // reorder window after arrival
  std::int64_t future_tolerance_ns = 50'000'000;  // clock-sync tolerance
};

struct ReceiverCounters {
  std::uint64_t received = 0, delivered = 0;
  std::uint64_t truncated = 0, bad_magic = 0, wrong_version = 0, wrong_channels = 0, bad_crc = 0, non_finite = 0;
  std::uint64_t duplicate = 0, future = 0, late = 0, overflow = 0;
  std::uint64_t dropped() const noexcept {
    return truncated + bad_magic + wrong_version + wrong_channels + bad_crc + non_finite + duplicate + future + late + overflow;
  }
};

enum class ReceiveStatus { kAccepted = 0, kUndecodable, kDuplicate, kFuture, kLate, kOverflow };

template <int kChannels>
struct Delivered {
  Packet<kChannels> packet;
  std::int64_t arrival_ns = 0;  // robot clock
  std::int64_t tau_f_ns = 0;    // (S8)
};

template <int kChannels, int kCapacity = 64>
class Receiver {
 public:
  explicit Receiver(const ReceiverSettings& s = {}) noexcept : settings_(s) {}

  /// One datagram arrived at robot time `now_ns`.
  ReceiveStatus receive(const std::uint8_t* bytes, std::size_t size, std::int64_t now_ns,
                        DecodeStatus* decode_status = nullptr) noexcept {
    ++counters_.received;
    Packet<kChannels> p;
    const DecodeStatus ds = decode<kChannels>(bytes, size, p);
    if (decode_status) *decode_status = ds;
    switch (ds) {
      case DecodeStatus::kOk: break;
      case DecodeStatus::kTruncated: ++counters_.truncated; return ReceiveStatus::kUndecodable;
      case DecodeStatus::kBadMagic: ++counters_.bad_magic; return ReceiveStatus::kUndecodable;
      case DecodeStatus::kWrongVersion: ++counters_.wrong_version; return ReceiveStatus::kUndecodable;
      case DecodeStatus::kWrongChannelCount: ++counters_.wrong_channels; return ReceiveStatus::kUndecodable;
      case DecodeStatus::kBadCrc: ++counters_.bad_crc; return ReceiveStatus::kUndecodable;
      case DecodeStatus::kNonFinite: ++counters_.non_finite; return ReceiveStatus::kUndecodable;
    }
    if (p.operator_time_ns > now_ns + settings_.future_tolerance_ns) {
      ++counters_.future;
      return ReceiveStatus::kFuture;
    }
    if (seen(p.sequence)) {
      ++counters_.duplicate;
      return ReceiveStatus::kDuplicate;
    }
    if (has_delivered_ && p.operator_time_ns <= last_delivered_ns_) {
      ++counters_.late;
      return ReceiveStatus::kLate;
    }
    if (count_ == kCapacity) {
      // Full (drain() not called for a long time): drop the oldest held packet.
      ++counters_.overflow;
      for (int i = 1; i < count_; ++i) held_[i - 1] = held_[i];
      --count_;
    }
    // Insert sorted by operator timestamp (bounded: kCapacity moves).
    int i = count_;
    while (i > 0 && held_[i - 1].packet.operator_time_ns > p.operator_time_ns) {
      held_[i] = held_[i - 1];
      --i;
    }
    held_[i].packet = p;
    held_[i].arrival_ns = now_ns;
    held_[i].tau_f_ns = now_ns - p.operator_time_ns;
    ++count_;
    return ReceiveStatus::kAccepted;
  }

  /// Delivers, oldest timestamp first, every held packet whose hold has
  /// expired (and every older one held with it). Returns how many were written.
  int drain(std::int64_t now_ns, Delivered<kChannels>* out, int max) noexcept {
    // The newest expired packet decides: everything older goes with it.
    int last = -1;
    for (int i = 0; i < count_; ++i)
      if (now_ns - held_[i].arrival_ns >= settings_.hold_ns) last = i;
    const int n = std::min(last + 1, max);
    for (int i = 0; i < n; ++i) {
      out[i] = held_[i];
      remember(held_[i].packet.sequence);
      last_delivered_ns_ = held_[i].packet.operator_time_ns;
      has_delivered_ = true;
    }
    for (int i = n; i < count_; ++i) held_[i - n] = held_[i];
    count_ -= n;
    counters_.delivered += static_cast<std::uint64_t>(n);
    return n;
  }

  const ReceiverCounters& counters() const noexcept { return counters_; }
  int held() const noexcept { return count_; }
  const ReceiverSettings& settings() const noexcept { return settings_; }

 private:
  bool seen(std::uint32_t seq) const noexcept {
    for (int i = 0; i < count_; ++i)
      if (held_[i].packet.sequence == seq) return true;
    for (int i = 0; i < recent_count_; ++i)
      if (recent_[i] == seq) return true;
    return false;
  }
  void remember(std::uint32_t seq) noexcept {
    recent_[recent_next_] = seq;
    recent_next_ = (recent_next_ + 1) % kRecent;
    recent_count_ = std::min(recent_count_ + 1, kRecent);
  }

  static constexpr int kRecent = 64;
  ReceiverSettings settings_;
  ReceiverCounters counters_;
  Delivered<kChannels> held_[kCapacity];
  int count_ = 0;
  std::uint32_t recent_[kRecent] = {};
  int recent_count_ = 0, recent_next_ = 0;
  std::int64_t last_delivered_ns_ = 0;
  bool has_delivered_ = false;
};

/// Running estimate of the deterministic part of the forward delay, tau_f,D:
/// the median of tau_f over the last kWindow packets (robust to jitter spikes
/// and reordering). The paper sets tau_b = tau_f,D when tau_b is not measured
/// (S7-S10). Bounded work: O(kWindow) per update.
template <int kWindow = 101>
class DelayEstimator {
 public:
  void add(std::int64_t tau_f_ns) noexcept {
    window_[next_] = tau_f_ns;
    next_ = (next_ + 1) % kWindow;
    count_ = std::min(count_ + 1, kWindow);
  }
  bool valid() const noexcept { return count_ > 0; }
  int samples() const noexcept { return count_; }
  std::int64_t median() const noexcept { return quantile(0.5); }
  /// The q-quantile (0 <= q <= 1; nearest rank) of the window.
  std::int64_t quantile(double q) const noexcept {
    if (count_ == 0) return 0;
    if (!(q >= 0.0)) q = 0.0;
    if (q > 1.0) q = 1.0;
    int k = static_cast<int>(q * count_);
    if (k > count_ - 1) k = count_ - 1;
    std::int64_t tmp[kWindow];
    std::copy(window_, window_ + count_, tmp);
    std::nth_element(tmp, tmp + k, tmp + count_);
    return tmp[k];
  }

 private:
  std::int64_t window_[kWindow] = {};
  int count_ = 0, next_ = 0;
};

}  // namespace prescient::link
