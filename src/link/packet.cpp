#include "prescient/link/packet.hpp"

#include <sodium.h>

#include <cmath>
#include <cstring>

namespace prescient::link {
static_assert(kMacBytes == crypto_auth_BYTES, "the packet's MAC field is crypto_auth's tag");
static_assert(kKeyBytes == crypto_auth_KEYBYTES, "the link key is crypto_auth's key");

bool cryptoInit() noexcept { return sodium_init() >= 0; }  // 0: now initialised, 1: already

KeyStatus Key::fromBytes(const std::uint8_t* bytes, std::size_t size, Key& out) noexcept {
  out = Key{};
  if (bytes == nullptr || size != kKeyBytes) return KeyStatus::kWrongSize;
  std::uint8_t any = 0;
  for (std::size_t i = 0; i < kKeyBytes; ++i) any = static_cast<std::uint8_t>(any | bytes[i]);
  if (any == 0) return KeyStatus::kAllZero;  // an unset key, never a secret
  if (!cryptoInit()) return KeyStatus::kCryptoInitFailed;
  std::memcpy(out.k_, bytes, kKeyBytes);
  out.valid_ = true;
  return KeyStatus::kOk;
}

DecodeStatus readHeaderUnauthenticated(const std::uint8_t* in, std::size_t size, Header& out) noexcept {
  if (in == nullptr || size < kHeaderBytes + kMacBytes) return DecodeStatus::kTruncated;
  if (in[0] != 'P' || in[1] != 'R' || in[2] != 'S' || in[3] != 'C') return DecodeStatus::kBadMagic;
  if (in[4] != kPacketVersion) return DecodeStatus::kWrongVersion;
  const std::size_t n = kHeaderBytes + 8u * in[6] + trailerBytes(in[5]) + kMacBytes;
  if (size < n) return DecodeStatus::kTruncated;
  if (size > n) return DecodeStatus::kTooLong;
  Header h;
  h.version = in[4];
  h.type = in[5];
  h.values = in[6];
  h.reserved = in[7];
  h.sequence = detail::getU32(in + 8);
  h.time_ns = static_cast<std::int64_t>(detail::getU64(in + 12));
  out = h;
  return DecodeStatus::kOk;
}

const char* toString(DecodeStatus s) noexcept {
  switch (s) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kTruncated: return "truncated";
    case DecodeStatus::kTooLong: return "longer than a packet";
    case DecodeStatus::kBadMagic: return "bad magic";
    case DecodeStatus::kWrongVersion: return "wrong version";
    case DecodeStatus::kBadMac: return "bad MAC";
    case DecodeStatus::kBadReserved: return "reserved byte not zero";
    case DecodeStatus::kWrongType: return "wrong packet type";
    case DecodeStatus::kWrongChannelCount: return "wrong channel count";
    case DecodeStatus::kNonFinite: return "non-finite channel";
    case DecodeStatus::kBadTrailer: return "malformed echo/feedback trailer";
  }
  return "?";
}

const char* toString(KeyStatus s) noexcept {
  switch (s) {
    case KeyStatus::kOk: return "ok";
    case KeyStatus::kWrongSize: return "key is not 32 bytes";
    case KeyStatus::kAllZero: return "key is all zero (not provisioned)";
    case KeyStatus::kCryptoInitFailed: return "sodium_init failed";
  }
  return "?";
}

namespace detail {
void putU32(std::uint8_t* p, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void putU64(std::uint8_t* p, std::uint64_t v) noexcept {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint32_t getU32(const std::uint8_t* p) noexcept {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}
std::uint64_t getU64(const std::uint8_t* p) noexcept {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}
std::uint64_t doubleBits(double v) noexcept {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}
double bitsDouble(std::uint64_t b) noexcept {
  double v;
  std::memcpy(&v, &b, sizeof v);
  return v;
}
bool isFinite(double v) noexcept { return std::isfinite(v); }
void putEcho(std::uint8_t* p, const Echo& e) noexcept {
  if (!e.present) {
    std::memset(p, 0, kEchoBytes);
    return;
  }
  putU32(p, 1u);
  putU32(p + 4, e.sequence);
  putU64(p + 8, static_cast<std::uint64_t>(e.robot_time_ns));
  putU64(p + 16, static_cast<std::uint64_t>(e.arrival_ns));
}
bool getEcho(const std::uint8_t* p, Echo& e) noexcept {
  const std::uint32_t flags = getU32(p);
  if (flags > 1u) return false;  // unknown flag bits
  Echo x;
  x.present = flags == 1u;
  x.sequence = getU32(p + 4);
  x.robot_time_ns = static_cast<std::int64_t>(getU64(p + 8));
  x.arrival_ns = static_cast<std::int64_t>(getU64(p + 16));
  if (!x.present && (x.sequence != 0 || x.robot_time_ns != 0 || x.arrival_ns != 0)) return false;  // no echo: all zero
  e = x;
  return true;
}
bool mac(const Key& key, const std::uint8_t* data, std::size_t size, std::uint8_t* out) noexcept {
  if (!key.valid()) return false;
  return crypto_auth(out, data, size, key.bytes()) == 0;
}
bool verify(const Key& key, const std::uint8_t* data, std::size_t size, const std::uint8_t* tag) noexcept {
  if (!key.valid()) return false;
  return crypto_auth_verify(tag, data, size, key.bytes()) == 0;
}
}  // namespace detail

}  // namespace prescient::link
