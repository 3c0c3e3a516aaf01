// The physics plant against independent references: the MuJoCo model comes
// from the URDF through MuJoCo's own URDF import, the kinematic tables from
// the project's generator (urdfdom), so mass, joint order/limits and forward
// kinematics must agree although no code is shared. Then the bad inputs, and
// one motion replayed with physics.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sys/wait.h>

#include "common/output.hpp"
#include "prescient/multiple_tasks/promp_tables.hpp"
#include "plant/mujoco_plant.hpp"
#include "plant/plant_report.hpp"
#include "prescient/ik/icub_nancy01.hpp"
#include "replay/replay.hpp"
#include "support/shared_data.hpp"

namespace {

using namespace prescient;
using namespace prescient::hil;
namespace gen = generated::icub_nancy01;
namespace fs = std::filesystem;

constexpr const char* kUrdf = "robots/icub-models/iCub/robots/iCubNancy01/model.urdf";

const plant::Mjcf& nancyMjcf(const std::string& urdf) {
  static const plant::Mjcf m = plant::buildMjcf(nancyMjcfOptions(urdf));
  return m;
}

TEST(Mjcf, BuildsTheDocumentedModelFromTheUrdf) {
  PRESCIENT_REQUIRE_SHARED(urdf, kUrdf);
  const plant::Mjcf& mj = nancyMjcf(urdf);
  MujocoPlant p(mj);
  const mjModel* m = p.model();
  // 32 hinges + the free joint; 32 position actuators in the generated joint
  // order (the controller's command order); floor + 2 sole boxes are all the geometry.
  EXPECT_EQ(m->njnt, 33);
  EXPECT_EQ(m->nq, 7 + 32);
  ASSERT_EQ(m->nu, 32);
  EXPECT_EQ(m->ngeom, 3);
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.001);
  EXPECT_EQ(m->jnt_type[m->body_jntadr[mj_name2id(m, mjOBJ_BODY, "root_link")]], mjJNT_FREE);
  for (int j = 0; j < 32; ++j) {
    EXPECT_STREQ(mj_id2name(m, mjOBJ_ACTUATOR, j), gen::kJointTable[j].name);
    EXPECT_EQ(m->actuator_trnid[2 * j], mj_name2id(m, mjOBJ_JOINT, gen::kJointTable[j].name));
    // Torque limits = the URDF effort limits (the generator's max_effort).
    EXPECT_EQ(m->actuator_forcelimited[j], 1);
    EXPECT_DOUBLE_EQ(m->actuator_forcerange[2 * j + 1], gen::kJointTable[j].max_effort) << gen::kJointTable[j].name;
    EXPECT_DOUBLE_EQ(m->actuator_forcerange[2 * j], -gen::kJointTable[j].max_effort);
    EXPECT_NEAR(m->actuator_gainprm[10 * j], gen::kJointTable[j].max_effort / 0.05, 1e-9);
    const int dof = m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, gen::kJointTable[j].name)];
    EXPECT_GT(m->dof_damping[dof], 0);
    EXPECT_GT(m->dof_armature[dof], 0);
  }
  // Exactly the placeholder inertias of physics-plant.md were replaced, by the sphere rule.
  std::set<std::string> fixed;
  for (const auto& f : mj.fixes) {
    fixed.insert(f.link);
    EXPECT_NEAR(f.replaced, plant::sphereInertia(f.mass), 1e-15);
  }
  EXPECT_EQ(fixed, (std::set<std::string>{"head", "l_ankle_1", "l_ankle_2", "r_ankle_1", "r_ankle_2", "root_link"}));
  const int head = mj_name2id(m, mjOBJ_BODY, "head");
  EXPECT_NEAR(m->body_inertia[3 * head], plant::sphereInertia(1.33687), 1e-12);
  // The rule's numbers: 1 kg of water is a sphere of r = 6.2 cm, I = 2/5 m r^2.
  EXPECT_NEAR(plant::sphereInertia(1.0), 0.4 * std::pow(3.0 / (4 * M_PI * 1000), 2.0 / 3.0), 1e-15);
  // The MJCF text is what the plant compiles, and it round-trips.
  EXPECT_NE(mj.xml.find("<freejoint name=\"root_link_free\""), std::string::npos);
  EXPECT_NE(mj.report().find("| l_ankle_1 |"), std::string::npos);
}

