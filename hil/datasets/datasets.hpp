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
  // Per channel, RMS over the demo of what the IK realised (channels of its
  // kinematics, floating base included) minus the reference (SI units).
  controller::ChannelVector ik_rms = controller::ChannelVector::Zero();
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

/// Sensor noise std the simulated operator adds to channel c (0.1 mm on
/// Cartesian channels, 0.001 rad on postural ones).
double channelNoise(int channel);

/// How much a channel moves in a dataset: per demonstration, its range
/// (max - min over the demo's samples); over the dataset's demonstrations
/// (both splits), the smallest / median / largest of those ranges; and how
/// well the IK realised it (median over demos of DemoInfo::ik_rms).
struct ChannelRange {
  double noise = 0;  // channelNoise(c)
  double min_range = 0, median_range = 0, max_range = 0;
  double median_ik_rms = 0;
};
using DatasetRanges = std::vector<std::pair<std::string, std::vector<ChannelRange>>>;  // dataset -> kChannels rows
DatasetRanges channelRanges(const std::vector<std::pair<DemoInfo, Demonstration>>& demos);

/// The datasets report: demos, mean duration, IK held ticks and hand error
/// per dataset/split/task, then the per-channel ranges of every dataset.
std::string formatDatasetsReport(const std::vector<std::pair<DemoInfo, Demonstration>>& demos);

/// Writes the demonstrations, a manifest.csv, report.txt (formatDatasetsReport)
/// and one ProMP training spec per dataset (<dataset>.spec, training demos
/// only) under `out`.
void writeDatasets(const std::string& out, const std::vector<std::pair<DemoInfo, Demonstration>>& demos);

}  // namespace prescient::hil
