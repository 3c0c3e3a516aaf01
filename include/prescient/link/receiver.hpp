#pragma once
// Robot side of the operator link: authentication, replay protection, timing
// validation, a fixed-capacity reorder buffer by operator timestamp, a queue
// of late packets, and the forward delay of every packet (S8: tau_f = robot
// clock at arrival - operator timestamp; the clocks are assumed synchronised,
// as with NTP in the paper, up to the clock-step correction below).
//
// Every datagram ends in exactly one class, each with its counter:
//   undecodable   truncated, too_long, bad_magic, wrong_version (framing)
//   unauthentic   bad_mac: the HMAC-SHA-512-256 tag (crypto_auth) does not
//                 verify with the provisioned key. Nothing of such a packet
//                 is looked at further; it never reaches the controller.
//   authentic but malformed: bad_reserved, wrong_type, wrong_channels, non_finite, bad_trailer (echo)
//   replay protection (time window, then sequence window):
//     stale       older than max_age_ns (robot now - operator time), also
//                 every time difference that would overflow (F2)
//     duplicate   sequence number already seen among the last kSeqWindow
//                 (network duplicates and replays look the same)
//     replayed    sequence number older than the window (unless it is a
//                 sequence restart: a fresh packet newer in time than the stream)
//     future      operator time beyond robot now + future_tolerance_ns
//   accepted      held for hold_ns, then delivered by drain() in timestamp order
//   late          older than a packet drain() already delivered: queued for
//                 drainLate() (capacity kLateCapacity, late_overflow drops the oldest)
//   suspect       held aside (see F6 below) until it is vindicated (then
//                 accepted or late) or condemned (outlier)
//   overflow      the reorder buffer was full: its oldest packet was dropped
//
// F6, bounded recovery from one bad timestamp and from clock steps:
//  * The delay reference: median and MAD of the offset (robot arrival -
//    operator time) of the last kRefWindow consistent packets. Once it has
//    kRefMin samples, a packet whose offset is below the median by more than
//    tol = max(ahead_min_ns, ahead_sigmas * 1.4826 * MAD) is "ahead of the
//    stream" (network delay cannot make a packet early), as is one with an
//    older sequence number but a later time than the stream's head.
//    Such a packet is a suspect: it does not advance the head or the last
//    delivered time. A later-sequence packet stamped later vindicates it
//    (a real drop of the delay: delivered one packet later); one stamped
//    earlier (or an earlier-sequence packet stamped later) condemns it; after
//    suspect_timeout_ns, or when kSuspects are waiting, it is condemned.
//    One bad timestamp therefore costs no genuine packet; one below the
//    tolerance can make at most tol / packet period genuine packets late
//    (handed to drainLate), and the resync below bounds that too.
//  * A clock step (operator or robot clock, either direction): packets from
//    the future, or with a newer sequence number but a time at or before
//    the head's ("regression"), or stale with a newer sequence number, are
//    anomalies. resync_packets of them in a row (no consistent packet in
//    between), with increasing sequence numbers, offsets within
//    max(resync_spread_ns, 2 tol) of each other and spanning at least
//    resync_after_ns of arrival time, resynchronise: if the reference is
//    established and their median offset differs from it by more than tol,
//    the difference is added to the clock correction (every later operator
//    time is corrected by it, so delivered times and tau_f stay continuous);
//    else (no established reference, e.g. a bad first packet) the reference
//    is re-learned from them. The head and the last delivered time are reset
//    to the run's newest packet; packets held from before are delivered at
//    the next drain(), before any later one, and every packet accepted
//    after the resync carries the next Delivered::epoch (an operator
//    sequence restart starts one too). Delivered times and tau_f stay
//    continuous in the robot's clock (an operator step is hidden; a robot
//    clock step moves the delivered times with the robot's clock). Bound: with packets every P ns, normal
//    delivery resumes at most resync_after_ns + 2 P after the step (defaults
//    at 50 Hz: 240 ms); the packets in between are dropped (stale/future)
//    or late-queued. A robot clock step forward below max_age_ns looks like
//    a longer delay (accepted, tau_f grows); a step back below tol is not
//    corrected (delivered times may step back by less than tol).
//
// Bounded work: receive() O(kCapacity + kRefWindow + kSuspects), drain()
// O(kCapacity + kSuspects), no allocation, no crypto initialisation per
// packet (init() does it). Every int64 time difference is saturating.
#include <algorithm>
#include <cstdint>

