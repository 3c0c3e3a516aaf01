// prescient-codegen robot: determinism (the committed tables regenerate byte for
// byte), every mesh vertex inside its capsule, COLLADA node transforms, the
// capsules sitting where the links are, and one clear error for each bad input.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "common/output.hpp"
#include "prescient/kinematics/icub_nancy01.hpp"
#include "robot/robot_gen.hpp"
#include "support/shared_data.hpp"

namespace fs = std::filesystem;
namespace pc = prescient::codegen;
namespace gen = prescient::generated::icub_nancy01;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct RunResult {
  int exit_code;
  std::string out;  // stdout + stderr
};

RunResult runCodegen(const std::string& args) {
  const std::string cmd = std::string(PRESCIENT_CODEGEN_EXE) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 512> buf{};
  while (p && fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = p ? pclose(p) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

fs::path tmpDir(const std::string& name) {
  const fs::path d = fs::path(PRESCIENT_TEST_TMP) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

const char* kRoot = "robots/icub-models";

TEST(CodegenRobot, CommittedNancyTablesRegenerateByteForByte) {
  PRESCIENT_REQUIRE_SHARED(root, kRoot);
  const fs::path out = tmpDir("nancy") / "icub_nancy01";
  const RunResult r = runCodegen("robot --urdf " + root + "/iCub/robots/iCubNancy01/model.urdf --package-root " + root + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::printf("%s", r.out.c_str());
  for (const char* f : {"robot.hpp", "report.md"}) {
    const std::string committed = slurp(fs::path(PRESCIENT_SOURCE_DIR) / "generated/icub_nancy01" / f);
    ASSERT_FALSE(committed.empty()) << f;
    EXPECT_TRUE(committed == slurp(out / f)) << "generated/icub_nancy01/" << f
                                             << " differs from a fresh generation: regenerate and commit it";
  }
}

TEST(CodegenRobot, GenovaGeneratesDeterministically) {
  PRESCIENT_REQUIRE_SHARED(root, kRoot);
  const std::string urdf = root + "/iCub/robots/iCubGenova03/model.urdf";
  const fs::path a = tmpDir("genova_a") / "icub_genova03", b = tmpDir("genova_b") / "icub_genova03";
  const RunResult ra = runCodegen("robot --urdf " + urdf + " --package-root " + root + " --out " + a.string());
  const RunResult rb = runCodegen("robot --urdf " + urdf + " --package-root " + root + " --out " + b.string());
  ASSERT_EQ(ra.exit_code, 0) << ra.out;
  ASSERT_EQ(rb.exit_code, 0) << rb.out;
  std::printf("%s", ra.out.c_str());
  EXPECT_EQ(slurp(a / "robot.hpp"), slurp(b / "robot.hpp"));
  EXPECT_NE(slurp(a / "robot.hpp"), slurp(fs::path(PRESCIENT_SOURCE_DIR) / "generated/icub_nancy01/robot.hpp"));
  EXPECT_NE(slurp(a / "robot.hpp").find("sha256"), std::string::npos);
}

double pointSegment(const Eigen::Vector3d& x, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // Independent of the generator: dense sampling of the segment, then refine.
  double best = 1e300;
  for (int i = 0; i <= 2000; ++i) best = std::min(best, (x - (a + (b - a) * (i / 2000.0))).norm());
  const Eigen::Vector3d d = b - a;
  const double t = d.squaredNorm() > 0 ? std::clamp((x - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  return std::min(best, (x - (a + t * d)).norm());
}

TEST(CodegenRobot, EveryCollisionMeshVertexIsInsideItsCapsule) {
  PRESCIENT_REQUIRE_SHARED(meshes, "robots/icub-models/iCub/meshes/upmc/collision");
  int files = 0, vertices = 0;
  for (const auto& e : fs::directory_iterator(meshes)) {
    if (e.path().extension() != ".dae") continue;
    const auto pts = pc::readColladaVertices(e.path().string());
    const pc::GenCapsule c = pc::fitCapsule(pts);
    Eigen::Vector3d lo = pts[0], hi = pts[0];
    for (const auto& p : pts) {
      EXPECT_LE(pointSegment(p, c.p0, c.p1), c.radius + 1e-12) << e.path();
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      ++vertices;
    }
    // Not absurdly loose: the capsule's radius is at most half the box diagonal.
    EXPECT_LE(c.radius, 0.5 * (hi - lo).norm() + 1e-12) << e.path();
    ++files;
  }
  std::printf("[capsules] %d meshes, %d vertices, all enclosed\n", files, vertices);
  EXPECT_EQ(files, 28);
}

TEST(CodegenRobot, FittedCapsuleEnclosesRandomClouds) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Eigen::Vector3d> pts;
    const Eigen::Vector3d scale(0.05 + 0.1 * std::abs(n(rng)), 0.02, 0.03);
    for (int i = 0; i < 50; ++i) pts.push_back(Eigen::Vector3d(n(rng), n(rng), n(rng)).cwiseProduct(scale));
    const pc::GenCapsule c = pc::fitCapsule(pts);
    for (const auto& p : pts) ASSERT_LE(pointSegment(p, c.p0, c.p1), c.radius + 1e-12);
  }
}

TEST(CodegenRobot, SegmentDistanceMatchesBruteForce) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 300; ++trial) {
    Eigen::Vector3d a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), c(u(rng), u(rng), u(rng)), d(u(rng), u(rng), u(rng));
    if (trial % 10 == 0) d = c + 0.5 * (b - a);  // parallel
    if (trial % 17 == 0) b = a;                  // degenerate
    double brute = 1e300;
    for (int i = 0; i <= 400; ++i)
      for (int j = 0; j <= 400; ++j) brute = std::min(brute, ((a + (b - a) * (i / 400.0)) - (c + (d - c) * (j / 400.0))).norm());
    const double exact = pc::segmentDistance(a, b, c, d);
    EXPECT_LE(exact, brute + 1e-12);
    EXPECT_GE(exact, brute - 5e-3);
  }
}

TEST(CodegenRobot, ColladaNodeTransformsAndUnitsAreApplied) {
  const fs::path d = tmpDir("collada");
  std::ofstream(d / "t.dae") << R"(<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
 <asset><unit meter="0.01"/><up_axis>Y_UP</up_axis></asset>
 <library_geometries><geometry id="g"><mesh>
  <source id="pos"><float_array id="pa" count="6">1 0 0 0 2 0</float_array>
   <technique_common><accessor source="#pa" count="2" stride="3"/></technique_common></source>
  <vertices id="v"><input semantic="POSITION" source="#pos"/></vertices>
 </mesh></geometry></library_geometries>
 <library_visual_scenes><visual_scene id="s"><node id="n">
  <translate>10 0 0</translate><rotate>0 0 1 90</rotate><scale>2 2 2</scale>
  <instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
 <scene><instance_visual_scene url="#s"/></scene></COLLADA>)";
  const auto pts = pc::readColladaVertices((d / "t.dae").string());
  ASSERT_EQ(pts.size(), 2u);
  // (1,0,0) -> scale 2 -> (2,0,0) -> rot z 90 -> (0,2,0) -> +10x -> (10,2,0) -> cm
  EXPECT_NEAR((pts[0] - Eigen::Vector3d(0.10, 0.02, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((pts[1] - Eigen::Vector3d(0.06, 0.0, 0)).norm(), 0, 1e-12);
}

TEST(CodegenRobot, CapsulesSitOnTheirLinksAtHome) {
  // A wrong mesh convention (e.g. applying the Y-up axis) would put the foot
  // capsules beside the feet: at home their lowest points must be at the soles.
  prescient::kinematics::NancyKinematics kin;
  prescient::kinematics::NancyKinematics::JointVector q;
  for (int j = 0; j < gen::kDofs; ++j) q[j] = gen::kJointTable[j].home;
  ASSERT_EQ(kin.update({}, q), prescient::kinematics::Status::kOk);
  auto lowest = [&](const char* link) {
    for (int c = 0; c < gen::kCapsules; ++c) {
      const auto& cap = gen::kCapsuleTable[c];
      if (std::string(cap.link) != link) continue;
      const auto& X = kin.bodyPose(cap.body);
      const Eigen::Vector3d a = X.p + X.R * Eigen::Vector3d(cap.p0[0], cap.p0[1], cap.p0[2]);
      const Eigen::Vector3d b = X.p + X.R * Eigen::Vector3d(cap.p1[0], cap.p1[1], cap.p1[2]);
      return std::min(a.z(), b.z()) - cap.radius;
    }
    return 1e300;
  };
  const double sole = kin.framePose(gen::kFrameLeftSole).p.z();
  std::printf("[capsules] left sole z %.4f, lowest point of l_foot capsule %.4f\n", sole, lowest("l_foot"));
  // The simplified foot mesh stops ~1.4 cm above the sole plate.
  EXPECT_NEAR(lowest("l_foot"), sole, 0.02);
  EXPECT_NEAR(lowest("r_foot"), kin.framePose(gen::kFrameRightSole).p.z(), 0.02);
  // The hand capsule contains the palm frame.
  for (int c = 0; c < gen::kCapsules; ++c) {
    const auto& cap = gen::kCapsuleTable[c];
    if (std::string(cap.link) != "r_hand") continue;
    const auto& X = kin.bodyPose(cap.body);
    const Eigen::Vector3d a = X.p + X.R * Eigen::Vector3d(cap.p0[0], cap.p0[1], cap.p0[2]);
    const Eigen::Vector3d b = X.p + X.R * Eigen::Vector3d(cap.p1[0], cap.p1[1], cap.p1[2]);
    EXPECT_LE(pointSegment(kin.framePose(gen::kFrameRightHand).p, a, b), cap.radius);
  }
}

// ---- bad input: one clear error line naming file and element, exit != 0, no output ----

std::string minimalUrdf(const std::string& joints) {
  return R"(<robot name="t"><link name="root_link"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>)" +
         joints + "</robot>";
}

std::string revolute(const std::string& name, const std::string& parent, const std::string& child) {
  return "<link name=\"" + child + "\"/><joint name=\"" + name + "\" type=\"revolute\"><parent link=\"" + parent + "\"/><child link=\"" +
         child + "\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>";
}

struct BadCase {
  std::string name, urdf, dae, expect_in_error;
  int joints = 1;
};

void expectCleanFailure(const BadCase& c) {
  const fs::path d = tmpDir("bad_" + c.name);
  std::ofstream(d / "model.urdf") << c.urdf;
  if (!c.dae.empty()) std::ofstream(d / "m.dae") << c.dae;
  std::ofstream table(d / "joints.tsv");
  for (int i = 0; i < c.joints; ++i) table << "j" << i << " 10 0\n";
  table.close();
  std::ofstream(d / "frames.tsv") << "Root root_link\n";
  const fs::path out = d / "out";
  const RunResult r = runCodegen("robot --urdf " + (d / "model.urdf").string() + " --package-root " + d.string() + " --joint-table " +
                           (d / "joints.tsv").string() + " --frame-table " + (d / "frames.tsv").string() + " --out " + out.string());
  EXPECT_NE(r.exit_code, 0) << c.name << ": " << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << c.name << ": expected one line, got: " << r.out;
  EXPECT_EQ(r.out.rfind("error: ", 0), 0u) << c.name << ": " << r.out;
  EXPECT_NE(r.out.find(c.expect_in_error), std::string::npos) << c.name << ": '" << c.expect_in_error << "' not in: " << r.out;
  EXPECT_FALSE(fs::exists(out)) << c.name << ": partial output left behind";
  for (const auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path().string().find("tmp-codegen"), std::string::npos) << e.path();
  std::printf("[bad input] %-14s -> %s", c.name.c_str(), r.out.c_str());
}

TEST(CodegenRobot, BadInputsGiveOneClearErrorAndNoOutput) {
  const std::string mesh_joint = revolute("j0", "root_link", "l1");
  std::string with_mesh = minimalUrdf(mesh_joint);
  with_mesh.insert(with_mesh.find("</link>"), R"(<collision><geometry><mesh filename="package://m.dae"/></geometry></collision>)");
  std::string missing_mesh = with_mesh;
  missing_mesh.replace(missing_mesh.find("m.dae"), 5, "nope.dae");
  const std::string empty_dae = R"(<COLLADA><library_geometries><geometry id="g"><mesh><source id="p"><float_array id="a" count="0"></float_array></source><vertices id="v"><input semantic="POSITION" source="#p"/></vertices></mesh></geometry></library_geometries></COLLADA>)";
  std::string many;
  for (int i = 0; i < 70; ++i) many += revolute("j" + std::to_string(i), i == 0 ? "root_link" : "l" + std::to_string(i - 1), "l" + std::to_string(i));
  std::string prismatic = minimalUrdf(revolute("j0", "root_link", "l1"));
  prismatic.replace(prismatic.find("revolute"), 8, "prismatic");
  const std::string loop = minimalUrdf(revolute("j0", "root_link", "l1") +
                                       R"(<joint name="back" type="fixed"><parent link="l1"/><child link="root_link"/></joint>)");
  const std::vector<BadCase> cases = {
      {"malformed_xml", "<robot name=\"t\"><link name=\"root_link\">", "", "model.urdf"},
      {"missing_mesh", missing_mesh, "", "nope.dae"},
      {"empty_mesh", with_mesh, empty_dae, "no vertices"},
      {"broken_mesh", with_mesh, "<COLLADA><unclosed>", "m.dae"},
      {"kinematic_loop", loop, "", "model.urdf"},
      {"prismatic", prismatic, "", "joint name=\"j0\""},
      {"too_many", minimalUrdf(many), "", "capacity", 70},
  };
  for (const auto& c : cases) expectCleanFailure(c);
}

}  // namespace
