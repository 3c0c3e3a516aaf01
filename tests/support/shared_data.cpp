#include "support/shared_data.hpp"

#include <cstdlib>
#include <sys/stat.h>

namespace prescient::test {
namespace {
bool exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}
}  // namespace

std::string sharedDir() {
  if (const char* env = std::getenv("PRESCIENT_SHARED_DIR"); env != nullptr && exists(env)) return env;
  if (exists(PRESCIENT_DEFAULT_SHARED_DIR)) return PRESCIENT_DEFAULT_SHARED_DIR;
  return "";
}

std::string sharedPath(const std::string& relative) {
  const std::string dir = sharedDir();
  if (dir.empty()) return "";
  const std::string p = dir + "/" + relative;
  return exists(p) ? p : "";
}

}  // namespace prescient::test