#include "prescient/link/packet.hpp"
#include "prescient/link/sequence_window.hpp"

namespace prescient::link {

struct ReceiverSettings {
  Key key;                                        // required: init() refuses a missing key
  std::int64_t hold_ns = 30'000'000;              // reorder window after arrival
  std::int64_t future_tolerance_ns = 50'000'000;  // clock-sync tolerance
  std::int64_t max_age_ns = 4'000'000'000;        // older packets are stale (time window of the replay protection)
  std::int64_t ahead_min_ns = 20'000'000;         // least "ahead of the stream" tolerance
  double ahead_sigmas = 6.0;                      // tolerance in robust standard deviations of the offset
  int resync_packets = 5;                         // K anomalous packets in a row ...
  std::int64_t resync_after_ns = 200'000'000;     // ... spanning at least this much arrival time
  std::int64_t resync_spread_ns = 500'000'000;    // ... with offsets this close (or 2 tol)
  std::int64_t suspect_timeout_ns = 500'000'000;  // a suspect not vindicated by then is condemned
};

enum class InitStatus { kOk = 0, kNoKey, kInvalidSettings, kCryptoInitFailed };
const char* toString(InitStatus s) noexcept;

struct ReceiverCounters {
  std::uint64_t received = 0, delivered = 0, late = 0, late_delivered = 0;
  // decode (framing, then authenticity, then contents)
  std::uint64_t truncated = 0, too_long = 0, bad_magic = 0, wrong_version = 0, bad_mac = 0;
  std::uint64_t bad_reserved = 0, wrong_type = 0, wrong_channels = 0, non_finite = 0, bad_trailer = 0;
  // authentic, rejected
  std::uint64_t stale = 0, duplicate = 0, replayed = 0, future = 0, outlier = 0, overflow = 0, late_overflow = 0;
  std::uint64_t not_initialised = 0;
  // events (not drops)
  std::uint64_t suspects = 0, vindicated = 0, resyncs = 0, sequence_restarts = 0;
  std::uint64_t undecodable() const noexcept {
    return truncated + too_long + bad_magic + wrong_version + bad_mac + bad_reserved + wrong_type + wrong_channels + non_finite + bad_trailer;
  }
  /// Every datagram that will never be delivered (by drain() or drainLate()).
  std::uint64_t dropped() const noexcept {
    return undecodable() + stale + duplicate + replayed + future + outlier + overflow + late_overflow + not_initialised;
  }
};

enum class ReceiveStatus {
  kAccepted = 0,   // held; drain() delivers it
  kLate,           // queued for drainLate()
  kSuspect,        // held aside until vindicated or condemned (F6)
  kUndecodable,    // framing or contents (see DecodeStatus)
  kUnauthentic,    // bad MAC
  kStale,
  kDuplicate,
  kReplayed,
  kFuture,
  kNotInitialised,
};
const char* toString(ReceiveStatus s) noexcept;

template <int kChannels>
struct Delivered {
  Packet<kChannels> packet;          // operator_time_ns corrected by correction_ns
  std::int64_t arrival_ns = 0;       // robot clock
  std::int64_t tau_f_ns = 0;         // (S8), saturating
  std::int64_t correction_ns = 0;    // clock-step correction added to the packet's own time
  // Timeline: incremented by every resync and every operator sequence restart.
  // Along drain()'s stream epochs never decrease, and within one epoch the
  // timestamps never decrease; across an epoch change they may step either way
  // (a clock step that is not corrected, e.g. both clocks stepping together).
  std::uint32_t epoch = 0;
};

namespace detail {
/// Median of v[0, n) (upper median), partially reorders v.
inline std::int64_t medianOf(std::int64_t* v, int n) noexcept {
  std::nth_element(v, v + n / 2, v + n);
  return v[n / 2];
}
}  // namespace detail

template <int kChannels, int kCapacity = 64>
class Receiver {
 public:
  static constexpr int kSeqWindow = 256;    // replay window (5 s at 50 Hz)
  static constexpr int kLateCapacity = 32;
  static constexpr int kSuspects = 8;
  static constexpr int kRefWindow = 32, kRefMin = 16;
  static constexpr int kMaxRun = 16;

  Receiver() noexcept = default;

