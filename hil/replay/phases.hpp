#pragma once
// Where the compensated run loses RMS against the detection floor, per phase
// of the compensated run (issue 10 part 5). Each operator sample at t is
// scored against the robot's reference at robot time t - tau_b (what the
// operator sees); it belongs to the phase of the compensated run at that tick:
//   before onset   the engine has not detected the motion yet (both runs delayed)
//   detected       onset detected, no prediction blended in yet (recognition, early wait)
//   blend-in       delayed -> predicted transition (S27-S28)
//   restart        predicting, inside the transient planned at a (task, alpha) restart
//   predicting     predicting, no restart transient
//   blend-out      predicted -> delayed (S29 fall-back, or the prediction ended)
//   after          delayed again after a prediction (or holding)
// Per phase: the squared error of the compensated run, of the uncompensated
// run and of the detection floor (a perfect predictor from the detected onset,
// zero hold), summed over samples; and the counterfactual ratio with that
// phase's error replaced by the floor's (how much of the gap it holds).
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "datasets/datasets.hpp"
#include "prescient/controller/reference_channels.hpp"

namespace prescient::hil {

enum class Phase : unsigned char { kBeforeOnset = 0, kDetected, kBlendIn, kRestart, kPredicting, kBlendOut, kAfter };
constexpr int kPhases = 7;
const char* toString(Phase p);

/// Per-motion squared errors of the right hand (x, y, z) by phase.
struct PhaseSplit {
  std::array<Eigen::Vector3d, kPhases> comp{}, none{}, floor{};
  std::array<int, kPhases> samples{};
  int total = 0;
  PhaseSplit() {
    for (int p = 0; p < kPhases; ++p) comp[p] = none[p] = floor[p] = Eigen::Vector3d::Zero();
  }
};

/// `phase[j]`: the compensated run's phase at robot tick j. `comp`, `none`,
/// `floor`: per-tick reference series; scored as rmsSeen does.
PhaseSplit splitByPhase(const Demonstration& d, const std::vector<unsigned char>& phase, const std::vector<controller::ChannelVector>& comp,
                        const std::vector<controller::ChannelVector>& none, const std::vector<controller::ChannelVector>& floor,
                        double tau_b, double tick);

/// The report section over motions (text).
std::string phaseBlock(const std::vector<const PhaseSplit*>& splits);
/// One line per motion and phase (CSV).
std::string phaseCsv(const std::vector<std::string>& motions, const std::vector<const PhaseSplit*>& splits);

}  // namespace prescient::hil
