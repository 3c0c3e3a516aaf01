#include "prescient/link/feedback.hpp"

namespace prescient::link {

namespace detail {
std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc) noexcept {
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}
std::uint32_t crc32Doubles(const double* v, int n) noexcept {
  std::uint32_t crc = 0;
  for (int i = 0; i < n; ++i) {
    std::uint8_t b[8];
    putU64(b, doubleBits(v[i]));
    crc = crc32(b, 8, crc);
  }
  return crc;
}
}  // namespace detail

std::size_t encodeFeedback(const Feedback& f, const Key& key, std::uint8_t* out, std::size_t capacity) noexcept {
  const std::size_t n = kFeedbackPacketBytes;
  if (out == nullptr || capacity < n || !key.valid() || f.mode >= kMaxMode) return 0;
  out[0] = 'P'; out[1] = 'R'; out[2] = 'S'; out[3] = 'C';
  out[4] = kPacketVersion;
  out[5] = static_cast<std::uint8_t>(PacketType::kRobotFeedback);
  out[6] = 0;
  out[7] = 0;
  detail::putU32(out + 8, f.sequence);
  detail::putU64(out + 12, static_cast<std::uint64_t>(f.robot_time_ns));
  out[kHeaderBytes] = f.mode;
  out[kHeaderBytes + 1] = out[kHeaderBytes + 2] = out[kHeaderBytes + 3] = 0;
  detail::putU32(out + kHeaderBytes + 4, f.posture_crc);
  if (!detail::mac(key, out, n - kMacBytes, out + n - kMacBytes)) return 0;
  return n;
}

DecodeStatus decodeFeedback(const std::uint8_t* in, std::size_t size, const Key& key, Feedback& out) noexcept {
  Header h;
  const DecodeStatus hs = readHeaderUnauthenticated(in, size, h);
  if (hs != DecodeStatus::kOk) return hs;
  const std::size_t n = kHeaderBytes + 8u * h.values + trailerBytes(h.type) + kMacBytes;  // == size
  if (!detail::verify(key, in, n - kMacBytes, in + n - kMacBytes)) return DecodeStatus::kBadMac;
  if (h.reserved != 0) return DecodeStatus::kBadReserved;
  if (h.type != static_cast<std::uint8_t>(PacketType::kRobotFeedback)) return DecodeStatus::kWrongType;
  if (h.values != 0) return DecodeStatus::kWrongChannelCount;
  const std::uint8_t* t = in + kHeaderBytes;
  if (t[0] >= kMaxMode || t[1] != 0 || t[2] != 0 || t[3] != 0) return DecodeStatus::kBadTrailer;
  Feedback f;
  f.sequence = h.sequence;
  f.robot_time_ns = h.time_ns;
  f.mode = t[0];
  f.posture_crc = detail::getU32(t + 4);
  out = f;
  return DecodeStatus::kOk;
}

InitStatus FeedbackReceiver::init(const FeedbackReceiverSettings& s) noexcept {
  initialised_ = false;
  if (!s.key.valid()) return InitStatus::kNoKey;
  if (s.max_age_ns <= 0 || s.future_tolerance_ns < 0) return InitStatus::kInvalidSettings;
  if (!cryptoInit()) return InitStatus::kCryptoInitFailed;
  settings_ = s;
  counters_ = FeedbackCounters{};
  echo_ = Echo{};
  newest_ = Feedback{};
  initialised_ = true;
  return InitStatus::kOk;
}

FeedbackStatus FeedbackReceiver::receive(const std::uint8_t* bytes, std::size_t size, std::int64_t now_ns) noexcept {
  ++counters_.received;
  if (!initialised_) {
    ++counters_.not_initialised;
    return FeedbackStatus::kNotInitialised;
  }
  Feedback f;
  switch (decodeFeedback(bytes, size, settings_.key, f)) {
    case DecodeStatus::kOk: break;
    case DecodeStatus::kBadMac: ++counters_.bad_mac; return FeedbackStatus::kUnauthentic;
    case DecodeStatus::kTruncated:
    case DecodeStatus::kTooLong:
    case DecodeStatus::kBadMagic:
    case DecodeStatus::kWrongVersion: ++counters_.undecodable; return FeedbackStatus::kUndecodable;
    default: ++counters_.malformed; return FeedbackStatus::kMalformed;
  }
  const std::int64_t age = saturatingSub(now_ns, f.robot_time_ns);  // synchronised clocks (S8)
  if (age > settings_.max_age_ns) {  // also every saturated difference
    ++counters_.stale;
    return FeedbackStatus::kStale;
  }
  if (age < -settings_.future_tolerance_ns) {
    ++counters_.future;
    return FeedbackStatus::kFuture;
  }
  if (echo_.present) {
    // The echo is the most recently *arrived* feedback, not the newest by
    // sequence: echoing the newest would favour the packets that overtook
    // others, i.e. the short delays (measured: -16 ms at 20 ms return jitter).
    const std::int64_t d = detail::serialDiff(f.sequence, newest_.sequence);  // wraps with the uint32 sequence
    if (d == 0 || f.sequence == echo_.sequence || d <= -kOrderWindow) {
      ++counters_.old;  // a duplicate, or older than the order window
      return FeedbackStatus::kOld;
    }
    if ((d > 0 && f.robot_time_ns <= newest_.robot_time_ns) || (d < 0 && f.robot_time_ns >= newest_.robot_time_ns)) {
      ++counters_.regression;  // sequence and robot time disagree
      return FeedbackStatus::kRegression;
    }
  }
  if (!echo_.present || detail::serialDiff(f.sequence, newest_.sequence) > 0) newest_ = f;
  echo_.present = true;
  echo_.sequence = f.sequence;
  echo_.robot_time_ns = f.robot_time_ns;
  echo_.arrival_ns = now_ns;
  ++counters_.accepted;
  return FeedbackStatus::kAccepted;
}

const char* toString(FeedbackStatus s) noexcept {
  switch (s) {
    case FeedbackStatus::kAccepted: return "accepted";
    case FeedbackStatus::kUndecodable: return "undecodable";
    case FeedbackStatus::kUnauthentic: return "bad MAC";
    case FeedbackStatus::kMalformed: return "malformed";
    case FeedbackStatus::kStale: return "stale";
    case FeedbackStatus::kFuture: return "future";
    case FeedbackStatus::kOld: return "old";
    case FeedbackStatus::kRegression: return "regression";
    case FeedbackStatus::kNotInitialised: return "not initialised";
  }
  return "?";
}

const char* toString(EchoStatus s) noexcept {
  switch (s) {
    case EchoStatus::kAccepted: return "accepted";
    case EchoStatus::kNone: return "no echo";
    case EchoStatus::kRepeated: return "repeated";
    case EchoStatus::kOld: return "old";
    case EchoStatus::kWrap: return "wrap (overflow)";
    case EchoStatus::kFuture: return "future";
    case EchoStatus::kStale: return "stale";
    case EchoStatus::kOutlier: return "outlier";
  }
  return "?";
}

}  // namespace prescient::link
