// Emits generated/<robot>/robot.hpp and report.md from a GenRobot.
#include <sstream>

#include "common/output.hpp"
#include "robot/robot_gen.hpp"

namespace prescient::codegen {
namespace {

std::string num(double v) { return formatDouble(v); }

std::string vec3(const Eigen::Vector3d& v) { return "{" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "}"; }

std::string transform(const Eigen::Isometry3d& T) {
  std::string s = "{{";
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s += num(T.linear()(i, j)) + (i == 2 && j == 2 ? "" : ", ");
  return s + "}, " + vec3(T.translation()) + "}";
}

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

}  // namespace

std::string emitRobotHeader(const GenRobot& r, const std::string& ns, const std::string& banner) {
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
  for (std::size_t i = 0; i < r.joints.size(); ++i) {
    std::string n = r.joints[i].name, c = "kJoint";
    bool up = true;
    for (char ch : n) {
      if (ch == '_') { up = true; continue; }
      c += up ? static_cast<char>(std::toupper(static_cast<unsigned char>(ch))) : ch;
      up = false;
    }
    o << "inline constexpr int " << c << " = " << i << ";\n";
  }
  o << "\n// Bodies in topological order (parent < child); body 0 is the floating base.\n"
    << "// {name, parent, dof, origin {R row-major, p}, axis, mass, com, inertia {xx xy xz yy yz zz}}\n"
    << "inline constexpr model::Body kBodyTable[kBodies] = {\n";
  for (const GenBody& b : r.bodies) {
    const Eigen::Matrix3d& I = b.inertia;
    o << "    {" << quoted(b.name) << ", " << b.parent << ", " << b.dof << ",\n     " << transform(b.origin) << ",\n     "
      << vec3(b.axis) << ", " << num(b.mass) << ", " << vec3(b.com) << ",\n     {" << num(I(0, 0)) << ", " << num(I(0, 1)) << ", "
      << num(I(0, 2)) << ", " << num(I(1, 1)) << ", " << num(I(1, 2)) << ", " << num(I(2, 2)) << "}},\n";
  }
  o << "};\n\n// {name, body, lower, upper, max_velocity, max_effort, home}\n"
    << "inline constexpr model::Joint kJointTable[kDofs] = {\n";
  for (const GenJoint& j : r.joints)
    o << "    {" << quoted(j.name) << ", " << j.body << ", " << num(j.lower) << ", " << num(j.upper) << ", " << num(j.max_velocity)
      << ", " << num(j.max_effort) << ", " << num(j.home) << "},\n";
  o << "};\n\n// {link, body, offset in the body frame}\n"
    << "inline constexpr model::Frame kFrameTable[kFrames] = {\n";
  for (const GenFrame& f : r.frames) o << "    {" << quoted(f.link) << ", " << f.body << ", " << transform(f.offset) << "},\n";
  o << "};\n\n// Capsules enclosing every vertex of each link's collision mesh, in body frames.\n"
    << "// {link, body, p0, p1, radius}\n"
    << "inline constexpr model::Capsule kCapsuleTable[kCapsules > 0 ? kCapsules : 1] = {\n";
  for (const GenCapsule& c : r.capsules)
    o << "    {" << quoted(c.link) << ", " << c.body << ", " << vec3(c.p0) << ", " << vec3(c.p1) << ", " << num(c.radius) << "},\n";
  if (r.capsules.empty()) o << "    {\"\", -1, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, 0.0},\n";
  o << "};\n\n// Self-collision pairs (capsule indices).\n"
    << "inline constexpr model::CollisionPair kCollisionPairTable[kCollisionPairs > 0 ? kCollisionPairs : 1] = {\n";
  for (std::size_t i = 0; i < npairs; ++i)
    o << (i % 8 == 0 ? "    " : " ") << "{" << r.pairs[i].first << ", " << r.pairs[i].second << "}," << (i % 8 == 7 || i + 1 == npairs ? "\n" : "");
  if (npairs == 0) o << "    {-1, -1},\n";
  o << "};\n\n"
    << "/// Traits of this robot for the runtime's templates (Kinematics<Robot>, ...).\n"
    << "struct Robot {\n"
    << "  static constexpr const char* kName = kRobotName;\n"
    << "  static constexpr int kDofs = " << ns << "::kDofs;\n"
    << "  static constexpr int kBodies = " << ns << "::kBodies;\n"
    << "  static constexpr int kFrames = " << ns << "::kFrames;\n"
    << "  static constexpr int kCapsules = " << ns << "::kCapsules;\n"
    << "  static constexpr int kCollisionPairs = " << ns << "::kCollisionPairs;\n";
  for (const GenFrame& f : r.frames) o << "  static constexpr int kFrame" << f.role << " = " << ns << "::kFrame" << f.role << ";\n";
  o
    << "  static constexpr const model::Body* bodies() { return kBodyTable; }\n"
    << "  static constexpr const model::Joint* joints() { return kJointTable; }\n"
    << "  static constexpr const model::Frame* frames() { return kFrameTable; }\n"
    << "  static constexpr const model::Capsule* capsules() { return kCapsuleTable; }\n"
    << "  static constexpr const model::CollisionPair* collisionPairs() { return kCollisionPairTable; }\n"
    << "};\n\n"
    << "}  // namespace prescient::generated::" << ns << "\n";
  return o.str();
}

std::string emitRobotReport(const GenRobot& r) {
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
  return o.str();
}

}  // namespace prescient::codegen
