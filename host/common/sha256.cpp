#include "common/sha256.hpp"

#include <sodium.h>

#include <array>
#include <cstdio>

#include "common/error.hpp"
#include "common/output.hpp"

namespace prescient::codegen {

// libsodium's crypto_hash_sha256 (FIPS 180-4): the one SHA-256 of the project
// (the link's MAC is libsodium too), not a hand-written one.
std::string sha256Hex(const std::string& bytes) {
  if (sodium_init() < 0) throw prescient::host::Error("libsodium failed to initialise (sodium_init)");
  std::array<unsigned char, crypto_hash_sha256_BYTES> digest{};
  crypto_hash_sha256(digest.data(), reinterpret_cast<const unsigned char*>(bytes.data()),
                     static_cast<unsigned long long>(bytes.size()));
  std::array<char, 2 * crypto_hash_sha256_BYTES + 1> hex{};
  sodium_bin2hex(hex.data(), hex.size(), digest.data(), digest.size());
  return std::string(hex.data(), 2 * crypto_hash_sha256_BYTES);
}

std::string sha256File(const std::string& path) { return sha256Hex(readFile(path)); }

}  // namespace prescient::codegen
