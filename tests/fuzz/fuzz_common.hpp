#pragma once
// Shared by the fuzz targets of tests/fuzz/ (see README.md there).
//
//  - ByteReader: the fuzz input as a stream of fields; reading past the end
//    yields zeros, so every input is a valid (possibly short) program.
//  - FUZZ_CHECK: an invariant of the code under test. On failure it prints
//    the invariant and aborts, which libFuzzer and the corpus tests report as
//    a crash with the input that caused it.
//  - masked("F2"): the findings of issue 13 that today's code still has are
//    listed in known_findings.cmake and compiled in as PRESCIENT_FUZZ_KNOWN.
//    A target steers away from the inputs of a masked finding (or skips its
//    invariant), so the fuzzers keep looking for new bugs instead of
//    re-finding the known ones in every CI run. The fix of a finding removes
//    it from the list; from then on its reproducers in corpus/<target>/ run
//    unmasked in the corpus regression tests. PRESCIENT_FUZZ_UNMASK=all (or
//    a list such as "F1,F2") in the environment unmasks at run time
//    (check_known_findings.sh uses it to show the reproducers still fail).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#ifndef PRESCIENT_FUZZ_KNOWN
#define PRESCIENT_FUZZ_KNOWN ""
#endif

namespace prescient::fuzz {

#define FUZZ_CHECK(cond, ...)                                                      \
  do {                                                                             \
    if (!(cond)) {                                                                 \
      std::fprintf(stderr, "fuzz invariant failed: %s (%s:%d): ", #cond, __FILE__, \
                   __LINE__);                                                      \
      std::fprintf(stderr, __VA_ARGS__);                                           \
      std::fprintf(stderr, "\n");                                                  \
      std::abort();                                                                \
    }                                                                              \
  } while (0)

/// True while finding `id` (e.g. "F2") is listed as known and not unmasked.
inline bool masked(const char* id) {
  auto listed = [&](const char* list) {
    const std::string l = std::string(",") + list + ",", key = std::string(",") + id + ",";
    return l.find(key) != std::string::npos;
  };
  if (!listed(PRESCIENT_FUZZ_KNOWN)) return false;
  const char* unmask = std::getenv("PRESCIENT_FUZZ_UNMASK");
  if (unmask != nullptr && (std::strcmp(unmask, "all") == 0 || listed(unmask))) return false;
  return true;
}

class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : p_(data), end_(data + size) {}
  bool empty() const { return p_ >= end_; }
  std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }
  std::uint8_t u8() { return p_ < end_ ? *p_++ : 0; }
  // Little-endian; each read in its own statement (the evaluation order of
  // the operands of | is unspecified: one expression reads differently per compiler).
  std::uint16_t u16() {
    const std::uint16_t lo = u8();
    const std::uint16_t hi = u8();
    return static_cast<std::uint16_t>(lo | (hi << 8));
  }
  std::uint32_t u32() {
    const std::uint32_t lo = u16();
    const std::uint32_t hi = u16();
    return lo | (hi << 16);
  }
  std::uint64_t u64() {
    const std::uint64_t lo = u32();
    const std::uint64_t hi = u32();
    return lo | (hi << 32);
  }
  std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
  double f64() {
    const std::uint64_t b = u64();
    double v;
    std::memcpy(&v, &b, sizeof v);
    return v;
  }
  /// Up to n bytes (fewer at the end of the input).
  const std::uint8_t* take(std::size_t n, std::size_t& got) {
    got = n < remaining() ? n : remaining();
    const std::uint8_t* q = p_;
    p_ += got;
    return q;
  }

 private:
  const std::uint8_t* p_;
  const std::uint8_t* end_;
};

/// a + b for int64, saturated (the harnesses' own time arithmetic must not overflow).
inline std::int64_t addSat(std::int64_t a, std::int64_t b) {
  std::int64_t r;
  if (__builtin_add_overflow(a, b, &r)) return b > 0 ? INT64_MAX : INT64_MIN;
  return r;
}

/// The host readers take a path: the input is written to one file per process
/// (under $TMPDIR or /tmp), overwritten for every input.
std::string writeInputFile(const char* suffix, const std::uint8_t* data, std::size_t size);
/// A folder private to this process (created once), for targets that need several files.
std::string scratchDir();

}  // namespace prescient::fuzz
