#pragma once
// Whole-body inverse kinematics (S1) as one QP per 10 ms tick.
//
//   min_nu  sum_i w_i |J_i nu - xdot_i|^2 + sum_j w_j (qdot_j - qdot_ref_j)^2 + eps |nu|^2
//   s.t.    J_comxy nu = cxy_dot            (CoM x and y, 2 rows: rate- and acceleration-limited)
//           J_lsole nu = -gamma e_lsole / dt, J_rsole nu = -gamma e_rsole / dt   (6 + 6 rows)
//           max(-vmax', (qmin - q)/dt) <= qdot <= min(vmax', (qmax - q)/dt)
//           |omega_base,z| <= max_pelvis_yaw_rate   (the pelvis' yaw on the fixed feet, see Settings)
//             (vmax' = (1 - feet_velocity_margin) vmax on the legs: room for the feet projection)
//           support polygon: n_e^T (c_xy + J_cxy nu dt) <= b_e - margin (one row per edge)
//           leg torques: |tau_j + dtau_j/dnu nu dt| <= f tau_max,j  (static gravity torque, see below)
//           self-collision: n^T (J_pB - J_pA) nu >= -xi (d - d_s)/(d_i - d_s)
// nu = [v_base; w_base; qdot] (world frame, see model/robot_model.hpp). Tasks:
// both hand positions (w = 1), waist height (root z, 0.65), and joint
// postures with per-joint weights (robotSettings<Robot>(): the generated
// posture table, by role; iCub: the paper's head 1, torso 0.72, elbow/wrist 0.11). Each
// reference velocity is xdot = xdot_ref + K (x_ref - x).
//
// The paper constrains the ZMP. Here the CoM's ground projection follows its
// reference (com_x, com_y channels) as an equality whose rate is saturated at
// max_com_speed and whose change per tick is bounded by max_com_acceleration
// (with braking: |cdot| <= sqrt(2 a |e|)). In the cart-table model the ZMP is
// p = c - (z_c/g) c'', so |p - c| <= (z_c/g) a_max (0.5 m/s^2 at z_c ~ 0.5 m:
// 2.5 cm) while the CoM itself stays inside the support polygon less the
// margin (one row per edge): the ZMP stays inside. Between the soles, the CoM
// target keeps min_load_share of the line from the right to the left sole
// centre and the ZMP min_zmp_share (capture point and rate change bounded,
// see Settings): each foot keeps a share of the weight. (Issue 12: with CoM y free
// the hand tasks swung the pelvis sideways at ~3 m/s^2 and the simulated robot
// rolled over a sole edge.)
// Leg torques (issue 12: PutasideBox's deep squats with an upright pelvis put
// the knees ~15 cm ahead of the CoM; the simulated knees saturated at their
// URDF effort when rising). The static gravity torque of a joint j on foot f's
// chain is that of the foot's ground reaction F_f = lambda_f m g z acting at
// the foot's CoP p_f = (c_x, y_sole_f, z_sole_f) (double support: each foot's
// CoP under the CoM sagittally; the load share lambda_f by the CoM's lateral
// position between the soles, + 0.1, at most 1):
//   tau_j = a_j . ((p_f - o_j) x F_f) = lambda_f m g (a_jx d_y - a_jy d_x),  d = p_f - o_j
// (the leg's own mass below j ignored). Its first-order change over the tick,
// with d_x' = (J_cx - J_ojx) nu, d_y' = -J_ojy nu, is bounded to
// +-support_torque_fraction x the joint's URDF effort, for the kTorqueRows
// support joints with the largest |tau_j| / effort (at least half the bound);
// a bound already exceeded may not grow.
// If the QP is infeasible or fails, the IK holds the last safe posture
// (nu = 0, within limits) and reports it.
//
// What is sent is q: after the Euler step, the base re-anchoring and the feet
// projection, every joint's step q(k+1) - q(k) is clamped to [-vmax, vmax] dt
// and q to [qmin, qmax] (issue 13, F3: the projection alone exceeded vmax dt
// by up to 0.7% on the hips). The legs' QP bounds keep a margin for the
// projection's correction, so the clamp is a rare last resort
// (Result::step_clamped counts its joints) and the feet stay projected.
// Bounded work for any input: every reference is saturated before it enters
// the QP (finite references of any size give well-scaled QP data) and the QP
// has an iteration cap (Settings::qp_max_iterations).
#include <Eigen/Core>
#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <chrono>
#include <cmath>

#include "prescient/collision/self_collision.hpp"
#include "prescient/kinematics/kinematics.hpp"
#include "prescient/qp/active_set_qp.hpp"

