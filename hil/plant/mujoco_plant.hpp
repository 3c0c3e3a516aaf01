#pragma once
// The MuJoCo plant: iCub simulated from the URDF (plant/mjcf.hpp), 1 ms
// physics steps, 10 per controller tick, position actuators whose set points
// are the controller's joint commands.
#include <memory>
#include <string>

#include "plant/mjcf.hpp"
#include "plant/plant.hpp"

struct mjModel_;
struct mjData_;

namespace prescient::hil {

/// The MJCF options of iCubNancy01: actuators in the generated joint table's
/// order (the controller's command order), the home posture for the damping
/// rule, the IK's sole rectangle for the sole boxes.
plant::MjcfOptions nancyMjcfOptions(const std::string& urdf);

class MujocoPlant final : public Plant {
 public:
  static constexpr int kStepsPerTick = 10;
  static constexpr double kSettleS = 1.0;  // settling time at reset [s] (not part of the metrics)

  /// Compiles `mjcf` (from buildMjcf with nancyMjcfOptions). Throws
  /// codegen::CodegenError if it does not compile or lacks a joint, a sole or the floor.
  explicit MujocoPlant(const plant::Mjcf& mjcf);
  ~MujocoPlant() override;
  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;

  void reset(const kinematics::Pose& base, const PlantJoints& q) override;
  void step(const PlantJoints& command) override;
  const kinematics::Pose& base() const override { return base_; }
  const PlantJoints& q() const override { return q_; }
  const PlantMetrics& metrics() const override { return metrics_; }
  const std::vector<PlantSample>& samples() const override { return samples_; }
  /// Capacity for `ticks` steps after the last reset (no allocation while stepping: the UDP robot loop).
  void reserve(int ticks);

  // For the checks (tests): the model and its state.
  const mjModel_* model() const { return m_; }
  mjData_* data() const { return d_; }
  int qposAddress(int joint) const { return qadr_[joint]; }
  /// Sets the state to (base, q) (the caller's world, shifted by the floor
  /// offset of the last reset) with zero velocity and runs MuJoCo's forward
  /// kinematics only (no physics).
  void setPosture(const kinematics::Pose& base, const PlantJoints& q);
  double floorHeight() const;
  double totalMass() const;

 private:
  void readState();
  double copMargin(PlantSample& s, bool* any_contact) const;

  mjModel_* m_ = nullptr;
  mjData_* d_ = nullptr;
  int qadr_[kPlantJoints], vadr_[kPlantJoints], act_[kPlantJoints];
  double effort_[kPlantJoints];
  int free_qadr_ = 0, root_body_ = 0, floor_geom_ = 0;
  int sole_body_[2] = {0, 0}, sole_geom_[2] = {0, 0};
  kinematics::Pose base_;
  PlantJoints q_ = PlantJoints::Zero();
  PlantMetrics metrics_;
  std::vector<PlantSample> samples_;
  double root_z0_ = 0;
  Eigen::Matrix3d root_R0_ = Eigen::Matrix3d::Identity();
  kinematics::Pose sole0_pose_;  // left sole after settling, the caller's world (FK of the simulated posture): the commanded root's reference
  std::unique_ptr<kinematics::NancyKinematics> kin_ = std::make_unique<kinematics::NancyKinematics>();
  Eigen::Vector3d sole0_[2];
  double t_ = 0;
  double offset_ = 0;  // MuJoCo's world = the caller's world + (0, 0, offset_) (floor at MuJoCo z = 0)
};

}  // namespace prescient::hil
