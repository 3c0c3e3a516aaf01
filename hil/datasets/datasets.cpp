// The simulated operator and the three datasets. Every parameter is named
// here; README.md ("Datasets") tabulates them.
#include "datasets/datasets.hpp"

#include "datasets/retarget.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <fstream>
#include <map>
#include <sstream>

#include "common/output.hpp"
#include "common/rng.hpp"
#include "prescient/ik/icub_nancy01.hpp"

namespace prescient::hil {
namespace {

namespace gen = generated::icub_nancy01;
using namespace controller;
using Vec3 = Eigen::Vector3d;

// ---- parameters of the simulated operator --------------------------------------
constexpr double kRestBefore = 0.3;        // still before the motion [s]
constexpr double kRestAfter = 0.3;          // still after it [s]
constexpr double kSettle = 1.5;            // IK settles on the first reference before recording [s]
constexpr double kTrialTiming = 0.20;      // trial duration factor uniform in [1 - 0.2, 1 + 0.2] ...
constexpr double kOperatorTiming[3] = {0.94, 1.0, 1.06};  // ... times the operator's own factor
constexpr double kViaSigma = 0.012;        // via-point offset std [m], per trial
constexpr double kOperatorViaSigma = 0.010;  // per-operator offset of all via points [m]
constexpr double kPostureSigma = 0.03;     // via-point posture offset std [rad]
constexpr double kNoiseCartesian = 0.0001; // sensor noise std on Cartesian channels [m] (retargeted Xsens, x 0.4)
constexpr double kNoisePosture = 0.001;    // sensor noise std on postural channels [rad]
constexpr int kOperators = 3;              // demonstrations cycle through 3 simulated operators

// ---- the arm/trunk posture layer (shoulder rotation, forearm rotation, torso
// roll, the idle arm, CoM y, a small knee dip) ----------------------------------------------------
// What the via-point script above does not say: how the operator turns the
// forearm and the upper arm to orient the hand, how they lean sideways, what
// the arm that does not reach does, and where the CoM goes when they lean.
// Sizes from the retargeted PutasideBox recordings (p1-p10, `prescient-hil
// datasets --xsens ../shared/demos/PutasideBox`, report.txt; per-demo range
// min / median / max): r_shoulder_yaw 0.04 / 0.13 / 0.37 rad, l_shoulder_yaw
// 0.11 / 0.21 / 0.30, r_wrist_prosup 0.02 / 0.09 / 0.16, l_wrist_prosup 0.07 /
// 0.14 / 0.20, torso_roll 0.29 / 0.42 / 0.50 (putting a box aside is a large
// lean), torso_yaw 0.20 / 0.29 / 0.50, com_y 2.8 / 4.1 / 6.3 cm, with com_y
// falling 0.06-0.16 m (mean 0.11) per rad of torso roll (least squares per
// recording). The synthetic tasks are smaller motions than putting a box
// aside, so the leans are smaller; arm rotations are of the same size.
// Signs (iCub joints at home, checked with the FK): +shoulder_yaw is internal
// rotation (the hand moves inwards and down), +wrist_prosup turns the palm
// down (pronation), both mirrored left/right (the same value is the mirror
// motion); +torso_roll leans left (the right hand rises, the CoM moves to -y).
// Task intents (rad, at the grasp / hold keys; see the primitives):
//   bottle: forearm +0.10 pronated for a low bottle (table), -0.12 supinated
//     for a high one (box top); shoulder kSyForward internal for a forward reach
//     plus kSyPerLateral per m the hand moves inwards (reaching across: more
//     internal; around an obstacle on the outside: external); lean towards the
//     hand's side, kRollPerLateral per m, and kRollLow more for a low bottle.
//   box: both forearms kBoxProsup (palms on the box sides), both upper arms
//     kBoxShoulderYaw internal (squeezing the box); leans: pick low 0.12, mid
//     0.06, table 0.03, place on the floor 0.15, on the table 0.04, into the
//     container (to the right, where the trunk turns) -0.20 with the shoulders
//     turned the same way (right external, left internal, kSidewaysShoulderYaw),
//     to a person 0.10.
constexpr double kSyForward = 0.08;         // internal shoulder rotation of a forward reach [rad]
constexpr double kSyPerLateral = 1.5;       // ... plus per m of inward hand motion [rad/m]
constexpr double kRollPerLateral = 1.0;     // lean towards the reaching hand, per m of its lateral motion [rad/m]
constexpr double kRollLow = 0.06;           // extra lean (towards the hand) for a low bottle [rad]
constexpr double kProsupLow = 0.10;         // forearm for a low bottle (pronated) [rad]
constexpr double kProsupHigh = -0.12;       // forearm for a high bottle (supinated) [rad]
constexpr double kBoxProsup = -0.15;        // both forearms holding a box [rad]
constexpr double kBoxShoulderYaw = 0.12;    // both upper arms holding a box (internal) [rad]
constexpr double kSidewaysShoulderYaw = 0.15;  // placing to the side: the shoulders turn that way [rad]
constexpr double kIdleElbow = 0.06;         // the idle (left) arm of a one-handed reach: elbow flexes ... [rad]
constexpr double kIdleShoulderYaw = 0.05;   // ... the upper arm rotates inwards ... [rad]
constexpr double kIdleProsup = 0.04;        // ... and the forearm turns, as the trunk leans [rad]
constexpr double kComYPerRoll = -0.11;      // CoM y per rad of torso roll (PutasideBox least squares) [m/rad]
// Variability of this layer, as for the via points: per operator, a gain on
// each intent (1 + kStyleGainSigma N, clipped to [0.6, 1.4]) and a habitual
// offset at every moving key; per trial, an offset at every moving key.
constexpr double kStyleGainSigma = 0.2;
constexpr double kOperatorArmSigma = 0.03;  // per-operator shoulder yaw / forearm offset [rad]
constexpr double kOperatorTrunkSigma = 0.02;  // per-operator torso roll / torso yaw offset [rad]
constexpr double kTrialArmSigma = 0.03;     // per-trial shoulder yaw / forearm / idle-arm offset [rad]
constexpr double kTrialTrunkSigma = 0.02;   // per-trial torso roll / torso yaw offset [rad]
constexpr double kComYGainSigma = 0.25;     // per-operator CoM y gain factor std (1 + 0.25 N, in [0.5, 1.5])
constexpr double kTrialComYSigma = 0.002;   // per-trial CoM y offset [m]
constexpr double kOperatorWaistSigma = 0.002;  // per-operator knee dip at a moving key [m] (a box picked from the
constexpr double kTrialWaistSigma = 0.003;  // table, placed on it or handed over has no scripted waist motion) [m]
// The layer draws from its own generator (seed ^ kStyleSeed), so that the hands,
// the timing and the other postures are the same draws as without it.
constexpr unsigned long long kStyleSeed = 0x5771eull;

using tools::Rng;

// A keyframe: channel offsets from the operator's rest references, reached at
// time t (nominal seconds from the motion start) by a minimum-jerk segment.
// The posture layer's intents at a key (see "the arm/trunk posture layer").
struct Arms {
  double r_shoulder_yaw = 0, l_shoulder_yaw = 0, r_prosup = 0, l_prosup = 0, torso_roll = 0;
  bool one_handed = false;  // the left arm is idle (kIdle*) and its hand moves with the trunk
  bool operator==(const Arms& o) const {
    return r_shoulder_yaw == o.r_shoulder_yaw && l_shoulder_yaw == o.l_shoulder_yaw && r_prosup == o.r_prosup &&
           l_prosup == o.l_prosup && torso_roll == o.torso_roll && one_handed == o.one_handed;
  }
};

struct Key {
  double t;
  ChannelVector delta;
  Arms arms{};
};

struct Script {
  std::string task;
  std::vector<Key> keys;  // first key at t = 0 (the start posture)
};

ChannelVector zero() { return ChannelVector::Zero(); }

// Offsets of the bodily channels for a pose: right/left hand deltas, waist,
// CoM, torso pitch, neck pitch, and the arm postures that go with the reach.
ChannelVector pose(const Vec3& right, const Vec3& left, double waist = 0, double com_x = 0, double torso_pitch = 0,
                   double neck_pitch = 0, double elbow = 0, double torso_yaw = 0) {
  ChannelVector d = zero();
  d.segment<3>(kRHandX) = right;
  d.segment<3>(kLHandX) = left;
  d[kWaistZ] = waist;
  d[kComX] = com_x;
  d[kTorsoPitch] = torso_pitch;
  d[kNeckPitch] = neck_pitch;
  d[kRElbow] = elbow;
  d[kLElbow] = left.norm() > 0 ? elbow : 0.0;
  d[kTorsoYaw] = torso_yaw;
  d[kNeckYaw] = -0.5 * torso_yaw;
  return d;
}

// ---- the primitives (iCub root frame: x back, y right, z up) --------------------
// Bottle reaching, right hand: reach (with an optional via point around an
// obstacle), grasp, then bring the bottle to a second place (`then`). The
// motion is continuous over ~5.5 s, as a teleoperated reach is.
Script bottle(const std::string& task, const Vec3& target, const Vec3* via, double slow = 1.0,
              const Vec3& then = Vec3(-0.04, -0.08, 0.10)) {
  Script s{task, {}};
  const bool low = target.z() < 0.05;
  // The arm/trunk intents of the right hand at a place p (offset from rest):
  // inward motion is -y for the right hand.
  auto arms = [&](const Vec3& p, double prosup, double share) {
    Arms a;
    a.one_handed = true;
    a.r_shoulder_yaw = share * (kSyForward + kSyPerLateral * -p.y());
    a.r_prosup = share * prosup;
    a.torso_roll = share * (-kRollPerLateral * p.y() - (low ? kRollLow : 0.0));
    return a;
  };
  s.keys.push_back({0.0, zero(), Arms{0, 0, 0, 0, 0, true}});
  const double look = low ? 0.3 : -0.1;  // look down at a low bottle, up at a high one
  const double bend = low ? 0.18 : 0.02;
  const double prosup = low ? kProsupLow : kProsupHigh;
  if (via) s.keys.push_back({1.4, pose(*via, Vec3::Zero(), -0.005, 0.002, 0.5 * bend, 0.5 * look, -0.2, 0.05), arms(*via, prosup, 0.6)});
  s.keys.push_back({3.0, pose(target, Vec3::Zero(), -0.01, 0.004, bend, look, -0.35, 0.1), arms(target, prosup, 1.0)});
  s.keys.push_back({3.3, pose(target, Vec3::Zero(), -0.01, 0.004, bend, look, -0.35, 0.1), arms(target, prosup, 1.0)});
  // Bringing the bottle to its second place, upright: the forearm half way back.
  Arms carry = arms(then, 0.5 * prosup, 1.0);
  carry.torso_roll = -kRollPerLateral * then.y();
  s.keys.push_back({5.5, pose(then, Vec3::Zero(), -0.005, 0.002, 0.04, 0.1, -0.1, -0.05), carry});
  for (auto& k : s.keys) k.t *= slow;
  return s;
}

// Box handling, both hands 20 cm apart (the box between the palms).
constexpr double kBoxSqueeze = 0.07;  // each hand moves 7 cm inwards (y)
// Both arms holding the box, leaning `roll`; `side` turns the shoulders towards +y (right).
Arms boxArms(double share, double roll, double side = 0) {
  Arms a;
  a.r_shoulder_yaw = share * kBoxShoulderYaw - side * kSidewaysShoulderYaw;
  a.l_shoulder_yaw = share * kBoxShoulderYaw + side * kSidewaysShoulderYaw;
  a.r_prosup = a.l_prosup = share * kBoxProsup;
  a.torso_roll = roll;
  return a;
}
const Arms kCarryArms = boxArms(1.0, 0.0);

Script pickUp(const std::string& task, double forward, double down, double waist, double torso, double roll) {
  Script s{task, {}};
  s.keys.push_back({0.0, zero()});
  const Vec3 r(-forward, -kBoxSqueeze, -down), l(-forward, kBoxSqueeze, -down);
  s.keys.push_back({1.2, pose(r + Vec3(0, 0.05, 0.03), l + Vec3(0, -0.05, 0.03), 0.6 * waist, 0.006, 0.7 * torso, 0.3, -0.3),
                    boxArms(0.5, 0.6 * roll)});
  s.keys.push_back({3.0, pose(r, l, waist, 0.01, torso, 0.4, -0.4), boxArms(1.0, roll)});
  s.keys.push_back({3.8, pose(r, l, waist, 0.01, torso, 0.4, -0.4), boxArms(1.0, roll)});
  const Vec3 carry_r(-0.03, -kBoxSqueeze, 0.02), carry_l(-0.03, kBoxSqueeze, 0.02);
  s.keys.push_back({6.2, pose(carry_r, carry_l, 0.0, 0.004, 0.05, 0.1, 0.1), kCarryArms});
  return s;
}

Script place(const std::string& task, const Vec3& where, double waist, double torso, double yaw, double roll, double side = 0) {
  Script s{task, {}};
  const Vec3 carry_r(-0.03, -kBoxSqueeze, 0.02), carry_l(-0.03, kBoxSqueeze, 0.02);
  const ChannelVector carry = pose(carry_r, carry_l, 0.0, 0.004, 0.05, 0.1, 0.1);
  s.keys.push_back({0.0, carry, kCarryArms});
  const Vec3 r = carry_r + where, l = carry_l + where;
  s.keys.push_back({2.6, pose(r, l, waist, 0.008, torso, 0.3, -0.3, yaw), boxArms(1.0, roll, side)});
  s.keys.push_back({3.2, pose(r, l, waist, 0.008, torso, 0.3, -0.3, yaw), boxArms(1.0, roll, side)});
  // Let go: the hands open outwards and come back up, the forearms turn back.
  s.keys.push_back({4.8, pose(r + Vec3(0.04, 0.04, 0.06), l + Vec3(0.04, -0.04, 0.06), 0.5 * waist, 0.004, 0.5 * torso, 0.15, -0.1,
                             0.5 * yaw), boxArms(0.3, 0.5 * roll, 0.5 * side)});
  return s;
}

// Three draws in a fixed order. The order in which a call's arguments are
// evaluated is unspecified: Vec3(rng.normal(), rng.normal(), rng.normal())
// gave other datasets with clang (left to right) than with gcc (right to
// left). The draws keep gcc's order (z, y, x) so the datasets, the
// Multiple Tasks tables and the golden stream stay the same bytes.
Vec3 draw3(const std::function<double()>& draw) {
  const double z = draw();
  const double y = draw();
  const double x = draw();
  return Vec3(x, y, z);
}

// Minimum-jerk position between two keys.
double minJerk(double u) { return u * u * u * (10 - 15 * u + 6 * u * u); }

struct Operator {
  double timing;     // operator's duration factor
  Vec3 offset;       // operator's habitual via-point offset
  // The posture layer: gains on the intents and habitual offsets, per channel
  // (shoulder yaw, forearm, idle elbow, torso roll, torso yaw), and the CoM y gain factor.
  ChannelVector gain = ChannelVector::Ones(), habit = ChannelVector::Zero();
  double com_y_gain = 1.0;
};

// The channels of the posture layer and their per-operator / per-trial offset std.
struct LayerChannel {
  int channel;
  double operator_sigma, trial_sigma;
};
constexpr LayerChannel kLayer[] = {
    {kRShoulderYaw, kOperatorArmSigma, kTrialArmSigma}, {kLShoulderYaw, kOperatorArmSigma, kTrialArmSigma},
    {kRWristProsup, kOperatorArmSigma, kTrialArmSigma}, {kLWristProsup, kOperatorArmSigma, kTrialArmSigma},
    {kLElbow, kOperatorArmSigma, kTrialArmSigma},       {kTorsoRoll, kOperatorTrunkSigma, kTrialTrunkSigma},
    {kTorsoYaw, kOperatorTrunkSigma, kTrialTrunkSigma}, {kWaistZ, kOperatorWaistSigma, kTrialWaistSigma},
};

Operator drawStyle(Operator op, Rng& srng) {
  for (const LayerChannel& l : kLayer) {
    op.gain[l.channel] = std::clamp(1 + kStyleGainSigma * srng.normal(), 0.6, 1.4);
    op.habit[l.channel] = l.operator_sigma * srng.normal();
  }
  op.com_y_gain = std::clamp(1 + kComYGainSigma * srng.normal(), 0.5, 1.5);
  return op;
}

// The robot's body at home, for the idle hand that the trunk carries.
struct Body {
  kinematics::NancyKinematics k;
  int joint_of[kChannels];
  JointVector home;
  Vec3 left_hand;
  // Where the left hand goes (offset from home) when the postural channels
  // move by d and the arm keeps its other joints.
  Vec3 leftHandOffset(const ChannelVector& d) {
    JointVector q = home;
    for (int c : {kTorsoPitch, kTorsoRoll, kTorsoYaw, kLShoulderYaw, kLElbow, kLWristProsup}) q[joint_of[c]] += d[c];
    (void)k.update(kinematics::Pose{}, q);
    return k.framePose(gen::kFrameLeftHand).p - left_hand;
  }
};

// Adds the posture layer to a key's (already perturbed) offsets: the intents
// times the operator's gains, plus the operator's habit and a trial offset at a
// moving key; the neck turns back by half the added trunk yaw; the CoM follows
// the lean; a one-handed task's left hand goes where the trunk and the idle arm take it.
void addLayer(const Arms& a, bool moving, const Operator& op, Rng& srng, Body& body, ChannelVector& d) {
  ChannelVector intent = ChannelVector::Zero();
  intent[kRShoulderYaw] = a.r_shoulder_yaw;
  intent[kLShoulderYaw] = a.l_shoulder_yaw + (a.one_handed && moving ? kIdleShoulderYaw : 0.0);
  intent[kRWristProsup] = a.r_prosup;
  intent[kLWristProsup] = a.l_prosup + (a.one_handed && moving ? kIdleProsup : 0.0);
  intent[kLElbow] = a.one_handed && moving ? kIdleElbow : 0.0;
  intent[kTorsoRoll] = a.torso_roll;
  const double yaw_before = d[kTorsoYaw];
  for (const LayerChannel& l : kLayer) {
    d[l.channel] += op.gain[l.channel] * intent[l.channel];
    if (moving) d[l.channel] += op.habit[l.channel] + l.trial_sigma * srng.normal();
  }
  d[kNeckYaw] -= 0.5 * (d[kTorsoYaw] - yaw_before);
  d[kComY] += op.com_y_gain * kComYPerRoll * d[kTorsoRoll] + (moving ? kTrialComYSigma * srng.normal() : 0.0);
  if (a.one_handed) d.segment<3>(kLHandX) = body.leftHandOffset(d);
}

// Samples a script for one trial into channel references at `rate`.
std::vector<ChannelVector> perform(const Script& script, const ChannelVector& rest, const Operator& op, Rng& rng, Rng& srng,
                                   Body& body, double rate, double* duration) {
  const double factor = op.timing * rng.uniform(1 - kTrialTiming, 1 + kTrialTiming);
  std::vector<Key> keys = script.keys;
  for (std::size_t k = 1; k < keys.size(); ++k) {
    ChannelVector& d = keys[k].delta;
    const bool moved_r = d.segment<3>(kRHandX).norm() > 0, moved_l = d.segment<3>(kLHandX).norm() > 0;
    const Vec3 trial = draw3([&] { return kViaSigma * rng.normal(); });
    if (moved_r) d.segment<3>(kRHandX) += op.offset + trial;
    if (moved_l) d.segment<3>(kLHandX) += op.offset + trial;
    for (int c = kLShoulderYaw; c < kChannels; ++c)
      if (d[c] != 0) d[c] += kPostureSigma * rng.normal();
    keys[k].t *= factor;
  }
  // The posture layer (its own generator), every key: the start key too, for
  // a script that starts from a held posture (placing starts holding the box).
  for (std::size_t k = 0; k < keys.size(); ++k) addLayer(keys[k].arms, k > 0, op, srng, body, keys[k].delta);
  // A held key (same delta as the previous one) stays held after perturbation.
  for (std::size_t k = 1; k < script.keys.size(); ++k)
    if (script.keys[k].delta == script.keys[k - 1].delta && script.keys[k].arms == script.keys[k - 1].arms)
      keys[k].delta = keys[k - 1].delta;
  const double motion = keys.back().t;
  const double total = kRestBefore + motion + kRestAfter;
  const int n = static_cast<int>(std::round(total * rate)) + 1;
  std::vector<ChannelVector> out(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double t = i / rate - kRestBefore;
    ChannelVector d = keys.front().delta;
    if (t >= motion) {
      d = keys.back().delta;
    } else if (t > 0) {
      std::size_t k = 1;
      while (keys[k].t < t) ++k;
      const double u = (t - keys[k - 1].t) / (keys[k].t - keys[k - 1].t);
      d = keys[k - 1].delta + minJerk(u) * (keys[k].delta - keys[k - 1].delta);
    }
    ChannelVector y = rest + d;
    for (int c = 0; c < kChannels; ++c)
      y[c] += (kChannelTable[c].kind == ChannelKind::kCartesian ? kNoiseCartesian : kNoisePosture) * rng.normal();
    out[static_cast<std::size_t>(i)] = y;
  }
  *duration = (n - 1) / rate;
  return out;
}

// Runs the IK along the references (no delay) and records them with the joints.
Demonstration track(const std::string& name, std::vector<ChannelVector> refs, double rate, const int (&joint_of)[kChannels],
                    DemoInfo& info) {
  auto ik = std::make_unique<ik::NancyIk>();
  auto settings = ik::icubSettings();
  settings.dt = 1.0 / rate;
  if (const ik::Status st = ik->init(settings, kinematics::Pose{}, ik::homePosture()); st != ik::Status::kOk)
    throw codegen::CodegenError(name + ": IK init failed (" + ik::toString(st) + ")");
  const JointVector rest = ik::homePosture();
  ik::NancyIk::ReferencesT r;
  ik::NancyIk::Result res;
  const ChannelVector still = ChannelVector::Zero();
  // Clip postural references into the joint limits (a retargeted reference
  // never asks for more than the robot can do).
  for (auto& y : refs)
    for (int c = 0; c < kChannels; ++c)
      if (joint_of[c] >= 0) y[c] = std::clamp(y[c], gen::kJointTable[joint_of[c]].lower, gen::kJointTable[joint_of[c]].upper);
  controller::toIkReferences<kinematics::NancyRobot>(refs.front(), still, joint_of, rest, r);
  for (int i = 0; i < static_cast<int>(kSettle * rate); ++i) (void)ik->step(r, res);
  Demonstration d;
  d.name = name;
  ChannelVector sq = ChannelVector::Zero();
  for (std::size_t i = 0; i < refs.size(); ++i) {
    const ChannelVector ydot = i + 1 < refs.size() ? ChannelVector((refs[i + 1] - refs[i]) * rate) : still;
    controller::toIkReferences<kinematics::NancyRobot>(refs[i], ydot, joint_of, rest, r);
    if (ik->step(r, res) != ik::Status::kOk) ++info.held_ticks;
    const auto& k = ik->kinematics();
    info.max_hand_error = std::max({info.max_hand_error, (k.framePose(gen::kFrameLeftHand).p - r.hand_position[0]).norm(),
                                    (k.framePose(gen::kFrameRightHand).p - r.hand_position[1]).norm()});
    d.time.push_back(static_cast<double>(i) / rate);
    d.reference.push_back(refs[i]);
    d.joints.push_back(ik->q());
    const ChannelVector e = channelsOf<kinematics::NancyRobot>(k, ik->q(), joint_of) - refs[i];
    sq += e.cwiseProduct(e);
  }
  info.ik_rms = (sq / static_cast<double>(refs.size())).cwiseSqrt();
  return d;
}

std::string twoDigits(int i) { return (i < 10 ? "0" : "") + std::to_string(i); }

}  // namespace

std::vector<std::pair<DemoInfo, Demonstration>> generateDatasets(const DatasetOptions& o) {
  int joint_of[kChannels];
  if (!postureJointMap<kinematics::NancyRobot>(joint_of)) throw codegen::CodegenError("a postural channel has no robot joint");
  kinematics::NancyKinematics home;
  (void)home.update(kinematics::Pose{}, ik::homePosture());
  // The operator's rest references: the robot's home posture seen as references.
  const ChannelVector rest = channelsOf<kinematics::NancyRobot>(home, ik::homePosture(), joint_of);
  Rng rng{o.seed};
  Rng srng{o.seed ^ kStyleSeed};  // the posture layer's draws
  Operator ops[kOperators];
  for (auto& op : ops)
    op = drawStyle({kOperatorTiming[&op - ops], draw3([&] { return kOperatorViaSigma * rng.normal(); })}, srng);
  auto body = std::make_unique<Body>();
  std::copy(std::begin(joint_of), std::end(joint_of), std::begin(body->joint_of));
  body->home = ik::homePosture();
  body->left_hand = home.framePose(gen::kFrameLeftHand).p;

  std::vector<std::pair<DemoInfo, Demonstration>> all;
  std::map<std::string, int> counter;
  auto add = [&](const std::string& dataset, const std::string& split, const Script& s, const std::string& scenario) {
    const int idx = counter[dataset + split + s.task]++;
    const Operator& op = ops[static_cast<std::size_t>(idx % kOperators)];
    double duration = 0;
    auto refs = perform(s, rest, op, rng, srng, *body, o.rate_hz, &duration);
    DemoInfo info{dataset, split, s.task, scenario, idx, dataset + "/" + split + "/" + s.task + "_" + twoDigits(idx) + ".csv", duration};
    Demonstration d = track(info.file, std::move(refs), o.rate_hz, joint_of, info);
    all.push_back({info, std::move(d)});
  };

  // Bottle positions relative to the right hand's rest position.
  // The bottle on the table is low and in front; on top of the box it is high and to the side.
  const Vec3 table(-0.11, -0.03, -0.03), box_top(-0.05, 0.02, 0.17);
  const Vec3 around_table(-0.05, 0.06, 0.05), around_box(-0.01, 0.08, 0.12);  // via points around the obstacle
  // ---- Multiple Tasks ----
  for (const char* split : {"train", "test"}) {
    const bool train = std::string(split) == "train";
    const int n = train ? 6 : 10, with_obstacle = train ? 3 : 5;
    for (int i = 0; i < n; ++i) {
      const bool obst = i < with_obstacle;
      add("multiple_tasks", split, bottle("bottle_table", table, obst ? &around_table : nullptr), obst ? "obstacle" : "free");
      add("multiple_tasks", split, bottle("bottle_box", box_top, obst ? &around_box : nullptr, 1.0, Vec3(-0.09, -0.06, 0.05)),
          obst ? "obstacle" : "free");
    }
    const int nb = train ? 6 : 3;
    for (int i = 0; i < nb; ++i) {
      add("multiple_tasks", split, pickUp("pick_low", 0.06, 0.12, -0.04, 0.40, 0.12), "box");
      add("multiple_tasks", split, pickUp("pick_mid", 0.07, 0.05, -0.02, 0.25, 0.06), "box");
      add("multiple_tasks", split, pickUp("pick_table", 0.08, 0.00, 0.0, 0.15, 0.03), "box");
      add("multiple_tasks", split, place("place_floor", Vec3(-0.03, 0.0, -0.12), -0.04, 0.40, 0.0, 0.15), "box");
      add("multiple_tasks", split, place("place_table", Vec3(-0.05, 0.0, -0.03), -0.01, 0.15, 0.0, 0.04), "box");
      add("multiple_tasks", split, place("place_container", Vec3(-0.04, 0.03, 0.07), 0.0, 0.10, 0.25, -0.20, 1.0), "box");
      add("multiple_tasks", split, place("place_person", Vec3(-0.07, 0.0, 0.05), 0.0, 0.12, 0.0, 0.10), "box");
    }
  }
  // ---- Obstacles: bottle reaching; training with no obstacle, obstacle A, obstacle B ----
  const Vec3 goal(-0.10, -0.05, 0.06);
  const Vec3 via_a(-0.04, 0.05, 0.12), via_b(-0.05, -0.10, 0.13);
  // The Obstacles operator moves more carefully (paper: ~6.9 s instead of ~6.1 s).
  constexpr double kCareful = 1.16;
  for (int i = 0; i < 2; ++i) add("obstacles", "train", bottle("bottle_reach", goal, nullptr, kCareful), "free");
  for (int i = 0; i < 2; ++i) add("obstacles", "train", bottle("bottle_reach", goal, &via_a, kCareful), "obstacle_A");
  for (int i = 0; i < 2; ++i) add("obstacles", "train", bottle("bottle_reach", goal, &via_b, kCareful), "obstacle_B");
  const Vec3 unseen[3] = {Vec3(-0.05, 0.0, 0.16), Vec3(-0.02, 0.08, 0.09), Vec3(-0.06, -0.09, 0.08)};
  for (int s = 0; s < 3; ++s)
    for (int i = 0; i < 3; ++i) add("obstacles", "test", bottle("bottle_reach", goal, &unseen[s], kCareful), "scenario_" + std::to_string(s + 1));
  // ---- Goals: 7 training goals on a grid, 10 test goals inside its range ----
  const Vec3 train_goals[7] = {Vec3(-0.12, -0.09, 0.02), Vec3(-0.12, -0.01, 0.02), Vec3(-0.12, -0.09, 0.12), Vec3(-0.12, -0.01, 0.12),
                               Vec3(-0.07, -0.09, 0.07), Vec3(-0.07, -0.01, 0.07), Vec3(-0.10, -0.05, 0.07)};
  for (int g = 0; g < 7; ++g) add("goals", "train", bottle("bottle_reach", train_goals[g], nullptr), "goal_" + std::to_string(g + 1));
  Rng goal_rng{o.seed ^ 0x60a15ull};
  for (int g = 0; g < 10; ++g) {
    const double gz = goal_rng.uniform(0.03, 0.11), gy = goal_rng.uniform(-0.085, -0.015), gx = goal_rng.uniform(-0.115, -0.075);
    const Vec3 tg(gx, gy, gz);  // drawn z, y, x: the order gcc gave the former one-expression form (see draw3)
    add("goals", "test", bottle("bottle_reach", tg, nullptr), "test_goal_" + std::to_string(g + 1));
  }
  // ---- PutasideBox: real human motion retargeted (S2) ----
  if (!o.xsens_dir.empty()) {
    for (int i = 1; i <= 10; ++i) {
      const std::string src = o.xsens_dir + "/p" + std::to_string(i) + ".csv";
      RetargetOptions ro;
      ro.rate_out_hz = o.rate_hz;
      auto refs = retarget(readXsensSegments(src), ro);
      const std::string split = i <= 7 ? "train" : "test";
      DemoInfo info{"putaside_box", split, "putaside_box", "xsens_p" + std::to_string(i), i,
                    "putaside_box/" + split + "/putaside_box_" + twoDigits(i) + ".csv", (refs.size() - 1) / o.rate_hz};
      Demonstration d = track(info.file, std::move(refs), o.rate_hz, joint_of, info);
      all.push_back({info, std::move(d)});
    }
  }
  return all;
}

double channelNoise(int channel) {
  return kChannelTable[channel].kind == ChannelKind::kCartesian ? kNoiseCartesian : kNoisePosture;
}

DatasetRanges channelRanges(const std::vector<std::pair<DemoInfo, Demonstration>>& demos) {
  std::map<std::string, std::vector<std::pair<ChannelVector, ChannelVector>>> per;  // dataset -> (range, IK rms) per demo
  std::vector<std::string> order;
  for (const auto& [info, d] : demos) {
    if (per.find(info.dataset) == per.end()) order.push_back(info.dataset);
    ChannelVector lo = d.reference.front(), hi = lo;
    for (const ChannelVector& y : d.reference) {
      lo = lo.cwiseMin(y);
      hi = hi.cwiseMax(y);
    }
    per[info.dataset].push_back({hi - lo, info.ik_rms});
  }
  DatasetRanges out;
  for (const auto& name : order) {
    const auto& v = per[name];
    std::vector<ChannelRange> rows(kChannels);
    for (int c = 0; c < kChannels; ++c) {
      std::vector<double> r, e;
      for (const auto& [range, rms] : v) {
        r.push_back(range[c]);
        e.push_back(rms[c]);
      }
      std::sort(r.begin(), r.end());
      std::sort(e.begin(), e.end());
      rows[c] = {channelNoise(c), r.front(), r[r.size() / 2], r.back(), e[e.size() / 2]};
    }
    out.push_back({name, rows});
  }
  return out;
}

std::string formatDatasetsReport(const std::vector<std::pair<DemoInfo, Demonstration>>& demos) {
  std::string o;
  char line[256];
  struct Stat {
    int n = 0, held = 0;
    double duration = 0, hand = 0;
  };
  std::map<std::string, Stat> stats;  // dataset/split/task
  for (const auto& [info, d] : demos) {
    auto& s = stats[info.dataset + " " + info.split + " " + info.task];
    ++s.n;
    s.duration += info.duration;
    s.held += info.held_ticks;
    s.hand = std::max(s.hand, info.max_hand_error);
  }
  std::snprintf(line, sizeof line, "%-40s %5s %9s %10s %14s\n", "dataset split task", "demos", "mean [s]", "IK held", "max hand err");
  o += line;
  for (const auto& [key, s] : stats) {
    std::snprintf(line, sizeof line, "%-40s %5d %9.2f %10d %11.1f mm\n", key.c_str(), s.n, s.duration / s.n, s.held, 1000 * s.hand);
    o += line;
  }
  o += "\nPer-channel motion: range = max - min over one demonstration's samples; min / median / max over the dataset's\n"
       "demonstrations (train + test); noise = the simulated sensor noise std; IK rms = median over demos of the RMS of the\n"
       "executed channel (the IK's kinematics, floating base included) minus the reference. m for positions, rad for postures.\n";
  for (const auto& [name, rows] : channelRanges(demos)) {
    std::snprintf(line, sizeof line, "\n== %s ==\n%-16s %9s %9s %9s %9s %8s %9s\n", name.c_str(), "channel", "noise", "min rng",
                  "med rng", "max rng", "min/noise", "IK rms");
    o += line;
    for (int c = 0; c < kChannels; ++c) {
      const ChannelRange& r = rows[static_cast<std::size_t>(c)];
      std::snprintf(line, sizeof line, "%-16s %9.4f %9.4f %9.4f %9.4f %8.0fx %9.4f\n", kChannelTable[c].name, r.noise, r.min_range,
                    r.median_range, r.max_range, r.min_range / r.noise, r.median_ik_rms);
      o += line;
    }
  }
  return o;
}

void writeDatasets(const std::string& out, const std::vector<std::pair<DemoInfo, Demonstration>>& demos) {
  std::vector<std::pair<std::string, std::string>> files;
  files.push_back({"report.txt", formatDatasetsReport(demos)});
  std::string manifest = "dataset,split,task,scenario,index,file,duration_s,ik_held_ticks,ik_max_hand_error_m\n";
  std::map<std::string, std::map<std::string, std::vector<std::string>>> train;  // dataset -> task -> files
  for (const auto& [info, demo] : demos) {
    files.push_back({info.file, formatDemo(demo, out + "/" + info.file)});
    manifest += info.dataset + "," + info.split + "," + info.task + "," + info.scenario + "," + std::to_string(info.index) + "," +
                info.file + "," + codegen::formatDouble(info.duration, out + "/manifest.csv: " + info.file + ": duration_s") + "," +
                std::to_string(info.held_ticks) + "," +
                codegen::formatDouble(info.max_hand_error, out + "/manifest.csv: " + info.file + ": ik_max_hand_error_m") + "\n";
    if (info.split == "train") train[info.dataset][info.task].push_back(info.file);
  }
  files.push_back({"manifest.csv", manifest});
  for (const auto& [dataset, tasks] : train) {
    std::string spec = "# ProMP training spec of the '" + dataset + "' dataset (written by prescient-hil datasets).\n";
    spec += "set " + dataset + "\nsample_rate_hz 100\nbasis 25\nbasis_width default\nridge 1e-12\ncov_floor 1e-6\nstd_samples 101\n";
    spec += "max_observations 200\nhorizon 100\nonset_speed 0.02\nonset_window 0.1\nalpha_grid 10 0.1\nheader 1\n";
    for (int c = 0; c < kChannels; ++c)
      spec += std::string("trajectory ") + kChannelTable[c].name + " " + std::to_string(1 + c) + " " + kChannelTable[c].unit + "\n";
    spec += "hand l_hand_x l_hand_y l_hand_z\nhand r_hand_x r_hand_y r_hand_z\n";
    for (const auto& [task, list] : tasks) {
      spec += "task " + task;
      for (const auto& f : list) spec += " " + f;
      spec += "\n";
    }
    files.push_back({dataset + ".spec", spec});
  }
  codegen::writeOutputAtomically(out, files);
}

}  // namespace prescient::hil
