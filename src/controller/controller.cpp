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

}  // namespace prescient::controller
