#include "prescient/ik/whole_body_ik.hpp"

namespace prescient::ik {

const char* toString(Status s) noexcept {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kHeld: return "held";
    case Status::kNotInitialised: return "not-initialised";
    case Status::kInvalidReference: return "invalid-reference";
    case Status::kBadState: return "bad-state";
  }
  return "?";
}

}  // namespace prescient::ik
