#pragma once
// The operator's reference channels: what the retargeting produces, what the
// packets carry, what the ProMPs learn and predict, and what the IK tracks.
// The paper's set (Appendix II): CoM ground projection, waist height, both hand
// positions, arm postures (shoulder rotation, elbow flexion, forearm rotation),
// neck posture (flexion, rotation), torso posture (flexion, rotation, abduction).
// Positions in metres in the world frame (the iCub root frame at the start:
// x back, y right, z up); postures in radians (joint angles of the robot).
// The channel table is generated with the robot (codegen/robot/*_channels.tsv,
// `Robot::channels()`, Robot::kChannels entries): the first nine are the fixed
// Cartesian layout below, the rest postural channels, one joint each. The
// names without a robot (kChannels, kChannelTable, ChannelVector, the
// postural indices) are iCubNancy01's, the shipped configuration.
#include "prescient/ik/whole_body_ik.hpp"
#include "prescient/kinematics/icub_nancy01.hpp"

namespace prescient::controller {

using ChannelKind = model::ChannelKind;
using Channel = model::Channel;

/// The runtime's Cartesian channel layout, the same for every robot.
enum CartesianChannel : int {
  kComX = 0, kComY, kWaistZ,
  kLHandX, kLHandY, kLHandZ,
  kRHandX, kRHandY, kRHandZ,
  kCartesianChannels,
};

template <class Robot>
using ChannelVectorOf = Eigen::Matrix<double, Robot::kChannels, 1>;

/// True when a robot's generated channel table fits the runtime: the fixed
/// Cartesian layout first, then postural channels on distinct joints.
template <class Robot>
constexpr bool validChannelTable() noexcept {
  if (Robot::kChannels < kCartesianChannels) return false;
  for (int c = 0; c < Robot::kChannels; ++c) {
    const Channel& ch = Robot::channels()[c];
    if ((c < kCartesianChannels) != (ch.kind == ChannelKind::kCartesian)) return false;
    if (ch.kind == ChannelKind::kPostural && (ch.joint < 0 || ch.joint >= Robot::kDofs)) return false;
  }
  return true;
}

// iCubNancy01's channels (the shipped configuration).
inline constexpr int kChannels = kinematics::NancyRobot::kChannels;
inline constexpr const Channel (&kChannelTable)[kChannels] = generated::icub_nancy01::kChannelTable;
using ChannelVector = ChannelVectorOf<kinematics::NancyRobot>;
static_assert(validChannelTable<kinematics::NancyRobot>());

/// Nancy's postural channel indices (its generated table's order).
enum NancyPosturalChannel : int {
  kLShoulderYaw = generated::icub_nancy01::kChannelLShoulderYaw,
  kLElbow = generated::icub_nancy01::kChannelLElbow,
  kLWristProsup = generated::icub_nancy01::kChannelLWristProsup,
  kRShoulderYaw = generated::icub_nancy01::kChannelRShoulderYaw,
  kRElbow = generated::icub_nancy01::kChannelRElbow,
  kRWristProsup = generated::icub_nancy01::kChannelRWristProsup,
  kNeckPitch = generated::icub_nancy01::kChannelNeckPitch,
  kNeckYaw = generated::icub_nancy01::kChannelNeckYaw,
  kTorsoPitch = generated::icub_nancy01::kChannelTorsoPitch,
  kTorsoYaw = generated::icub_nancy01::kChannelTorsoYaw,
  kTorsoRoll = generated::icub_nancy01::kChannelTorsoRoll,
};

/// Maps channels onto the robot's joints: joint_of[c] is the q index of
/// postural channel c, -1 for Cartesian channels, from the generated channel
/// table. False when the table does not fit the runtime (validChannelTable).
template <class Robot>
bool postureJointMap(int (&joint_of)[Robot::kChannels]) noexcept {
  if (!validChannelTable<Robot>()) return false;
  for (int c = 0; c < Robot::kChannels; ++c)
    joint_of[c] = Robot::channels()[c].kind == ChannelKind::kPostural ? Robot::channels()[c].joint : -1;
  return true;
}

/// The channels a robot state realises: CoM ground projection, waist (root)
/// height and hand positions from the kinematics, postures from q. Used as
/// the operator's rest references and to read the executed posture.
template <class Robot>
ChannelVectorOf<Robot> channelsOf(const kinematics::Kinematics<Robot>& k, const Eigen::Matrix<double, Robot::kDofs, 1>& q,
                                  const int (&joint_of)[Robot::kChannels]) noexcept {
  ChannelVectorOf<Robot> y = ChannelVectorOf<Robot>::Zero();
  y[kComX] = k.com().x();
  y[kComY] = k.com().y();
  y[kWaistZ] = k.framePose(Robot::kFrameRoot).p.z();
  y.template segment<3>(kLHandX) = k.framePose(Robot::kFrameLeftHand).p;
  y.template segment<3>(kRHandX) = k.framePose(Robot::kFrameRightHand).p;
  for (int c = 0; c < Robot::kChannels; ++c)
    if (joint_of[c] >= 0) y[c] = q[joint_of[c]];
  return y;
}

/// IK references from channel values and their rates. Joints without a
/// channel keep the posture in `rest` (the home posture).
template <class Robot>
void toIkReferences(const ChannelVectorOf<Robot>& y, const ChannelVectorOf<Robot>& ydot, const int (&joint_of)[Robot::kChannels],
                    const Eigen::Matrix<double, Robot::kDofs, 1>& rest, ik::References<Robot::kDofs>& r) noexcept {
  r.hand_position[0] = y.template segment<3>(kLHandX);
  r.hand_velocity[0] = ydot.template segment<3>(kLHandX);
  r.hand_position[1] = y.template segment<3>(kRHandX);
  r.hand_velocity[1] = ydot.template segment<3>(kRHandX);
  r.com_x = y[kComX];
  r.com_x_velocity = ydot[kComX];
  r.com_y = y[kComY];
  r.com_y_velocity = ydot[kComY];
  r.waist_z = y[kWaistZ];
  r.waist_z_velocity = ydot[kWaistZ];
  r.posture = rest;
  r.posture_velocity.setZero();
  for (int c = 0; c < Robot::kChannels; ++c) {
    if (joint_of[c] < 0) continue;
    r.posture[joint_of[c]] = y[c];
    r.posture_velocity[joint_of[c]] = ydot[c];
  }
}

}  // namespace prescient::controller
