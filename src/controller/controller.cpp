#include "prescient/controller/controller.hpp"

namespace prescient::controller {

const char* toString(Mode m) noexcept {
  switch (m) {
    case Mode::kWaiting: return "waiting";
    case Mode::kDelayed: return "delayed";
    case Mode::kBlendingIn: return "blending-in";
    case Mode::kPredicting: return "predicting";
    case Mode::kBlendingOut: return "blending-out";
    case Mode::kHolding: return "holding";
  }
  return "?";
}

const char* toString(GuardResult r) noexcept {
  switch (r) {
    case GuardResult::kAccepted: return "accepted";
    case GuardResult::kClamped: return "clamped";
    case GuardResult::kDroppedNonFinite: return "dropped-non-finite";
    case GuardResult::kDroppedOutOfRange: return "dropped-out-of-range";
    case GuardResult::kDroppedRate: return "dropped-rate";
  }
  return "?";
}

const char* toString(Status s) noexcept {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kNotInitialised: return "not-initialised";
    case Status::kInvalidArgument: return "invalid-argument";
    case Status::kIkInitFailed: return "ik-init-failed";
    case Status::kPrompInitFailed: return "promp-init-failed";
    case Status::kLinkInitFailed: return "link-init-failed";
  }
  return "?";
}

}  // namespace prescient::controller
