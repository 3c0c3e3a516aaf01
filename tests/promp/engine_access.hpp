#pragma once
// The ProMP engine's building blocks of observe(), for the benchmarks (and
// tests) only: they change the engine's state without the state machine's
// checks, so they are not in the public header (Engine befriends this struct).
#include "prescient/promp/engine.hpp"

namespace prescient::promp {

struct EngineAccess {
  /// The S17 distance update of all K tasks for one observation at t* ...
  template <class E>
  static void stepRecognitionDistance(E& engine, double t_star, const typename E::Vector& y) noexcept {
    engine.accumulateDistance(t_star, y);
  }
  /// ... and the S19-S23 conditioning of all N trajectories (needs a recognised task).
  template <class E>
  static void stepCondition(E& engine, double t_star, const typename E::Vector& y) noexcept {
    if (engine.mode_ == Mode::kPredicting) engine.condition(t_star, y);
  }
};

}  // namespace prescient::promp