namespace prescient::ik {

/// Gravitational acceleration [m/s^2] of the static leg torques and the cart-table ZMP.
inline constexpr double kGravity = 9.81;

enum class Status {
  kOk = 0,
  kHeld,             // QP infeasible or failed: posture held (qdot = 0), see qp_status
  kNotInitialised,
  kInvalidReference, // NaN/inf in the references: posture held
  kBadState,         // initial state not finite or outside the joint limits
};
const char* toString(Status s) noexcept;

template <int kDofs>
struct Settings {
  double dt = 0.01;                 // tick [s]
  double w_hands = 1.0;             // task weights (paper)
  double w_waist = 0.65;
  Eigen::Matrix<double, kDofs, 1> w_posture = Eigen::Matrix<double, kDofs, 1>::Zero();  // per joint
  double regularisation = 1e-3;     // eps on |nu|^2
  double k_hands = 10.0;            // task gains [1/s]
  double k_waist = 10.0;
  double k_posture = 5.0;
  double k_com = 10.0;
  double feet_gamma = 1.0;          // fraction of the feet pose error removed per tick
  double max_hand_speed = 0.5;      // saturation of each hand's reference velocity [m/s]
  double max_com_speed = 0.05;      // saturation of the CoM x and y rates [m/s]
  double max_com_acceleration = 0.5;  // bound on the CoM xy rate change per tick / dt [m/s^2] (ZMP - CoM <= z_c/g * this)
  double max_waist_speed = 1.0;     // saturation of the waist height reference velocity [m/s]
  double max_posture_speed_factor = 10.0;  // posture feed-forward saturated to this x the joint's vmax
  double feet_velocity_margin = 0.02;  // fraction of vmax the legs' QP bounds leave to the feet projection
  int qp_max_iterations = 200;      // QP add/remove steps per tick (a failing QP holds the posture)
  // Support rectangle of each sole (left, right) in its sole frame [m] (x
  // forward, y left): robotSettings<Robot>() sets the generated ones, the
  // extent of each foot's collision mesh. init() refuses empty rectangles.
  model::SoleRectangle sole[2] = {{0, 0, 0, 0}, {0, 0, 0, 0}};
  double support_margin = 0.01;     // [m]
  // The CoM target stays between the soles: its position along the line from
  // the right to the left sole centre within [rho, 1 - rho] of it, so each foot
  // keeps ~rho of the weight (issue 12: with the CoM over one sole the other,
  // nearly unloaded, slid under the legs' internal forces). 0: off.
  double min_load_share = 0.3;
  // The cart-table ZMP keeps min_zmp_share of the weight on each foot: along
  // the same line, the capture point xi = c + cdot / omega stays in
  // [rho_z, 1 - rho_z] and each tick's CoM rate change keeps
  // p = c - cddot / omega^2 there (omega^2 = g / z_c). rho_z < min_load_share:
  // leaving the CoM band's edge needs the ZMP beyond it. 0: off.
  double min_zmp_share = 0.2;
  // Bound on the pelvis' yaw rate |omega_base,z| [rad/s] (a box bound on nu,
  // so it slows a turn and never moves where it converges); <= 0: off. The legs
  // close a chain through the floor: yawing the pelvis on the fixed feet moves
  // every leg joint, and the position-servoed legs' lag pushed the loaded soles
  // in opposite x directions (issue 12: PutasideBox's turn, 8-11 N per sole for
  // 0.7 s, 2.9 mm of creep). With the bound the torso's yaw joint takes more
  // of the fast part of a turn, and the hands lag more during it.
  double max_pelvis_yaw_rate = 0.1;
  // Static gravity torque of the support joints bounded to this fraction of
  // their URDF effort (the rest: dynamics and the servos' margin); <= 0: off.
  double support_torque_fraction = 0.6;
  bool self_collision = true;
  collision::Settings collision{};
};

/// The settings of a generated robot: its posture weights by role and the
/// sole rectangles of its collision meshes; the rest as the defaults above.
template <class Robot>
Settings<Robot::kDofs> robotSettings() noexcept {
  static_assert(Robot::kHasSoles, "the robot's frame table needs LeftSole and RightSole frames on bodies with a collision mesh");
  Settings<Robot::kDofs> s;
  for (int j = 0; j < Robot::kDofs; ++j) s.w_posture[j] = Robot::postureWeights()[j];
  for (int f = 0; f < 2; ++f) s.sole[f] = Robot::soles()[f];
  return s;
}

/// The home posture of a generated robot's joint table.
template <class Robot>
Eigen::Matrix<double, Robot::kDofs, 1> homePostureOf() noexcept {
  Eigen::Matrix<double, Robot::kDofs, 1> q;
  for (int j = 0; j < Robot::kDofs; ++j) q[j] = Robot::joints()[j].home;
  return q;
}

template <int kDofs>
struct References {
  Eigen::Vector3d hand_position[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};  // left, right (world)
  Eigen::Vector3d hand_velocity[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  double com_x = 0, com_x_velocity = 0;
  double com_y = 0, com_y_velocity = 0;
  double waist_z = 0, waist_z_velocity = 0;
  Eigen::Matrix<double, kDofs, 1> posture = Eigen::Matrix<double, kDofs, 1>::Zero();
  Eigen::Matrix<double, kDofs, 1> posture_velocity = Eigen::Matrix<double, kDofs, 1>::Zero();
};

struct Timing {
  double tasks_us = 0;      // Jacobians, cost, equalities, bounds, support rows
  double collision_us = 0;  // FCL distances and damper rows
  double qp_us = 0;
  double integrate_us = 0;  // integration, base re-anchoring, feet projection, FK of the new state
  double total_us = 0;
};

template <class Robot, int kMaxCollisionRows>
class WholeBodyIk {
 public:
  using Kinematics = kinematics::Kinematics<Robot>;
  static constexpr int kDofs = Robot::kDofs;
  static constexpr int kN = Kinematics::kVelocities;
  static constexpr int kEq = 14;
  static constexpr int kPolygonRows = 8;  // convex hull of two rectangles: at most 8 edges
  static constexpr int kTorqueRows = 4;   // leg joints with the largest static torque / effort
  static constexpr int kIneq = kPolygonRows + kTorqueRows + kMaxCollisionRows;
  using Qp = qp::ActiveSetQp<kN, kEq, kIneq>;
  using JointVector = typename Kinematics::JointVector;
  using VelocityVector = typename Kinematics::VelocityVector;
  using Collision = collision::SelfCollision<Robot, kMaxCollisionRows>;
  using SettingsT = Settings<kDofs>;
  using ReferencesT = References<kDofs>;

