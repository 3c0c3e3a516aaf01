// A synthetic bigger humanoid for the scale sweep's IK-variable axis (issue
// 15, "Scale"): iCubNancy01's URDF with `extra` more revolute joints, each
// made by splitting a link. A chosen joint J (parent P -> child C, origin O)
// becomes
//   P --J_split (revolute, at half of O's translation, no rotation)--> C_split
//     --J (O's rotation, the other half of the translation)--> C
// so the chain's geometry at q = 0 is unchanged; C_split is a massless link
// without collision geometry (P keeps its mesh), J_split turns about the link
// (P -> C direction) or, when that is J's own axis, about an axis
// perpendicular to it, within +-0.5 rad. Written into the build tree with the
// joint table (iCub's rows + the new joints, 100 deg/s, home 0) and the
// posture table (iCub's roles + role "split" 0.11 with the new joints), for
// `prescient-codegen robot`. Host tool, may exit(1) with one error: line.
//   scale_synthetic_robot <model.urdf> <icub_joints.tsv> <icub_posture.tsv> <extra> <out-dir>
#include <tinyxml.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

[[noreturn]] void fail(const std::string& m) {
  std::fprintf(stderr, "error: %s\n", m.c_str());
  std::exit(1);
}

// The joints split, in order (the first `extra` are used): proximal links of
// both arms and legs first, then the spine and neck, then distal links.
const char* const kSplitJoints[] = {"l_elbow",        "r_elbow",        "l_knee",          "r_knee",          "l_wrist_prosup",
                                    "r_wrist_prosup", "torso_yaw",      "neck_pitch",      "l_ankle_pitch",   "r_ankle_pitch",
                                    "l_hip_yaw",      "r_hip_yaw",      "l_shoulder_roll", "r_shoulder_roll", "l_wrist_pitch",
                                    "r_wrist_pitch",  "torso_roll",     "neck_roll",       "l_hip_roll",      "r_hip_roll",
                                    "l_ankle_roll",   "r_ankle_roll",   "l_shoulder_yaw",  "r_shoulder_yaw"};
constexpr int kMaxExtra = sizeof kSplitJoints / sizeof kSplitJoints[0];

Eigen::Vector3d vec(const char* s, const Eigen::Vector3d& dflt) {
  if (!s) return dflt;
  std::istringstream in(s);
  Eigen::Vector3d v;
  if (!(in >> v.x() >> v.y() >> v.z())) fail(std::string("bad vector '") + s + "'");
  return v;
}

std::string str(const Eigen::Vector3d& v) {
  char b[128];
  std::snprintf(b, sizeof b, "%.17g %.17g %.17g", v.x(), v.y(), v.z());
  return b;
}

TiXmlElement* child(TiXmlElement* e, const char* name, const std::string& joint) {
  TiXmlElement* c = e->FirstChildElement(name);
  if (!c) fail("joint '" + joint + "' has no <" + name + ">");
  return c;
}

std::string readAll(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail(path + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 6) fail("usage: scale_synthetic_robot <model.urdf> <icub_joints.tsv> <icub_posture.tsv> <extra> <out-dir>");
  const int extra = std::atoi(argv[4]);
  if (extra < 1 || extra > kMaxExtra) fail("extra must be in [1, " + std::to_string(kMaxExtra) + "]");
  TiXmlDocument doc;
  if (!doc.LoadFile(argv[1])) fail(std::string(argv[1]) + ": " + doc.ErrorDesc());
  TiXmlElement* robot = doc.RootElement();
  if (!robot || std::string(robot->Value()) != "robot") fail(std::string(argv[1]) + ": no <robot>");
  robot->SetAttribute("name", (std::string(robot->Attribute("name") ? robot->Attribute("name") : "robot") + "_split" +
                               std::to_string(extra)).c_str());
  std::string joint_rows, names;
  for (int k = 0; k < extra; ++k) {
    const std::string jn = kSplitJoints[k];
    TiXmlElement* j = robot->FirstChildElement("joint");
    while (j && jn != (j->Attribute("name") ? j->Attribute("name") : "")) j = j->NextSiblingElement("joint");
    if (!j) fail(std::string(argv[1]) + ": joint '" + jn + "' not found");
    TiXmlElement* origin = child(j, "origin", jn);
    TiXmlElement* parent = child(j, "parent", jn);
    const Eigen::Vector3d xyz = vec(origin->Attribute("xyz"), Eigen::Vector3d::Zero());
    const Eigen::Vector3d rpy = vec(origin->Attribute("rpy"), Eigen::Vector3d::Zero());
    const Eigen::Vector3d axis = vec(j->FirstChildElement("axis") ? j->FirstChildElement("axis")->Attribute("xyz") : nullptr,
                                     Eigen::Vector3d::UnitX());
    // URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll); J's axis in P's frame.
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    const Eigen::Vector3d a = (R * axis).normalized();
    Eigen::Vector3d s = xyz.norm() > 1e-6 ? xyz.normalized() : Eigen::Vector3d::UnitZ();
    if (std::abs(s.dot(a)) > 0.9) s = a.unitOrthogonal();
    const std::string split = jn + "_split", link = std::string(child(j, "child", jn)->Attribute("link")) + "_split";
    // The new link and joint; J now starts at the new link, half way.
    TiXmlElement l("link");
    l.SetAttribute("name", link.c_str());
    TiXmlElement sj("joint");
    sj.SetAttribute("name", split.c_str());
    sj.SetAttribute("type", "revolute");
    TiXmlElement so("origin");
    so.SetAttribute("xyz", str(0.5 * xyz).c_str());
    so.SetAttribute("rpy", "0 0 0");
    sj.InsertEndChild(so);
    TiXmlElement sa("axis");
    sa.SetAttribute("xyz", str(s).c_str());
    sj.InsertEndChild(sa);
    TiXmlElement sp("parent");
    sp.SetAttribute("link", parent->Attribute("link"));
    sj.InsertEndChild(sp);
    TiXmlElement sc("child");
    sc.SetAttribute("link", link.c_str());
    sj.InsertEndChild(sc);
    TiXmlElement lim("limit");
    const TiXmlElement* jl = j->FirstChildElement("limit");
    lim.SetAttribute("effort", jl && jl->Attribute("effort") ? jl->Attribute("effort") : "10");
    lim.SetAttribute("velocity", "100");
    lim.SetAttribute("lower", "-0.5");
    lim.SetAttribute("upper", "0.5");
    sj.InsertEndChild(lim);
    robot->InsertEndChild(l);
    robot->InsertEndChild(sj);
    origin->SetAttribute("xyz", str(0.5 * xyz).c_str());
    parent->SetAttribute("link", link.c_str());
    joint_rows += split + "  100  0\n";
    names += " " + split;
  }
  namespace fs = std::filesystem;
  const fs::path out = argv[5];
  fs::create_directories(out);
  if (!doc.SaveFile((out / "model.urdf").string().c_str())) fail((out / "model.urdf").string() + ": cannot write");
  std::ofstream jt(out / "joints.tsv"), pt(out / "posture.tsv");
  jt << readAll(argv[2]) << "# split links (scale_synthetic_robot)\n" << joint_rows;
  pt << readAll(argv[3]) << "split  0.11" << names << "\n";
  if (!jt || !pt) fail(out.string() + ": cannot write the tables");
  std::printf("scale_synthetic_robot: %d extra joints -> %s\n", extra, out.string().c_str());
  return 0;
}
