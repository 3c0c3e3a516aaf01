// `prescient-hil plant-play [--urdf U] [--trace DIR] FILE...`
// Diagnostic (issue 12): plays a demonstration's joint columns (the IK's own
// trajectory along the undelayed reference) on the MuJoCo plant, no network
// or controller, and prints per motion the physics next to the kinematic
// balance of the commanded trajectory: root tilt of the IK's state, the
// cart-table ZMP of its CoM (central differences, p = c - (z_c/g) c'') and its
// margin to the support polygon. With --trace, one CSV per motion.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "common/demo_csv.hpp"
#include "common/subcommand.hpp"
#include "plant/mujoco_plant.hpp"
#include "prescient/ik/icub_nancy01.hpp"
#include "replay/replay.hpp"

namespace prescient::hil::plant {
namespace {

namespace gen = generated::icub_nancy01;

double polygonMargin(const Eigen::Vector2d* poly, int m, const Eigen::Vector2d& p) {
  double inside = 1e9;
  for (int e = 0; e < m; ++e) {
    const Eigen::Vector2d edge = poly[(e + 1) % m] - poly[e];
    const Eigen::Vector2d n = Eigen::Vector2d(edge.y(), -edge.x()).normalized();
    inside = std::min(inside, n.dot(poly[e]) - n.dot(p));
  }
  return inside;
}

int runPlay(const std::vector<std::string>& args) {
  std::string urdf = PRESCIENT_NANCY_URDF, trace;
  std::vector<std::string> files;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--urdf" && i + 1 < args.size()) urdf = args[++i];
    else if (args[i] == "--trace" && i + 1 < args.size()) trace = args[++i];
    else files.push_back(args[i]);
  }
  MujocoPlant plant(buildMjcf(nancyMjcfOptions(urdf)));
  plant.record = true;
  auto ik = std::make_unique<ik::NancyIk>();
  if (ik->init(ik::icubSettings(), kinematics::Pose{}, ik::homePosture()) != ik::Status::kOk) return 1;
  Eigen::Vector2d poly[8];
  const int m = ik->supportPolygon(poly, 8);
  const kinematics::Pose lsole0 = ik->kinematics().framePose(gen::kFrameLeftSole);
  const double zs = lsole0.p.z();
  kinematics::NancyKinematics k;
  for (const std::string& f : files) {
    const Demonstration d = readDemo(f);
    const std::size_t n = d.joints.size();
    std::vector<Eigen::Vector3d> com(n);
    std::vector<double> tilt(n);
    std::vector<PlantJoints> est(n, PlantJoints::Zero());  // the IK's static leg-torque estimate of the commanded posture
    for (std::size_t i = 0; i < n; ++i) {
      (void)k.update(kinematics::Pose{}, d.joints[i]);
      kinematics::Pose b;
      const kinematics::Pose& s = k.framePose(gen::kFrameLeftSole);
      b.R = lsole0.R * s.R.transpose();
      b.p = lsole0.p - b.R * s.p;
      (void)k.update(b, d.joints[i]);
      com[i] = k.com();
      for (int j = 0; j < gen::kDofs; ++j) est[i][j] = ik->staticSupportTorque(k, j);
      tilt[i] = std::acos(std::clamp(b.R(2, 2), -1.0, 1.0)) * 180 / M_PI;
    }
    plant.reset(standingBase(d.joints.front()), d.joints.front());
    for (std::size_t i = 0; i < n; ++i) plant.step(d.joints[i]);
    const PlantMetrics& M = plant.metrics();
    double zmp_min = 1e9, com_min = 1e9, tilt_max = 0, zmp_t = 0;
    std::ofstream o;
    if (!trace.empty()) {
      std::filesystem::create_directories(trace);
      o.open(std::filesystem::path(trace) / std::filesystem::path(f).filename());
      o << "t,com_x,com_y,zmp_x,zmp_y,zmp_margin,com_margin,kin_tilt,plant_tilt,root_z,root_z_cmd,tilt_vs_cmd,cop_x,cop_y,cop_margin,slip_lx,slip_ly,slip_rx,slip_ry,f_lx,f_ly,f_lz,f_rx,f_ry,f_rz";
      for (int j = 0; j < gen::kDofs; ++j) o << ",q_" << gen::kJointTable[j].name;
      for (int j = 0; j < gen::kDofs; ++j) o << ",cmd_" << gen::kJointTable[j].name;
      for (int j = 0; j < gen::kDofs; ++j) o << ",tau_" << gen::kJointTable[j].name;
      for (int j = 0; j < gen::kDofs; ++j) o << ",est_" << gen::kJointTable[j].name;
      o << '\n';
      o << "#torque_limits";
      for (int j = 0; j < gen::kDofs; ++j) o << ',' << plant.samples().front().torque_limit[j];
      o << '\n';
    }
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const double dt = 0.01, z = com[i].z() - zs;
      const Eigen::Vector2d acc = (com[i + 1] - 2 * com[i] + com[i - 1]).head<2>() / (dt * dt);
      const Eigen::Vector2d p = com[i].head<2>() - (z / 9.81) * acc;
      const double zm = polygonMargin(poly, m, p), cm = polygonMargin(poly, m, com[i].head<2>());
      if (zm < zmp_min) {
        zmp_min = zm;
        zmp_t = d.time[i];
      }
      com_min = std::min(com_min, cm);
      tilt_max = std::max(tilt_max, tilt[i]);
      if (o.is_open()) {
        const PlantSample& s = plant.samples()[i];
        o << d.time[i] << ',' << com[i].x() << ',' << com[i].y() << ',' << p.x() << ',' << p.y() << ',' << zm << ',' << cm << ',' << tilt[i] << ','
          << s.tilt_deg << ',' << s.root_z << ',' << s.root_z_command << ',' << s.tilt_vs_command_deg << ',' << s.cop.x() << ',' << s.cop.y() << ','
          << s.margin;
        for (int f = 0; f < 2; ++f) o << ',' << s.slip[f].x() << ',' << s.slip[f].y();
        for (int f = 0; f < 2; ++f) o << ',' << s.foot_force[f].x() << ',' << s.foot_force[f].y() << ',' << s.foot_force[f].z();
        for (const PlantJoints* v : {&s.q, &s.command, &s.torque, static_cast<const PlantJoints*>(&est[i])})
          for (int j = 0; j < gen::kDofs; ++j) o << ',' << (*v)[j];
        o << '\n';
      }
    }
    std::printf("%-28s %-16s vs cmd drop %5.3f tilt %5.1f | abs drop %5.3f tilt %5.1f (kin %5.1f) slip %5.2f | CoP min %6.2f p1 %5.2f <1cm %4d/%4d | ZMP(kin) min %6.2f cm at %.2f s, CoM min %5.2f cm | sat %d track max %.2f deg (%s)\n",
                std::filesystem::path(f).filename().c_str(),
                M.fell ? (M.fall_rule + " " + std::to_string(M.fall_time).substr(0, 4)).c_str() : "stands", M.max_drop_vs_command, M.max_tilt_vs_command_deg, M.max_root_drop, M.max_tilt_deg, tilt_max,
                M.slipMax(), 100 * M.marginMin(), 100 * M.marginQuantile(0.01), M.ticksBelow(0.01), M.ticks, 100 * zmp_min, zmp_t, 100 * com_min,
                M.saturated_ticks, M.track_max * 180 / M_PI, M.track_max_joint >= 0 ? gen::kJointTable[M.track_max_joint].name : "-");
  }
  return 0;
}

const tools::Subcommand kPlay{"plant-play", "diagnostic: play demonstrations' joint columns on the MuJoCo plant (no link)", &runPlay};

}  // namespace
}  // namespace prescient::hil::plant
