#pragma once
// The operator's reference channels: what the retargeting produces, what the
// packets carry, what the ProMPs learn and predict, and what the IK tracks.
// The paper's set (Appendix II): CoM ground projection, waist height, both hand
// positions, arm postures (shoulder rotation, elbow flexion, forearm rotation),
// neck posture (flexion, rotation), torso posture (flexion, rotation, abduction).
// Positions in metres in the world frame (the iCub root frame at the start:
// x back, y right, z up); postures in radians (joint angles of the robot).
#include "prescient/ik/whole_body_ik.hpp"

namespace prescient::controller {

enum class ChannelKind { kCartesian, kPostural };

struct Channel {
  const char* name;
  const char* unit;
  ChannelKind kind;
  const char* joint;  // the robot joint a postural channel drives, else nullptr
};

inline constexpr int kChannels = 20;
inline constexpr Channel kChannelTable[kChannels] = {
    {"com_x", "m", ChannelKind::kCartesian, nullptr},
    {"com_y", "m", ChannelKind::kCartesian, nullptr},
    {"waist_z", "m", ChannelKind::kCartesian, nullptr},
    {"l_hand_x", "m", ChannelKind::kCartesian, nullptr},
    {"l_hand_y", "m", ChannelKind::kCartesian, nullptr},
    {"l_hand_z", "m", ChannelKind::kCartesian, nullptr},
    {"r_hand_x", "m", ChannelKind::kCartesian, nullptr},
    {"r_hand_y", "m", ChannelKind::kCartesian, nullptr},
    {"r_hand_z", "m", ChannelKind::kCartesian, nullptr},
    {"l_shoulder_yaw", "rad", ChannelKind::kPostural, "l_shoulder_yaw"},
    {"l_elbow", "rad", ChannelKind::kPostural, "l_elbow"},
    {"l_wrist_prosup", "rad", ChannelKind::kPostural, "l_wrist_prosup"},
    {"r_shoulder_yaw", "rad", ChannelKind::kPostural, "r_shoulder_yaw"},
    {"r_elbow", "rad", ChannelKind::kPostural, "r_elbow"},
    {"r_wrist_prosup", "rad", ChannelKind::kPostural, "r_wrist_prosup"},
    {"neck_pitch", "rad", ChannelKind::kPostural, "neck_pitch"},
    {"neck_yaw", "rad", ChannelKind::kPostural, "neck_yaw"},
    {"torso_pitch", "rad", ChannelKind::kPostural, "torso_pitch"},
    {"torso_yaw", "rad", ChannelKind::kPostural, "torso_yaw"},
    {"torso_roll", "rad", ChannelKind::kPostural, "torso_roll"},
};

enum ChannelIndex : int {
  kComX = 0, kComY, kWaistZ,
  kLHandX, kLHandY, kLHandZ,
  kRHandX, kRHandY, kRHandZ,
  kLShoulderYaw, kLElbow, kLWristProsup,
  kRShoulderYaw, kRElbow, kRWristProsup,
  kNeckPitch, kNeckYaw,
  kTorsoPitch, kTorsoYaw, kTorsoRoll,
};

using ChannelVector = Eigen::Matrix<double, kChannels, 1>;

/// Maps channels onto the robot's joints: joint_of[c] is the q index of
/// postural channel c, -1 for Cartesian channels. Built once (init-time name
/// lookup); false when a postural channel's joint is not in the robot.
template <class Robot>
bool postureJointMap(int (&joint_of)[kChannels]) noexcept {
  for (int c = 0; c < kChannels; ++c) {
    joint_of[c] = -1;
    if (kChannelTable[c].joint == nullptr) continue;
    for (int j = 0; j < Robot::kDofs; ++j) {
      const char* a = Robot::joints()[j].name;
      const char* b = kChannelTable[c].joint;
      while (*a && *a == *b) { ++a; ++b; }
      if (*a == 0 && *b == 0) joint_of[c] = j;
    }
    if (joint_of[c] < 0) return false;
  }
  return true;
}

/// The channels a robot state realises: CoM ground projection, waist (root)
/// height and hand positions from the kinematics, postures from q. Used as
/// the operator's rest references and to read the executed posture.
template <class Robot>
ChannelVector channelsOf(const kinematics::Kinematics<Robot>& k, const Eigen::Matrix<double, Robot::kDofs, 1>& q,
                         const int (&joint_of)[kChannels]) noexcept {
  ChannelVector y = ChannelVector::Zero();
  y[kComX] = k.com().x();
  y[kComY] = k.com().y();
  y[kWaistZ] = k.framePose(Robot::kFrameRoot).p.z();
  y.template segment<3>(kLHandX) = k.framePose(Robot::kFrameLeftHand).p;
  y.template segment<3>(kRHandX) = k.framePose(Robot::kFrameRightHand).p;
  for (int c = 0; c < kChannels; ++c)
    if (joint_of[c] >= 0) y[c] = q[joint_of[c]];
  return y;
}

/// IK references from channel values and their rates. Joints without a
/// channel keep the posture in `rest` (the home posture).
template <class Robot>
void toIkReferences(const ChannelVector& y, const ChannelVector& ydot, const int (&joint_of)[kChannels],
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
  for (int c = 0; c < kChannels; ++c) {
    if (joint_of[c] < 0) continue;
    r.posture[joint_of[c]] = y[c];
    r.posture_velocity[joint_of[c]] = ydot[c];
  }
}

}  // namespace prescient::controller
