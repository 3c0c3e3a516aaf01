// Fuzz target: link::decode of one datagram (operator -> robot packet).
// Invariants: never reads past `size` (ASan), kOk only for a well-formed
// packet whose channels are all finite, and a decoded packet re-encodes to
// exactly the bytes that were accepted.
#include "fuzz_common.hpp"
#include "prescient/controller/reference_channels.hpp"
#include "prescient/link/packet.hpp"
#include "prescient/link/test_key.hpp"

#include <cmath>
#include <vector>

using namespace prescient;
using prescient::fuzz::masked;

namespace {
template <int N>
void decodeAs(const std::uint8_t* data, std::size_t size) {
  // An exact-size heap copy, so ASan sees any read past the datagram.
  std::vector<std::uint8_t> copy(data, data + size);
  link::Packet<N> p;
  const link::DecodeStatus s = link::decode<N>(size ? copy.data() : nullptr, size, link::insecureTestKey(), p);
  FUZZ_CHECK(link::toString(s) != nullptr, "status without a name");
  if (s != link::DecodeStatus::kOk) return;
  const std::size_t n = link::packetBytes(N);
  FUZZ_CHECK(size >= n, "kOk for %zu bytes, a packet needs %zu", size, n);
  for (int c = 0; c < N; ++c) FUZZ_CHECK(std::isfinite(p.channels[c]), "channel %d not finite", c);
  std::uint8_t again[link::packetBytes(N)];
  FUZZ_CHECK(link::encode(p, link::insecureTestKey(), again, sizeof again) == n, "re-encode failed");
  // F12: the decoder ignores the reserved bytes and accepts trailing bytes.
  const bool f12 = masked("F12");
  if (!f12) FUZZ_CHECK(size == n, "kOk for a %zu-byte datagram, the packet is %zu bytes", size, n);
  for (std::size_t i = 0; i < n; ++i) {
    if (f12 && (i == 7 || i >= n - link::kMacBytes)) continue;  // the MAC covers them
    FUZZ_CHECK(again[i] == copy[i], "byte %zu differs after decode + encode", i);
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  decodeAs<controller::kChannels>(data, size);
  decodeAs<1>(data, size);
  decodeAs<255>(data, size);
  return 0;
}
