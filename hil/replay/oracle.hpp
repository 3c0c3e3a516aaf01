#pragma once
// The replay's oracle diagnostics (issue 10, part 5: is 1.15x the detection
// floor reachable with ProMPs learned from these demonstrations?). Never the
// default: `prescient-hil replay --oracle recognition|timing` gives the
// compensated run's engine what recognition (S17) and time modulation (S18)
// should have found; every other stage (onset, early prediction, conditioning
// on the delayed observations, blending, transition limits, benefit gate,
// S29) is the controller's own. The oracle posterior (always reported) is the
// learned ProMP of the true task conditioned on the motion's whole recording:
// the best the learned basis and prior can represent, known non-causally.
#include <string>
#include <vector>

#include "datasets/datasets.hpp"
#include "prescient/promp/primitive_set.hpp"

namespace prescient::hil {

enum class Oracle {
  kNone,         ///< the controller's own recognition (the default)
  kRecognition,  ///< task = the motion's label, alpha = its true one; t0 the engine's onset
  kTiming,       ///< as kRecognition, and t0 = the motion's true start (the trainer's rule)
};
const char* toString(Oracle o);

struct OracleOptions {
  Oracle mode = Oracle::kNone;
  bool grid_alpha = false;  ///< alpha = the value of S_alpha nearest the true one, not the true one
  double observation_std = 0;  ///< > 0: the compensated run's engine conditions with this std [m, rad] on every trajectory (S20), not the controller's
  // The trainer's motion range (host/promp/training.hpp motionRange, the datasets' spec):
  // the true start and duration of a test motion are measured exactly as the training
  // demonstrations' were, so alpha = duration / mean duration is on the same scale.
  double onset_speed = 0.02;    ///< m/s (spec: onset_speed)
  double onset_window = 0.1;    ///< s (spec: onset_window)
  double sample_rate_hz = 100;  ///< spec: sample_rate_hz
};

/// What recognition and time modulation should find for a test motion.
struct MotionTruth {
  int task = -1;            ///< index of the motion's labelled task in the set (-1: not in it)
  int first = 0, last = 0;  ///< the trainer's motion range (sample indices)
  double start = 0;         ///< operator time of phase 0 [s]
  double duration = 0;      ///< phase 0 -> 1 [s]
  double alpha = 0;         ///< duration / the task's mean duration
  double grid_alpha = 0;    ///< the value of S_alpha_k nearest alpha
};

template <class Sizes>
MotionTruth motionTruth(const promp::PrimitiveSet<Sizes>& set, const char* const* names, const DemoInfo& info, const Demonstration& demo,
                        const OracleOptions& o);

/// The oracle posterior: the true task's learned prior conditioned (S19-S23,
/// observation std `obs_std` per trajectory) on every recorded sample of the
/// motion's range at its true phase, evaluated at the operator times `times`
/// (phase clamped to [0, 1], as the engine does). Empty when the task is unknown.
template <class Sizes>
std::vector<controller::ChannelVector> posteriorSeries(const promp::PrimitiveSet<Sizes>& set, const MotionTruth& truth,
                                                       const Demonstration& demo, const Eigen::Matrix<double, Sizes::kTrajectories, 1>& obs_std,
                                                       const std::vector<double>& times);

}  // namespace prescient::hil
