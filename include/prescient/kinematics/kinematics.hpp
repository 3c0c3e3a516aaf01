#pragma once
// Forward kinematics, frame Jacobians and whole-body CoM of a generated robot,
// on fixed-size Eigen types: no heap, no exceptions, bounded work.
//
// One forward pass (update) computes every body and frame pose, the world
// joint axes and the subtree mass moments; Jacobians are then read from those
// results without another pass. Velocity ordering (model/robot_model.hpp):
// nu = [v_base (world, at the base origin), w_base (world), qdot].
// A frame Jacobian maps nu to [v (world, at the frame origin); w (world)].
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "prescient/model/robot_model.hpp"

namespace prescient::kinematics {

/// A rigid transform: x_world = R * x_local + p.
struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

enum class Status {
  kOk = 0,
  kNonFiniteInput,  // a NaN or inf in the base pose or joint positions
  kNotUpdated,      // results requested before a successful update()
  kBadIndex,        // frame or body index out of range
};
const char* toString(Status s) noexcept;

/// A body tree as one forward pass reads it (model/robot_model.hpp conventions):
/// body b > 0 hangs from parent[b] (parents precede children, body 0 is the
/// base) at origin_R[b], origin_p[b] in the parent's frame and turns by
/// q[dof[b]] about axis[b] (unit, in its own frame). Views arrays the caller owns:
/// Kinematics<Robot> its fixed-size copy of the generated tables, the generator
/// (codegen/robot/geometry.cpp) the robot it has just parsed from the URDF.
struct BodyTreeView {
  int bodies = 0;
  const int* parent = nullptr;
  const int* dof = nullptr;
  const Eigen::Matrix3d* origin_R = nullptr;
  const Eigen::Vector3d* origin_p = nullptr;
  const Eigen::Vector3d* axis = nullptr;
};

/// One step of the forward pass: the pose of a body hanging from P at origin
/// (origin_R, origin_p) and turned by q about its unit axis a (own frame),
/// X = P * origin * Rot(a, q); its joint axis in the world into *world_axis
/// (may be null).
inline void childPose(const Pose& P, const Eigen::Matrix3d& origin_R, const Eigen::Vector3d& origin_p,
                      const Eigen::Vector3d& a, double q, Pose& X, Eigen::Vector3d* world_axis) noexcept {
  // Joint frame in the world, then the rotation about the joint axis
  // (Rodrigues: R = I + s K + (1 - c) K^2, K = [axis]x).
  const Eigen::Matrix3d Rj = P.R * origin_R;
  const double s = std::sin(q), c = std::cos(q), v = 1.0 - c;
  Eigen::Matrix3d Rq;
  Rq << c + v * a.x() * a.x(), v * a.x() * a.y() - s * a.z(), v * a.x() * a.z() + s * a.y(),
      v * a.x() * a.y() + s * a.z(), c + v * a.y() * a.y(), v * a.y() * a.z() - s * a.x(),
      v * a.x() * a.z() - s * a.y(), v * a.y() * a.z() + s * a.x(), c + v * a.z() * a.z();
  X.p = P.p + P.R * origin_p;
  X.R.noalias() = Rj * Rq;
  if (world_axis) world_axis->noalias() = Rj * a;  // the axis is invariant under its own rotation
}

/// The forward pass, the one implementation of forward kinematics in the
/// project: X_b = X_parent(b) * origin_b * Rot(axis_b, q[dof_b]) for every
/// body (pose[0] = base), and each joint's axis in the world, world_axis[b]
/// (b > 0; may be null). q must be finite (Kinematics::update checks it).
inline void bodyPoses(const BodyTreeView& tree, const Pose& base, const double* q, Pose* pose,
                      Eigen::Vector3d* world_axis) noexcept {
  pose[0] = base;
  for (int b = 1; b < tree.bodies; ++b)
    childPose(pose[tree.parent[b]], tree.origin_R[b], tree.origin_p[b], tree.axis[b], q[tree.dof[b]], pose[b],
              world_axis ? &world_axis[b] : nullptr);
}

/// Kinematics of the robot described by `Robot` (a generated traits struct,
/// e.g. prescient::generated::icub_nancy01::Robot).
template <class Robot>
class Kinematics {
 public:
  static constexpr int kDofs = Robot::kDofs;
  static constexpr int kVelocities = kDofs + 6;
  static constexpr int kBodies = Robot::kBodies;
  static constexpr int kFrames = Robot::kFrames;
  static_assert(kDofs > 0 && kDofs <= model::kMaxDofs, "robot exceeds the runtime's joint capacity");
  static_assert(kBodies == kDofs + 1, "one body per actuated joint plus the floating base");

