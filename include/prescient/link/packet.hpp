#pragma once
// Authenticated link frames: a documented little-endian binary format shared
// by every stream of the link (operator -> robot references now, robot ->
// operator feedback later), told apart by the type byte.
//
//   offset  size  field
//   0       4     magic "PRSC"
//   4       1     version (kPacketVersion = 3)
//   5       1     packet type (PacketType: 1 operator reference, 2 robot feedback)
//   6       1     value count N
//   7       1     reserved, 0 (a packet with a non-zero reserved byte is rejected)
//   8       4     sequence number (uint32, +1 per packet, wraps)
//   12      8     sender timestamp [ns] (int64, sender clock)
//   20      8N    values (IEEE-754 binary64), in the order of the generated tables
//   20+8N   T     the type's trailer (T = trailerBytes(type)):
//                 type 1, operator reference (T = 24), the echo of the feedback stream:
//                   +0  4  echo flags: bit 0 = an echo is present, every other bit 0
//                   +4  4  sequence number of the echoed feedback packet
//                   +8  8  its robot timestamp [ns] (robot clock)
//                   +16 8  operator time at which it arrived [ns] (operator clock)
//                   (no echo: all 24 bytes 0)
//                 type 2, robot feedback (N = 0, T = 8):
//                   +0  1  controller mode (Mode, < kMaxMode)
//                   +1  3  reserved, 0
//                   +4  4  digest of the executed posture: CRC-32 (IEEE) of
//                          the joint commands' binary64 little-endian bytes
//                 any other type: T = 0
//   20+8N+T 32    MAC = HMAC-SHA-512-256(key, bytes [0, 20+8N+T)): libsodium's
//                 crypto_auth, with the 32-byte key provisioned at init()
//
// Version 1 (CRC-32, no key) and version 2 (no trailer) are no longer
// accepted: CRC is not authentication. The MAC covers the type byte, so a packet of one stream
// cannot be replayed into another. A datagram must be exactly one packet:
// shorter is kTruncated, longer is kTooLong.
//
// decode() never trusts the input: every failure is a status, nothing is read
// past `size`, the MAC is checked (constant time, crypto_auth_verify) before
// any field is interpreted beyond the length, and no value of an unauthentic
// packet is returned. Neither encode() nor decode() allocates
// (crypto_auth keeps its HMAC state on the stack).
#include <cstddef>
#include <cstdint>

#include "prescient/common/saturating.hpp"

namespace prescient::link {

inline constexpr std::uint8_t kPacketVersion = 3;
inline constexpr std::size_t kHeaderBytes = 20;
inline constexpr std::size_t kMacBytes = 32;  // crypto_auth_BYTES (checked in packet.cpp)
inline constexpr std::size_t kKeyBytes = 32;  // crypto_auth_KEYBYTES (checked in packet.cpp)

enum class PacketType : std::uint8_t {
  kOperatorReference = 1,  // operator -> robot: the reference channels
  kRobotFeedback = 2,      // robot -> operator: robot time, mode, posture digest (feedback.hpp)
};

inline constexpr std::size_t kEchoBytes = 24;      // operator reference trailer
inline constexpr std::size_t kFeedbackBytes = 8;   // robot feedback trailer
constexpr std::size_t trailerBytes(std::uint8_t type) noexcept {
  return type == static_cast<std::uint8_t>(PacketType::kOperatorReference)
             ? kEchoBytes
             : (type == static_cast<std::uint8_t>(PacketType::kRobotFeedback) ? kFeedbackBytes : 0);
}
/// Bytes of a packet of `values` values and type `type` (an operator reference by default).
constexpr std::size_t packetBytes(int values, PacketType type = PacketType::kOperatorReference) noexcept {
  return kHeaderBytes + 8u * static_cast<std::size_t>(values) + trailerBytes(static_cast<std::uint8_t>(type)) + kMacBytes;
}

enum class DecodeStatus {
  kOk = 0,
  kTruncated,          // fewer bytes than the header or than N values need
  kTooLong,            // more bytes than one packet of N values (F12)
  kBadMagic,
  kWrongVersion,
  kBadMac,             // wrong key, forged or corrupted (any bit of the packet)
  kBadReserved,        // authentic, but the reserved byte is not 0 (F12)
  kWrongType,          // authentic, but another stream's packet
  kWrongChannelCount,  // authentic, but N differs from the robot's channel set
  kNonFinite,          // authentic, but a NaN or inf value (never conditioned on)
  kBadTrailer,         // authentic, but the echo / feedback trailer is malformed (flags, reserved, mode)
};
const char* toString(DecodeStatus s) noexcept;

enum class KeyStatus { kOk = 0, kWrongSize, kAllZero, kCryptoInitFailed };
const char* toString(KeyStatus s) noexcept;

/// The link's shared secret. A default-constructed key is not valid; the only
/// way to a valid key is fromBytes(), which also initialises libsodium
/// (sodium_init, once, at init time): holding a valid Key proves that the
/// per-packet calls (crypto_auth, crypto_auth_verify) may be used.
class Key {
 public:
  Key() noexcept = default;
  [[nodiscard]] static KeyStatus fromBytes(const std::uint8_t* bytes, std::size_t size, Key& out) noexcept;
  bool valid() const noexcept { return valid_; }
  const std::uint8_t* bytes() const noexcept { return k_; }