  struct Result {
    Status status = Status::kNotInitialised;
    qp::Status qp_status = qp::Status::kOptimal;
    collision::Status collision_status = collision::Status::kOk;
    int qp_iterations = 0;
    int step_clamped = 0;      // joints whose command step was clamped onto vmax dt after the feet projection
    int collision_rows = 0;
    double min_distance = 0;   // closest self-collision pair [m]
    int min_pair = -1;
    Timing timing;
  };

  WholeBodyIk() noexcept = default;

  /// Sets the state, records the feet poses to hold, builds the collision
  /// capsules. May be called again to restart.
  [[nodiscard]] Status init(const SettingsT& settings, const kinematics::Pose& base, const JointVector& q) noexcept;

  /// One tick: solves for nu, integrates it over dt into (base, q).
  [[nodiscard]] Status step(const ReferencesT& refs, Result& result) noexcept;

  const JointVector& q() const noexcept { return q_; }
  const kinematics::Pose& base() const noexcept { return base_; }
  const VelocityVector& velocity() const noexcept { return nu_; }
  /// Kinematics of the current state (after init() and after every step()).
  const Kinematics& kinematics() const noexcept { return kin_; }
  const SettingsT& settings() const noexcept { return settings_; }
  SettingsT& mutableSettings() noexcept { return settings_; }
  const Collision& collision() const noexcept { return collision_; }
  /// The QP of the last step() (the data it was solved on), for host tools that record the
  /// IK's QP sequence (bench/bench_qp --dump, docs/QP_SEQUENCE.md).
  const typename Qp::Problem& qpProblem() const noexcept { return problem_; }
  /// Support polygon of the feet (world xy), counter-clockwise, and its size.
  int supportPolygon(Eigen::Vector2d* out, int capacity) const noexcept;
  /// The static gravity torque the IK's leg-torque rows bound (see the header
  /// comment) of joint j in the posture `k`, or 0 for a joint on no sole's chain [N m].
  double staticSupportTorque(const Kinematics& k, int j) const noexcept;

 private:
  using Clock = std::chrono::steady_clock;
  static double us(Clock::time_point a, Clock::time_point b) noexcept {
    return std::chrono::duration<double, std::micro>(b - a).count();
  }
  static Eigen::Vector3d rotationError(const Eigen::Matrix3d& R, const Eigen::Matrix3d& Rd) noexcept {
    // Small-angle world-frame error log(R Rd^T) ~ vee(R Rd^T - Rd R^T) / 2.
    const Eigen::Matrix3d E = R * Rd.transpose();
    const Eigen::AngleAxisd aa(E);
    return aa.angle() * aa.axis();
  }
  void buildSupportPolygon() noexcept;
  void addTorqueRows() noexcept;
  // Load share of sole f (see the header comment).
  double loadShare(const Kinematics& k, int f) const noexcept;
  // staticSupportTorque with the chain's sole load share already computed (the IK's tick: once per sole).
  double supportTorque(const Kinematics& k, int j, double share) const noexcept;
  void anchorBase() noexcept;
  void projectFeet() noexcept;
  // Adds w |J nu - xdot|^2 to the cost. Coefficient-based products only
  // (lazyProduct): Eigen's blocked GEMM would use alloca (unbounded stack).
  template <int kRows, class JBlock>
  void addTask(const JBlock& J, const Eigen::Matrix<double, kRows, 1>& xdot, double w) noexcept {
    const Eigen::Matrix<double, kRows, kN> Jw = J;
    problem_.H.noalias() += w * Jw.transpose().lazyProduct(Jw);
    problem_.g.noalias() -= w * Jw.transpose().lazyProduct(xdot);
  }

  SettingsT settings_;
  bool initialised_ = false;
  kinematics::Pose base_;
  JointVector q_ = JointVector::Zero();
  VelocityVector nu_ = VelocityVector::Zero();
  kinematics::Pose sole_target_[2];
  Eigen::Vector2d polygon_[kPolygonRows];
  int polygon_size_ = 0;
  double polygon_x_min_ = 0, polygon_x_max_ = 0, polygon_y_min_ = 0, polygon_y_max_ = 0;
  Eigen::Vector2d sole_center_[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};  // world xy of each support rectangle's centre
  Eigen::Vector2d com_rate_ = Eigen::Vector2d::Zero();  // the CoM xy rate of the last tick's equalities