  using JointVector = Eigen::Matrix<double, kDofs, 1>;
  using VelocityVector = Eigen::Matrix<double, kVelocities, 1>;
  using FrameJacobian = Eigen::Matrix<double, 6, kVelocities>;
  using PointJacobian = Eigen::Matrix<double, 3, kVelocities>;

  Kinematics() noexcept;

  /// The forward pass. On a non-finite input nothing is changed and the
  /// previous results stay valid (or kNotUpdated ones stay unavailable).
  [[nodiscard]] Status update(const Pose& base, const JointVector& q) noexcept;

  bool updated() const noexcept { return updated_; }
  const Pose& bodyPose(int body) const noexcept { return body_[body]; }
  const Pose& framePose(int frame) const noexcept { return frame_[frame]; }
  /// World joint axis of the joint moving `body` (body > 0).
  const Eigen::Vector3d& jointAxis(int body) const noexcept { return axis_[body]; }
  const Eigen::Vector3d& com() const noexcept { return com_; }
  double totalMass() const noexcept { return total_mass_; }

  /// The pose of `frame` for the base pose `base` and joints q, through the
  /// bodies of its chain only (root to the frame's body, not all kBodies): the
  /// same steps as update()'s forward pass, so the same bits as update(base, q)
  /// followed by framePose(frame). Changes no state; needs no update(). A bad
  /// index gives the base pose; q and base must be finite (the caller's).
  Pose chainFramePose(int frame, const Pose& base, const JointVector& q) const noexcept;

  /// 6 x (6 + kDofs) Jacobian of a named frame (Robot's kFrame* index).
  [[nodiscard]] Status frameJacobian(int frame, FrameJacobian& J) const noexcept;
  /// 3 x (6 + kDofs) Jacobian of a world point rigidly attached to `body`.
  [[nodiscard]] Status pointJacobian(int body, const Eigen::Vector3d& point, PointJacobian& J) const noexcept;
  /// 3 x (6 + kDofs) Jacobian of the whole-body CoM.
  [[nodiscard]] Status comJacobian(PointJacobian& J) const noexcept;

 private:
  static Eigen::Matrix3d rotation(const double* r) noexcept {
    Eigen::Matrix3d R;
    R << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
    return R;
  }

  // Frame f's pose on its body's pose B.
  void framePoseOn(const Pose& B, int f, Pose& X) const noexcept {
    X.R.noalias() = B.R * frame_R_[f];
    X.p = B.p + B.R * frame_p_[f];
  }

  // Model data copied once into aligned fixed-size form (no heap).
  Eigen::Matrix3d origin_R_[kBodies];
  Eigen::Vector3d origin_p_[kBodies];
  Eigen::Vector3d axis_local_[kBodies];
  Eigen::Vector3d com_local_[kBodies];
  double mass_[kBodies];
  int parent_[kBodies];
  int dof_[kBodies];
  Eigen::Matrix3d frame_R_[kFrames];
  Eigen::Vector3d frame_p_[kFrames];
  int frame_body_[kFrames];
  double total_mass_ = 0;