  /// Validates the settings, initialises libsodium and resets every state.
  [[nodiscard]] InitStatus init(const ReceiverSettings& s) noexcept {
    initialised_ = false;
    if (!s.key.valid()) return InitStatus::kNoKey;
    if (s.hold_ns < 0 || s.future_tolerance_ns < 0 || s.max_age_ns <= 0 || s.ahead_min_ns < 0 || !(s.ahead_sigmas > 0) ||
        s.resync_packets < 1 || s.resync_packets > kMaxRun || s.resync_after_ns < 0 || s.resync_spread_ns < 0 || s.suspect_timeout_ns < 0)
      return InitStatus::kInvalidSettings;
    if (!cryptoInit()) return InitStatus::kCryptoInitFailed;
    settings_ = s;
    counters_ = ReceiverCounters{};
    count_ = flush_ = late_head_ = late_count_ = suspect_count_ = ref_count_ = ref_next_ = run_count_ = 0;
    seq_ = SequenceWindow<kSeqWindow>{};
    have_head_ = has_delivered_ = false;
    head_seq_ = 0;
    head_t_ = last_delivered_ns_ = correction_ns_ = 0;
    epoch_ = 0;
    resync_floor_ = false;
    initialised_ = true;
    return InitStatus::kOk;
  }
  bool initialised() const noexcept { return initialised_; }

  /// One datagram arrived at robot time `now_ns`.
  ReceiveStatus receive(const std::uint8_t* bytes, std::size_t size, std::int64_t now_ns,
                        DecodeStatus* decode_status = nullptr) noexcept {
    ++counters_.received;
    if (!initialised_) {
      ++counters_.not_initialised;
      return ReceiveStatus::kNotInitialised;
    }
    Packet<kChannels> p;
    const DecodeStatus ds = decode<kChannels>(bytes, size, settings_.key, p);
    if (decode_status) *decode_status = ds;
    switch (ds) {
      case DecodeStatus::kOk: break;
      case DecodeStatus::kTruncated: ++counters_.truncated; return ReceiveStatus::kUndecodable;
      case DecodeStatus::kTooLong: ++counters_.too_long; return ReceiveStatus::kUndecodable;
      case DecodeStatus::kBadMagic: ++counters_.bad_magic; return ReceiveStatus::kUndecodable;
      case DecodeStatus::kWrongVersion: ++counters_.wrong_version; return ReceiveStatus::kUndecodable;
      case DecodeStatus::kBadMac: ++counters_.bad_mac; return ReceiveStatus::kUnauthentic;
      case DecodeStatus::kBadReserved: ++counters_.bad_reserved; return ReceiveStatus::kUndecodable;
      case DecodeStatus::kWrongType: ++counters_.wrong_type; return ReceiveStatus::kUndecodable;
      case DecodeStatus::kWrongChannelCount: ++counters_.wrong_channels; return ReceiveStatus::kUndecodable;
      case DecodeStatus::kNonFinite: ++counters_.non_finite; return ReceiveStatus::kUndecodable;
      case DecodeStatus::kBadTrailer: ++counters_.bad_trailer; return ReceiveStatus::kUndecodable;
    }
    expireSuspects(now_ns);
    const std::int64_t raw_t = p.operator_time_ns;
    p.operator_time_ns = saturatingAdd(raw_t, correction_ns_);
    std::int64_t offset = saturatingSub(now_ns, p.operator_time_ns);
    const std::int64_t head_diff = have_head_ ? detail::serialDiff(p.sequence, head_seq_) : 0;  // > 0: newer than the head

    // ---- time window, then sequence window (replay protection) ----
    if (offset > settings_.max_age_ns) {  // also every saturated difference (F2)
      ++counters_.stale;
      if (head_diff > 0 && seqClass(p.sequence) == kSeqNew) (void)runAdd(offset, now_ns, p.sequence);
      return ReceiveStatus::kStale;
    }
    const int sc = seqClass(p.sequence);
    if (sc == kSeqSeen) {
      ++counters_.duplicate;
      return ReceiveStatus::kDuplicate;
    }
    if (sc == kSeqBehindWindow) {
      // A fresh packet newer in time than the stream's head: the operator restarted its sequence.
      if (offset >= -settings_.future_tolerance_ns && have_head_ && p.operator_time_ns > head_t_) {
        seq_.reset();
        have_head_ = false;
        ++counters_.sequence_restarts;
        flush_ = count_;  // the old stream's held packets go first (their own epoch)
        ++epoch_;
      } else {
        ++counters_.replayed;
        return ReceiveStatus::kReplayed;
      }
    }
    if (offset < -settings_.future_tolerance_ns) {
      ++counters_.future;
      if (seqIsAfterRun(p.sequence)) (void)runAdd(offset, now_ns, p.sequence);
      return ReceiveStatus::kFuture;
    }

    // ---- authentic, fresh, new sequence number: markSeq from here on ----
    const bool regression = have_head_ && head_diff > 0 && p.operator_time_ns <= head_t_;
    const bool older_but_later = have_head_ && head_diff < 0 && p.operator_time_ns >= head_t_;
    markSeq(p.sequence);
    if (regression) {
      if (runAdd(offset, now_ns, p.sequence)) {
        // Resynchronised on this packet: it is consistent in the new epoch.
        p.operator_time_ns = saturatingAdd(raw_t, correction_ns_);
        offset = saturatingSub(now_ns, p.operator_time_ns);
        have_head_ = false;
        return acceptConsistent(p, now_ns, offset);
      }
      return accept(p, now_ns, offset);
    }
    std::int64_t tol = 0;
    const bool ref = reference(&tol);
    if (older_but_later || (ref && offset < saturatingSub(ref_median_, tol))) {
      // Ahead of the stream (F6): held aside; newer packets decide.
      resolveSuspects(p.sequence, p.operator_time_ns);  // this one may vindicate older suspects (a delay drop)
      holdSuspect(p, now_ns, offset);
      return ReceiveStatus::kSuspect;
    }
    run_count_ = 0;  // a consistent packet ends any run of anomalies
    resolveSuspects(p.sequence, p.operator_time_ns);
    return acceptConsistent(p, now_ns, offset);
  }

