#pragma once
// Synthetic datasets with the structure of the paper's (Appendix II; zenodo
// 5913573 cannot be reached from here): a simulated operator makes
// human-like motions (minimum-jerk segments through via points, with
// operator-to-operator and trial-to-trial variability in timing and path,
// and small noise), the project's own whole-body IK tracks them on
// iCubNancy01 with no delay, and the references plus the IK's joint
// trajectory are recorded (hil/common/demo_csv.hpp format).
#include <string>
#include <vector>

#include "common/demo_csv.hpp"

namespace prescient::hil {

struct DemoInfo {
  std::string dataset;   // multiple_tasks | obstacles | goals
  std::string split;     // train | test
  std::string task;      // primitive (ProMP) name
  std::string scenario;  // free, obstacle, obstacle_A, goal_3, ...
  int index = 0;
  std::string file;      // relative to the output folder
  double duration = 0;   // [s]
  int held_ticks = 0;    // IK ticks held (QP infeasible or failed)
  double max_hand_error = 0;  // worst |hand - reference| of the IK [m]
};

struct DatasetOptions {
  unsigned long long seed = 5913573ull;
  double rate_hz = 100.0;
  /// Folder of the real Xsens PutasideBox recordings (pN.csv); empty: no
  /// fourth dataset. p1-p7 train, p8-p10 test.
  std::string xsens_dir;
};

/// Generates every demonstration of the three datasets. Returns them with
/// their metadata (no files written).
std::vector<std::pair<DemoInfo, Demonstration>> generateDatasets(const DatasetOptions& options);

/// Writes the demonstrations, a manifest.csv and one ProMP training spec per
/// dataset (<dataset>.spec, training demos only) under `out`.
void writeDatasets(const std::string& out, const std::vector<std::pair<DemoInfo, Demonstration>>& demos);

}  // namespace prescient::hil
