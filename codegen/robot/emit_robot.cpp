// Emits generated/<robot>/robot.hpp and report.md from a GenRobot.
#include <set>
#include <sstream>

#include "common/output.hpp"
#include "robot/robot_gen.hpp"

namespace prescient::codegen {
namespace {

// Every number names where it comes from, so a non-finite one gives an error
// naming the file and the element ("model.urdf: <link name=\"chest\">: mass: ...").
struct Emitter {
  std::string file;  // the URDF

  std::string num(double v, const std::string& element, const char* what) const {
    return formatDouble(v, file + ": " + element + ": " + what);
  }
  std::string vec3(const Eigen::Vector3d& v, const std::string& element, const char* what) const {
    return "{" + num(v.x(), element, what) + ", " + num(v.y(), element, what) + ", " + num(v.z(), element, what) + "}";
  }
  std::string transform(const Eigen::Isometry3d& T, const std::string& element, const char* what) const {
    std::string s = "{{";
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) s += num(T.linear()(i, j), element, what) + (i == 2 && j == 2 ? "" : ", ");
    return s + "}, " + vec3(T.translation(), element, what) + "}";
  }
};

std::string element(const char* tag, const std::string& name) { return "<" + std::string(tag) + " name=" + cppStringLiteral(name) + ">"; }

// kJoint + the joint name in CamelCase ("l_hip_pitch" -> "kJointLHipPitch").
std::string camelConstant(const char* prefix, const std::string& n) {
  std::string c = prefix;
  bool up = true;
  for (char ch : n) {
    if (ch == '_') { up = true; continue; }
    c += up ? static_cast<char>(std::toupper(static_cast<unsigned char>(ch))) : ch;
    up = false;
  }
  return c;
}
std::string jointConstant(const std::string& n) { return camelConstant("kJoint", n); }

// Names go into string literals, // comments and report.md; names of constants
// and the namespace must be identifiers. Anything else is rejected (F9: a '"'
// or a newline in a URDF name would otherwise inject code into robot.hpp).
void checkNames(const GenRobot& r) {
  const std::string& f = r.source;
  auto plain = [&](const char* tag, const std::string& name) {
    if (!isPlainName(name))
      throw CodegenError(f + ": " + element(tag, name) + ": name must be printable ASCII without '\"' or '\\'");
  };
  plain("robot", r.name);
  for (const GenBody& b : r.bodies) plain("link", b.name);
  for (const GenFrame& fr : r.frames) plain("link", fr.link);
  for (const GenCapsule& c : r.capsules) plain("link", c.link);
  std::set<std::string> constants;
  for (const GenJoint& j : r.joints) {
    plain("joint", j.name);
    const std::string c = jointConstant(j.name);
    if (!isCppIdentifier(c) || j.name.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos)
      throw CodegenError(f + ": " + element("joint", j.name) + ": name must be letters, digits and '_' (it names the constant " + c + ")");
    if (!constants.insert(c).second) throw CodegenError(f + ": " + element("joint", j.name) + ": gives the constant " + c + " of another joint");
  }
  for (const GenFrame& fr : r.frames) {
    const std::string c = "kFrame" + fr.role;
    if (!isCppIdentifier(c) || fr.role.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos)
      throw CodegenError(r.frame_table + ": frame role " + cppStringLiteral(fr.role) + ": must be letters, digits and '_' (it names the constant " + c + ")");
    if (!constants.insert(c).second) throw CodegenError(r.frame_table + ": frame role " + cppStringLiteral(fr.role) + " listed twice");
  }
  for (const GenChannel& ch : r.channels) {
    const std::string c = camelConstant("kChannel", ch.name);
    if (!isCppIdentifier(c) || ch.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") != std::string::npos)
      throw CodegenError(r.channel_table + ": channel " + cppStringLiteral(ch.name) + ": must be letters, digits and '_' (it names the constant " + c + ")");
    if (!constants.insert(c).second) throw CodegenError(r.channel_table + ": channel " + cppStringLiteral(ch.name) + " gives the constant " + c + " twice");
  }
}

}  // namespace

std::string emitRobotHeader(const GenRobot& r, const std::string& ns, const std::string& banner) {
  checkNames(r);
  if (!isCppIdentifier(ns))
    throw CodegenError("namespace " + cppStringLiteral(ns) + " (from --out or --name) is not a usable C++ identifier (or is a keyword)");
  const Emitter e{r.source};
  auto quoted = [](const std::string& s) { return cppStringLiteral(s); };
  std::ostringstream o;
  const std::size_t npairs = r.pairs.size();
  o << banner << "#pragma once\n"
    << "// Robot '" << r.name << "': " << r.joints.size() << " actuated joints, " << r.bodies.size() << " bodies (fixed joints merged), "
    << r.capsules.size() << " capsules, " << npairs << " self-collision pairs.\n"
    << "// Conventions: include/prescient/model/robot_model.hpp.\n"
    << "#include \"prescient/model/robot_model.hpp\"\n\n"
    << "namespace prescient::generated::" << ns << " {\n\n"
    << "inline constexpr const char kRobotName[] = " << quoted(r.name) << ";\n"
    << "inline constexpr int kDofs = " << r.joints.size() << ";\n"
    << "inline constexpr int kBodies = " << r.bodies.size() << ";\n"
    << "inline constexpr int kFrames = " << r.frames.size() << ";\n"
    << "inline constexpr int kCapsules = " << r.capsules.size() << ";\n"
    << "inline constexpr int kCollisionPairs = " << npairs << ";\n\n";
  o << "// Frame indices by role.\n";
  for (std::size_t i = 0; i < r.frames.size(); ++i) o << "inline constexpr int kFrame" << r.frames[i].role << " = " << i << ";\n";
  o << "\n// Joint indices in q, in the order of the generator's joint table.\n";
  for (std::size_t i = 0; i < r.joints.size(); ++i) o << "inline constexpr int " << jointConstant(r.joints[i].name) << " = " << i << ";\n";
  o << "\n// Bodies in topological order (parent < child); body 0 is the floating base.\n"
    << "// {name, parent, dof, origin {R row-major, p}, axis, mass, com, inertia {xx xy xz yy yz zz}}\n"
    << "inline constexpr model::Body kBodyTable[kBodies] = {\n";
  for (const GenBody& b : r.bodies) {
    const Eigen::Matrix3d& I = b.inertia;
    const std::string el = element("link", b.name);
    o << "    {" << quoted(b.name) << ", " << b.parent << ", " << b.dof << ",\n     " << e.transform(b.origin, el, "joint origin") << ",\n     "
      << e.vec3(b.axis, el, "joint axis") << ", " << e.num(b.mass, el, "mass") << ", " << e.vec3(b.com, el, "centre of mass") << ",\n     {"
      << e.num(I(0, 0), el, "inertia") << ", " << e.num(I(0, 1), el, "inertia") << ", " << e.num(I(0, 2), el, "inertia") << ", "
      << e.num(I(1, 1), el, "inertia") << ", " << e.num(I(1, 2), el, "inertia") << ", " << e.num(I(2, 2), el, "inertia") << "}},\n";
  }
  o << "};\n\n// {name, body, lower, upper, max_velocity, max_effort, home}\n"
    << "inline constexpr model::Joint kJointTable[kDofs] = {\n";
  for (const GenJoint& j : r.joints) {
    const std::string el = element("joint", j.name);
    o << "    {" << quoted(j.name) << ", " << j.body << ", " << e.num(j.lower, el, "lower limit") << ", " << e.num(j.upper, el, "upper limit")
      << ", " << e.num(j.max_velocity, el + " (joint table)", "max velocity") << ", " << e.num(j.max_effort, el, "effort limit") << ", "
      << e.num(j.home, el + " (joint table)", "home") << "},\n";
  }
  o << "};\n\n// {link, body, offset in the body frame}\n"
    << "inline constexpr model::Frame kFrameTable[kFrames] = {\n";
  for (const GenFrame& f : r.frames)
    o << "    {" << quoted(f.link) << ", " << f.body << ", " << e.transform(f.offset, element("link", f.link), "frame offset") << "},\n";
  o << "};\n\n// Capsules enclosing every vertex of each link's collision mesh, in body frames.\n"
    << "// {link, body, p0, p1, radius}\n"
    << "inline constexpr model::Capsule kCapsuleTable[kCapsules > 0 ? kCapsules : 1] = {\n";
  for (const GenCapsule& c : r.capsules) {
    const std::string el = element("link", c.link) + "<collision> (" + c.mesh + ")";
    o << "    {" << quoted(c.link) << ", " << c.body << ", " << e.vec3(c.p0, el, "capsule end") << ", " << e.vec3(c.p1, el, "capsule end") << ", "
      << e.num(c.radius, el, "capsule radius") << "},\n";
  }
  if (r.capsules.empty()) o << "    {\"\", -1, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, 0.0},\n";
  o << "};\n\n// Self-collision pairs (capsule indices).\n"
    << "inline constexpr model::CollisionPair kCollisionPairTable[kCollisionPairs > 0 ? kCollisionPairs : 1] = {\n";
  for (std::size_t i = 0; i < npairs; ++i)
    o << (i % 8 == 0 ? "    " : " ") << "{" << r.pairs[i].first << ", " << r.pairs[i].second << "}," << (i % 8 == 7 || i + 1 == npairs ? "\n" : "");
  if (npairs == 0) o << "    {-1, -1},\n";
  o << "};\n\n";
  // The controller's configuration: reference channels, posture weights, sole rectangles.
  const std::size_t nch = r.channels.size();
  o << "// Reference channels (" << (r.channel_table.empty() ? std::string("no channel table") : "the channel table") << "), the\n"
    << "// packets' and the ProMPs' channel space: {name, unit, kind, joint index in q or -1}.\n"
    << "inline constexpr int kChannels = " << nch << ";\n";
  for (std::size_t i = 0; i < nch; ++i) o << "inline constexpr int " << camelConstant("kChannel", r.channels[i].name) << " = " << i << ";\n";
  o << "inline constexpr model::Channel kChannelTable[kChannels > 0 ? kChannels : 1] = {\n";
  for (const GenChannel& c : r.channels)
    o << "    {" << quoted(c.name) << ", " << quoted(c.unit) << ", model::ChannelKind::" << (c.cartesian ? "kCartesian" : "kPostural") << ", "
      << c.joint << "},  // " << c.source << "\n";
  if (nch == 0) o << "    {\"\", \"\", model::ChannelKind::kCartesian, -1},\n";
  o << "};\n\n// IK posture weight of each joint, by role (the posture table; 0: no role).\n"
    << "inline constexpr double kPostureWeightTable[kDofs > 0 ? kDofs : 1] = {\n";
  for (std::size_t j = 0; j < r.joints.size(); ++j)
    o << "    " << e.num(r.posture_weights.empty() ? 0.0 : r.posture_weights[j], element("joint", r.joints[j].name) + " (posture table)", "weight")
      << ",  // " << r.joints[j].name << "\n";
  if (r.joints.empty()) o << "    0.0,\n";
  o << "};\n\n// Support rectangle of each sole in its sole frame [m] (x forward, y left): the\n"
    << "// extent of the collision-mesh vertices of the sole's body. {x_min, x_max, y_min, y_max}\n"
    << "inline constexpr bool kHasSoles = " << (r.soles.size() == 2 ? "true" : "false") << ";\n"
    << "inline constexpr model::SoleRectangle kSoleTable[2] = {\n";
  for (int f = 0; f < 2; ++f) {
    if (r.soles.size() == 2) {
      const GenSole& so = r.soles[static_cast<std::size_t>(f)];
      const std::string el = "frame " + so.role + " (collision mesh)";
      o << "    {" << e.num(so.x_min, el, "sole x") << ", " << e.num(so.x_max, el, "sole x") << ", " << e.num(so.y_min, el, "sole y") << ", "
        << e.num(so.y_max, el, "sole y") << "},  // " << so.role << "\n";
    } else {
      o << "    {0.0, 0.0, 0.0, 0.0},\n";
    }
  }
  o << "};\n\n"
    << "/// Traits of this robot for the runtime's templates (Kinematics<Robot>, ...).\n"
    << "struct Robot {\n"
    << "  static constexpr const char* kName = kRobotName;\n"
    << "  static constexpr int kDofs = " << ns << "::kDofs;\n"
    << "  static constexpr int kBodies = " << ns << "::kBodies;\n"
    << "  static constexpr int kFrames = " << ns << "::kFrames;\n"
    << "  static constexpr int kCapsules = " << ns << "::kCapsules;\n"
    << "  static constexpr int kCollisionPairs = " << ns << "::kCollisionPairs;\n"
    << "  static constexpr int kChannels = " << ns << "::kChannels;\n"
    << "  static constexpr bool kHasSoles = " << ns << "::kHasSoles;\n";
  for (const GenFrame& f : r.frames) o << "  static constexpr int kFrame" << f.role << " = " << ns << "::kFrame" << f.role << ";\n";
  o
    << "  static constexpr const model::Body* bodies() { return kBodyTable; }\n"
    << "  static constexpr const model::Joint* joints() { return kJointTable; }\n"
    << "  static constexpr const model::Frame* frames() { return kFrameTable; }\n"
    << "  static constexpr const model::Capsule* capsules() { return kCapsuleTable; }\n"
    << "  static constexpr const model::CollisionPair* collisionPairs() { return kCollisionPairTable; }\n"
    << "  static constexpr const model::Channel* channels() { return kChannelTable; }\n"
    << "  static constexpr const double* postureWeights() { return kPostureWeightTable; }\n"
    << "  static constexpr const model::SoleRectangle* soles() { return kSoleTable; }\n"
    << "};\n\n"
    << "}  // namespace prescient::generated::" << ns << "\n";
  return o.str();
}

std::string emitRobotReport(const GenRobot& r) {
  checkNames(r);
  std::ostringstream o;
  const PairReport& p = r.pair_report;
  o << "# Generated robot: " << r.name << "\n\n"
    << "- actuated joints: " << r.joints.size() << "\n- bodies (fixed joints merged): " << r.bodies.size() << "\n- frames: "
    << r.frames.size() << "\n- capsules: " << r.capsules.size() << "\n\n"
    << "## Self-collision pairs\n\n"
    << "| | count |\n|---|---|\n"
    << "| all capsule pairs | " << p.candidates << " |\n"
    << "| removed: same body | " << p.same_body << " |\n"
    << "| removed: adjacent bodies | " << p.adjacent << " |\n"
    << "| removed: in contact at home | " << p.home_contact << " |\n"
    << "| removed: never within 5 cm (" << p.samples << " seeded samples + local search) | " << p.never_close << " |\n"
    << "| **kept** | " << p.kept << " |\n\n"
    << "## Capsules\n\n| link | body | radius [m] | length [m] | vertices enclosed | max(dist - radius) [m] |\n|---|---|---|---|---|---|\n";
  char buf[256];
  for (const GenCapsule& c : r.capsules) {
    std::snprintf(buf, sizeof buf, "| %s | %s | %.4f | %.4f | %d | %.3g |\n", c.link.c_str(), r.bodies[static_cast<std::size_t>(c.body)].name.c_str(),
                  c.radius, (c.p1 - c.p0).norm(), c.vertices, c.max_vertex_excess);
    o << buf;
  }
  o << "\n## Joints\n\n| # | joint | lower [deg] | upper [deg] | max vel [deg/s] | home [deg] |\n|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < r.joints.size(); ++i) {
    const GenJoint& j = r.joints[i];
    std::snprintf(buf, sizeof buf, "| %zu | %s | %.1f | %.1f | %.0f | %.1f |\n", i, j.name.c_str(), j.lower * 180 / M_PI, j.upper * 180 / M_PI,
                  j.max_velocity * 180 / M_PI, j.home * 180 / M_PI);
    o << buf;
  }
  if (!r.channels.empty()) {
    o << "\n## Reference channels\n\n| # | channel | unit | source |\n|---|---|---|---|\n";
    for (std::size_t i = 0; i < r.channels.size(); ++i)
      o << "| " << i << " | " << r.channels[i].name << " | " << r.channels[i].unit << " | " << r.channels[i].source << " |\n";
  }
  if (!r.posture_roles.empty()) {
    o << "\n## Posture weights by role\n\n| role | weight | joints |\n|---|---|---|\n";
    for (std::size_t i = 0; i < r.posture_roles.size(); ++i) {
      std::snprintf(buf, sizeof buf, "| %s | %g | ", r.posture_roles[i].first.c_str(), r.posture_roles[i].second);
      o << buf << r.posture_role_joints[i] << " |\n";
    }
  }
  if (r.soles.size() == 2) {
    o << "\n## Sole rectangles (sole frame, from the collision mesh)\n\n| sole | x [cm] | y [cm] | vertices |\n|---|---|---|---|\n";
    for (const GenSole& so : r.soles) {
      std::snprintf(buf, sizeof buf, "| %s | %.2f .. %.2f | %.2f .. %.2f | %d |\n", so.role.c_str(), so.x_min * 100, so.x_max * 100, so.y_min * 100,
                    so.y_max * 100, so.vertices);
      o << buf;
    }
  }
  return o.str();
}

}  // namespace prescient::codegen
