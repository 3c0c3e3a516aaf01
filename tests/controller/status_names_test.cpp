// Every status enum of the runtime has a toString() that names each of its
// values distinctly (never the "?" / "unknown" of an unlisted value), so a
// tool prints a status as a word, never as a bare number.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "prescient/blend/blend.hpp"
#include "prescient/collision/self_collision.hpp"
#include "prescient/controller/controller.hpp"
#include "prescient/controller/reference_guard.hpp"
#include "prescient/ik/whole_body_ik.hpp"
#include "prescient/kinematics/kinematics.hpp"
#include "prescient/link/feedback.hpp"
#include "prescient/link/packet.hpp"
#include "prescient/link/receiver.hpp"
#include "prescient/promp/status.hpp"
#include "prescient/qp/status.hpp"

namespace {

using namespace prescient;

// The names of values first..last of E (the enum's whole range).
template <class E>
std::vector<std::string> names(E first, E last) {
  std::vector<std::string> out;
  for (int v = static_cast<int>(first); v <= static_cast<int>(last); ++v) out.push_back(toString(static_cast<E>(v)));
  return out;
}

void expectDistinctNames(std::vector<std::string> n, const char* what) {
  for (const std::string& s : n) EXPECT_TRUE(!s.empty() && s != "?" && s != "unknown") << what << ": '" << s << "'";
  std::sort(n.begin(), n.end());
  EXPECT_TRUE(std::adjacent_find(n.begin(), n.end()) == n.end()) << what << ": two values share a name";
}

TEST(StatusNames, EveryStatusEnumNamesEachValue) {
  expectDistinctNames(names(kinematics::Status::kOk, kinematics::Status::kBadIndex), "kinematics::Status");
  expectDistinctNames(names(collision::Status::kOk, collision::Status::kRowsTruncated), "collision::Status");
  expectDistinctNames(names(qp::Status::kOptimal, qp::Status::kInvalidInput), "qp::Status");
  expectDistinctNames(names(ik::Status::kOk, ik::Status::kBadState), "ik::Status");
  expectDistinctNames(names(promp::Status::kOk, promp::Status::kIgnoredStale), "promp::Status");
  expectDistinctNames(names(promp::Mode::kIdle, promp::Mode::kDelayed), "promp::Mode");
  expectDistinctNames(names(blend::Status::kOk, blend::Status::kNotStarted), "blend::Status");
  expectDistinctNames(names(link::DecodeStatus::kOk, link::DecodeStatus::kBadTrailer), "link::DecodeStatus");
  expectDistinctNames(names(link::KeyStatus::kOk, link::KeyStatus::kCryptoInitFailed), "link::KeyStatus");
  expectDistinctNames(names(link::InitStatus::kOk, link::InitStatus::kCryptoInitFailed), "link::InitStatus");
  expectDistinctNames(names(link::ReceiveStatus::kAccepted, link::ReceiveStatus::kNotInitialised), "link::ReceiveStatus");
  expectDistinctNames(names(link::FeedbackStatus::kAccepted, link::FeedbackStatus::kNotInitialised), "link::FeedbackStatus");
  expectDistinctNames(names(link::EchoStatus::kAccepted, link::EchoStatus::kOutlier), "link::EchoStatus");
  expectDistinctNames(names(controller::GuardResult::kAccepted, controller::GuardResult::kDroppedRate), "controller::GuardResult");
  expectDistinctNames(names(controller::Mode::kWaiting, controller::Mode::kHolding), "controller::Mode");
  expectDistinctNames(names(controller::Status::kOk, controller::Status::kLinkInitFailed), "controller::Status");
  EXPECT_STREQ(toString(controller::Status::kLinkInitFailed), "link-init-failed");
  EXPECT_STREQ(toString(ik::Status::kHeld), "held");
}

}  // namespace
