#pragma once
// NOT A SECRET. The one link key of the host tools and tests (replay, udp
// roles, unit tests): published in this repository, so it authenticates
// nothing. Never provision it on a robot; the runtime never includes this
// header (a robot's key comes from its own configuration at init()).
#include <cstdint>

#include "prescient/link/packet.hpp"

namespace prescient::link {

inline constexpr std::uint8_t kInsecureTestKeyBytes[kKeyBytes] = {
    0x70, 0x72, 0x65, 0x73, 0x63, 0x69, 0x65, 0x6e, 0x74, 0x2d, 0x74, 0x65, 0x73, 0x74, 0x2d, 0x6b,  // "prescient-test-k"
    0x65, 0x79, 0x2d, 0x6e, 0x6f, 0x74, 0x2d, 0x61, 0x2d, 0x73, 0x65, 0x63, 0x72, 0x65, 0x74, 0x21,  // "ey-not-a-secret!"
};

/// The test key, ready to use (initialises libsodium on the first call).
inline Key insecureTestKey() noexcept {
  Key k;
  (void)Key::fromBytes(kInsecureTestKeyBytes, kKeyBytes, k);
  return k;
}

}  // namespace prescient::link