  /// Delivers, oldest timestamp first, every held packet whose hold has
  /// expired (and every older one held with it). Returns how many were written.
  int drain(std::int64_t now_ns, Delivered<kChannels>* out, int max) noexcept {
    if (!initialised_ || out == nullptr || max <= 0) return 0;
    expireSuspects(now_ns);
    // The newest expired packet decides: everything older goes with it.
    // Packets held from before a resync (the first flush_) go first, without hold.
    int last = flush_ - 1;
    for (int i = flush_; i < count_; ++i)
      if (saturatingSub(now_ns, held_[i].arrival_ns) >= settings_.hold_ns) last = i;
    const int n = std::min(last + 1, max);
    flush_ = std::max(0, flush_ - n);
    for (int i = 0; i < n; ++i) {
      out[i] = held_[i];
      last_delivered_ns_ = held_[i].packet.operator_time_ns;
      has_delivered_ = true;
    }
    for (int i = n; i < count_; ++i) held_[i - n] = held_[i];
    count_ -= n;
    counters_.delivered += static_cast<std::uint64_t>(n);
    return n;
  }

  /// Hands out the late packets (authentic, new, not stale, but older than a
  /// packet drain() already delivered), oldest arrival first, at once (no hold).
  int drainLate(Delivered<kChannels>* out, int max) noexcept {
    if (!initialised_ || out == nullptr || max <= 0) return 0;
    const int n = std::min(late_count_, max);
    for (int i = 0; i < n; ++i) {
      out[i] = late_[late_head_];
      late_head_ = (late_head_ + 1) % kLateCapacity;
    }
    late_count_ -= n;
    counters_.late_delivered += static_cast<std::uint64_t>(n);
    return n;
  }

  const ReceiverCounters& counters() const noexcept { return counters_; }
  int held() const noexcept { return count_; }
  int lateQueued() const noexcept { return late_count_; }
  int suspectsHeld() const noexcept { return suspect_count_; }
  /// The clock-step correction added to every operator time (F6 resync).
  std::int64_t clockCorrectionNs() const noexcept { return correction_ns_; }
  const ReceiverSettings& settings() const noexcept { return settings_; }

 private:
  enum { kSeqNew = 0, kSeqSeen = 1, kSeqBehindWindow = 2 };
  struct Suspect {
    Delivered<kChannels> d;
    std::int64_t offset;
  };
  struct RunEntry {
    std::int64_t offset, arrival;
    std::uint32_t seq;
  };

  // ---- sequence window (replay protection) ----
  int seqClass(std::uint32_t seq) const noexcept {
    switch (seq_.classify(seq)) {
      case SequenceWindow<kSeqWindow>::Class::kSeen: return kSeqSeen;
      case SequenceWindow<kSeqWindow>::Class::kBehind: return kSeqBehindWindow;
      case SequenceWindow<kSeqWindow>::Class::kNew: break;
    }
    return kSeqNew;
  }
  void markSeq(std::uint32_t seq) noexcept { seq_.mark(seq); }

