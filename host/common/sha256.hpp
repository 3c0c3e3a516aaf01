#pragma once
#include <string>

namespace prescient::codegen {

/// SHA-256 (FIPS 180-4) of a byte string, lower-case hex.
std::string sha256Hex(const std::string& bytes);

/// SHA-256 of a file's contents; throws CodegenError naming the path.
std::string sha256File(const std::string& path);

}  // namespace prescient::codegen