  // Results of the last update().
  bool updated_ = false;
  Pose body_[kBodies];
  Pose frame_[kFrames];
  Eigen::Vector3d axis_[kBodies];
  Eigen::Vector3d subtree_moment_[kBodies];  // sum of m * c_world over the subtree
  double subtree_mass_[kBodies];
  Eigen::Vector3d com_ = Eigen::Vector3d::Zero();
};

// ---------------------------------------------------------------------------

template <class Robot>
Kinematics<Robot>::Kinematics() noexcept {
  const model::Body* bodies = Robot::bodies();
  for (int b = 0; b < kBodies; ++b) {
    origin_R_[b] = rotation(bodies[b].origin.rotation);
    origin_p_[b] = Eigen::Vector3d(bodies[b].origin.translation[0], bodies[b].origin.translation[1], bodies[b].origin.translation[2]);
    axis_local_[b] = Eigen::Vector3d(bodies[b].axis[0], bodies[b].axis[1], bodies[b].axis[2]);
    com_local_[b] = Eigen::Vector3d(bodies[b].com[0], bodies[b].com[1], bodies[b].com[2]);
    mass_[b] = bodies[b].mass;
    parent_[b] = bodies[b].parent;
    dof_[b] = bodies[b].dof;
    total_mass_ += mass_[b];
    axis_[b].setZero();
    subtree_moment_[b].setZero();
    subtree_mass_[b] = 0;
  }
  const model::Frame* frames = Robot::frames();
  for (int f = 0; f < kFrames; ++f) {
    frame_R_[f] = rotation(frames[f].offset.rotation);
    frame_p_[f] = Eigen::Vector3d(frames[f].offset.translation[0], frames[f].offset.translation[1], frames[f].offset.translation[2]);
    frame_body_[f] = frames[f].body;
  }
}

template <class Robot>
Status Kinematics<Robot>::update(const Pose& base, const JointVector& q) noexcept {
  if (!q.allFinite() || !base.R.allFinite() || !base.p.allFinite()) return Status::kNonFiniteInput;
  bodyPoses(BodyTreeView{kBodies, parent_, dof_, origin_R_, origin_p_, axis_local_}, base, q.data(), body_, axis_);
  for (int f = 0; f < kFrames; ++f) framePoseOn(body_[frame_body_[f]], f, frame_[f]);
  // Subtree mass moments, leaves to root (parents precede children).
  for (int b = 0; b < kBodies; ++b) {
    subtree_mass_[b] = mass_[b];
    subtree_moment_[b] = mass_[b] * (body_[b].p + body_[b].R * com_local_[b]);
  }
  for (int b = kBodies - 1; b > 0; --b) {
    subtree_mass_[parent_[b]] += subtree_mass_[b];
    subtree_moment_[parent_[b]] += subtree_moment_[b];
  }
  com_ = total_mass_ > 0 ? Eigen::Vector3d(subtree_moment_[0] / total_mass_) : body_[0].p;
  updated_ = true;
  return Status::kOk;
}

template <class Robot>
Pose Kinematics<Robot>::chainFramePose(int frame, const Pose& base, const JointVector& q) const noexcept {
  if (frame < 0 || frame >= kFrames) return base;
  int chain[kBodies];  // the frame's body and its ancestors, leaf first (body 0 excluded)
  int n = 0;
  for (int b = frame_body_[frame]; b > 0 && n < kBodies; b = parent_[b]) chain[n++] = b;
  Pose P = base;
  while (n > 0) {
    const int b = chain[--n];
    Pose X;
    childPose(P, origin_R_[b], origin_p_[b], axis_local_[b], q[dof_[b]], X, nullptr);
    P = X;
  }
  Pose F;
  framePoseOn(P, frame, F);
  return F;
}

template <class Robot>
Status Kinematics<Robot>::pointJacobian(int body, const Eigen::Vector3d& point, PointJacobian& J) const noexcept {
  if (!updated_) return Status::kNotUpdated;
  if (body < 0 || body >= kBodies) return Status::kBadIndex;
  J.setZero();
  const Eigen::Vector3d r = point - body_[0].p;
  J.template block<3, 3>(0, 0).setIdentity();
  // v = v_base + w_base x r  ->  columns of -[r]x
  J(0, 4) = r.z();  J(0, 5) = -r.y();
  J(1, 3) = -r.z(); J(1, 5) = r.x();
  J(2, 3) = r.y();  J(2, 4) = -r.x();
  for (int b = body; b > 0; b = parent_[b]) J.col(6 + dof_[b]) = axis_[b].cross(point - body_[b].p);
  return Status::kOk;
}

template <class Robot>
Status Kinematics<Robot>::frameJacobian(int frame, FrameJacobian& J) const noexcept {
  if (!updated_) return Status::kNotUpdated;
  if (frame < 0 || frame >= kFrames) return Status::kBadIndex;
  J.setZero();
  const Eigen::Vector3d& x = frame_[frame].p;
  const Eigen::Vector3d r = x - body_[0].p;
  J.template block<3, 3>(0, 0).setIdentity();
  J(0, 4) = r.z();  J(0, 5) = -r.y();
  J(1, 3) = -r.z(); J(1, 5) = r.x();
  J(2, 3) = r.y();  J(2, 4) = -r.x();
  J.template block<3, 3>(3, 3).setIdentity();
  for (int b = frame_body_[frame]; b > 0; b = parent_[b]) {
    const int col = 6 + dof_[b];
    J.template block<3, 1>(0, col) = axis_[b].cross(x - body_[b].p);
    J.template block<3, 1>(3, col) = axis_[b];
  }
  return Status::kOk;
}

template <class Robot>
Status Kinematics<Robot>::comJacobian(PointJacobian& J) const noexcept {
  if (!updated_) return Status::kNotUpdated;
  const Eigen::Vector3d r = com_ - body_[0].p;
  J.template block<3, 3>(0, 0).setIdentity();
  J(0, 3) = 0;      J(0, 4) = r.z();  J(0, 5) = -r.y();
  J(1, 3) = -r.z(); J(1, 4) = 0;      J(1, 5) = r.x();
  J(2, 3) = r.y();  J(2, 4) = -r.x(); J(2, 5) = 0;
  const double inv_m = total_mass_ > 0 ? 1.0 / total_mass_ : 0.0;
  // dc/dq_j = a_j x (sum_{subtree} m c - M_sub o_j) / M
  for (int b = 1; b < kBodies; ++b)
    J.col(6 + dof_[b]) = inv_m * axis_[b].cross(subtree_moment_[b] - subtree_mass_[b] * body_[b].p);
  return Status::kOk;
}

}  // namespace prescient::kinematics