  // ---- delay reference (F6) ----
  bool reference(std::int64_t* tol) noexcept {
    if (ref_count_ < kRefMin) return false;
    std::int64_t tmp[kRefWindow];
    std::copy(ref_, ref_ + ref_count_, tmp);
    ref_median_ = detail::medianOf(tmp, ref_count_);
    for (int i = 0; i < ref_count_; ++i) {
      const std::int64_t d = saturatingSub(ref_[i], ref_median_);
      tmp[i] = d < 0 ? saturatingSub(0, d) : d;
    }
    const double mad = static_cast<double>(detail::medianOf(tmp, ref_count_));
    const double t = settings_.ahead_sigmas * 1.4826 * mad;  // 1.4826 MAD: the standard deviation of a normal
    *tol = std::max<std::int64_t>(settings_.ahead_min_ns, t < 4e18 ? static_cast<std::int64_t>(t) : INT64_MAX / 2);
    return true;
  }
  void addReference(std::int64_t offset) noexcept {
    ref_[ref_next_] = offset;
    ref_next_ = (ref_next_ + 1) % kRefWindow;
    ref_count_ = std::min(ref_count_ + 1, kRefWindow);
  }

  // ---- anomaly runs and resync (F6) ----
  bool seqIsAfterRun(std::uint32_t seq) const noexcept {
    return run_count_ == 0 || detail::serialDiff(seq, run_[run_count_ - 1].seq) > 0;
  }
  /// Adds an anomalous packet; returns true if it completed a resync.
  bool runAdd(std::int64_t offset, std::int64_t arrival, std::uint32_t seq) noexcept {
    if (!seqIsAfterRun(seq)) return false;
    if (run_count_ == kMaxRun) {
      for (int i = 1; i < run_count_; ++i) run_[i - 1] = run_[i];
      --run_count_;
    }
    run_[run_count_++] = RunEntry{offset, arrival, seq};
    std::int64_t tol = 0;
    const bool ref = reference(&tol);
    const std::int64_t spread = std::max(settings_.resync_spread_ns, ref ? saturatingAdd(tol, tol) : 0);
    std::int64_t lo = offset, hi = offset;
    for (int i = 0; i < run_count_; ++i) {
      lo = std::min(lo, run_[i].offset);
      hi = std::max(hi, run_[i].offset);
    }
    if (saturatingSub(hi, lo) > spread) {  // not one consistent epoch: start again from this packet
      run_[0] = run_[run_count_ - 1];
      run_count_ = 1;
    }
    if (run_count_ < settings_.resync_packets || saturatingSub(arrival, run_[0].arrival) < settings_.resync_after_ns) return false;
    std::int64_t tmp[kMaxRun];
    for (int i = 0; i < run_count_; ++i) tmp[i] = run_[i].offset;
    const std::int64_t run_median = detail::medianOf(tmp, run_count_);
    if (ref) {
      const std::int64_t shift = saturatingSub(run_median, ref_median_);
      if (shift > tol || shift < -tol) correction_ns_ = saturatingAdd(correction_ns_, shift);
    } else {
      ref_count_ = ref_next_ = 0;  // the reference was not established: learn it from this run
      for (int i = 0; i < run_count_; ++i) addReference(run_[i].offset);
    }
    // The run's packets were counted in their classes; from now on the stream continues from its newest.
    run_count_ = 0;
    have_head_ = false;  // set by the caller (regression) or by the next consistent packet
    resync_floor_ = true;  // the next consistent packet may be at or before the last delivered time
    flush_ = count_;       // the packets held now are delivered first, at the next drain()
    ++epoch_;              // ... in their own epoch; the packets accepted from now on in the next
    ++counters_.resyncs;
    return true;
  }

