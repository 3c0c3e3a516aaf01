#pragma once
// Retargeting of real Xsens MVN recordings to iCub references (paper S2).
//
//  - Postures: Delta q_R = q_0R + (q_H - q_0H) per mapped joint. q_H - q_0H is
//    the human's rotation of the child segment relative to its parent since
//    the first frame, as a rotation vector in the parent's initial orientation,
//    mapped into the robot's root frame and projected on the robot joint's axis
//    at the home posture (for a one-axis rotation about that axis this is
//    exactly the joint angle change). Clipped to the robot's limits.
//    Map (child rel. parent -> robot joints):
//      T8 rel Pelvis          -> torso_pitch, torso_roll, torso_yaw
//      Head rel T8            -> neck_pitch, neck_yaw
//      UpperArm rel Shoulder  -> *_shoulder_yaw (humeral rotation)
//      ForeArm rel UpperArm   -> *_elbow
//      Hand rel ForeArm       -> *_wrist_prosup
//  - Hands: translation relative to the initial pose, scaled by 0.4, in the
//    robot frame (human heading at the first frame = robot forward).
//  - CoM: the human CoM from segment positions and de Leva (1996) segment mass
//    fractions ("Adjustments to Zatsiorsky-Seluyanov's segment inertia
//    parameters", J. Biomech. 29(9)); its normalised offset along the feet line
//    o = ((c - l)·(r - l)) / |r - l|^2, and the same across it, rebuilt
//    between the robot's feet.
//  - Waist height: the pelvis height change scaled by robot/human leg length.
// Axes: Xsens world x forward (at the first frame, after removing the
// heading), y left, z up; iCub root frame x back, y right, z up.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "prescient/controller/reference_channels.hpp"

namespace prescient::hil {

/// One sample of the 23 Xsens MVN segments (pN.csv: position, quaternion x 180/pi).
struct XsensFrame {
  Eigen::Vector3d position[23];
  Eigen::Quaterniond orientation[23];
};

enum XsensSegment : int {
  kPelvis = 0, kL5, kL3, kT12, kT8, kNeck, kHead,
  kRightShoulder, kRightUpperArm, kRightForeArm, kRightHand,
  kLeftShoulder, kLeftUpperArm, kLeftForeArm, kLeftHand,
  kRightUpperLeg, kRightLowerLeg, kRightFoot, kRightToe,
  kLeftUpperLeg, kLeftLowerLeg, kLeftFoot, kLeftToe,
};

/// Reads pN.csv; throws CodegenError naming file and line on bad input.
std::vector<XsensFrame> readXsensSegments(const std::string& path);

/// Whole-body CoM from the segments (de Leva 1996, male fractions).
Eigen::Vector3d humanCom(const XsensFrame& f);

struct RetargetOptions {
  double rate_in_hz = 60.0;   // pN.csv has no rate; 60 Hz (see codegen/promp/specs/putaside_box.spec)
  double rate_out_hz = 100.0;
  double hand_scale = 0.4;
};

/// Retargets a recording into reference channels at rate_out_hz.
std::vector<controller::ChannelVector> retarget(const std::vector<XsensFrame>& frames, const RetargetOptions& options);

}  // namespace prescient::hil
