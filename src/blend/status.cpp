#include "prescient/blend/blend.hpp"

namespace prescient::blend {

const char* toString(Status s) noexcept {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kInvalidArgument: return "invalid-argument";
    case Status::kNotStarted: return "not-started";
  }
  return "?";
}

}  // namespace prescient::blend
