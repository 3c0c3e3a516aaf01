// prescient-codegen robot: determinism (the committed tables regenerate byte for
// byte), every mesh vertex inside its capsule, COLLADA node transforms, the
// capsules sitting where the links are, and one clear error for each bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "common/output.hpp"
#include "common/sha256.hpp"
#include "common/xml_guard.hpp"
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

// The digests the generator records for its inputs: the FIPS 180-2 examples
// (appendix B: one block, two blocks, a million 'a'), the empty message, and a
// 55/56/64-byte message (the padding's block boundaries).
TEST(CodegenRobot, Sha256MatchesTheFipsExamples) {
  EXPECT_EQ(pc::sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(pc::sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(pc::sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(pc::sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  EXPECT_EQ(pc::sha256Hex(std::string(55, 'a')), "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
  EXPECT_EQ(pc::sha256Hex(std::string(56, 'a')), "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
  EXPECT_EQ(pc::sha256Hex(std::string(64, 'a')), "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb");
}

TEST(CodegenRobot, CommittedNancyTablesRegenerateByteForByte) {
  PRESCIENT_REQUIRE_SHARED(root, kRoot);
  const fs::path out = tmpDir("nancy") / "icub_nancy01";
  const RunResult r = runCodegen("robot --urdf " + root + "/iCub/robots/iCubNancy01/model.urdf --package-root " + root + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::printf("%s", r.out.c_str());
  for (const char* f : {"robot.hpp", "report.md"}) {
    const std::string committed = slurp(fs::path(PRESCIENT_SOURCE_DIR) / "generated/prescient/icub_nancy01" / f);
    ASSERT_FALSE(committed.empty()) << f;
    EXPECT_TRUE(committed == slurp(out / f)) << "generated/prescient/icub_nancy01/" << f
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
  EXPECT_NE(slurp(a / "robot.hpp"), slurp(fs::path(PRESCIENT_SOURCE_DIR) / "generated/prescient/icub_nancy01/robot.hpp"));
  EXPECT_NE(slurp(a / "robot.hpp").find("sha256"), std::string::npos);
  for (const char* f : {"robot.hpp", "report.md"})
    EXPECT_TRUE(slurp(fs::path(PRESCIENT_SOURCE_DIR) / "generated/prescient/icub_genova03" / f) == slurp(a / f))
        << "generated/prescient/icub_genova03/" << f << " differs from a fresh generation: regenerate and commit it";
}

// The controller's configuration: a channel table that breaks the runtime's
// Cartesian layout, or names a joint the robot lacks, is one clear error.
TEST(CodegenRobot, BadChannelAndPostureTablesAreOneClearError) {
  PRESCIENT_REQUIRE_SHARED(root, kRoot);
  const std::string urdf = root + "/iCub/robots/iCubNancy01/model.urdf";
  const fs::path d = tmpDir("bad_channels");
  const std::string good = slurp(fs::path(PRESCIENT_SOURCE_DIR) / "codegen/robot/icub_channels.tsv");
  struct Case {
    const char* file;
    std::string text;
    const char* expect;
  };
  std::string swapped = good;
  swapped.replace(swapped.find("m    com.x") + 5, 5, "com.y");
  std::string unknown = good;
  unknown.replace(unknown.find("rad  torso_roll"), 15, "rad  torso_rol");
  const Case cases[] = {
      {"channel", swapped, "must be com.x"},
      {"channel", unknown, "is not a joint of the joint table"},
      {"channel", "com_x m com.x\n", "Cartesian layout needs the first 9"},
      {"posture", "head 1.0 neck_pitch neck_pitch\n", "has a role already"},
      {"posture", "head -1 neck_pitch\n", "weight must be >= 0"},
  };
  for (const Case& c : cases) {
    const fs::path t = d / (std::string(c.file) + ".tsv");
    std::ofstream(t) << c.text;
    const RunResult r = runCodegen("robot --urdf " + urdf + " --package-root " + root + " --" + c.file + "-table " + t.string() + " --out " +
                                   (d / "out").string());
    EXPECT_EQ(r.exit_code, 1) << c.expect;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("error:"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(d / "out" / "robot.hpp")) << c.expect;
  }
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

// ---- F8: values urdfdom drops or accepts must not silently change the model ----

// Runs the generator on `urdf` (written into `dir`) against the real package
// root; the default joint and frame tables.
RunResult runOnUrdf(const fs::path& dir, const std::string& urdf, const std::string& root, const std::string& extra = "") {
  std::ofstream(dir / "model.urdf") << urdf;
  return runCodegen("robot --urdf " + (dir / "model.urdf").string() + " --package-root " + root + " --out " + (dir / "out").string() +
                    " --pair-samples 100 " + extra);
}

void expectOneErrorLine(const RunResult& r, const fs::path& dir, const std::vector<std::string>& needles, const std::string& what) {
  EXPECT_EQ(r.exit_code, 1) << what << ": " << r.out;
  EXPECT_EQ(r.out.rfind("error: ", 0), 0u) << what << ": " << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << what << ": expected one line, got: " << r.out;
  for (const auto& n : needles) EXPECT_NE(r.out.find(n), std::string::npos) << what << ": '" << n << "' not in: " << r.out;
  EXPECT_FALSE(fs::exists(dir / "out")) << what << ": output written";
  std::printf("[bad input] %-22s -> %s", what.c_str(), r.out.c_str());
}

TEST(CodegenRobot, CorruptedValuesInTheRealModelAreFatalAndNameTheLink) {
  PRESCIENT_REQUIRE_SHARED(root, kRoot);
  const std::string nancy = slurp(root + "/iCub/robots/iCubNancy01/model.urdf");
  const std::size_t chest = nancy.find("<link name=\"chest\">");
  ASSERT_NE(chest, std::string::npos);
  // Each case replaces the first `from` after the chest link's start.
  struct Case {
    std::string name, from, to;
    std::vector<std::string> needles;
  };
  const std::vector<Case> cases = {
      {"mass_nan", "<mass value=\"4.81\" />", "<mass value=\"nan\" />", {"Link [chest]", "mass"}},
      {"mass_negative", "<mass value=\"4.81\" />", "<mass value=\"-4.81\" />", {"<link name=\"chest\">", "mass", "-4.81"}},
      {"ixx_nan", "ixx=\"0.07472\"", "ixx=\"nan\"", {"Link [chest]", "ixx"}},
      {"mesh_scale_nan", "scale=\"1 1 1\" />\n            </geometry>\n        </collision>", "scale=\"nan 1 1\" />\n            </geometry>\n        </collision>",
       {"Link [chest]", "scale"}},
      {"mesh_scale_zero", "scale=\"1 1 1\" />\n            </geometry>\n        </collision>", "scale=\"0 1 1\" />\n            </geometry>\n        </collision>",
       {"<link name=\"chest\">", "scale"}},
      {"inertial_origin_inf", "<origin xyz=\"0.00222898 0.075 -1.18362e-17\"", "<origin xyz=\"1e999 0.075 0\"", {"Link [chest]"}},
  };
  for (const Case& c : cases) {
    const std::size_t at = nancy.find(c.from, chest);
    ASSERT_NE(at, std::string::npos) << c.name;
    std::string urdf = nancy;
    urdf.replace(at, c.from.size(), c.to);
    const fs::path d = tmpDir("f8_" + c.name);
    std::vector<std::string> needles = c.needles;
    needles.push_back("model.urdf");
    expectOneErrorLine(runOnUrdf(d, urdf, root), d, needles, c.name);
  }
  // The unmodified copy still generates (the cases fail for their change only).
  const fs::path ok = tmpDir("f8_unmodified");
  const RunResult r = runOnUrdf(ok, nancy, root);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("28 capsules"), std::string::npos) << r.out;
}

TEST(CodegenRobot, NonFiniteJointValuesAreFatal) {
  // Synthetic: values urdfdom rejects (an error it used to only log) in joints.
  std::string bad_origin = minimalUrdf(revolute("j0", "root_link", "l1"));
  bad_origin.insert(bad_origin.find("<axis"), "<origin xyz=\"0 0 nan\"/>");
  std::string bad_limit = minimalUrdf(revolute("j0", "root_link", "l1"));
  bad_limit.replace(bad_limit.find("upper=\"1\""), 9, "upper=\"inf\"");
  std::string deep;  // a chain of 1,200 fixed links: more than the generator's bound of 1,000
  for (int i = 0; i < 1200; ++i)
    deep += "<link name=\"f" + std::to_string(i) + "\"/><joint name=\"fj" + std::to_string(i) + "\" type=\"fixed\"><parent link=\"" +
            (i == 0 ? std::string("root_link") : "f" + std::to_string(i - 1)) + "\"/><child link=\"f" + std::to_string(i) + "\"/></joint>";
  const std::vector<BadCase> cases = {
      {"joint_origin_nan", bad_origin, "", "model.urdf"},
      {"joint_limit_inf", bad_limit, "", "model.urdf"},
      {"deep_chain", minimalUrdf(revolute("j0", "root_link", "l1") + deep), "", "more than 1000 links"},
  };
  for (const auto& c : cases) expectCleanFailure(c);
}

// ---- F9: names cannot inject code ------------------------------------------

// An independent decoder of the C++ string literals cppStringLiteral writes
// (plain characters and 3-digit octal escapes only).
bool decodeLiteral(const std::string& lit, std::string& out) {
  if (lit.size() < 2 || lit.front() != '"' || lit.back() != '"') return false;
  out.clear();
  for (std::size_t i = 1; i + 1 < lit.size(); ++i) {
    const char c = lit[i];
    if (c == '"') return false;  // an unescaped quote would end the literal
    if (c == '\\') {
      if (i + 3 >= lit.size()) return false;
      int v = 0;
      for (int k = 1; k <= 3; ++k) {
        const char d = lit[i + static_cast<std::size_t>(k)];
        if (d < '0' || d > '7') return false;
        v = v * 8 + (d - '0');
      }
      out += static_cast<char>(v);
      i += 3;
    } else {
      if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) return false;
      out += c;
    }
  }
  return true;
}

TEST(CodegenNames, StringLiteralsRoundTripEveryByte) {
  std::string all;
  for (int b = 0; b < 256; ++b) all += static_cast<char>(b);
  for (const std::string& s : {all, std::string("iCub\";\nint x = 1; //"), std::string("a?" "?=b\\"), std::string("plain_name 1")}) {
    const std::string lit = pc::cppStringLiteral(s);
    std::string back;
    ASSERT_TRUE(decodeLiteral(lit, back)) << lit;
    EXPECT_EQ(back, s);
    EXPECT_EQ(lit.find('\n'), std::string::npos);
    EXPECT_EQ(lit.find("??"), std::string::npos);
  }
  EXPECT_EQ(pc::cppStringLiteral("l_hip_pitch"), "\"l_hip_pitch\"");  // real names are unchanged (byte-identical output)
}

TEST(CodegenNames, IdentifiersExcludeKeywordsAndReservedNames) {
  for (const char* ok : {"icub_nancy01", "putaside_box", "_x", "a1", "Robot"}) EXPECT_TRUE(pc::isCppIdentifier(ok)) << ok;
  for (const char* bad : {"", "int", "namespace", "and", "co_await", "3d", "a-b", "a b", "a__b", "_Robot", "x\"y"})
    EXPECT_FALSE(pc::isCppIdentifier(bad)) << bad;
  EXPECT_TRUE(pc::isPlainName("r_upper_arm 1"));
  for (const char* bad : {"a\"b", "a\\", "a\nb", "\x7f", "caf\xc3\xa9"}) EXPECT_FALSE(pc::isPlainName(bad)) << bad;
}

TEST(CodegenRobot, NamesThatWouldInjectCodeAreRejected) {
  // A quote or a newline in a URDF name (XML entities) used to end the string
  // literal or the comment and put the rest into robot.hpp as code.
  std::string robot_name = minimalUrdf(revolute("j0", "root_link", "l1"));
  robot_name.replace(robot_name.find("name=\"t\""), 8, "name=\"t&quot;; int injected = 1; //\"");
  std::string robot_newline = minimalUrdf(revolute("j0", "root_link", "l1"));
  robot_newline.replace(robot_newline.find("name=\"t\""), 8, "name=\"t&#10;int injected = 1;\"");
  std::string link_name = minimalUrdf(revolute("j0", "root_link", "l1"));
  for (std::size_t at; (at = link_name.find("\"l1\"")) != std::string::npos;) link_name.replace(at, 4, "\"l1&quot;, 0}}; int injected[] = {{&quot;\"");
  const std::vector<BadCase> cases = {
      {"robot_quote", robot_name, "", "<robot name=\"t\\042; int injected = 1; //\">"},
      {"robot_newline", robot_newline, "", "<robot name=\"t\\012int injected = 1;\">"},
      {"link_quote", link_name, "", "<link name=\"l1\\042, 0}}; int injected[] = {{\\042\">"},
  };
  for (const auto& c : cases) expectCleanFailure(c);

  // A joint name that is not letters, digits and '_' would make kJoint<name> code.
  {
    const fs::path d = tmpDir("bad_joint_name");
    std::ofstream(d / "model.urdf") << minimalUrdf(revolute("j=0;int", "root_link", "l1"));
    std::ofstream(d / "joints.tsv") << "j=0;int 10 0\n";
    std::ofstream(d / "frames.tsv") << "Root root_link\n";
    const RunResult r = runCodegen("robot --urdf " + (d / "model.urdf").string() + " --package-root " + d.string() + " --joint-table " +
                                   (d / "joints.tsv").string() + " --frame-table " + (d / "frames.tsv").string() + " --out " + (d / "out").string());
    expectOneErrorLine(r, d, {"<joint name=\"j=0;int\">", "letters, digits"}, "joint_name");
  }
  // A frame role names kFrame<role>.
  {
    const fs::path d = tmpDir("bad_frame_role");
    std::ofstream(d / "model.urdf") << minimalUrdf(revolute("j0", "root_link", "l1"));
    std::ofstream(d / "joints.tsv") << "j0 10 0\n";
    std::ofstream(d / "frames.tsv") << "Root=0;int root_link\n";
    const RunResult r = runCodegen("robot --urdf " + (d / "model.urdf").string() + " --package-root " + d.string() + " --joint-table " +
                                   (d / "joints.tsv").string() + " --frame-table " + (d / "frames.tsv").string() + " --out " + (d / "out").string());
    expectOneErrorLine(r, d, {"frames.tsv: frame role \"Root=0;int\"", "letters, digits"}, "frame_role");
  }
  // Namespaces from --out (or --name) must be identifiers and not keywords.
  for (const std::string& out : {std::string("int"), std::string("3d"), std::string("namespace"), std::string("a__b")}) {
    const fs::path d = tmpDir("bad_ns_" + out);
    std::ofstream(d / "model.urdf") << minimalUrdf(revolute("j0", "root_link", "l1"));
    std::ofstream(d / "joints.tsv") << "j0 10 0\n";
    std::ofstream(d / "frames.tsv") << "Root root_link\n";
    const RunResult r = runCodegen("robot --urdf " + (d / "model.urdf").string() + " --package-root " + d.string() + " --joint-table " +
                                   (d / "joints.tsv").string() + " --frame-table " + (d / "frames.tsv").string() + " --out " + (d / out).string());
    EXPECT_EQ(r.exit_code, 1) << out << ": " << r.out;
    EXPECT_NE(r.out.find("namespace '" + out + "'"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(d / out)) << out;
  }
  // The emitter itself refuses, whoever calls it.
  pc::GenRobot g;
  g.source = "x.urdf";
  g.name = "r";
  g.bodies.resize(1);
  g.bodies[0].name = "base\"; int injected; //";
  EXPECT_THROW((void)pc::emitRobotHeader(g, "r", ""), pc::CodegenError);
  g.bodies[0].name = "base";
  EXPECT_THROW((void)pc::emitRobotHeader(g, "int", ""), pc::CodegenError);
  EXPECT_NO_THROW((void)pc::emitRobotHeader(g, "r", ""));
}

// ---- F10: a non-finite number names the file and the element ------------------

std::string emitError(const pc::GenRobot& g) {
  try {
    (void)pc::emitRobotHeader(g, "r", "");
  } catch (const pc::CodegenError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(CodegenRobot, NonFiniteNumbersNameFileAndElement) {
  pc::GenRobot g;
  g.source = "dir/model.urdf";
  g.name = "r";
  g.bodies.resize(2);
  g.bodies[0].name = "base";
  g.bodies[1].name = "chest";
  g.bodies[1].parent = 0;
  g.bodies[1].dof = 0;
  g.joints.push_back({"j0", 1, -1, 1, 1, 1, 0});
  pc::GenRobot a = g;
  a.bodies[1].mass = std::nan("");
  EXPECT_EQ(emitError(a), "dir/model.urdf: <link name=\"chest\">: mass: cannot emit a non-finite number (nan)");
  pc::GenRobot b = g;
  b.bodies[1].inertia(1, 2) = INFINITY;
  EXPECT_EQ(emitError(b), "dir/model.urdf: <link name=\"chest\">: inertia: cannot emit a non-finite number (inf)");
  pc::GenRobot c = g;
  c.joints[0].upper = -INFINITY;
  EXPECT_EQ(emitError(c), "dir/model.urdf: <joint name=\"j0\">: upper limit: cannot emit a non-finite number (-inf)");
  pc::GenRobot d = g;
  d.capsules.push_back({"chest", "meshes/chest.dae", 1, {0, 0, 0}, {0, 0, 1}, std::nan(""), 3, 0});
  EXPECT_EQ(emitError(d), "dir/model.urdf: <link name=\"chest\"><collision> (meshes/chest.dae): capsule radius: cannot emit a non-finite number (nan)");
  EXPECT_EQ(emitError(g), "(no error)");
}

// ---- F7: malformed COLLADA scene graphs give an error, not a stack overflow ----

const char* kGeometry = R"(<library_geometries><geometry id="g"><mesh>
  <source id="pos"><float_array id="pa" count="3">1 2 3</float_array></source>
  <vertices id="v"><input semantic="POSITION" source="#pos"/></vertices></mesh></geometry></library_geometries>)";

std::string collada(const std::string& nodes, const std::string& scene) {
  return std::string("<?xml version=\"1.0\"?>\n<COLLADA version=\"1.4.1\">") + kGeometry + "\n<library_nodes>" + nodes +
         "</library_nodes>\n<library_visual_scenes><visual_scene id=\"s\">" + scene +
         "</visual_scene></library_visual_scenes><scene><instance_visual_scene url=\"#s\"/></scene></COLLADA>\n";
}

std::string colladaError(const std::string& name, const std::string& text, std::size_t* vertices = nullptr) {
  const fs::path f = tmpDir("f7_" + name) / (name + ".dae");
  std::ofstream(f) << text;
  try {
    const auto pts = pc::readColladaVertices(f.string());
    if (vertices) *vertices = pts.size();
  } catch (const pc::CodegenError& e) {
    std::printf("[collada] %-16s -> %s\n", name.c_str(), e.what());
    return e.what();
  }
  return "(no error)";
}

TEST(CodegenCollada, CyclesDeepNestingAndExpansionAreErrors) {
  // Self reference: node n instances itself.
  std::string e = colladaError("self", collada("", R"(<node id="n"><instance_geometry url="#g"/><instance_node url="#n"/></node>)"));
  EXPECT_NE(e.find("self.dae"), std::string::npos) << e;
  EXPECT_NE(e.find("cycle"), std::string::npos) << e;
  EXPECT_NE(e.find("id=\"n\""), std::string::npos) << e;
  // Mutual: a -> b -> a through library_nodes.
  e = colladaError("mutual", collada(R"(<node id="a"><instance_node url="#b"/></node><node id="b"><instance_node url="#a"/></node>)",
                                     R"(<node id="top"><instance_node url="#a"/></node>)"));
  EXPECT_NE(e.find("mutual.dae"), std::string::npos) << e;
  EXPECT_NE(e.find("cycle"), std::string::npos) << e;
  EXPECT_NE(e.find("id=\"a\""), std::string::npos) << e;
  // 20,000 nested <node>s: rejected on the text, before TinyXML recurses into them.
  std::string deep;
  for (int i = 0; i < 20000; ++i) deep += "<node id=\"d" + std::to_string(i) + "\">";
  deep += "<instance_geometry url=\"#g\"/>";
  for (int i = 0; i < 20000; ++i) deep += "</node>";
  e = colladaError("nested", collada("", deep));
  EXPECT_NE(e.find("nested.dae:"), std::string::npos) << e;
  EXPECT_NE(e.find("nested deeper than 256"), std::string::npos) << e;
  // A chain of 300 <instance_node>s (no cycle, flat XML): the scene-graph depth bound.
  std::string chain;
  for (int i = 0; i < 300; ++i)
    chain += "<node id=\"c" + std::to_string(i) + "\">" + (i + 1 < 300 ? "<instance_node url=\"#c" + std::to_string(i + 1) + "\"/>" : "<instance_geometry url=\"#g\"/>") + "</node>";
  e = colladaError("chain", collada(chain, R"(<node id="top"><instance_node url="#c0"/></node>)"));
  EXPECT_NE(e.find("chain.dae"), std::string::npos) << e;
  EXPECT_NE(e.find("nested deeper than 256"), std::string::npos) << e;
  // Exponential sharing: x_i instances x_{i+1} twice, 40 levels = 2^40 visits.
  std::string dag;
  for (int i = 0; i < 40; ++i) {
    const std::string next = "<instance_node url=\"#x" + std::to_string(i + 1) + "\"/>";
    dag += "<node id=\"x" + std::to_string(i) + "\">" + next + next + "</node>";
  }
  dag += "<node id=\"x40\"><instance_geometry url=\"#g\"/></node>";
  e = colladaError("expansion", collada(dag, R"(<node id="top"><instance_node url="#x0"/></node>)"));
  EXPECT_NE(e.find("expansion.dae"), std::string::npos) << e;
  EXPECT_NE(e.find("node visits"), std::string::npos) << e;
  // Legitimate sharing (a node instanced twice, 10 levels: 1,024 instances) still works.
  std::string share;
  for (int i = 0; i < 10; ++i) {
    const std::string next = "<instance_node url=\"#y" + std::to_string(i + 1) + "\"/>";
    share += "<node id=\"y" + std::to_string(i) + "\">" + next + next + "</node>";
  }
  share += "<node id=\"y10\"><instance_geometry url=\"#g\"/></node>";
  std::size_t n = 0;
  EXPECT_EQ(colladaError("sharing", collada(share, R"(<node id="top"><instance_node url="#y0"/></node>)"), &n), "(no error)");
  EXPECT_EQ(n, 1024u);
}

TEST(CodegenCollada, XmlNestingGuardSkipsCommentsAndQuotes) {
  // '<' and '>' inside comments, CDATA and attribute values do not count as elements.
  const std::string ok = "<?xml version=\"1.0\"?><!-- <a><a><a> --><r a=\"<x>\" b='>'><![CDATA[<b><b>]]><c/><d></d></r>";
  EXPECT_NO_THROW(pc::checkXmlNesting("ok.xml", ok, 2));
  EXPECT_THROW(pc::checkXmlNesting("bad.xml", "<r><a><b></b></a></r>", 2), pc::CodegenError);
  try {
    pc::checkXmlNesting("bad.xml", "<r>\n<a>\n<b/>\n<c>", 2);
    ADD_FAILURE() << "no error";
  } catch (const pc::CodegenError& e) {
    EXPECT_EQ(std::string(e.what()), "bad.xml:4: elements nested deeper than 2 levels (a bound of the generator)");
  }
}

}  // namespace
