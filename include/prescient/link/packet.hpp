#pragma once
// Operator -> robot packet: a documented little-endian binary format.
//
//   offset  size  field
//   0       4     magic "PRSC"
//   4       1     version (kPacketVersion)
//   5       1     channel count N
//   6       2     reserved, 0
//   8       4     sequence number (uint32, +1 per packet, wraps)
//   12      8     operator timestamp [ns] (int64, operator clock)
//   20      8N    channels (IEEE-754 binary64), in the order of the generated tables
//   20+8N   4     CRC-32 (IEEE 802.3, reflected, poly 0xEDB88320) of bytes [0, 20+8N)
//
// Sent at 50 Hz by the operator side. decode() never trusts the input: every
// failure is a status, nothing is read past `size`.
#include <cstddef>
#include <cstdint>

namespace prescient::link {

inline constexpr std::uint8_t kPacketVersion = 1;
inline constexpr std::size_t kHeaderBytes = 20;
inline constexpr std::size_t kCrcBytes = 4;

constexpr std::size_t packetBytes(int channels) noexcept {
  return kHeaderBytes + 8u * static_cast<std::size_t>(channels) + kCrcBytes;
}

enum class DecodeStatus {
  kOk = 0,
  kTruncated,          // fewer bytes than the header or than N channels need
  kBadMagic,
  kWrongVersion,
  kWrongChannelCount,  // N differs from the robot's channel set
  kBadCrc,
  kNonFinite,          // a NaN or inf channel (never conditioned on)
};

const char* toString(DecodeStatus s) noexcept;

/// CRC-32 (IEEE 802.3) of a byte range.
std::uint32_t crc32(const std::uint8_t* data, std::size_t size) noexcept;

template <int kChannels>
struct Packet {
  std::uint32_t sequence = 0;
  std::int64_t operator_time_ns = 0;
  double channels[kChannels] = {};
};

namespace detail {
void putU32(std::uint8_t* p, std::uint32_t v) noexcept;
void putU64(std::uint8_t* p, std::uint64_t v) noexcept;
std::uint32_t getU32(const std::uint8_t* p) noexcept;
std::uint64_t getU64(const std::uint8_t* p) noexcept;
std::uint64_t doubleBits(double v) noexcept;
double bitsDouble(std::uint64_t v) noexcept;
bool isFinite(double v) noexcept;
}  // namespace detail

/// Writes the packet into `out` (capacity >= packetBytes(kChannels)); returns bytes written or 0.
template <int kChannels>
std::size_t encode(const Packet<kChannels>& p, std::uint8_t* out, std::size_t capacity) noexcept {
  static_assert(kChannels > 0 && kChannels < 256, "channel count must fit the header's byte");
  const std::size_t n = packetBytes(kChannels);
  if (capacity < n) return 0;
  out[0] = 'P'; out[1] = 'R'; out[2] = 'S'; out[3] = 'C';
  out[4] = kPacketVersion;
  out[5] = static_cast<std::uint8_t>(kChannels);
  out[6] = 0; out[7] = 0;
  detail::putU32(out + 8, p.sequence);
  detail::putU64(out + 12, static_cast<std::uint64_t>(p.operator_time_ns));
  for (int i = 0; i < kChannels; ++i) detail::putU64(out + kHeaderBytes + 8u * static_cast<std::size_t>(i), detail::doubleBits(p.channels[i]));
  detail::putU32(out + n - kCrcBytes, crc32(out, n - kCrcBytes));
  return n;
}

template <int kChannels>
[[nodiscard]] DecodeStatus decode(const std::uint8_t* in, std::size_t size, Packet<kChannels>& out) noexcept {
  if (in == nullptr || size < kHeaderBytes + kCrcBytes) return DecodeStatus::kTruncated;
  if (in[0] != 'P' || in[1] != 'R' || in[2] != 'S' || in[3] != 'C') return DecodeStatus::kBadMagic;
  if (in[4] != kPacketVersion) return DecodeStatus::kWrongVersion;
  const int n_channels = in[5];
  const std::size_t n = packetBytes(n_channels);
  if (size < n) return DecodeStatus::kTruncated;
  if (detail::getU32(in + n - kCrcBytes) != crc32(in, n - kCrcBytes)) return DecodeStatus::kBadCrc;
  if (n_channels != kChannels) return DecodeStatus::kWrongChannelCount;
  Packet<kChannels> p;
  p.sequence = detail::getU32(in + 8);
  p.operator_time_ns = static_cast<std::int64_t>(detail::getU64(in + 12));
  for (int i = 0; i < kChannels; ++i) {
    p.channels[i] = detail::bitsDouble(detail::getU64(in + kHeaderBytes + 8u * static_cast<std::size_t>(i)));
    if (!detail::isFinite(p.channels[i])) return DecodeStatus::kNonFinite;
  }
  out = p;
  return DecodeStatus::kOk;
}

}  // namespace prescient::link