TEST(Mjcf, InertiaRuleFlagsExactlyTheInvalidTensors) {
  std::string why;
  EXPECT_TRUE(plant::inertiaValid({0.07472, 0.08145, 0.01306, -3.6e-06, -4.705e-05, 0.004567}, &why)) << why;  // chest
  EXPECT_FALSE(plant::inertiaValid({0, 0, 0, 0, 0, 0}, &why));
  EXPECT_FALSE(plant::inertiaValid({4.76593, 0.0040935, 0.0036688, 9.7426e-06, 2.68085e-05, -0.000353796}, &why));  // l_ankle_1
  EXPECT_NE(why.find("triangle"), std::string::npos);
  EXPECT_FALSE(plant::inertiaValid({1e-18, 1e-18, 1e-18, 0, 0, 0}, &why));  // "zero in effect"
  EXPECT_FALSE(plant::inertiaValid({1, 1, 1, 2, 0, 0}, &why));                // not positive definite
}

TEST(Mjcf, MassJointOrderAndLimitsEqualTheGeneratedTables) {
  PRESCIENT_REQUIRE_SHARED(urdf, kUrdf);
  MujocoPlant p(nancyMjcf(urdf));
  const mjModel* m = p.model();
  double generated_mass = 0;
  for (const auto& b : gen::kBodyTable) generated_mass += b.mass;
  std::printf("[plant] total mass: MuJoCo %.6f kg, generated tables %.6f kg (%.2e relative)\n", p.totalMass(), generated_mass,
              p.totalMass() / generated_mass - 1);
  EXPECT_NEAR(p.totalMass() / generated_mass, 1.0, 1e-3);
  for (int j = 0; j < 32; ++j) {
    const int jid = mj_name2id(m, mjOBJ_JOINT, gen::kJointTable[j].name);
    ASSERT_GE(jid, 0) << gen::kJointTable[j].name;
    EXPECT_EQ(m->jnt_limited[jid], 1);
    EXPECT_DOUBLE_EQ(m->jnt_range[2 * jid], gen::kJointTable[j].lower) << gen::kJointTable[j].name;
    EXPECT_DOUBLE_EQ(m->jnt_range[2 * jid + 1], gen::kJointTable[j].upper) << gen::kJointTable[j].name;
    // The actuator's set point range is the joint's range.
    EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * j], gen::kJointTable[j].lower);
    EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * j + 1], gen::kJointTable[j].upper);
  }
}

TEST(Mjcf, ForwardKinematicsEqualsKinematicsAtTheSamePosture) {
  PRESCIENT_REQUIRE_SHARED(urdf, kUrdf);
  MujocoPlant p(nancyMjcf(urdf));
  const mjModel* m = p.model();
  const mjData* d = p.data();
  auto kin = std::make_unique<kinematics::NancyKinematics>();
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(0, 1);
  double worst_p = 0, worst_R = 0, worst_com = 0;
  for (int trial = 0; trial < 50; ++trial) {
    PlantJoints q;
    for (int j = 0; j < 32; ++j) q[j] = gen::kJointTable[j].lower + u(rng) * (gen::kJointTable[j].upper - gen::kJointTable[j].lower);
    kinematics::Pose base;
    base.R = Eigen::AngleAxisd(2 * M_PI * u(rng), Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized()).toRotationMatrix();
    base.p = Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng));
    p.setPosture(base, q);
    mj_comPos(m, p.data());  // subtree CoMs (mj_kinematics alone does not compute them)
    ASSERT_EQ(kin->update(base, q), kinematics::Status::kOk);
    auto compare = [&](const char* name, const kinematics::Pose& X) {
      const int b = mj_name2id(m, mjOBJ_BODY, name);
      ASSERT_GE(b, 0) << name;
      Eigen::Vector3d pm(d->xpos + 3 * b);
      // (setPosture before any reset: no floor offset, MuJoCo's world is the caller's.)
      Eigen::Matrix3d Rm;
      for (int k = 0; k < 9; ++k) Rm(k / 3, k % 3) = d->xmat[9 * b + k];
      worst_p = std::max(worst_p, (pm - X.p).norm());
      worst_R = std::max(worst_R, (Rm - X.R).cwiseAbs().maxCoeff());
    };
    for (int b = 0; b < gen::kBodies; ++b) compare(gen::kBodyTable[b].name, kin->bodyPose(b));
    for (int f = 0; f < gen::kFrames; ++f) compare(gen::kFrameTable[f].name, kin->framePose(f));
    // The CoM differs only by MuJoCo's 1 mg bound on the ~30 massless bodies.
    worst_com = std::max(worst_com, (Eigen::Vector3d(d->subtree_com + 3 * mj_name2id(m, mjOBJ_BODY, "root_link")) - kin->com()).norm());
  }
  std::printf("[plant] FK, MuJoCo vs Kinematics over 50 random postures: max position error %.2e m, max rotation entry error %.2e, CoM %.2e m\n",
              worst_p, worst_R, worst_com);
  EXPECT_LT(worst_p, 1e-9);
  EXPECT_LT(worst_R, 1e-9);
  EXPECT_LT(worst_com, 1e-5);
}

