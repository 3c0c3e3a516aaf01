#include "fuzz_common.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace prescient::fuzz {

std::string scratchDir() {
  static const std::string dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    const std::string d = std::string(tmp && *tmp ? tmp : "/tmp") + "/prescient-fuzz-" + std::to_string(::getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

std::string writeInputFile(const char* suffix, const std::uint8_t* data, std::size_t size) {
  const std::string path = scratchDir() + "/input" + suffix;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  FUZZ_CHECK(out.good(), "cannot write %s", path.c_str());
  return path;
}

}  // namespace prescient::fuzz

// Sanitizer defaults for every fuzz binary (an ASAN_OPTIONS / UBSAN_OPTIONS
// in the environment still overrides them): an allocation above 2 GiB is a
// finding (the host readers must bound their sizes; libFuzzer's own
// -malloc_limit_mb is the same 2 GiB), and UBSan prints where.
extern "C" const char* __asan_default_options() { return "max_allocation_size_mb=2048:detect_stack_use_after_return=0"; }
extern "C" const char* __ubsan_default_options() { return "print_stacktrace=1:halt_on_error=1"; }
// Debian's urdfdom (third-party) leaks on some malformed URDFs inside
// urdf::parseURDF; those leaks are not the generator's.
extern "C" const char* __lsan_default_suppressions() { return "leak:liburdfdom_model.so\n"; }
