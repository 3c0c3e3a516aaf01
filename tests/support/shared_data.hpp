#pragma once
// Where the shared data folder (robots, demos, QP test set) is, for tests.
// Order: $PRESCIENT_SHARED_DIR, then the path configured at build time.
#include <string>

namespace prescient::test {

/// The shared folder, or "" when it does not exist.
std::string sharedDir();

/// sharedDir() + "/" + relative when that path exists, else "".
std::string sharedPath(const std::string& relative);

}  // namespace prescient::test

/// Skips the current test, naming what is missing, when a shared file is absent.
#define PRESCIENT_REQUIRE_SHARED(var, relative)                                       \
  const std::string var = ::prescient::test::sharedPath(relative);                   \
  if (var.empty()) {                                                                 \
    GTEST_SKIP() << "skipped: model not found: " << (relative)                       \
                 << " (set PRESCIENT_SHARED_DIR or place shared/ beside the project)"; \
  }
