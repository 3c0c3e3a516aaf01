#pragma once
// The robot -> operator feedback stream and the backward delay measured over
// it (issue 11, part 2).
//
//   robot   --feedback(seq, robot time t0, mode, posture CRC)-->  operator
//   operator: newest authentic feedback arrived at operator time o1
//   operator --reference packet (operator time o2, echo{seq, t0, o1})--> robot, arrives r3
//
// Per echo the robot measures (robot clock r, operator clock o):
//   tau_b sample  = o1 - t0                      (the S8 convention: clocks
//                   synchronised, as for tau_f = r3 - o2; the receiver's
//                   clock-step correction is applied to o1 as to o2)
//   RTT           = (r3 - t0) - (o2 - o1)        (needs no synchronised clocks:
//                   each difference is taken on one clock)
//   NTP estimate  = RTT / 2                      (no synchronised clocks, but it
//                   assumes a symmetric path, tau_b = tau_f: under asymmetry it
//                   is off by (tau_b - tau_f) / 2 -- exactly the case the
//                   measurement is for, so it is reported, not used.
//                   RTT - tau_f of the echoing packet is o1 - t0 again, i.e.
//                   the synchronised sample: no gain.)
// The estimate is the median of the last kWindow accepted samples; it is
// valid once min_samples have been accepted (until then the controller uses
// its configured tau_b). Outlier rule: once valid, a sample further than
// max(outlier_min_ns, outlier_sigmas * 1.4826 MAD) from the median is counted
// and not used; outlier_run of them in a row (the return delay changed) replace
// the window.
//
// Every echo ends in one class with a counter: none (no echo in the packet),
// repeated (the echo of a feedback already used: a window of the last
// kSeqWindow feedback sequence numbers, serial-number arithmetic, so the
// uint32 sequence may wrap; reordered echoes of newer-than-the-window
// feedback are used), old (of a feedback older than that window), wrap (a time difference overflows
// int64), future (a feedback time after the robot's newest sent feedback or
// after the echo's arrival, an operator arrival after the echoing packet's
// own time, or a sample below -future_tolerance_ns), stale (sample or round
// trip beyond max_delay_ns), outlier, accepted. Bad MACs and malformed echoes
// never get here: the Receiver drops the whole packet (bad_mac, bad_trailer).
//
// The operator's side (FeedbackReceiver) validates feedback packets the same
// way: framing, MAC, trailer, stale / future against its own clock, and
// sequence order with serial-number arithmetic (a wrapping uint32 sequence is
// fine; sequence and robot time ordered differently is a regression, the
// echoed one again or one kOrderWindow behind the newest is old). It echoes
// the most recently arrived valid feedback (unbiased; see receive()).
//
// No allocation, bounded work: O(kWindow) per echo, O(1) per feedback packet.
#include <algorithm>
#include <cstdint>

#include "prescient/link/packet.hpp"
#include "prescient/link/receiver.hpp"
#include "prescient/link/sequence_window.hpp"

namespace prescient::link {

inline constexpr std::uint8_t kMaxMode = 16;  // feedback mode byte must be below this

struct Feedback {
  std::uint32_t sequence = 0;
  std::int64_t robot_time_ns = 0;
  std::uint8_t mode = 0;
  std::uint32_t posture_crc = 0;
};

namespace detail {
/// CRC-32 (IEEE 802.3, reflected, 0xEDB88320), bitwise: no table.
std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc = 0) noexcept;
/// CRC-32 of n doubles' binary64 little-endian bytes.
std::uint32_t crc32Doubles(const double* v, int n) noexcept;
}  // namespace detail

inline constexpr std::size_t kFeedbackPacketBytes = packetBytes(0, PacketType::kRobotFeedback);

/// Returns bytes written (kFeedbackPacketBytes) or 0 (invalid key, capacity, mode).
std::size_t encodeFeedback(const Feedback& f, const Key& key, std::uint8_t* out, std::size_t capacity) noexcept;
/// Strict: framing, MAC, reserved, type, N == 0, trailer (mode < kMaxMode, reserved bytes 0).
[[nodiscard]] DecodeStatus decodeFeedback(const std::uint8_t* in, std::size_t size, const Key& key, Feedback& out) noexcept;

// ---------------------------------------------------------------------------
// Operator side: the newest authentic feedback, for the echo.

struct FeedbackReceiverSettings {
  Key key;
  std::int64_t max_age_ns = 4'000'000'000;        // older feedback (operator now - robot time) is stale
  std::int64_t future_tolerance_ns = 50'000'000;  // clock-sync tolerance
};

struct FeedbackCounters {
  std::uint64_t received = 0, accepted = 0;
  std::uint64_t undecodable = 0, bad_mac = 0, malformed = 0;  // framing / MAC / reserved, type, N, trailer
  std::uint64_t stale = 0, future = 0, old = 0, regression = 0, not_initialised = 0;
  std::uint64_t dropped() const noexcept { return undecodable + bad_mac + malformed + stale + future + old + regression + not_initialised; }
};

