// Checks that a test binary runs where it was built for and sees what ctest
// gives it: on the host build directly, on the aarch64 build under qemu-aarch64.
// The oracles are the operating system (uname), the environment ctest sets,
// the build's own configuration, and residuals computed independently of the
// solver.
#include <gtest/gtest.h>
#include <sys/utsname.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "prescient/common/version.hpp"
#include "support/alloc_counter.hpp"
#include "support/shared_data.hpp"

namespace {

// Stores through a volatile pointer so the compiler cannot elide the
// allocations the counter is expected to see.
void* volatile g_sink = nullptr;

bool underCtest() { return std::getenv("PRESCIENT_PLATFORM_UNDER_CTEST") != nullptr; }

TEST(Platform, RunsOnTheArchitectureItWasBuiltFor) {
  struct utsname u {};
  ASSERT_EQ(::uname(&u), 0);
  // Under qemu-user the kernel is the host's, but qemu reports the guest's
  // machine: an x86-64 binary here would read "x86_64".
  EXPECT_STREQ(u.machine, PRESCIENT_EXPECTED_MACHINE);
#if defined(__aarch64__)
  EXPECT_STREQ(PRESCIENT_EXPECTED_MACHINE, "aarch64");
#elif defined(__x86_64__)
  EXPECT_STREQ(PRESCIENT_EXPECTED_MACHINE, "x86_64");
#endif
  EXPECT_EQ(sizeof(void*), 8u);
}

TEST(Platform, RuntimeLinksAndReportsTheProjectVersion) {
  ASSERT_NE(prescient::version(), nullptr);
  EXPECT_STREQ(prescient::version(), PRESCIENT_EXPECTED_VERSION);
}

TEST(Platform, CtestEnvironmentReachesTheTest) {
  if (!underCtest()) GTEST_SKIP() << "skipped: not run by ctest (PRESCIENT_PLATFORM_UNDER_CTEST unset)";
  const char* shared = std::getenv("PRESCIENT_SHARED_DIR");
  ASSERT_NE(shared, nullptr) << "ctest sets PRESCIENT_SHARED_DIR; it did not reach the process";
  EXPECT_STREQ(shared, PRESCIENT_DEFAULT_SHARED_DIR);
}

TEST(Platform, SharedDataIsReadableFromTheTest) {
  PRESCIENT_REQUIRE_SHARED(urdf, "robots/icub-models/iCub/robots/iCubNancy01/model.urdf");
  std::FILE* f = std::fopen(urdf.c_str(), "rb");
  ASSERT_NE(f, nullptr) << urdf;
  char head[4096] = {};
  const std::size_t n = std::fread(head, 1, sizeof(head) - 1, f);
  std::fclose(f);
  ASSERT_GT(n, 0u);
  EXPECT_NE(std::strstr(head, "<robot"), nullptr) << "no <robot element in the first bytes of " << urdf;
}

TEST(Platform, AllocationCounterCountsOnThisTarget) {
  prescient::test::CountingScope scope;
  EXPECT_EQ(scope.allocations(), 0u);
  int* p = new int(7);
  g_sink = p;
  void* q = std::malloc(16);
  g_sink = q;
  const std::size_t counted = scope.allocations();
  std::free(q);
  delete p;
  EXPECT_EQ(counted, 2u);
}

TEST(Platform, FixedSizeEigenSolvesWithoutAllocating) {
  // A small SPD system: the residual is the oracle, not the factorisation.
  Eigen::Matrix<double, 4, 4> a;
  a << 4, 1, 0, 0,  //
      1, 5, 2, 0,   //
      0, 2, 6, 1,   //
      0, 0, 1, 3;
  const Eigen::Matrix<double, 4, 1> b(1.0, -2.0, 0.5, 3.0);
  Eigen::Matrix<double, 4, 1> x;
  prescient::test::CountingScope scope;
  const Eigen::LLT<Eigen::Matrix<double, 4, 4>> llt(a);
  x = llt.solve(b);
  EXPECT_EQ(scope.allocations(), 0u);
  ASSERT_EQ(llt.info(), Eigen::Success);
  EXPECT_LT((a * x - b).cwiseAbs().maxCoeff(), 1e-14);
}

}  // namespace
