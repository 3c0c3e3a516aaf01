#pragma once
// The physics part of the replay report (--plant): per motion and scenario,
// falls, foot slip, CoP margin, torque saturation, joint tracking, and the
// Table S2 rows of the simulated posture next to the kinematic ones; the
// adversarial cases; SVG plots (root height, CoP vs support polygon, a
// filmstrip drawn from FK).
#include <string>
#include <utility>
#include <vector>

#include "replay/replay.hpp"

namespace prescient::hil {

/// Acceptance bounds of issue 12.
struct PlantAcceptance {
  double max_slip_mm = 2.0;
  double margin_m = 0.01;          // CoP margin required ...
  double margin_fraction = 0.99;   // ... on this fraction of the ticks
  double hand_rms_tolerance = 0.10;  // |physics / kinematic - 1| of the hand RMS
};

/// Text report; `ok` (if given) says whether every acceptance bound holds on `reports`.
std::string formatPlantReport(const std::vector<MotionReport>& reports, const PlantAcceptance& a, bool* ok = nullptr);
/// The adversarial cases, one block each (what happened).
std::string formatAdversarial(const std::vector<MotionReport>& cases);
/// Per motion and run: every plant metric (CSV).
std::string plantCsv(const std::vector<MotionReport>& reports);

/// The traced motion's plant samples (compensated run): t, root z, tilt, CoP, margin, joints.
std::string plantTraceCsv(const Trace& trace);

std::string svgRootHeight(const Trace& trace, const std::string& title);
std::string svgCop(const Trace& trace, const std::string& title);
std::string svgFilmstrip(const Trace& trace, const std::string& title, int instants = 6);

/// Adversarial versions of a test motion (changeOfMind-style demo edits):
/// the right-hand reference steps by 20 cm (up) at `fraction` of the motion;
/// or moves (1 s minimum jerk) 0.6 m forward and 0.2 m up, out of the arm's reach.
std::pair<DemoInfo, Demonstration> handStep(const std::pair<DemoInfo, Demonstration>& demo, double fraction);
std::pair<DemoInfo, Demonstration> outsideWorkspace(const std::pair<DemoInfo, Demonstration>& demo, double fraction);

}  // namespace prescient::hil
