#include "prescient/kinematics/kinematics.hpp"

namespace prescient::kinematics {

const char* toString(Status s) noexcept {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kNonFiniteInput: return "non-finite-input";
    case Status::kNotUpdated: return "not-updated";
    case Status::kBadIndex: return "bad-index";
  }
  return "?";
}

}  // namespace prescient::kinematics
