#pragma once
// A plant the replay drives: something that plays the robot. After every
// 100 Hz controller tick the replay hands it the controller's 32 joint
// commands (step) and reads back the executed posture (base, q). Without a
// plant the executed posture is the IK's own integrated state.
//
// This header has no MuJoCo types: the replay library only sees this
// interface; the MuJoCo implementation is plant/mujoco_plant.hpp.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "prescient/kinematics/icub_nancy01.hpp"

namespace prescient::hil {

using PlantJoints = kinematics::NancyKinematics::JointVector;
constexpr int kPlantJoints = kinematics::NancyKinematics::kDofs;

/// One controller tick of a plant (kept when Plant::record is set).
struct PlantSample {
  double t = 0;                        // since reset [s]
  double root_z = 0;                   // root height [m]
  double tilt_deg = 0;                 // root tilt from its initial orientation [deg]
  double root_z_command = 0;           // the commanded root height [m]
  double tilt_vs_command_deg = 0;      // root tilt from its commanded orientation [deg]
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();  // centre of pressure (world xy) [m]
  bool cop_valid = false;              // false: no sole in contact
  double margin = 0;                   // CoP distance inside the support polygon [m] (< 0: outside)
  int polygon_size = 0;                // support polygon (world xy, counter-clockwise)
  Eigen::Vector2d polygon[8];
  kinematics::Pose base;               // the executed posture
  PlantJoints q = PlantJoints::Zero();
  PlantJoints command = PlantJoints::Zero();  // the set points of this tick
  Eigen::Vector3d foot_force[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};  // sole-floor contact force on each sole (world), mean over the tick's physics steps [N]
  Eigen::Vector2d slip[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};  // each sole's horizontal displacement since settling [m]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          // the simulated robot's centre of mass (the caller's world) [m]
  Eigen::Vector3d com_command = Eigen::Vector3d::Zero();  // that of the commanded posture (the commanded root, see PlantMetrics) [m]
  PlantJoints torque = PlantJoints::Zero();   // actuator torques at the tick's last physics step [N m]
  PlantJoints torque_limit = PlantJoints::Zero();  // their limits (URDF effort) [N m]
};

/// What happened to the plant since its last reset.
struct PlantMetrics {
  int ticks = 0;
  // Fall rule (the plant diverging from the plan): the root more than 10 cm
  // below its COMMANDED height or tilted more than 20 deg away from its
  // COMMANDED orientation. The commanded root is the FK of the tick's joint
  // commands with the left sole where it stood after settling. A commanded
  // lean (the IK pitches the pelvis to reach) with the feet flat and the CoP
  // inside is not a fall; a robot that sags or tips while its commands stand is.
  bool fell = false;
  double fall_time = -1;               // [s] since reset
  std::string fall_rule;               // "height" or "tilt" (vs the commanded root)
  double max_drop_vs_command = 0;      // commanded root height - simulated [m]
  double max_tilt_vs_command_deg = 0;  // angle between the simulated and the commanded root z axes
  // The absolute rule, printed next to it: root height > 10 cm below its
  // initial height or root tilt > 20 deg from its initial orientation.
  bool fell_absolute = false;
  double max_root_drop = 0;            // below the initial height [m]
  double max_tilt_deg = 0;             // from the initial orientation
  double slip_mm[2] = {0, 0};          // max horizontal displacement of each sole frame (left, right) [mm]
  double lift_mm[2] = {0, 0};          // max vertical displacement of each sole frame [mm]
  std::vector<double> margins;         // per tick: the worst CoP margin of its physics steps [m]
  int no_contact_ticks = 0;            // ticks with a physics step without any sole contact
  int saturated_ticks = 0;             // ticks with any actuator at its torque limit
  int saturated_joint_ticks[kPlantJoints] = {};
  double track_sq_sum = 0;             // sum over ticks and joints of (command - q)^2 [rad^2]
  double track_max = 0;                // [rad]
  int track_max_joint = -1;
  double wall_s = 0;                   // wall-clock time spent in the physics [s]

  double trackRms() const { return ticks ? std::sqrt(track_sq_sum / (static_cast<double>(ticks) * kPlantJoints)) : 0; }
  double marginMin() const;
  double marginQuantile(double p) const;  // e.g. 0.01: the 1st percentile
  int ticksOutside() const;               // margin < 0
  int ticksBelow(double m) const;         // margin < m
  double slipMax() const { return std::max(slip_mm[0], slip_mm[1]); }
};

class Plant {
 public:
  virtual ~Plant() = default;
  /// Puts the robot at (base, q), standing, joints held at q, and lets it
  /// settle; metrics and samples start from zero.
  virtual void reset(const kinematics::Pose& base, const PlantJoints& q) = 0;
  /// One controller tick (10 ms): the commands are the actuators' set points.
  virtual void step(const PlantJoints& command) = 0;
  virtual const kinematics::Pose& base() const = 0;
  virtual const PlantJoints& q() const = 0;
  virtual const PlantMetrics& metrics() const = 0;
  /// Per-tick samples since reset (empty unless `record`).
  virtual const std::vector<PlantSample>& samples() const = 0;
  bool record = false;
};

}  // namespace prescient::hil
