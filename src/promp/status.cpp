#include "prescient/promp/status.hpp"

namespace prescient::promp {

const char* toString(Status s) noexcept {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kNotInitialised: return "not-initialised";
    case Status::kInvalidArgument: return "invalid-argument";
    case Status::kRejectedNonFinite: return "rejected-non-finite";
    case Status::kIgnoredStale: return "ignored-stale";
  }
  return "unknown";
}

const char* toString(Mode m) noexcept {
  switch (m) {
    case Mode::kIdle: return "idle";
    case Mode::kRecognising: return "recognising";
    case Mode::kPredicting: return "predicting";
    case Mode::kDelayed: return "delayed";
  }
  return "unknown";
}

}  // namespace prescient::promp
