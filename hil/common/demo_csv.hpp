#pragma once
// The demonstration file format (host side), read by the ProMP trainer and the replay.
//
// CSV, comma-separated, one header line then one row per 10 ms sample (100 Hz):
//   time[s], <20 reference channels name[unit]>, q_<joint>[rad] for every robot joint
// The reference channels are prescient::controller::kChannelTable, in order
// (com_x[m], com_y[m], waist_z[m], l_hand_x[m] ..., torso_roll[rad]); the joint
// columns are the IK's joint trajectory, in the generated joint order. Numbers
// are written round-trip exact (shortest std::to_chars form).
#include <string>
#include <vector>

#include "prescient/controller/reference_channels.hpp"
#include "prescient/kinematics/icub_nancy01.hpp"

namespace prescient::hil {

using ChannelVector = controller::ChannelVector;
using JointVector = kinematics::NancyKinematics::JointVector;

struct Demonstration {
  std::string name;
  std::vector<double> time;              // [s]
  std::vector<ChannelVector> reference;  // per sample
  std::vector<JointVector> joints;       // per sample (may be empty: references only)
};

/// The header line (without newline).
std::string demoHeader(bool with_joints);

/// Writes a demonstration in the format above. A non-finite value throws
/// codegen::CodegenError naming `name` (the file), the line and the channel.
std::string formatDemo(const Demonstration& d, const std::string& name = "demonstration");

/// Reads and validates a demonstration (the rows by host/common/csv.hpp, the
/// one CSV reader). Throws codegen::CodegenError with one line naming the file,
/// the line, the column (from 0) and its channel: missing/unknown channel in
/// the header, ragged row, non-number or NaN/inf, time not increasing,
/// a joint outside the robot's limits.
Demonstration readDemo(const std::string& path);

}  // namespace prescient::hil
