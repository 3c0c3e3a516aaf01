#include "plant/mujoco_plant.hpp"

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>

#include "common/output.hpp"
#include "common/stats.hpp"
#include "prescient/ik/icub_nancy01.hpp"

namespace prescient::hil {

namespace gen = generated::icub_nancy01;
using codegen::CodegenError;

// ---- PlantMetrics -------------------------------------------------------------

double PlantMetrics::marginMin() const {
  return margins.empty() ? 0 : *std::min_element(margins.begin(), margins.end());
}

double PlantMetrics::marginQuantile(double p) const {
  return tools::quantile(margins, p);
}

int PlantMetrics::ticksOutside() const { return ticksBelow(0); }

int PlantMetrics::ticksBelow(double m) const {
  return static_cast<int>(std::count_if(margins.begin(), margins.end(), [m](double x) { return x < m; }));
}

// ---- The model options of iCubNancy01 ----------------------------------------

plant::MjcfOptions nancyMjcfOptions(const std::string& urdf) {
  plant::MjcfOptions o;
  o.urdf = urdf;
  o.base_link = gen::kBodyTable[0].name;
  const ik::NancyIk::JointVector home = ik::homePosture();
  for (int j = 0; j < gen::kDofs; ++j) {
    o.joints.push_back(gen::kJointTable[j].name);
    o.home.push_back(home[j]);
  }
  o.left_sole = gen::kFrameTable[gen::kFrameLeftSole].name;
  o.right_sole = gen::kFrameTable[gen::kFrameRightSole].name;
  const ik::Settings<gen::kDofs> s = ik::icubSettings();
  for (int f = 0; f < 2; ++f) {
    o.sole[f][0] = s.sole[f].x_min;
    o.sole[f][1] = s.sole[f].x_max;
    o.sole[f][2] = s.sole[f].y_min;
    o.sole[f][3] = s.sole[f].y_max;
  }
  return o;
}

// ---- MujocoPlant ---------------------------------------------------------------

namespace {

std::unique_ptr<mjVFS, void (*)(mjVFS*)> makeVfs() {
  return {new mjVFS, [](mjVFS* v) {
            mj_deleteVFS(v);
            delete v;
          }};
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

// Convex hull (Andrew's monotone chain), counter-clockwise; returns its size.
int convexHull(Eigen::Vector2d* pts, int n, Eigen::Vector2d* hull) {
  std::sort(pts, pts + n, [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  int k = 0;
  for (int i = 0; i < n; ++i) {
    while (k >= 2 && cross2(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (int i = n - 2, t = k + 1; i >= 0; --i) {
    while (k >= t && cross2(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  return std::max(0, k - 1);
}

}  // namespace

MujocoPlant::MujocoPlant(const plant::Mjcf& mjcf) {
  auto vfs = makeVfs();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), "model.xml", static_cast<int>(mjcf.xml.size())) != 0)
    throw CodegenError("plant: MuJoCo's virtual file system refused the model");
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), "model.xml")], mjcf.xml.data(), mjcf.xml.size());
  char err[1000] = "";
  m_ = mj_loadXML("model.xml", vfs.get(), err, sizeof err);
  if (!m_) throw CodegenError(std::string("plant: MuJoCo cannot compile the model: ") + err);
  d_ = mj_makeData(m_);
  for (int j = 0; j < kPlantJoints; ++j) {
    const char* name = gen::kJointTable[j].name;
    const int jid = mj_name2id(m_, mjOBJ_JOINT, name);
    const int aid = mj_name2id(m_, mjOBJ_ACTUATOR, name);
    if (jid < 0 || aid < 0 || m_->jnt_type[jid] != mjJNT_HINGE) throw CodegenError(std::string("plant: no hinge joint/actuator '") + name + "'");
    qadr_[j] = m_->jnt_qposadr[jid];
    vadr_[j] = m_->jnt_dofadr[jid];
    act_[j] = aid;
    effort_[j] = m_->actuator_forcerange[2 * aid + 1];
  }
  root_body_ = mj_name2id(m_, mjOBJ_BODY, gen::kBodyTable[0].name);
  if (root_body_ < 0 || m_->body_jntnum[root_body_] != 1 || m_->jnt_type[m_->body_jntadr[root_body_]] != mjJNT_FREE)
    throw CodegenError("plant: the base body has no free joint");
  free_qadr_ = m_->jnt_qposadr[m_->body_jntadr[root_body_]];
  floor_geom_ = mj_name2id(m_, mjOBJ_GEOM, "floor");
  const char* soles[2] = {gen::kFrameTable[gen::kFrameLeftSole].name, gen::kFrameTable[gen::kFrameRightSole].name};
  for (int f = 0; f < 2; ++f) {
    sole_body_[f] = mj_name2id(m_, mjOBJ_BODY, soles[f]);
    sole_geom_[f] = mj_name2id(m_, mjOBJ_GEOM, (std::string(soles[f]) + "_box").c_str());
    if (sole_body_[f] < 0 || sole_geom_[f] < 0) throw CodegenError(std::string("plant: no sole body/box '") + soles[f] + "'");
  }
  if (floor_geom_ < 0) throw CodegenError("plant: no floor");
}

MujocoPlant::~MujocoPlant() {
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
}

double MujocoPlant::floorHeight() const { return -offset_; }

double MujocoPlant::totalMass() const { return mj_getTotalmass(m_); }

void MujocoPlant::setPosture(const kinematics::Pose& base, const PlantJoints& q) {
  mj_resetData(m_, d_);
  const Eigen::Quaterniond r(base.R);
  for (int k = 0; k < 3; ++k) d_->qpos[free_qadr_ + k] = base.p[k];
  d_->qpos[free_qadr_ + 2] += offset_;
  d_->qpos[free_qadr_ + 3] = r.w();
  d_->qpos[free_qadr_ + 4] = r.x();
  d_->qpos[free_qadr_ + 5] = r.y();
  d_->qpos[free_qadr_ + 6] = r.z();
  for (int j = 0; j < kPlantJoints; ++j) {
    d_->qpos[qadr_[j]] = q[j];
    d_->ctrl[act_[j]] = q[j];
  }
  mj_kinematics(m_, d_);
  readState();
}

void MujocoPlant::readState() {
  for (int k = 0; k < 3; ++k) base_.p[k] = d_->xpos[3 * root_body_ + k];
  base_.p.z() -= offset_;
  for (int k = 0; k < 9; ++k) base_.R(k / 3, k % 3) = d_->xmat[9 * root_body_ + k];
  for (int j = 0; j < kPlantJoints; ++j) q_[j] = d_->qpos[qadr_[j]];
}

void MujocoPlant::reset(const kinematics::Pose& base, const PlantJoints& q) {
  // The floor (MuJoCo's z = 0; static geometry cannot move at run time) goes
  // under the lower sole of the initial posture: MuJoCo's world is the
  // caller's shifted up by offset_.
  offset_ = 0;
  setPosture(base, q);
  offset_ = -std::min(d_->xpos[3 * sole_body_[0] + 2], d_->xpos[3 * sole_body_[1] + 2]);
  setPosture(base, q);
  mj_forward(m_, d_);
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < static_cast<int>(std::lround(kSettleS / m_->opt.timestep)); ++i) mj_step(m_, d_);
  readState();
  metrics_ = PlantMetrics{};
  metrics_.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  samples_.clear();
  root_z0_ = base_.p.z();
  root_R0_ = base_.R;
  for (int f = 0; f < 2; ++f) sole0_[f] = Eigen::Vector3d(d_->xpos + 3 * sole_body_[f]);  // MuJoCo's world (slip only)
  (void)kin_->update(base_, q_);
  sole0_pose_ = kin_->framePose(gen::kFrameLeftSole);
  t_ = 0;
}

void MujocoPlant::reserve(int ticks) {
  metrics_.margins.reserve(static_cast<std::size_t>(std::max(0, ticks)));
  if (record) samples_.reserve(static_cast<std::size_t>(std::max(0, ticks)));
}

// Centre of pressure of the sole-floor contact forces and its signed distance
// to the support polygon: the convex hull of the sole boxes' bottom corners
// of the feet that carry load (normal force > 0).
double MujocoPlant::copMargin(PlantSample& s, bool* any_contact) const {
  double fz = 0, load[2] = {0, 0};
  Eigen::Vector2d moment = Eigen::Vector2d::Zero();
  for (int i = 0; i < d_->ncon; ++i) {
    const mjContact& c = d_->contact[i];
    int foot = -1;
    for (int f = 0; f < 2; ++f)
      if ((c.geom1 == sole_geom_[f] && c.geom2 == floor_geom_) || (c.geom2 == sole_geom_[f] && c.geom1 == floor_geom_)) foot = f;
    if (foot < 0) continue;
    mjtNum f6[6];
    mj_contactForce(m_, d_, i, f6);
    const double fn = f6[0];  // normal force (contact frame x = normal)
    if (!(fn > 0)) continue;
    for (int r = 0; r < 3; ++r)  // contact frame rows: normal, tangent 1, tangent 2 (force on geom2; the floor is geom1 or 2)
      s.foot_force[foot] += (c.geom2 == sole_geom_[foot] ? 1.0 : -1.0) * f6[r] * Eigen::Vector3d(c.frame + 3 * r);
    fz += fn;
    load[foot] += fn;
    moment += fn * Eigen::Vector2d(c.pos[0], c.pos[1]);
  }
  *any_contact = fz > 0;
  s.cop_valid = fz > 0;
  s.polygon_size = 0;
  if (!(fz > 0)) return -1.0;
  s.cop = moment / fz;
  Eigen::Vector2d corners[16];
  int n = 0;
  for (int f = 0; f < 2; ++f) {
    if (!(load[f] > 0)) continue;
    const int g = sole_geom_[f];
    const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> R(d_->geom_xmat + 9 * g);
    const Eigen::Vector3d p(d_->geom_xpos + 3 * g);
    const double* h = m_->geom_size + 3 * g;
    for (int sx = -1; sx <= 1; sx += 2)
      for (int sy = -1; sy <= 1; sy += 2) corners[n++] = (p + R * Eigen::Vector3d(sx * h[0], sy * h[1], -h[2])).head<2>();
  }
  Eigen::Vector2d hull[2 * 8 + 1];  // the monotone chain needs up to n + 1 slots
  s.polygon_size = std::min(8, convexHull(corners, n, hull));
  for (int i = 0; i < s.polygon_size; ++i) s.polygon[i] = hull[i];
  double margin = 1e9;
  for (int e = 0; e < s.polygon_size; ++e) {
    const Eigen::Vector2d a = s.polygon[e], b = s.polygon[(e + 1) % s.polygon_size];
    const Eigen::Vector2d t = (b - a).normalized();
    margin = std::min(margin, t.x() * (s.cop.y() - a.y()) - t.y() * (s.cop.x() - a.x()));  // left of the edge: inside
  }
  return margin;
}

void MujocoPlant::step(const PlantJoints& command) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int j = 0; j < kPlantJoints; ++j) d_->ctrl[act_[j]] = command[j];
  PlantSample s;
  double worst = 1e9;
  bool saturated[kPlantJoints] = {};
  bool lost_contact = false;
  Eigen::Vector3d force_sum[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  for (int k = 0; k < kStepsPerTick; ++k) {
    mj_step(m_, d_);
    for (int j = 0; j < kPlantJoints; ++j)
      if (std::abs(d_->actuator_force[act_[j]]) >= effort_[j] * (1 - 1e-9)) saturated[j] = true;
    bool contact = false;
    PlantSample sk;
    const double mk = copMargin(sk, &contact);
    if (!contact) lost_contact = true;
    if (mk < worst) worst = mk;
    for (int f = 0; f < 2; ++f) force_sum[f] += sk.foot_force[f];
    if (k == kStepsPerTick - 1) s = sk;
  }
  // The contact forces alternate from one 1 ms step to the next (soft contact,
  // pyramidal cone): a tick reports their mean over its physics steps.
  for (int f = 0; f < 2; ++f) s.foot_force[f] = force_sum[f] / kStepsPerTick;
  t_ += kStepsPerTick * m_->opt.timestep;
  readState();
  PlantMetrics& M = metrics_;
  ++M.ticks;
  M.margins.push_back(worst);
  if (lost_contact) ++M.no_contact_ticks;
  bool any = false;
  for (int j = 0; j < kPlantJoints; ++j)
    if (saturated[j]) {
      any = true;
      ++M.saturated_joint_ticks[j];
    }
  if (any) ++M.saturated_ticks;
  for (int j = 0; j < kPlantJoints; ++j) {
    const double e = std::abs(command[j] - q_[j]);
    M.track_sq_sum += e * e;
    if (e > M.track_max) {
      M.track_max = e;
      M.track_max_joint = j;
    }
  }
  for (int f = 0; f < 2; ++f) {
    const Eigen::Vector3d d = Eigen::Vector3d(d_->xpos + 3 * sole_body_[f]) - sole0_[f];
    M.slip_mm[f] = std::max(M.slip_mm[f], 1000 * d.head<2>().norm());
    s.slip[f] = d.head<2>();
    M.lift_mm[f] = std::max(M.lift_mm[f], 1000 * std::abs(d.z()));
  }
  const double drop = root_z0_ - base_.p.z();
  const double cos_tilt = std::clamp((root_R0_.col(2)).dot(base_.R.col(2)), -1.0, 1.0);
  const double tilt = std::acos(cos_tilt) * 180.0 / M_PI;
  M.max_root_drop = std::max(M.max_root_drop, drop);
  M.max_tilt_deg = std::max(M.max_tilt_deg, tilt);
  if (drop > 0.10 || tilt > 20.0) M.fell_absolute = true;
  // The commanded root: FK of the commands with the left sole where it stood after settling.
  (void)kin_->update(kinematics::Pose{}, command);
  const kinematics::Pose& sole_cmd = kin_->framePose(gen::kFrameLeftSole);  // in the base frame
  const Eigen::Matrix3d R_cmd = sole0_pose_.R * sole_cmd.R.transpose();
  const Eigen::Vector3d p_cmd = sole0_pose_.p - R_cmd * sole_cmd.p;
  const double drop_cmd = p_cmd.z() - base_.p.z();
  const double dev = std::acos(std::clamp(R_cmd.col(2).dot(base_.R.col(2)), -1.0, 1.0)) * 180.0 / M_PI;
  M.max_drop_vs_command = std::max(M.max_drop_vs_command, drop_cmd);
  M.max_tilt_vs_command_deg = std::max(M.max_tilt_vs_command_deg, dev);
  if (!M.fell && (drop_cmd > 0.10 || dev > 20.0)) {
    M.fell = true;
    M.fall_time = t_;
    M.fall_rule = drop_cmd > 0.10 ? "height" : "tilt";
  }
  M.wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (record) {
    s.t = t_;
    s.root_z = base_.p.z();
    s.tilt_deg = tilt;
    s.root_z_command = p_cmd.z();
    s.tilt_vs_command_deg = dev;
    s.margin = worst;
    s.base = base_;
    s.q = q_;
    s.command = command;
    s.com = Eigen::Vector3d(d_->subtree_com + 3 * root_body_) - Eigen::Vector3d(0, 0, offset_);
    kinematics::Pose root_cmd;
    root_cmd.R = R_cmd;
    root_cmd.p = p_cmd;
    (void)kin_->update(root_cmd, command);
    s.com_command = kin_->com();
    for (int j = 0; j < kPlantJoints; ++j) {
      s.torque[j] = d_->actuator_force[act_[j]];
      s.torque_limit[j] = effort_[j];
    }
    samples_.push_back(s);
  }
}

}  // namespace prescient::hil
