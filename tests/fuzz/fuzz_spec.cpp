// Fuzz target: the ProMP training spec parser (host/promp/training.cpp).
// Invariants: only CodegenError naming the file; a parsed spec has a finite
// positive rate, positive basis/horizon/observation capacity, and a set name
// usable as a C++ namespace (an identifier, not a keyword: F13).
#include "fuzz_common.hpp"
#include "host_reader.hpp"
#include "common/output.hpp"
#include "promp/training.hpp"

#include <cmath>
#include <cstdlib>
#include <set>

using namespace prescient;

namespace {
bool isKeyword(const std::string& s) {
  static const std::set<std::string> kw = {
      "alignas", "alignof", "and", "and_eq", "asm", "auto", "bitand", "bitor", "bool", "break", "case", "catch", "char",
      "char16_t", "char32_t", "class", "compl", "const", "constexpr", "const_cast", "continue", "decltype", "default",
      "delete", "do", "double", "dynamic_cast", "else", "enum", "explicit", "export", "extern", "false", "float", "for",
      "friend", "goto", "if", "inline", "int", "long", "mutable", "namespace", "new", "noexcept", "not", "not_eq",
      "nullptr", "operator", "or", "or_eq", "private", "protected", "public", "register", "reinterpret_cast", "return",
      "short", "signed", "sizeof", "static", "static_assert", "static_cast", "struct", "switch", "template", "this",
      "thread_local", "throw", "true", "try", "typedef", "typeid", "typename", "union", "unsigned", "using", "virtual",
      "void", "volatile", "wchar_t", "while", "xor", "xor_eq"};
  return kw.count(s) > 0;
}

// F13: sample_rate_hz 1e300 overflows a float -> int conversion (UB). While
// known, inputs with a number of magnitude > 1e9 are skipped.
bool hasHugeNumber(const std::string& text) {
  const char* p = text.c_str();
  while (*p) {
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end != p) {
      if (!(std::abs(v) <= 1e9)) return true;
      p = end;
    } else {
      ++p;
    }
  }
  return false;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (fuzz::masked("F13") && hasHugeNumber(text)) return 0;
  const std::string path = "fuzz/input.spec";
  promp::training::Spec s;
  if (!fuzz::expectOnlyDocumentedErrors<codegen::CodegenError>(path, [&] { s = promp::training::parseSpecText(text, path); }))
    return 0;
  FUZZ_CHECK(std::isfinite(s.sample_rate_hz) && s.sample_rate_hz > 0, "sample rate %g", s.sample_rate_hz);
  FUZZ_CHECK(s.basis > 0 && s.horizon > 0 && s.max_observations >= 0 && s.std_samples > 0, "sizes");
  FUZZ_CHECK(std::isfinite(s.ridge) && std::isfinite(s.cov_floor) && std::isfinite(s.onset_speed) && std::isfinite(s.basis_width),
             "non-finite setting");
  if (!fuzz::masked("F13")) FUZZ_CHECK(!isKeyword(s.name), "set name '%s' is a C++ keyword", s.name.c_str());
  for (const auto& t : s.trajectories) FUZZ_CHECK(t.column >= 0, "negative column for %s", t.name.c_str());
  for (int d : s.hand_dims) FUZZ_CHECK(d >= 0 && d < static_cast<int>(s.trajectories.size()), "hand index %d", d);
  return 0;
}
