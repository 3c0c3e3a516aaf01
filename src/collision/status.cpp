#include "prescient/collision/self_collision.hpp"

namespace prescient::collision {

const char* toString(Status s) noexcept {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kNotInitialised: return "not-initialised";
    case Status::kKinematicsNotUpdated: return "kinematics-not-updated";
    case Status::kBadSettings: return "bad-settings";
    case Status::kRowsTruncated: return "rows-truncated";
  }
  return "?";
}

}  // namespace prescient::collision