  // ---- suspects (F6) ----
  void holdSuspect(const Packet<kChannels>& p, std::int64_t now_ns, std::int64_t offset) noexcept {
    if (suspect_count_ == kSuspects) condemn(0);
    Suspect& s = suspects_[suspect_count_++];
    s.d.packet = p;
    s.d.arrival_ns = now_ns;
    s.d.tau_f_ns = offset;
    s.d.correction_ns = correction_ns_;
    s.offset = offset;
    ++counters_.suspects;
  }
  void condemn(int i) noexcept {
    ++counters_.outlier;
    for (int k = i + 1; k < suspect_count_; ++k) suspects_[k - 1] = suspects_[k];
    --suspect_count_;
  }
  void expireSuspects(std::int64_t now_ns) noexcept {
    for (int i = 0; i < suspect_count_;) {
      if (saturatingSub(now_ns, suspects_[i].d.arrival_ns) > settings_.suspect_timeout_ns) condemn(i);
      else ++i;
    }
  }
  /// A packet (seq, t) judges the suspects: later sequence and later time vindicates,
  /// later sequence but not later time (or earlier sequence but not earlier time) condemns.
  void resolveSuspects(std::uint32_t seq, std::int64_t t) noexcept {
    for (int i = 0; i < suspect_count_;) {
      const Suspect& s = suspects_[i];
      const std::int64_t d = detail::serialDiff(seq, s.d.packet.sequence);
      if (d > 0 && t > s.d.packet.operator_time_ns) {
        const Suspect v = s;
        for (int k = i + 1; k < suspect_count_; ++k) suspects_[k - 1] = suspects_[k];
        --suspect_count_;
        ++counters_.vindicated;
        (void)acceptConsistent(v.d.packet, v.d.arrival_ns, v.offset);
      } else if ((d > 0 && t <= s.d.packet.operator_time_ns) || (d < 0 && t >= s.d.packet.operator_time_ns)) {
        condemn(i);
      } else {
        ++i;
      }
    }
  }

  // ---- acceptance ----
  ReceiveStatus acceptConsistent(const Packet<kChannels>& p, std::int64_t arrival, std::int64_t offset) noexcept {
    addReference(offset);
    if (resync_floor_) {
      if (has_delivered_ && last_delivered_ns_ >= p.operator_time_ns) last_delivered_ns_ = saturatingSub(p.operator_time_ns, 1);
      resync_floor_ = false;
    }
    if (!have_head_ || detail::serialDiff(p.sequence, head_seq_) > 0) {
      head_seq_ = p.sequence;
      head_t_ = p.operator_time_ns;
      have_head_ = true;
    }
    return accept(p, arrival, offset);
  }
  ReceiveStatus accept(const Packet<kChannels>& p, std::int64_t arrival, std::int64_t offset) noexcept {
    Delivered<kChannels> d;
    d.packet = p;
    d.arrival_ns = arrival;
    d.tau_f_ns = offset;  // (S8), saturating
    d.correction_ns = correction_ns_;
    d.epoch = epoch_;
    if (has_delivered_ && p.operator_time_ns <= last_delivered_ns_) {
      ++counters_.late;
      if (late_count_ == kLateCapacity) {  // the oldest late packet goes
        late_head_ = (late_head_ + 1) % kLateCapacity;
        --late_count_;
        ++counters_.late_overflow;
      }
      late_[(late_head_ + late_count_) % kLateCapacity] = d;
      ++late_count_;
      return ReceiveStatus::kLate;
    }
    if (count_ == kCapacity) {
      // Full (drain() not called for a long time): drop the oldest held packet.
      ++counters_.overflow;
      for (int i = 1; i < count_; ++i) held_[i - 1] = held_[i];
      --count_;
      flush_ = std::max(0, flush_ - 1);
    }
    // Insert sorted by operator timestamp (bounded: kCapacity moves), after
    // the packets held from before a resync (their times are another epoch's).
    int i = count_;
    while (i > flush_ && held_[i - 1].packet.operator_time_ns > p.operator_time_ns) {
      held_[i] = held_[i - 1];
      --i;
    }
    held_[i] = d;
    ++count_;
    return ReceiveStatus::kAccepted;
  }

  ReceiverSettings settings_;
  ReceiverCounters counters_;
  bool initialised_ = false;
  Delivered<kChannels> held_[kCapacity];
  int count_ = 0, flush_ = 0;
  Delivered<kChannels> late_[kLateCapacity];
  int late_head_ = 0, late_count_ = 0;
  Suspect suspects_[kSuspects];
  int suspect_count_ = 0;
  SequenceWindow<kSeqWindow> seq_;
  std::uint32_t head_seq_ = 0;
  bool have_head_ = false;
  std::int64_t head_t_ = 0;
  std::int64_t ref_[kRefWindow] = {};
  int ref_count_ = 0, ref_next_ = 0;
  std::int64_t ref_median_ = 0;
  RunEntry run_[kMaxRun] = {};
  int run_count_ = 0;
  bool resync_floor_ = false;
  std::int64_t correction_ns_ = 0;
  std::uint32_t epoch_ = 0;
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
  /// Forgets every sample (in place: no estimator copied onto the stack).
  void reset() noexcept {
    for (auto& w : window_) w = 0;
    count_ = next_ = 0;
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