enum class FeedbackStatus { kAccepted = 0, kUndecodable, kUnauthentic, kMalformed, kStale, kFuture, kOld, kRegression, kNotInitialised };
const char* toString(FeedbackStatus s) noexcept;

class FeedbackReceiver {
 public:
  static constexpr std::int64_t kOrderWindow = 64;  // a feedback this many sequence numbers behind the newest is old
  [[nodiscard]] InitStatus init(const FeedbackReceiverSettings& s) noexcept;
  /// A feedback datagram arrived at operator time now_ns.
  FeedbackStatus receive(const std::uint8_t* bytes, std::size_t size, std::int64_t now_ns) noexcept;
  /// What the next operator packet echoes (present = false before the first feedback).
  const Echo& echo() const noexcept { return echo_; }
  /// The newest feedback by sequence (its mode and posture digest).
  const Feedback& newest() const noexcept { return newest_; }
  const FeedbackCounters& counters() const noexcept { return counters_; }

 private:
  FeedbackReceiverSettings settings_;
  FeedbackCounters counters_;
  Echo echo_;
  Feedback newest_;
  bool initialised_ = false;
};

// ---------------------------------------------------------------------------
// Robot side: tau_b from the echoes.

struct TauBSettings {
  // Echoes before the estimate is used (0.1 s at 50 Hz): the estimate starts
  // early (a wrong tau_b in the first motion costs more than a noisy one) and
  // sharpens as the window fills (128 echoes: 2.6 s at 50 Hz).
  int min_samples = 5;
  std::int64_t max_delay_ns = 4'000'000'000;      // a sample or round trip above this is stale
  std::int64_t future_tolerance_ns = 50'000'000;  // clock-sync tolerance (a sample below -this is "future")
  std::int64_t outlier_min_ns = 50'000'000;       // least outlier distance from the median
  double outlier_sigmas = 6.0;                    // outlier distance in robust standard deviations
  int outlier_run = 25;                           // consecutive outliers that replace the window
};

struct TauBCounters {
  std::uint64_t echoes = 0, accepted = 0, none = 0, repeated = 0;
  std::uint64_t old = 0, wrap = 0, future = 0, stale = 0, outlier = 0, restarts = 0;
  std::uint64_t dropped() const noexcept { return old + wrap + future + stale + outlier; }
};

enum class EchoStatus { kAccepted = 0, kNone, kRepeated, kOld, kWrap, kFuture, kStale, kOutlier };
const char* toString(EchoStatus s) noexcept;

template <int kWindow = 128>
class TauBEstimator {
 public:
  static_assert(kWindow >= 3, "window");
  static constexpr int kRunMax = 64;
  static constexpr int kSeqWindow = 256;  // echoed feedback sequences remembered (2.56 s at 100 Hz)

  [[nodiscard]] bool init(const TauBSettings& s) noexcept {
    if (s.min_samples < 1 || s.min_samples > kWindow || s.max_delay_ns <= 0 || s.future_tolerance_ns < 0 || s.outlier_min_ns < 0 ||
        !(s.outlier_sigmas > 0) || s.outlier_run < 1 || s.outlier_run > kRunMax || s.outlier_run > kWindow)
      return false;
    *this = TauBEstimator{};
    settings_ = s;
    return true;
  }