std::string writeTmp(const std::string& name, const std::string& text) {
  fs::create_directories(PRESCIENT_TEST_TMP);
  const std::string path = std::string(PRESCIENT_TEST_TMP) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

void expectOneLineError(const std::string& urdf, const std::string& needle) {
  try {
    (void)plant::buildMjcf(nancyMjcfOptions(urdf));
    ADD_FAILURE() << urdf << ": no error";
  } catch (const codegen::CodegenError& e) {
    const std::string w = e.what();
    EXPECT_EQ(w.find('\n'), std::string::npos) << w;
    EXPECT_NE(w.find(needle), std::string::npos) << w;
  }
}

// Runs the tool; returns its exit status and output (stdout + stderr).
int runTool(const std::string& args, std::string& output) {
  FILE* f = popen((std::string(PRESCIENT_HIL_EXE) + " " + args + " 2>&1").c_str(), "r");
  output.clear();
  char buf[512];
  while (f && std::fgets(buf, sizeof buf, f)) output += buf;
  const int st = f ? pclose(f) : -1;
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

TEST(Mjcf, MissingOrMalformedUrdfIsOneClearErrorLine) {
  PRESCIENT_REQUIRE_SHARED(urdf, kUrdf);
  expectOneLineError("/nonexistent/model.urdf", "/nonexistent/model.urdf");
  expectOneLineError(writeTmp("malformed.urdf", "<robot name='x'><link name='a'>\n<inertial></link>"), "malformed XML");
  expectOneLineError(writeTmp("not_urdf.urdf", "<sdf/>"), "no <robot>");
  // A URDF without one of the controller's joints.
  std::string text = codegen::readFile(urdf);
  const std::size_t at = text.find("<joint name=\"r_wrist_yaw\"");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 25, "<joint name=\"r_wrist_yaw_renamed\"");
  expectOneLineError(writeTmp("renamed.urdf", text), "r_wrist_yaw");
  // A link whose mass is not a number.
  std::string bad_mass = codegen::readFile(urdf);
  const std::size_t m = bad_mass.find("<mass value=\"4.72\"");
  ASSERT_NE(m, std::string::npos);
  bad_mass.replace(m, 18, "<mass value=\"heavy\"");
  expectOneLineError(writeTmp("bad_mass.urdf", bad_mass), "not a number");
  // The tools: exactly one "error:" line and exit status 1.
  for (const std::string& cmd : {std::string("mjcf --urdf /nonexistent/model.urdf --out ") + PRESCIENT_TEST_TMP + "/never",
                                 std::string("replay --plant mujoco --urdf ") + PRESCIENT_TEST_TMP + "/malformed.urdf --limit 1 --quiet --out " +
                                     PRESCIENT_TEST_TMP + "/never"}) {
    std::string out;
    EXPECT_EQ(runTool(cmd, out), 1) << cmd;
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
    EXPECT_EQ(out.rfind("error: ", 0), 0u) << out;
  }
}

TEST(Mjcf, TheMjcfStepWritesTheModelAndItsParameters) {
  PRESCIENT_REQUIRE_SHARED(urdf, kUrdf);
  const std::string dir = std::string(PRESCIENT_TEST_TMP) + "/mjcf";
  std::string out;
  ASSERT_EQ(runTool("mjcf --urdf " + urdf + " --out " + dir, out), 0) << out;
  const std::string xml = codegen::readFile(dir + "/model.xml");
  EXPECT_EQ(xml, nancyMjcf(urdf).xml);
  // MuJoCo compiles the written file as it is.
  char err[1000] = "";
  mjModel* m = mj_loadXML((dir + "/model.xml").c_str(), nullptr, err, sizeof err);
  ASSERT_NE(m, nullptr) << err;
  EXPECT_EQ(m->nu, 32);
  mj_deleteModel(m);
  EXPECT_NE(codegen::readFile(dir + "/plant_model.md").find("## Replaced inertias"), std::string::npos);
}

TEST(Plant, StandsStillAtHome) {
  PRESCIENT_REQUIRE_SHARED(urdf, kUrdf);
  MujocoPlant p(nancyMjcf(urdf));
  p.reset(kinematics::Pose{}, ik::homePosture());
  // After settling the robot stands where the IK's state is: floor under the soles.
  auto kin = std::make_unique<kinematics::NancyKinematics>();
  ASSERT_EQ(kin->update(kinematics::Pose{}, ik::homePosture()), kinematics::Status::kOk);
  EXPECT_NEAR(p.floorHeight(), std::min(kin->framePose(gen::kFrameLeftSole).p.z(), kin->framePose(gen::kFrameRightSole).p.z()), 1e-12);
  for (int i = 0; i < 300; ++i) p.step(ik::homePosture());
  const PlantMetrics& M = p.metrics();
  EXPECT_FALSE(M.fell);
  EXPECT_FALSE(M.fell_absolute);
  EXPECT_LT(M.slipMax(), 0.1);
  EXPECT_LT(M.max_root_drop, 0.001);
  // Standing on its commands: the simulated root is where the commands put it (the fall rule's reference).
  EXPECT_LT(M.max_drop_vs_command, 0.01);
  EXPECT_LT(M.max_tilt_vs_command_deg, 2.0);  // measured 1.0 deg: the servos' static sag under gravity
  EXPECT_GT(M.marginMin(), 0.05);  // the CoP is near the middle of the two feet
  EXPECT_EQ(M.saturated_ticks, 0);
  // Position servos under gravity: a static error (measured 0.011 rad at
  // most) and the base settles ~5 mm (joint sag plus contact penetration).
  EXPECT_LT(M.track_max, 0.02);
  EXPECT_LT((p.base().p - kinematics::Pose{}.p).norm(), 0.01);
}

// One motion of Multiple Tasks with physics, uncompensated and compensated:
// no fall and slip <= 2 mm. A regression guard of the plant and the replay's
// use of it, on a motion where both hold (pick_table_00: measured slip
// 0.6 mm); on many other motions the robot falls (README: a finding about the IK).
TEST(Plant, OneMotionReplayedWithPhysics) {
  PRESCIENT_REQUIRE_SHARED(urdf, kUrdf);
  auto tests = loadDatasetSplit(PRESCIENT_DATASETS_DIR, "multiple_tasks", "test");
  const std::string motion = "multiple_tasks/test/pick_table_00.csv";
  std::vector<std::pair<DemoInfo, Demonstration>> one;
  for (auto& t : tests)
    if (t.first.file == motion) one.push_back(t);
  ASSERT_EQ(one.size(), 1u) << motion;
  MujocoPlant plant(nancyMjcf(urdf));
  ReplayOptions o;
  o.progress = false;
  ReplayStats stats, stats_kin;
  ReplayOptions k = o;
  const auto kinematic = replay(generated::multiple_tasks::kSet, generated::multiple_tasks::kTaskNames, one, k, stats_kin, nullptr);
  o.plant = &plant;
  const auto r = replay(generated::multiple_tasks::kSet, generated::multiple_tasks::kTaskNames, one, o, stats, nullptr);
  ASSERT_EQ(r.size(), 1u);
  // The plant only observes: the controller's outputs are those of the replay without it.
  EXPECT_EQ(r[0].rms_comp, kinematic[0].rms_comp);
  EXPECT_EQ(r[0].rms_exec_comp, kinematic[0].rms_exec_comp);
  EXPECT_EQ(r[0].rms_exec_nocomp, kinematic[0].rms_exec_nocomp);
  for (const PlantMetrics* m : {&r[0].plant_comp, &r[0].plant_nocomp}) {
    std::printf("[plant] %s: fell %d, slip %.2f/%.2f mm, CoP margin min %.2f cm, p1 %.2f cm, saturated ticks %d, tracking rms %.3f deg, "
                "physics %.2f s for %.1f s\n",
                motion.c_str(), m->fell, m->slip_mm[0], m->slip_mm[1], 100 * m->marginMin(), 100 * m->marginQuantile(0.01), m->saturated_ticks,
                m->trackRms() * 180 / M_PI, m->wall_s, 0.01 * m->ticks);
    EXPECT_FALSE(m->fell);
    EXPECT_LE(m->slipMax(), 2.0);
    EXPECT_EQ(m->ticks, sessionTicks(one[0].second, o.delay) + 1);
  }
}

}  // namespace
