// One controller configuration as the target links it: the Multiple Tasks
// primitive set, the iCub (nancy01) IK, the link with a key; the controller in
// static storage (.bss), initialised and ticked (no packets: waiting/holding),
// built with the runtime's flags (-fno-exceptions -fno-rtti -fstack-usage).
// toolchain/footprint.sh reports its sections (aarch64 `size`) and stack
// frames; run, it prints the object sizes and fails when the Controller
// object exceeds its 512 KiB budget (issue 15).
#include <cstddef>
#include <cstdio>

#include "prescient/multiple_tasks/promp_tables.hpp"
#include "prescient/controller/controller.hpp"
#include "prescient/link/test_key.hpp"

namespace {
using C = prescient::controller::Controller<prescient::generated::multiple_tasks::Sizes>;
constexpr std::size_t kBudget = 512 * 1024;
static_assert(sizeof(C) <= kBudget, "the Controller object exceeds its 512 KiB budget (issue 15)");
C controller;
C::Output output;
}  // namespace

int main() {
  C::Settings s;
  s.receiver.key = prescient::link::insecureTestKey();
  if (controller.init(prescient::generated::multiple_tasks::kSet, s, prescient::kinematics::Pose{}, prescient::ik::homePosture()) !=
      prescient::controller::Status::kOk) {
    std::printf("error: controller init failed\n");
    return 1;
  }
  for (int j = 0; j < 10; ++j)
    if (controller.tick(static_cast<std::int64_t>(j) * 10'000'000LL, output) != prescient::controller::Status::kOk) {
      std::printf("error: tick %d failed\n", j);
      return 1;
    }
  std::printf("sizeof(Controller) %zu B (%.1f KiB; budget %zu KiB): Engine %zu B, IK %zu B, Output %zu B\n", sizeof(C),
              double(sizeof(C)) / 1024.0, kBudget / 1024, sizeof(C::Engine), sizeof(C::Ik), sizeof(C::Output));
  return sizeof(C) <= kBudget ? 0 : 1;
}