  /// One echo, carried by an operator packet stamped `packet_time_ns` (operator
  /// clock, the receiver's correction `correction_ns` already added) that
  /// arrived at robot time `arrival_ns`; `last_sent_ns` is the robot time of
  /// the newest feedback packet the robot has sent.
  EchoStatus add(const Echo& e, std::int64_t packet_time_ns, std::int64_t correction_ns, std::int64_t arrival_ns,
                 std::int64_t last_sent_ns) noexcept {
    ++counters_.echoes;
    if (!e.present) return count(EchoStatus::kNone);
    switch (seq_.classify(e.sequence)) {
      case SequenceWindow<kSeqWindow>::Class::kBehind: return count(EchoStatus::kOld);
      case SequenceWindow<kSeqWindow>::Class::kSeen: return count(EchoStatus::kRepeated);
      case SequenceWindow<kSeqWindow>::Class::kNew: break;
    }
    const std::int64_t o1 = saturatingAdd(e.arrival_ns, correction_ns);
    const std::int64_t sample = saturatingSub(o1, e.robot_time_ns);           // tau_b, synchronised clocks
    const std::int64_t there_back = saturatingSub(arrival_ns, e.robot_time_ns);  // r3 - t0
    const std::int64_t at_operator = saturatingSub(packet_time_ns, o1);        // o2 - o1
    if (saturated(o1) || saturated(sample) || saturated(there_back) || saturated(at_operator)) return count(EchoStatus::kWrap);
    const std::int64_t rtt = saturatingSub(there_back, at_operator);
    if (saturated(rtt)) return count(EchoStatus::kWrap);
    if (e.robot_time_ns > last_sent_ns || e.robot_time_ns > arrival_ns || at_operator < -settings_.future_tolerance_ns ||
        sample < -settings_.future_tolerance_ns)
      return count(EchoStatus::kFuture);
    if (sample > settings_.max_delay_ns || rtt > saturatingAdd(settings_.max_delay_ns, settings_.max_delay_ns)) return count(EchoStatus::kStale);
    seq_.mark(e.sequence);
    last_rtt_ns_ = rtt;
    last_sample_ns_ = sample;
    if (valid()) {
      std::int64_t tmp[kWindow];
      std::copy(window_, window_ + count_, tmp);
      const std::int64_t med = medianOf(tmp, count_);
      for (int i = 0; i < count_; ++i) tmp[i] = absDiff(window_[i], med);
      const double mad = static_cast<double>(medianOf(tmp, count_));
      const double t = settings_.outlier_sigmas * 1.4826 * mad;  // 1.4826 MAD: a normal's standard deviation
      const std::int64_t tol = std::max<std::int64_t>(settings_.outlier_min_ns, t < 4e18 ? static_cast<std::int64_t>(t) : INT64_MAX / 2);
      if (absDiff(sample, med) > tol) {
        run_[run_count_++] = sample;
        if (run_count_ < settings_.outlier_run) return count(EchoStatus::kOutlier);
        // The return delay changed: the run replaces the window.
        count_ = next_ = 0;
        for (int i = 0; i < run_count_; ++i) push(run_[i]);
        run_count_ = 0;
        ++counters_.restarts;
        ntp_[ntp_next_] = rtt / 2;
        ntp_next_ = (ntp_next_ + 1) % kWindow;
        ntp_count_ = std::min(ntp_count_ + 1, kWindow);
        return count(EchoStatus::kAccepted);
      }
    }
    run_count_ = 0;
    push(sample);
    ntp_[ntp_next_] = rtt / 2;  // NTP: symmetric path assumed
    ntp_next_ = (ntp_next_ + 1) % kWindow;
    ntp_count_ = std::min(ntp_count_ + 1, kWindow);
    return count(EchoStatus::kAccepted);
  }

  /// Enough samples for the estimate (else the configured tau_b is used).
  bool valid() const noexcept { return count_ >= settings_.min_samples; }
  int samples() const noexcept { return count_; }
  /// Median of the window [ns] (0 if empty).
  std::int64_t estimateNs() const noexcept { return medianCopy(window_, count_); }
  /// The NTP-style estimate RTT / 2 (median over the window; assumes tau_b = tau_f).
  std::int64_t ntpEstimateNs() const noexcept { return medianCopy(ntp_, ntp_count_); }
  std::int64_t lastSampleNs() const noexcept { return last_sample_ns_; }
  std::int64_t lastRttNs() const noexcept { return last_rtt_ns_; }
  const TauBCounters& counters() const noexcept { return counters_; }

 private:
  static bool saturated(std::int64_t v) noexcept { return v == INT64_MAX || v == INT64_MIN; }
  static std::int64_t absDiff(std::int64_t a, std::int64_t b) noexcept {
    const std::int64_t d = saturatingSub(a, b);
    return d < 0 ? saturatingSub(0, d) : d;
  }
  static std::int64_t medianOf(std::int64_t* v, int n) noexcept { return detail::medianOf(v, n); }
  static std::int64_t medianCopy(const std::int64_t* w, int n) noexcept {
    if (n == 0) return 0;
    std::int64_t tmp[kWindow];
    std::copy(w, w + n, tmp);
    return detail::medianOf(tmp, n);
  }
  void push(std::int64_t s) noexcept {
    window_[next_] = s;
    next_ = (next_ + 1) % kWindow;
    count_ = std::min(count_ + 1, kWindow);
  }
  EchoStatus count(EchoStatus s) noexcept {
    switch (s) {
      case EchoStatus::kAccepted: ++counters_.accepted; break;
      case EchoStatus::kNone: ++counters_.none; break;
      case EchoStatus::kRepeated: ++counters_.repeated; break;
      case EchoStatus::kOld: ++counters_.old; break;
      case EchoStatus::kWrap: ++counters_.wrap; break;
      case EchoStatus::kFuture: ++counters_.future; break;
      case EchoStatus::kStale: ++counters_.stale; break;
      case EchoStatus::kOutlier: ++counters_.outlier; break;
    }
    return s;
  }

  TauBSettings settings_;
  TauBCounters counters_;
  std::int64_t window_[kWindow] = {};
  int count_ = 0, next_ = 0;
  std::int64_t ntp_[kWindow] = {};
  int ntp_count_ = 0, ntp_next_ = 0;
  std::int64_t run_[kRunMax] = {};
  int run_count_ = 0;
  SequenceWindow<kSeqWindow> seq_;
  std::int64_t last_rtt_ns_ = 0, last_sample_ns_ = 0;
};

}  // namespace prescient::link