  Kinematics kin_;
  Collision collision_;
  typename Collision::Rows collision_rows_;
  Qp qp_;
  typename Qp::Problem problem_;
  typename Qp::Solution solution_;
  typename Kinematics::FrameJacobian J6_;
  typename Kinematics::PointJacobian J3_;
  Eigen::Matrix<double, 12, kN> feet_J_;
  Eigen::Matrix<double, 12, 1> feet_e_;
  Eigen::Matrix<double, 12, 12> feet_JJt_;
  Eigen::LDLT<Eigen::Matrix<double, 12, 12>> feet_ldlt_;
  VelocityVector feet_d_;
  JointVector q_previous_ = JointVector::Zero(), step_lo_ = JointVector::Zero(), step_hi_ = JointVector::Zero();
  bool support_joint_[kDofs] = {};  // moves a body on a sole's chain (the feet projection moves it)
  int support_foot_[kDofs] = {};    // which sole's chain (0 left, 1 right), -1: none
  typename Kinematics::PointJacobian Jo_;
};

// ---------------------------------------------------------------------------

template <class Robot, int R>
void WholeBodyIk<Robot, R>::anchorBase() noexcept {
  // The floating base is not actuated: it is where the stance foot puts it.
  // Re-anchor it so the left sole is exactly at its target (this removes the
  // integration drift of the base; the right sole is held by its equality).
  // The sole in the base frame: its leg's chain only (the same bits as a whole
  // forward pass at the identity base; q_ is finite, the QP's solution is checked).
  const kinematics::Pose sole = kin_.chainFramePose(Robot::kFrameLeftSole, kinematics::Pose{}, q_);
  base_.R.noalias() = sole_target_[0].R * sole.R.transpose();
  base_.p = sole_target_[0].p - base_.R * sole.p;
  (void)kin_.update(base_, q_);
}

template <class Robot, int R>
void WholeBodyIk<Robot, R>::projectFeet() noexcept {
  // One Gauss-Newton step back onto the feet constraints: the explicit Euler
  // step leaves an O(dt^2 |qdot|^2) pose error at the soles; the minimum-norm
  // displacement d = -J^T (J J^T)^-1 e (J: both soles, 12 x (6 + n)) removes it
  // to second order. Only leg and base coordinates have non-zero columns.
  // Workspace members, not locals: keeps the stack frame small.
  auto& J = feet_J_;
  auto& e = feet_e_;
  const int soles[2] = {Robot::kFrameLeftSole, Robot::kFrameRightSole};
  for (int f = 0; f < 2; ++f) {
    (void)kin_.frameJacobian(soles[f], J6_);
    J.template middleRows<6>(6 * f) = J6_;
    const kinematics::Pose& X = kin_.framePose(soles[f]);
    e.template segment<3>(6 * f) = X.p - sole_target_[f].p;
    e.template segment<3>(6 * f + 3) = rotationError(X.R, sole_target_[f].R);
  }
  if (e.template lpNorm<Eigen::Infinity>() < 1e-13) return;
  feet_JJt_ = J.lazyProduct(J.transpose());
  feet_JJt_.diagonal().array() += 1e-12;
  feet_ldlt_.compute(feet_JJt_);
  const Eigen::Matrix<double, 12, 1> lambda = feet_ldlt_.solve(e);
  feet_d_.noalias() = -J.transpose().lazyProduct(lambda);
  const VelocityVector& d = feet_d_;
  for (int j = 0; j < kDofs; ++j) q_[j] = std::clamp(q_[j] + d[6 + j], Robot::joints()[j].lower, Robot::joints()[j].upper);
  base_.p += d.template head<3>();
  const Eigen::Vector3d w = d.template segment<3>(3);
  const double angle = w.norm();
  if (angle > 0) base_.R = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix() * base_.R;
  (void)kin_.update(base_, q_);
}

template <class Robot, int R>
int WholeBodyIk<Robot, R>::supportPolygon(Eigen::Vector2d* out, int capacity) const noexcept {
  int n = 0;
  for (; n < polygon_size_ && n < capacity; ++n) out[n] = polygon_[n];
  return n;
}

template <class Robot, int R>
void WholeBodyIk<Robot, R>::buildSupportPolygon() noexcept {
  // Corners of both sole rectangles in the world, then their convex hull
  // (Andrew's monotone chain on 8 points: bounded, no heap).
  Eigen::Vector2d pts[8];
  int k = 0;
  const SettingsT& s = settings_;
  for (int f = 0; f < 2; ++f) {
    const kinematics::Pose& X = sole_target_[f];
    sole_center_[f] = (X.p + X.R * Eigen::Vector3d(0.5 * (s.sole[f].x_min + s.sole[f].x_max), 0.5 * (s.sole[f].y_min + s.sole[f].y_max), 0)).template head<2>();
    const double xs[2] = {s.sole[f].x_min, s.sole[f].x_max}, ys[2] = {s.sole[f].y_min, s.sole[f].y_max};
    for (double x : xs)
      for (double y : ys) pts[k++] = (X.p + X.R * Eigen::Vector3d(x, y, 0)).template head<2>();
  }
  for (int i = 1; i < 8; ++i)  // insertion sort by (x, y)
    for (int j = i; j > 0 && (pts[j].x() < pts[j - 1].x() || (pts[j].x() == pts[j - 1].x() && pts[j].y() < pts[j - 1].y())); --j)
      std::swap(pts[j], pts[j - 1]);
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  Eigen::Vector2d hull[16];
  int h = 0;
  for (int i = 0; i < 8; ++i) {
    while (h >= 2 && cross(hull[h - 2], hull[h - 1], pts[i]) <= 0) --h;
    hull[h++] = pts[i];
  }
  for (int i = 6, t = h + 1; i >= 0; --i) {
    while (h >= t && cross(hull[h - 2], hull[h - 1], pts[i]) <= 0) --h;
    hull[h++] = pts[i];
  }
  polygon_size_ = std::min(h - 1, kPolygonRows);
  polygon_x_min_ = polygon_y_min_ = 1e300;
  polygon_x_max_ = polygon_y_max_ = -1e300;
  for (int i = 0; i < polygon_size_; ++i) {
    polygon_[i] = hull[i];
    polygon_x_min_ = std::min(polygon_x_min_, hull[i].x());
    polygon_x_max_ = std::max(polygon_x_max_, hull[i].x());
    polygon_y_min_ = std::min(polygon_y_min_, hull[i].y());
    polygon_y_max_ = std::max(polygon_y_max_, hull[i].y());
  }
}

template <class Robot, int R>
double WholeBodyIk<Robot, R>::loadShare(const Kinematics& k, int f) const noexcept {
  const double yl = k.framePose(Robot::kFrameLeftSole).p.y(), yr = k.framePose(Robot::kFrameRightSole).p.y();
  const double span = yl - yr;
  if (!(std::abs(span) > 1e-6)) return 1.0;
  const double left = std::clamp((k.com().y() - yr) / span, 0.0, 1.0);
  return std::min(1.0, (f == 0 ? left : 1.0 - left) + 0.1);
}

template <class Robot, int R>
double WholeBodyIk<Robot, R>::staticSupportTorque(const Kinematics& k, int j) const noexcept {
  if (j < 0 || j >= kDofs || support_foot_[j] < 0) return 0;
  return supportTorque(k, j, loadShare(k, support_foot_[j]));
}

template <class Robot, int R>
double WholeBodyIk<Robot, R>::supportTorque(const Kinematics& k, int j, double share) const noexcept {
  const int f = support_foot_[j];
  const int b = Robot::joints()[j].body;
  const Eigen::Vector3d& a = k.jointAxis(b);
  const Eigen::Vector3d& o = k.bodyPose(b).p;
  const kinematics::Pose& sole = k.framePose(f == 0 ? Robot::kFrameLeftSole : Robot::kFrameRightSole);
  const double dx = k.com().x() - o.x(), dy = sole.p.y() - o.y();
  return share * k.totalMass() * kGravity * (a.x() * dy - a.y() * dx);
}

template <class Robot, int R>
void WholeBodyIk<Robot, R>::addTorqueRows() noexcept {
  // The kTorqueRows support joints with the largest static torque / effort
  // (at least half the bound) get a two-sided row; the others stay free.
  const SettingsT& s = settings_;
  for (int r = 0; r < kTorqueRows; ++r) problem_.A.row(kPolygonRows + r).setZero();
  if (!(s.support_torque_fraction > 0)) return;
  const double share[2] = {loadShare(kin_, 0), loadShare(kin_, 1)};  // once per tick, not per joint
  int pick[kTorqueRows];
  double ratio[kTorqueRows], tau[kTorqueRows];
  int n = 0;
  for (int j = 0; j < kDofs; ++j) {
    const double effort = Robot::joints()[j].max_effort;
    if (support_foot_[j] < 0 || !(effort > 0)) continue;
    const double t = supportTorque(kin_, j, share[support_foot_[j]]);
    const double q = std::abs(t) / (s.support_torque_fraction * effort);
    if (!(q >= 0.5)) continue;
    int at = n < kTorqueRows ? n++ : kTorqueRows;  // insertion by ratio, largest first
    while (at > 0 && ratio[at - 1] < q) {
      if (at < kTorqueRows) {
        pick[at] = pick[at - 1];
        ratio[at] = ratio[at - 1];
        tau[at] = tau[at - 1];
      }
      --at;
    }
    if (at < kTorqueRows) {
      pick[at] = j;
      ratio[at] = q;
      tau[at] = t;
    }
  }
  const double dt = s.dt;
  for (int r = 0; r < n; ++r) {
    const int j = pick[r], f = support_foot_[j], b = Robot::joints()[j].body;
    const Eigen::Vector3d& a = kin_.jointAxis(b);
    (void)kin_.pointJacobian(b, kin_.bodyPose(b).p, Jo_);
    const double w = share[f] * kin_.totalMass() * kGravity;
    // dtau/dnu = w (a_x d_y' - a_y d_x'), d_x' = J_cx - J_ox, d_y' = -J_oy (the sole holds still)
    problem_.A.row(kPolygonRows + r) = (w * dt) * (-a.x() * Jo_.row(1) - a.y() * (J3_.row(0) - Jo_.row(0)));
    const double limit = s.support_torque_fraction * Robot::joints()[j].max_effort;
    problem_.lA[kPolygonRows + r] = std::min(-limit - tau[r], 0.0);  // exceeded: may not grow
    problem_.uA[kPolygonRows + r] = std::max(limit - tau[r], 0.0);
  }
}

template <class Robot, int R>
Status WholeBodyIk<Robot, R>::init(const SettingsT& settings, const kinematics::Pose& base, const JointVector& q) noexcept {
  initialised_ = false;
  if (!q.allFinite() || !base.p.allFinite() || !base.R.allFinite() || !(settings.dt > 0)) return Status::kBadState;
  if (!(settings.feet_velocity_margin >= 0 && settings.feet_velocity_margin < 1) || settings.qp_max_iterations < 1)
    return Status::kBadState;
  for (const model::SoleRectangle& r : settings.sole)
    if (!(r.x_min < r.x_max && r.y_min < r.y_max) || !std::isfinite(r.x_min + r.x_max + r.y_min + r.y_max)) return Status::kBadState;
  for (int j = 0; j < kDofs; ++j)
    if (q[j] < Robot::joints()[j].lower - 1e-9 || q[j] > Robot::joints()[j].upper + 1e-9) return Status::kBadState;
  settings_ = settings;
  base_ = base;
  q_ = q;
  nu_.setZero();
  com_rate_.setZero();
  if (kin_.update(base_, q_) != kinematics::Status::kOk) return Status::kBadState;
  sole_target_[0] = kin_.framePose(Robot::kFrameLeftSole);
  sole_target_[1] = kin_.framePose(Robot::kFrameRightSole);
  buildSupportPolygon();
  collision::Settings cs = settings.collision;
  cs.support_frames[0] = Robot::kFrameLeftSole;
  cs.support_frames[1] = Robot::kFrameRightSole;
  if (collision_.init(cs) != collision::Status::kOk) return Status::kBadState;
  // Joints on a sole's chain: the feet projection moves exactly these.
  int on_chain[Robot::kBodies];
  for (int b = 0; b < Robot::kBodies; ++b) on_chain[b] = -1;
  const int sole_frames[2] = {Robot::kFrameLeftSole, Robot::kFrameRightSole};
  for (int f = 0; f < 2; ++f)
    for (int b = Robot::frames()[sole_frames[f]].body, steps = 0; b > 0 && b < Robot::kBodies && steps < Robot::kBodies; ++steps) {
      on_chain[b] = on_chain[b] < 0 ? f : 2;  // 2: on both chains (a joint above the legs' split: no single foot)
      b = Robot::bodies()[b].parent;
    }
  for (int j = 0; j < kDofs; ++j) {
    const int b = Robot::joints()[j].body;
    const int f = b >= 0 && b < Robot::kBodies ? on_chain[b] : -1;
    support_joint_[j] = f >= 0;
    support_foot_[j] = f == 0 || f == 1 ? f : -1;
  }
  qp_.settings().max_iterations = settings.qp_max_iterations;
  qp_.resetWarmStart();
  initialised_ = true;
  return Status::kOk;
}

template <class Robot, int R>
Status WholeBodyIk<Robot, R>::step(const ReferencesT& r, Result& out) noexcept {
  const auto t0 = Clock::now();
  out = Result{};
  if (!initialised_) return out.status = Status::kNotInitialised;
  bool finite = r.posture.allFinite() && r.posture_velocity.allFinite() && std::isfinite(r.com_x) &&
                std::isfinite(r.com_x_velocity) && std::isfinite(r.com_y) && std::isfinite(r.com_y_velocity) && std::isfinite(r.waist_z) && std::isfinite(r.waist_z_velocity);
  for (int h = 0; h < 2; ++h) finite = finite && r.hand_position[h].allFinite() && r.hand_velocity[h].allFinite();
  if (!finite) {
    nu_.setZero();
    com_rate_.setZero();
    return out.status = Status::kInvalidReference;
  }
  const SettingsT& s = settings_;
  const double dt = s.dt;
  // kin_ always holds the kinematics of the current state (base_, q_).

  // ---- cost (S1) ----
  problem_.H.setZero();
  problem_.g.setZero();
  const int hands[2] = {Robot::kFrameLeftHand, Robot::kFrameRightHand};
  for (int h = 0; h < 2; ++h) {
    (void)kin_.frameJacobian(hands[h], J6_);
    // Components saturated at 1e6 first: any finite reference gives a finite xdot.
    const Eigen::Vector3d e = (r.hand_position[h] - kin_.framePose(hands[h]).p).cwiseMax(-1e6).cwiseMin(1e6);
    Eigen::Vector3d xdot = r.hand_velocity[h].cwiseMax(-1e6).cwiseMin(1e6) + s.k_hands * e;
    const double speed = xdot.norm();
    if (speed > s.max_hand_speed) xdot *= s.max_hand_speed / speed;
    addTask<3>(J6_.template topRows<3>(), xdot, s.w_hands);
  }
  {
    (void)kin_.frameJacobian(Robot::kFrameRoot, J6_);
    const double z = kin_.framePose(Robot::kFrameRoot).p.z();
    const double zdot_ref = std::clamp(r.waist_z_velocity, -1e6, 1e6) + s.k_waist * std::clamp(r.waist_z - z, -1e6, 1e6);
    const Eigen::Matrix<double, 1, 1> zdot(std::clamp(zdot_ref, -s.max_waist_speed, s.max_waist_speed));
    addTask<1>(J6_.template middleRows<1>(2), zdot, s.w_waist);
  }
  for (int j = 0; j < kDofs; ++j) {
    const double w = s.w_posture[j];
    if (w <= 0) continue;
    // A posture beyond a joint limit is reached at the limit; the feed-forward
    // saturated at max_posture_speed_factor x vmax: bounded QP data for any input.
    const model::Joint& J = Robot::joints()[j];
    const double vmax = s.max_posture_speed_factor * J.max_velocity;
    const double qdot_ref = std::clamp(r.posture_velocity[j], -vmax, vmax) + s.k_posture * (std::clamp(r.posture[j], J.lower, J.upper) - q_[j]);
    problem_.H(6 + j, 6 + j) += w;
    problem_.g[6 + j] -= w * qdot_ref;
  }
  problem_.H.diagonal().array() += s.regularisation;

  // ---- equalities: CoM x and y, both soles ----
  (void)kin_.comJacobian(J3_);
  problem_.Aeq.template topRows<2>() = J3_.template topRows<2>();
  // The CoM references are equalities: keep them achievable and their ZMP
  // inside. Each target is clamped into the support polygon's range (less the
  // margin); the rate is the reference's velocity plus k_com times the error,
  // saturated at max_com_speed and at the braking speed sqrt(2 a |e|) (plus the
  // reference's own speed), then changed by at most a dt from the last tick's.
  {
    const double lo[2] = {polygon_x_min_ + s.support_margin, polygon_y_min_ + s.support_margin};
    const double hi[2] = {polygon_x_max_ - s.support_margin, polygon_y_max_ - s.support_margin};
    const double ref[2] = {r.com_x, r.com_y}, ref_v[2] = {r.com_x_velocity, r.com_y_velocity};
    const double a = s.max_com_acceleration, dv = a * dt;
    double target[2];
    for (int i = 0; i < 2; ++i) target[i] = lo[i] <= hi[i] ? std::clamp(ref[i], lo[i], hi[i]) : 0.5 * (lo[i] + hi[i]);
    // The line from the right to the left sole centre: both load-share bands lie on it.
    const Eigen::Vector2d pr = sole_center_[1], u = sole_center_[0] - sole_center_[1];
    if (s.min_load_share > 0 && s.min_load_share < 0.5) {  // between the soles (load share)
      const double uu = u.squaredNorm();
      if (uu > 1e-8) {
        const double at = (Eigen::Vector2d(target[0], target[1]) - pr).dot(u) / uu;
        const double shift = std::clamp(at, s.min_load_share, 1.0 - s.min_load_share) - at;
        target[0] += shift * u.x();
        target[1] += shift * u.y();
      }
    }
    Eigen::Vector2d v;
    for (int i = 0; i < 2; ++i) {
      const double e = target[i] - kin_.com()[i];
      const double v_ff = std::clamp(ref_v[i], -s.max_com_speed, s.max_com_speed);
      const double vmax = std::min(s.max_com_speed, std::sqrt(2.0 * a * std::abs(e)) + std::abs(v_ff));
      v[i] = std::clamp(v_ff + s.k_com * e, -vmax, vmax);
    }
    const double span = u.norm();
    const double z_c = kin_.com().z() - 0.5 * (sole_target_[0].p.z() + sole_target_[1].p.z());
    if (s.min_zmp_share > 0 && s.min_zmp_share < 0.5 && span > 1e-4 && z_c > 0.05) {
      // Load-share band of the cart-table ZMP along the sole-centre line (LIPM,
      // omega^2 = g / z_c): the divergent component xi = c + cdot / omega
      // (capture point) stays in [rho_z, 1 - rho_z] of the line, and the
      // tick's rate change keeps p = c - cddot / omega^2 in it.
      const Eigen::Vector2d uh = u / span;
      const double omega2 = kGravity / z_c, omega = std::sqrt(omega2);
      const double at = (kin_.com().template head<2>() - pr).dot(uh);
      const double lo_u = s.min_zmp_share * span, hi_u = (1.0 - s.min_zmp_share) * span;
      const double vu = v.dot(uh);
      const double vu_dcm = std::clamp(vu, omega * (lo_u - at), std::max(omega * (lo_u - at), omega * (hi_u - at)));
      const double prev_u = com_rate_.dot(uh);
      const double au = (vu_dcm - prev_u) / dt;
      const double a_lo = omega2 * (at - hi_u), a_hi = omega2 * (at - lo_u);
      const double au_zmp = std::clamp(au, std::min(a_lo, a_hi), a_hi);
      v += (prev_u + au_zmp * dt - vu) * uh;
    }
    for (int i = 0; i < 2; ++i) {
      com_rate_[i] = std::clamp(v[i], com_rate_[i] - dv, com_rate_[i] + dv);
      problem_.beq[i] = com_rate_[i];
    }
  }
  const int soles[2] = {Robot::kFrameLeftSole, Robot::kFrameRightSole};
  for (int f = 0; f < 2; ++f) {
    (void)kin_.frameJacobian(soles[f], J6_);
    problem_.Aeq.template middleRows<6>(2 + 6 * f) = J6_;
    const kinematics::Pose& X = kin_.framePose(soles[f]);
    problem_.beq.template segment<3>(2 + 6 * f) = -(s.feet_gamma / dt) * (X.p - sole_target_[f].p);
    problem_.beq.template segment<3>(5 + 6 * f) = -(s.feet_gamma / dt) * rotationError(X.R, sole_target_[f].R);
  }

  // ---- bounds: velocity limits and position limits over the tick ----
  const double inf = std::numeric_limits<double>::infinity();
  problem_.lb.template head<6>().setConstant(-inf);
  problem_.ub.template head<6>().setConstant(inf);
  for (int j = 0; j < kDofs; ++j) {
    const model::Joint& J = Robot::joints()[j];
    const double vmax = support_joint_[j] ? (1.0 - s.feet_velocity_margin) * J.max_velocity : J.max_velocity;
    double lo = std::max(-vmax, (J.lower - q_[j]) / dt);
    double hi = std::min(vmax, (J.upper - q_[j]) / dt);
    if (lo > hi) lo = hi = std::clamp(0.0, lo, hi);  // cannot happen inside the limits
    problem_.lb[6 + j] = lo;
    problem_.ub[6 + j] = hi;
  }
  if (s.max_pelvis_yaw_rate > 0) {  // nu[5]: the base's angular velocity about the world vertical
    problem_.lb[5] = -s.max_pelvis_yaw_rate;
    problem_.ub[5] = s.max_pelvis_yaw_rate;
  }

  // ---- general rows: support polygon, then self-collision ----
  problem_.A.setZero();
  problem_.lA.setConstant(-inf);
  problem_.uA.setConstant(inf);
  const Eigen::Vector2d c = kin_.com().template head<2>();
  for (int e = 0; e < polygon_size_; ++e) {
    const Eigen::Vector2d a = polygon_[e], b = polygon_[(e + 1) % polygon_size_];
    const Eigen::Vector2d edge = b - a;
    const Eigen::Vector2d n = Eigen::Vector2d(edge.y(), -edge.x()).normalized();  // outward (CCW hull)
    const double offset = n.dot(a) - s.support_margin;
    problem_.A.row(e) = dt * (n.x() * J3_.row(0) + n.y() * J3_.row(1));
    problem_.uA[e] = offset - n.dot(c);
  }
  addTorqueRows();
  const auto t2 = Clock::now();
  out.min_distance = 1e9;
  if (s.self_collision) {
    collision::Stats stats;
    out.collision_status = collision_.update(kin_, collision_rows_, stats);
    out.collision_rows = collision_rows_.count;
    out.min_distance = stats.min_distance;
    out.min_pair = stats.min_pair;
    for (int k = 0; k < collision_rows_.count; ++k) {
      problem_.A.row(kPolygonRows + kTorqueRows + k) = collision_rows_.A.row(k);
      problem_.lA[kPolygonRows + kTorqueRows + k] = collision_rows_.lower[k];
    }
  }
  const auto t3 = Clock::now();

  // ---- solve and integrate ----
  out.qp_status = qp_.solve(problem_, solution_);
  out.qp_iterations = solution_.iterations;
  const auto t4 = Clock::now();
  if (out.qp_status != qp::Status::kOptimal || !solution_.x.allFinite()) {
    nu_.setZero();  // hold the last safe posture
    com_rate_.setZero();
    qp_.resetWarmStart();
    out.status = Status::kHeld;
  } else {
    nu_ = solution_.x;
    q_previous_ = q_;
    // The command sent is q: its step stays within vmax dt and q within the
    // limits (F3). [lo, hi] is never empty: q(k) is within the limits.
    for (int j = 0; j < kDofs; ++j) {
      const model::Joint& J = Robot::joints()[j];
      const double step = J.max_velocity * dt;
      step_lo_[j] = std::max(J.lower, q_previous_[j] - step);
      step_hi_[j] = std::min(J.upper, q_previous_[j] + step);
      q_[j] = std::clamp(q_[j] + dt * nu_[6 + j], step_lo_[j], step_hi_[j]);  // clamp: rounding and QP tolerance only
    }
    anchorBase();
    projectFeet();
    // The projection moves the legs' joints only, within the QP bounds' margin
    // normally; beyond it, the step is clamped and the soles' residual goes to
    // the next tick's feet equalities.
    for (int j = 0; j < kDofs; ++j) {
      if (q_[j] < step_lo_[j] || q_[j] > step_hi_[j]) {
        q_[j] = std::clamp(q_[j], step_lo_[j], step_hi_[j]);
        ++out.step_clamped;
      }
    }
    if (out.step_clamped > 0) anchorBase();
    out.status = Status::kOk;
  }
  const auto t5 = Clock::now();
  out.timing.tasks_us = us(t0, t2);
  out.timing.collision_us = us(t2, t3);
  out.timing.qp_us = us(t3, t4);
  out.timing.integrate_us = us(t4, t5);
  out.timing.total_us = us(t0, t5);
  return out.status;
}

}  // namespace prescient::ik
