#include "datasets/retarget.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "common/csv.hpp"
#include "common/output.hpp"
#include "prescient/ik/icub_nancy01.hpp"

namespace prescient::hil {
namespace {

namespace gen = generated::icub_nancy01;
using namespace controller;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// Human (x fwd, y left, z up) -> iCub root (x back, y right, z up).
const Mat3 kHumanToRobot = Eigen::Vector3d(-1, -1, 1).asDiagonal();

// de Leva (1996), male: mass fraction and CoM position along proximal -> distal.
struct SegmentMass {
  int proximal, distal;
  double fraction, com_ratio;
};
constexpr SegmentMass kMasses[] = {
    {kPelvis, kL3, 0.1117, 0.6115},          // lower trunk (omphalion -> hip centres, reversed: approx.)
    {kL3, kT8, 0.1633, 0.4502},              // middle trunk
    {kT8, kNeck, 0.1596, 0.2999},            // upper trunk
    {kNeck, kHead, 0.0694, 1.0},             // head + neck (CoM near the head segment origin + above, approx.)
    {kRightUpperArm, kRightForeArm, 0.0271, 0.5772}, {kLeftUpperArm, kLeftForeArm, 0.0271, 0.5772},
    {kRightForeArm, kRightHand, 0.0162, 0.4574},     {kLeftForeArm, kLeftHand, 0.0162, 0.4574},
    {kRightHand, kRightHand, 0.0061, 0.0},           {kLeftHand, kLeftHand, 0.0061, 0.0},
    {kRightUpperLeg, kRightLowerLeg, 0.1416, 0.4095}, {kLeftUpperLeg, kLeftLowerLeg, 0.1416, 0.4095},
    {kRightLowerLeg, kRightFoot, 0.0433, 0.4459},    {kLeftLowerLeg, kLeftFoot, 0.0433, 0.4459},
    {kRightFoot, kRightToe, 0.0137, 0.4415},          {kLeftFoot, kLeftToe, 0.0137, 0.4415},
};

// Rotation of `child` relative to `parent` since frame 0, as a rotation vector
// expressed in the parent's initial (world) orientation.
Vec3 relativeRotation(const XsensFrame& f, const XsensFrame& f0, int parent, int child) {
  const Eigen::Quaterniond rel = f.orientation[parent].conjugate() * f.orientation[child];
  const Eigen::Quaterniond rel0 = f0.orientation[parent].conjugate() * f0.orientation[child];
  const Eigen::AngleAxisd d(rel * rel0.conjugate());  // in the parent frame
  Vec3 v = d.angle() * d.axis();
  if (d.angle() > M_PI) v = (d.angle() - 2 * M_PI) * d.axis();
  return f0.orientation[parent].toRotationMatrix() * v;
}

}  // namespace

std::vector<XsensFrame> readXsensSegments(const std::string& path) {
  codegen::CsvOptions options;
  options.min_rows = 2;
  const codegen::NumericCsv csv = codegen::readNumericCsv(path, options);
  if (csv.columns != 23 * 7)
    throw codegen::CodegenError(path + ":" + std::to_string(csv.lines[0]) + ": " + std::to_string(csv.columns) +
                                " columns, expected 161 (23 segments x 7)");
  std::vector<XsensFrame> frames;
  for (std::size_t r = 0; r < csv.rows(); ++r) {
    XsensFrame f;
    for (int s = 0; s < 23; ++s) {
      const std::size_t c = 7 * static_cast<std::size_t>(s);
      f.position[s] = Vec3(csv.at(r, c), csv.at(r, c + 1), csv.at(r, c + 2));
      Eigen::Quaterniond q(csv.at(r, c + 3), csv.at(r, c + 4), csv.at(r, c + 5), csv.at(r, c + 6));
      if (q.norm() < 1e-6) csv.fail(r, c + 3, "segment " + std::to_string(s) + ": zero quaternion");
      f.orientation[s] = q.normalized();  // the file stores it x 180/pi
    }
    frames.push_back(f);
  }
  return frames;
}

Vec3 humanCom(const XsensFrame& f) {
  Vec3 c = Vec3::Zero();
  double m = 0;
  for (const SegmentMass& s : kMasses) {
    const Vec3 p = f.position[s.proximal] + s.com_ratio * (f.position[s.distal] - f.position[s.proximal]);
    c += s.fraction * p;
    m += s.fraction;
  }
  return c / m;
}

std::vector<ChannelVector> retarget(const std::vector<XsensFrame>& frames, const RetargetOptions& o) {
  // The robot's home: rest references, joint axes (world) and feet.
  kinematics::NancyKinematics k;
  (void)k.update(kinematics::Pose{}, ik::homePosture());
  int joint_of[kChannels];
  (void)postureJointMap<kinematics::NancyRobot>(joint_of);
  const ChannelVector rest = channelsOf<kinematics::NancyRobot>(k, ik::homePosture(), joint_of);
  auto axis = [&](int c) { return k.jointAxis(gen::kJointTable[joint_of[c]].body); };
  const Vec3 robot_l = k.framePose(gen::kFrameLeftSole).p, robot_r = k.framePose(gen::kFrameRightSole).p;
  const double robot_leg = k.framePose(gen::kFrameRoot).p.z() - 0.5 * (robot_l.z() + robot_r.z());

  const XsensFrame& f0 = frames.front();
  // Heading: the pelvis forward axis at the first frame, in the ground plane.
  Vec3 fwd = f0.orientation[kPelvis].toRotationMatrix().col(0);
  fwd.z() = 0;
  const double heading = std::atan2(fwd.y(), fwd.x());
  const Mat3 unheading = Eigen::AngleAxisd(-heading, Vec3::UnitZ()).toRotationMatrix();
  const Mat3 toRobot = kHumanToRobot * unheading;
  const double human_leg = f0.position[kPelvis].z() - 0.5 * (f0.position[kLeftFoot].z() + f0.position[kRightFoot].z());

  struct Map {
    int channel, parent, child;
  };
  const Map maps[] = {{kTorsoPitch, kPelvis, kT8}, {kTorsoRoll, kPelvis, kT8}, {kTorsoYaw, kPelvis, kT8},
                      {kNeckPitch, kT8, kHead}, {kNeckYaw, kT8, kHead},
                      {kRShoulderYaw, kRightShoulder, kRightUpperArm}, {kLShoulderYaw, kLeftShoulder, kLeftUpperArm},
                      {kRElbow, kRightUpperArm, kRightForeArm}, {kLElbow, kLeftUpperArm, kLeftForeArm},
                      {kRWristProsup, kRightForeArm, kRightHand}, {kLWristProsup, kLeftForeArm, kLeftHand}};

  const double duration = (frames.size() - 1) / o.rate_in_hz;
  const int n_out = static_cast<int>(std::floor(duration * o.rate_out_hz)) + 1;
  std::vector<ChannelVector> out;
  out.reserve(static_cast<std::size_t>(n_out));
  auto channelsAt = [&](const XsensFrame& f) {
    ChannelVector y = rest;
    for (int h = 0; h < 2; ++h) {
      const int seg = h == 0 ? kLeftHand : kRightHand;
      y.segment<3>(h == 0 ? kLHandX : kRHandX) += o.hand_scale * toRobot * (f.position[seg] - f0.position[seg]);
    }
    // CoM: offsets along and across the feet line, normalised by the feet distance.
    const Vec3 c = humanCom(f), l = f.position[kLeftFoot], r = f.position[kRightFoot];
    Eigen::Vector2d lr = (r - l).head<2>(), lc = (c - l).head<2>();
    const double d2 = lr.squaredNorm();
    const double along = lc.dot(lr) / d2;
    const double across = (lr.x() * lc.y() - lr.y() * lc.x()) / d2;  // left-handed side positive
    const Eigen::Vector2d rl = (robot_r - robot_l).head<2>();
    const Eigen::Vector2d perp(-rl.y(), rl.x());  // robot_l->robot_r rotated +90 deg
    const Eigen::Vector2d com_xy = robot_l.head<2>() + along * rl + across * perp;
    y[kComX] = com_xy.x();
    y[kComY] = com_xy.y();
    y[kWaistZ] = rest[kWaistZ] + (robot_leg / human_leg) * (f.position[kPelvis].z() - f0.position[kPelvis].z());
    for (const Map& m : maps) {
      const Vec3 w = kHumanToRobot * (unheading * relativeRotation(f, f0, m.parent, m.child));
      const auto& J = gen::kJointTable[joint_of[m.channel]];
      y[m.channel] = std::clamp(rest[m.channel] + w.dot(axis(m.channel)), J.lower, J.upper);
    }
    return y;
  };
  // The CoM 'across' offset must map the human's left to the robot's left:
  // both perpendiculars are the left->right foot vector turned by +90 deg in
  // their own (right-handed, z up) frames, so the sign carries over.
  for (int i = 0; i < n_out; ++i) {
    const double t = i / o.rate_out_hz * o.rate_in_hz;
    const std::size_t a = std::min(static_cast<std::size_t>(t), frames.size() - 2);
    const double u = std::min(1.0, t - static_cast<double>(a));
    const ChannelVector ya = channelsAt(frames[a]), yb = channelsAt(frames[a + 1]);
    out.push_back((1 - u) * ya + u * yb);
  }
  return out;
}

}  // namespace prescient::hil