 private:
  std::uint8_t k_[kKeyBytes] = {};
  bool valid_ = false;
};

/// sodium_init(); true when libsodium is usable. Idempotent; init time only.
[[nodiscard]] bool cryptoInit() noexcept;

/// Header fields, read without authentication: for host tools that forward
/// packets without the key (a relay). Never act on them on the robot.
struct Header {
  std::uint8_t version = 0, type = 0, values = 0, reserved = 0;
  std::uint32_t sequence = 0;
  std::int64_t time_ns = 0;
};
/// Structural checks only (size, magic, version, exact length); no MAC check.
[[nodiscard]] DecodeStatus readHeaderUnauthenticated(const std::uint8_t* in, std::size_t size, Header& out) noexcept;

/// The echo an operator packet carries: the newest feedback packet the
/// operator received (its sequence and robot timestamp) and the operator time
/// it arrived. The robot measures tau_b from it (feedback.hpp).
struct Echo {
  bool present = false;
  std::uint32_t sequence = 0;
  std::int64_t robot_time_ns = 0;
  std::int64_t arrival_ns = 0;  // operator clock
};

template <int kChannels>
struct Packet {
  std::uint32_t sequence = 0;
  std::int64_t operator_time_ns = 0;
  double channels[kChannels] = {};
  Echo echo;
};

namespace detail {
void putU32(std::uint8_t* p, std::uint32_t v) noexcept;
void putU64(std::uint8_t* p, std::uint64_t v) noexcept;
std::uint32_t getU32(const std::uint8_t* p) noexcept;
std::uint64_t getU64(const std::uint8_t* p) noexcept;
std::uint64_t doubleBits(double v) noexcept;
double bitsDouble(std::uint64_t v) noexcept;
bool isFinite(double v) noexcept;
/// Writes / reads (strictly) the operator reference trailer.
void putEcho(std::uint8_t* p, const Echo& e) noexcept;
[[nodiscard]] bool getEcho(const std::uint8_t* p, Echo& e) noexcept;
/// crypto_auth over [data, data + size) into mac[kMacBytes]; false if the key is not valid.
bool mac(const Key& key, const std::uint8_t* data, std::size_t size, std::uint8_t* mac) noexcept;
/// crypto_auth_verify (constant time); false if the key is not valid or the MAC differs.
bool verify(const Key& key, const std::uint8_t* data, std::size_t size, const std::uint8_t* mac) noexcept;
}  // namespace detail

/// Writes the packet into `out` (capacity >= packetBytes(kChannels)); returns
/// bytes written, or 0 if the key is not valid or the capacity too small.
/// The operator reference layout (values + echo trailer); `type` other than
/// kOperatorReference only for tests of the type check.
template <int kChannels>
std::size_t encode(const Packet<kChannels>& p, const Key& key, std::uint8_t* out, std::size_t capacity,
                   PacketType type = PacketType::kOperatorReference) noexcept {
  static_assert(kChannels > 0 && kChannels < 256, "channel count must fit the header's byte");
  const std::size_t n = kHeaderBytes + 8u * kChannels + kEchoBytes + kMacBytes;
  if (out == nullptr || capacity < n || !key.valid()) return 0;
  out[0] = 'P'; out[1] = 'R'; out[2] = 'S'; out[3] = 'C';
  out[4] = kPacketVersion;
  out[5] = static_cast<std::uint8_t>(type);
  out[6] = static_cast<std::uint8_t>(kChannels);
  out[7] = 0;
  detail::putU32(out + 8, p.sequence);
  detail::putU64(out + 12, static_cast<std::uint64_t>(p.operator_time_ns));
  for (int i = 0; i < kChannels; ++i) detail::putU64(out + kHeaderBytes + 8u * static_cast<std::size_t>(i), detail::doubleBits(p.channels[i]));
  detail::putEcho(out + kHeaderBytes + 8u * kChannels, p.echo);
  if (!detail::mac(key, out, n - kMacBytes, out + n - kMacBytes)) return 0;
  return n;
}

template <int kChannels>
[[nodiscard]] DecodeStatus decode(const std::uint8_t* in, std::size_t size, const Key& key, Packet<kChannels>& out,
                                  PacketType type = PacketType::kOperatorReference) noexcept {
  Header h;
  const DecodeStatus hs = readHeaderUnauthenticated(in, size, h);
  if (hs != DecodeStatus::kOk) return hs;
  const std::size_t n = kHeaderBytes + 8u * h.values + trailerBytes(h.type) + kMacBytes;  // == size (checked above)
  if (!detail::verify(key, in, n - kMacBytes, in + n - kMacBytes)) return DecodeStatus::kBadMac;
  if (h.reserved != 0) return DecodeStatus::kBadReserved;
  if (h.type != static_cast<std::uint8_t>(type)) return DecodeStatus::kWrongType;
  if (h.values != kChannels) return DecodeStatus::kWrongChannelCount;
  Packet<kChannels> p;
  p.sequence = h.sequence;
  p.operator_time_ns = h.time_ns;
  for (int i = 0; i < kChannels; ++i) {
    p.channels[i] = detail::bitsDouble(detail::getU64(in + kHeaderBytes + 8u * static_cast<std::size_t>(i)));
    if (!detail::isFinite(p.channels[i])) return DecodeStatus::kNonFinite;
  }
  if (!detail::getEcho(in + kHeaderBytes + 8u * kChannels, p.echo)) return DecodeStatus::kBadTrailer;
  out = p;
  return DecodeStatus::kOk;
}

// ---- overflow-safe time arithmetic (every int64 difference of the link) ----

// One implementation for the whole runtime (common/saturating.hpp).
using prescient::saturatingAdd;
using prescient::saturatingSub;

}  // namespace prescient::link
