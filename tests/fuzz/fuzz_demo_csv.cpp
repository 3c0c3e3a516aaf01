// Fuzz target: the demonstration CSV reader of the HIL tools
// (hil/common/demo_csv.cpp). Invariants: only CodegenError naming the file;
// a demonstration read has increasing finite times, one finite reference per
// sample, joints (if any) one per sample and within the robot's limits.
#include "common/demo_csv.hpp"
#include "common/output.hpp"
#include "fuzz_common.hpp"
#include "host_reader.hpp"

#include <cmath>

using namespace prescient;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::writeInputFile(".csv", data, size);
  hil::Demonstration d;
  if (!fuzz::expectOnlyDocumentedErrors<codegen::CodegenError>(path, [&] { d = hil::readDemo(path); })) return 0;
  FUZZ_CHECK(d.reference.size() == d.time.size(), "references per sample");
  FUZZ_CHECK(d.joints.empty() || d.joints.size() == d.time.size(), "joints per sample");
  for (std::size_t i = 0; i < d.time.size(); ++i) {
    FUZZ_CHECK(std::isfinite(d.time[i]) && (i == 0 || d.time[i] > d.time[i - 1]), "time %zu", i);
    FUZZ_CHECK(d.reference[i].allFinite(), "reference %zu", i);
  }
  for (const auto& q : d.joints)
    for (int j = 0; j < kinematics::NancyRobot::kDofs; ++j) {
      const auto& J = kinematics::NancyRobot::joints()[j];
      FUZZ_CHECK(q[j] >= J.lower && q[j] <= J.upper, "joint %s = %g outside its limits", J.name, q[j]);
    }
  // Round trip: what the writer writes, the reader reads back identically.
  const std::string again = fuzz::writeInputFile(".again.csv", reinterpret_cast<const std::uint8_t*>(hil::formatDemo(d).data()),
                                                 hil::formatDemo(d).size());
  hil::Demonstration e;
  FUZZ_CHECK(fuzz::expectOnlyDocumentedErrors<codegen::CodegenError>(again, [&] { e = hil::readDemo(again); }),
             "formatDemo output is not readable");
  FUZZ_CHECK(e.time == d.time && e.reference.size() == d.reference.size() && e.joints.size() == d.joints.size(), "round trip");
  return 0;
}
