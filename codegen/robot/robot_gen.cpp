// URDF -> GenRobot: parse with urdfdom, choose the floating base, merge fixed
// joints, order the actuated joints by the joint table, fit one capsule per
// link with a collision mesh, and prune the self-collision pair list.
#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "common/output.hpp"
#include "common/rng.hpp"
#include "common/sha256.hpp"
#include "common/xml_guard.hpp"
#include "prescient/model/robot_model.hpp"
#include "robot/robot_gen.hpp"

namespace prescient::codegen {
namespace {

// Captures urdfdom's console_bridge messages so its error (which names the
// element) becomes part of our one-line error instead of going to stderr.
// Any error is fatal, also when urdfdom still returns a model: it drops the
// element it could not parse (mass="nan" -> a massless link, a NaN mesh scale
// -> no collision) and carries on (F8).
class CaptureHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!messages.empty()) messages += "; ";
      // urdfdom quotes the input, newlines included: the error stays one line (N2).
      for (const char c : text) {
        if (c == '\n') messages += "\\n";
        else if (c == '\r') messages += "\\r";
        else if (static_cast<unsigned char>(c) < 0x20) messages += '?';
        else messages += c;
      }
    }
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) errors = true;
  }
  std::string messages;
  bool errors = false;
};

// Restores console_bridge's handler however the parse ends.
struct CaptureScope {
  explicit CaptureScope(CaptureHandler* h) { console_bridge::useOutputHandler(h); }
  ~CaptureScope() { console_bridge::restorePreviousOutputHandler(); }
  CaptureScope(const CaptureScope&) = delete;
  CaptureScope& operator=(const CaptureScope&) = delete;
};

bool finitePose(const urdf::Pose& p) {
  const auto& t = p.position;
  const auto& r = p.rotation;
  return std::isfinite(t.x) && std::isfinite(t.y) && std::isfinite(t.z) && std::isfinite(r.x) && std::isfinite(r.y) &&
         std::isfinite(r.z) && std::isfinite(r.w);
}

std::string shortNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// What urdfdom accepts but the generator must not: negative or non-finite
// masses, non-finite inertia entries, non-finite origins, axes, limits, and
// non-finite or zero mesh scales. (Negative diagonal inertia entries are not
// rejected: iCubGenova03's r_hip_2 has ixx = iyy = -5.4e-20, rounding noise.) Every link and joint of the file is
// checked (not only those below the floating base), in name order.
void checkModelValues(const std::string& file, const urdf::ModelInterface& model) {
  for (const auto& [name, link] : model.links_) {
    const std::string el = file + ": <link name=" + cppStringLiteral(name) + ">";
    if (const auto& in = link->inertial) {
      if (!std::isfinite(in->mass) || in->mass < 0)
        throw CodegenError(el + "<inertial><mass>: mass must be finite and >= 0, got " + shortNumber(in->mass));
      const double I[6] = {in->ixx, in->ixy, in->ixz, in->iyy, in->iyz, in->izz};
      for (double v : I)
        if (!std::isfinite(v)) throw CodegenError(el + "<inertial><inertia>: non-finite entry " + shortNumber(v));
      if (!finitePose(in->origin)) throw CodegenError(el + "<inertial><origin>: non-finite origin");
    }
    for (const auto& col : link->collision_array) {
      if (!col) continue;
      if (!finitePose(col->origin)) throw CodegenError(el + "<collision><origin>: non-finite origin");
      if (col->geometry && col->geometry->type == urdf::Geometry::MESH) {
        const auto& m = static_cast<const urdf::Mesh&>(*col->geometry);
        for (double v : {m.scale.x, m.scale.y, m.scale.z})
          if (!std::isfinite(v) || v == 0)
            throw CodegenError(el + "<collision><mesh filename=" + cppStringLiteral(m.filename) + ">: scale must be finite and non-zero, got " +
                               shortNumber(v));
      }
    }
  }
  for (const auto& [name, joint] : model.joints_) {
    const std::string el = file + ": <joint name=" + cppStringLiteral(name) + ">";
    if (!finitePose(joint->parent_to_joint_origin_transform)) throw CodegenError(el + "<origin>: non-finite origin");
    if (!std::isfinite(joint->axis.x) || !std::isfinite(joint->axis.y) || !std::isfinite(joint->axis.z))
      throw CodegenError(el + "<axis>: non-finite axis");
    if (const auto& l = joint->limits) {
      for (double v : {l->lower, l->upper, l->effort, l->velocity})
        if (!std::isfinite(v)) throw CodegenError(el + "<limit>: non-finite limit " + shortNumber(v));
    }
  }
}

// Names end up in string literals, comments and report.md (F9).
void checkName(const std::string& file, const char* tag, const std::string& name) {
  if (!isPlainName(name))
    throw CodegenError(file + ": <" + tag + " name=" + cppStringLiteral(name) + ">: name must be printable ASCII without '\"' or '\\'");
}

Eigen::Isometry3d toIsometry(const urdf::Pose& p) {
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return T;
}

// Rows of whitespace-separated columns, between `min_columns` and `max_columns`
// of them; '#' starts a comment. Each row gets its line number appended.
std::vector<std::vector<std::string>> readRowsOf(const std::string& path, std::size_t min_columns, std::size_t max_columns) {
  std::ifstream in(path);
  if (!in) throw CodegenError(path + ": cannot open table");
  std::vector<std::vector<std::string>> rows;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream ss(line);
    std::vector<std::string> cols;
    std::string c;
    while (ss >> c) cols.push_back(c);
    if (cols.empty()) continue;
    if (cols.size() < min_columns || cols.size() > max_columns)
      throw CodegenError(path + ":" + std::to_string(lineno) + ": expected " + (min_columns == max_columns ? "" : "at least ") +
                         std::to_string(min_columns) + " columns, got " + std::to_string(cols.size()));
    cols.push_back(std::to_string(lineno));
    rows.push_back(cols);
  }
  return rows;
}

// Exactly `columns` columns per row.
std::vector<std::vector<std::string>> readTable(const std::string& path, std::size_t columns) { return readRowsOf(path, columns, columns); }

// At least `min_columns` per row.
std::vector<std::vector<std::string>> readRows(const std::string& path, std::size_t min_columns) {
  return readRowsOf(path, min_columns, static_cast<std::size_t>(-1));
}

double parseNumber(const std::string& path, const std::vector<std::string>& row, std::size_t col) {
  char* end = nullptr;
  const double v = std::strtod(row[col].c_str(), &end);
  if (*end != '\0' || !std::isfinite(v))
    throw CodegenError(path + ":" + row.back() + ": column " + std::to_string(col + 1) + ": not a number: '" + row[col] + "'");
  return v;
}

std::string relativeName(const std::string& path, const std::string& root) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(path, ec), r = fs::weakly_canonical(root, ec);
  const fs::path rel = p.lexically_relative(r);
  if (!rel.empty() && *rel.begin() != "..") return rel.generic_string();
  return fs::path(path).filename().string();
}

using tools::Rng;

// The runtime's Cartesian channel layout (controller/reference_channels.hpp):
// the channel table starts with exactly these sources, in this order.
const char* const kCartesianSources[] = {"com.x", "com.y", "Root.z", "LeftHand.x", "LeftHand.y", "LeftHand.z",
                                         "RightHand.x", "RightHand.y", "RightHand.z"};
constexpr std::size_t kCartesianChannels = sizeof kCartesianSources / sizeof kCartesianSources[0];

// Channel table (name unit source) and posture table (role weight joint...),
// checked against the joint table; joints of no role get weight 0.
void readControllerTables(const RobotGenOptions& o, GenRobot& robot) {
  namespace fs = std::filesystem;
  robot.posture_weights.assign(robot.joints.size(), 0.0);
  auto jointIndex = [&](const std::string& name) {
    for (std::size_t j = 0; j < robot.joints.size(); ++j)
      if (robot.joints[j].name == name) return static_cast<int>(j);
    return -1;
  };
  if (!o.channel_table.empty()) {
    robot.channel_table = o.channel_table;
    std::set<std::string> names;
    std::set<int> joints;
    for (const auto& row : readTable(o.channel_table, 3)) {
      const std::string where = o.channel_table + ":" + row.back() + ": channel '" + row[0] + "'";
      GenChannel c{row[0], row[1], row[2], false, -1};
      if (!isPlainName(c.name) || !isPlainName(c.unit)) throw CodegenError(where + ": name and unit must be printable ASCII without '\"' or '\\'");
      if (!names.insert(c.name).second) throw CodegenError(where + ": listed twice");
      const std::size_t i = robot.channels.size();
      if (i < kCartesianChannels) {
        if (c.source != kCartesianSources[i])
          throw CodegenError(where + ": source '" + c.source + "': channel " + std::to_string(i + 1) + " must be " + kCartesianSources[i] +
                             " (the runtime's Cartesian channel layout: com.x com.y Root.z LeftHand.xyz RightHand.xyz, then joints)");
        c.cartesian = true;
      } else {
        c.joint = jointIndex(c.source);
        if (c.joint < 0) throw CodegenError(where + ": source '" + c.source + "' is not a joint of the joint table " + o.joint_table);
        if (!joints.insert(c.joint).second) throw CodegenError(where + ": joint '" + c.source + "' drives another channel already");
      }
      robot.channels.push_back(c);
    }
    if (robot.channels.size() < kCartesianChannels)
      throw CodegenError(o.channel_table + ": " + std::to_string(robot.channels.size()) + " channels, the runtime's Cartesian layout needs the first " +
                         std::to_string(kCartesianChannels));
    robot.inputs.push_back({"codegen/robot/" + fs::path(o.channel_table).filename().string(), sha256File(o.channel_table)});
  }
  if (!o.posture_table.empty()) {
    robot.posture_table = o.posture_table;
    std::set<std::string> roles;
    std::vector<bool> listed(robot.joints.size(), false);
    for (const auto& row : readRows(o.posture_table, 3)) {
      const std::string where = o.posture_table + ":" + row.back() + ": role '" + row[0] + "'";
      if (!isPlainName(row[0])) throw CodegenError(where + ": name must be printable ASCII without '\"' or '\\'");
      if (!roles.insert(row[0]).second) throw CodegenError(where + ": listed twice");
      const double w = parseNumber(o.posture_table, row, 1);
      if (!(w >= 0)) throw CodegenError(where + ": weight must be >= 0");
      robot.posture_roles.push_back({row[0], w});
      std::string names;
      for (std::size_t k = 2; k + 1 < row.size(); ++k) names += (names.empty() ? "" : " ") + row[k];
      robot.posture_role_joints.push_back(names);
      for (std::size_t k = 2; k + 1 < row.size(); ++k) {
        const int j = jointIndex(row[k]);
        if (j < 0) throw CodegenError(where + ": '" + row[k] + "' is not a joint of the joint table " + o.joint_table);
        if (listed[static_cast<std::size_t>(j)]) throw CodegenError(where + ": joint '" + row[k] + "' has a role already");
        listed[static_cast<std::size_t>(j)] = true;
        robot.posture_weights[static_cast<std::size_t>(j)] = w;
      }
    }
    robot.inputs.push_back({"codegen/robot/" + fs::path(o.posture_table).filename().string(), sha256File(o.posture_table)});
  }
}

// Links on a path from the floating base (iCub: 12); the tree is walked recursively.
constexpr int kMaxTreeDepth = 1000;

struct LinkPlace {
  int body;
  Eigen::Isometry3d in_body;
};

}  // namespace

GenRobot buildRobot(const RobotGenOptions& o) {
  namespace fs = std::filesystem;
  const std::string& file = o.urdf;
  if (!fs::exists(file)) throw CodegenError(file + ": URDF file not found");
  {
    // Nesting first (TinyXML and urdfdom recurse into elements), then
    // well-formedness, for an error with a line number (urdfdom's has none).
    checkXmlNesting(file, readFile(file));
    TiXmlDocument doc;
    if (!doc.LoadFile(file.c_str()))
      throw CodegenError(file + ": line " + std::to_string(doc.ErrorRow()) + ": malformed XML: " + doc.ErrorDesc());
  }
  CaptureHandler capture;
  urdf::ModelInterfaceSharedPtr model;
  {
    CaptureScope scope(&capture);
    model = urdf::parseURDFFile(file);
  }
  if (!model || capture.errors)
    throw CodegenError(file + ": malformed URDF: " + (capture.messages.empty() ? "urdfdom could not parse it" : capture.messages));
  checkName(file, "robot", model->getName());
  for (const auto& [name, link] : model->links_) checkName(file, "link", name);
  for (const auto& [name, joint] : model->joints_) checkName(file, "joint", name);
  checkModelValues(file, *model);

  // Joint table (order, velocity limits, home) and frame table.
  std::vector<JointSpec> specs;
  std::map<std::string, int> joint_index;
  for (const auto& row : readTable(o.joint_table, 3)) {
    JointSpec s{row[0], parseNumber(o.joint_table, row, 1) * M_PI / 180.0, parseNumber(o.joint_table, row, 2) * M_PI / 180.0};
    if (!(s.max_velocity > 0)) throw CodegenError(o.joint_table + ":" + row.back() + ": joint '" + s.name + "': max velocity must be > 0");
    if (joint_index.count(s.name)) throw CodegenError(o.joint_table + ":" + row.back() + ": joint '" + s.name + "' listed twice");
    joint_index[s.name] = static_cast<int>(specs.size());
    specs.push_back(s);
  }
  std::vector<FrameSpec> frame_specs;
  for (const auto& row : readTable(o.frame_table, 2)) frame_specs.push_back({row[0], row[1]});

  const urdf::LinkConstSharedPtr base = model->getLink(o.floating_base);
  if (!base) throw CodegenError(file + ": <link name=\"" + o.floating_base + "\">: floating-base link not found");
  // Everything outside the base's subtree must be the massless chain up to the URDF root.
  for (urdf::LinkConstSharedPtr up = base->getParent(); up; up = up->getParent()) {
    if (up->inertial && up->inertial->mass > 0)
      throw CodegenError(file + ": <link name=\"" + up->name + "\">: link above the floating base '" + o.floating_base +
                         "' has mass; choose it as the floating base instead");
    if (up->child_links.size() > 1)
      throw CodegenError(file + ": <link name=\"" + up->name + "\">: link above the floating base has other children");
  }

  // Count and check the actuated joints below the base first (capacity, types).
  // The tree is walked recursively below, so its depth is bounded (F7's kind of crash).
  int actuated = 0;
  std::vector<std::pair<urdf::LinkConstSharedPtr, int>> stack = {{base, 1}};
  std::set<std::string> seen;
  while (!stack.empty()) {
    const auto [l, depth] = stack.back();
    stack.pop_back();
    if (!seen.insert(l->name).second) throw CodegenError(file + ": <link name=\"" + l->name + "\">: kinematic loop");
    if (depth > kMaxTreeDepth)
      throw CodegenError(file + ": <link name=\"" + l->name + "\">: more than " + std::to_string(kMaxTreeDepth) +
                         " links from the floating base to this one (a bound of the generator)");
    for (const auto& j : l->child_joints) {
      switch (j->type) {
        case urdf::Joint::FIXED: break;
        case urdf::Joint::REVOLUTE: ++actuated; break;
        default: {
          static const char* names[] = {"unknown", "revolute", "continuous", "prismatic", "floating", "planar", "fixed"};
          const int t = static_cast<int>(j->type);
          throw CodegenError(file + ": <joint name=\"" + j->name + "\">: type '" + (t >= 0 && t <= 6 ? names[t] : "?") +
                             "' is not supported by the runtime (revolute and fixed only)");
        }
      }
    }
    for (const auto& c : l->child_links) stack.push_back({c, depth + 1});
  }
  if (actuated > model::kMaxDofs)
    throw CodegenError(file + ": <robot name=\"" + model->getName() + "\">: " + std::to_string(actuated) +
                       " actuated joints, more than the runtime's capacity of " + std::to_string(model::kMaxDofs));
  if (actuated != static_cast<int>(specs.size()))
    throw CodegenError(file + ": <robot name=\"" + model->getName() + "\">: " + std::to_string(actuated) +
                       " actuated joints but the joint table " + o.joint_table + " lists " + std::to_string(specs.size()));

  GenRobot robot;
  robot.source = file;
  robot.frame_table = o.frame_table;
  robot.name = model->getName();
  robot.joints.resize(specs.size());
  std::map<std::string, LinkPlace> places;

  // Depth-first over bodies; a body absorbs its fixed-joint descendants, and
  // its revolute exits are visited in joint-table order.
  struct Exit {
    int table_index;
    urdf::JointConstSharedPtr joint;
    Eigen::Isometry3d origin;  // joint frame in the body frame
  };
  auto absorb = [&](int body, urdf::LinkConstSharedPtr link, const Eigen::Isometry3d& T, std::vector<Exit>& exits, auto& self) -> void {
    places[link->name] = {body, T};
    GenBody& b = robot.bodies[static_cast<std::size_t>(body)];
    if (link->inertial && link->inertial->mass > 0) {
      const auto& in = *link->inertial;
      const Eigen::Isometry3d Ti = T * toIsometry(in.origin);
      Eigen::Matrix3d I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      const Eigen::Matrix3d Ib = Ti.linear() * I * Ti.linear().transpose();
      const double m = in.mass, M = b.mass + m;
      const Eigen::Vector3d c = (b.mass * b.com + m * Ti.translation()) / M;
      auto shift = [](double mass, const Eigen::Vector3d& d) {
        return (mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose())).eval();
      };
      b.inertia = b.inertia + shift(b.mass, b.com - c) + Ib + shift(m, Ti.translation() - c);
      b.com = c;
      b.mass = M;
    }
    std::vector<urdf::JointConstSharedPtr> kids(link->child_joints.begin(), link->child_joints.end());
    std::sort(kids.begin(), kids.end(), [](const auto& a, const auto& c) { return a->name < c->name; });
    for (const auto& j : kids) {
      const Eigen::Isometry3d Tj = T * toIsometry(j->parent_to_joint_origin_transform);
      const auto child = model->getLink(j->child_link_name);
      if (j->type == urdf::Joint::FIXED) {
        self(body, child, Tj, exits, self);
      } else {
        auto it = joint_index.find(j->name);
        if (it == joint_index.end())
          throw CodegenError(file + ": <joint name=\"" + j->name + "\">: not listed in the joint table " + o.joint_table);
        exits.push_back({it->second, j, Tj});
      }
    }
  };
  auto visitBody = [&](int body, urdf::LinkConstSharedPtr link, auto& self) -> void {
    std::vector<Exit> exits;
    absorb(body, link, Eigen::Isometry3d::Identity(), exits, absorb);
    std::sort(exits.begin(), exits.end(), [](const Exit& a, const Exit& b) { return a.table_index < b.table_index; });
    for (const Exit& e : exits) {
      const urdf::Joint& j = *e.joint;
      GenBody nb;
      nb.name = j.child_link_name;
      nb.parent = body;
      nb.dof = e.table_index;
      nb.origin = e.origin;
      Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
      if (!(axis.norm() > 1e-9)) throw CodegenError(file + ": <joint name=\"" + j.name + "\">: <axis> is zero");
      nb.axis = axis.normalized();
      const int id = static_cast<int>(robot.bodies.size());
      robot.bodies.push_back(nb);
      const JointSpec& s = specs[static_cast<std::size_t>(e.table_index)];
      GenJoint& gj = robot.joints[static_cast<std::size_t>(e.table_index)];
      gj.name = j.name;
      gj.body = id;
      if (!j.limits || !(j.limits->lower <= j.limits->upper))
        throw CodegenError(file + ": <joint name=\"" + j.name + "\">: <limit> missing or lower > upper");
      gj.lower = j.limits->lower;
      gj.upper = j.limits->upper;
      gj.max_effort = j.limits->effort;
      gj.max_velocity = s.max_velocity;
      gj.home = std::clamp(s.home, gj.lower, gj.upper);
      self(id, model->getLink(j.child_link_name), self);
    }
  };
  GenBody root;
  root.name = base->name;
  robot.bodies.push_back(root);
  visitBody(0, base, visitBody);
  for (std::size_t i = 0; i < specs.size(); ++i)
    if (robot.joints[i].body < 0)
      throw CodegenError(o.joint_table + ": joint '" + specs[i].name + "' is not an actuated joint below '" + o.floating_base + "' in " + file);
  if (robot.bodies.size() > static_cast<std::size_t>(model::kMaxBodies))
    throw CodegenError(file + ": too many bodies for the runtime's capacity");

  // Frames.
  for (const FrameSpec& f : frame_specs) {
    auto it = places.find(f.link);
    if (it == places.end())
      throw CodegenError(file + ": <link name=\"" + f.link + "\">: frame '" + f.role + "' required by " + o.frame_table + " not found");
    robot.frames.push_back({f.role, f.link, it->second.body, it->second.in_body});
  }

  // Inputs named portably for the banner.
  robot.inputs.push_back({relativeName(file, o.package_root), sha256File(file)});
  robot.inputs.push_back({"codegen/robot/" + fs::path(o.joint_table).filename().string(), sha256File(o.joint_table)});
  robot.inputs.push_back({"codegen/robot/" + fs::path(o.frame_table).filename().string(), sha256File(o.frame_table)});
  readControllerTables(o, robot);

  // Capsules: one per link with a collision mesh, in link-name order.
  std::vector<std::string> link_names;
  for (const auto& [name, place] : places) link_names.push_back(name);  // std::map: sorted
  std::map<int, std::vector<Eigen::Vector3d>> body_vertices;  // collision-mesh vertices by body (body frame)
  for (const std::string& name : link_names) {
    const auto link = model->getLink(name);
    if (link->collision_array.empty()) continue;
    std::vector<Eigen::Vector3d> pts;
    std::string mesh_names;
    for (const auto& col : link->collision_array) {
      if (!col->geometry || col->geometry->type != urdf::Geometry::MESH)
        throw CodegenError(file + ": <link name=\"" + name + "\"><collision>: only mesh geometry is supported");
      const auto& mesh = static_cast<const urdf::Mesh&>(*col->geometry);
      std::string path = mesh.filename;
      const std::string pkg = "package://";
      if (path.rfind(pkg, 0) == 0) {
        path = (fs::path(o.package_root) / path.substr(pkg.size())).string();
      } else if (path.rfind("file://", 0) == 0) {
        path = path.substr(7);
      } else if (fs::path(path).is_relative()) {
        path = (fs::path(file).parent_path() / path).string();
      }
      if (!fs::exists(path))
        throw CodegenError(file + ": <link name=\"" + name + "\"><collision><mesh filename=\"" + mesh.filename + "\">: mesh file not found at " + path);
      std::vector<Eigen::Vector3d> v = readColladaVertices(path);
      const Eigen::Isometry3d T = places[name].in_body * toIsometry(col->origin);
      const Eigen::Vector3d scale(mesh.scale.x, mesh.scale.y, mesh.scale.z);
      for (const auto& p : v) pts.push_back(T * p.cwiseProduct(scale));
      const std::string rel = relativeName(path, o.package_root);
      robot.inputs.push_back({rel, sha256File(path)});
      mesh_names += (mesh_names.empty() ? "" : ",") + rel;
    }
    auto& bv = body_vertices[places[name].body];
    bv.insert(bv.end(), pts.begin(), pts.end());
    GenCapsule c = fitCapsule(pts);
    c.link = name;
    c.mesh = mesh_names;
    c.body = places[name].body;
    robot.capsules.push_back(c);
  }

  // Sole rectangles: the x-y extent, in each sole frame, of every collision-mesh
  // vertex of the sole's body (the foot's footprint, x forward, y left).
  {
    const GenFrame* sole_frames[2] = {nullptr, nullptr};
    for (const GenFrame& f : robot.frames) {
      if (f.role == "LeftSole") sole_frames[0] = &f;
      if (f.role == "RightSole") sole_frames[1] = &f;
    }
    if (sole_frames[0] && sole_frames[1]) {
      for (const GenFrame* f : sole_frames) {
        const auto it = body_vertices.find(f->body);
        if (it == body_vertices.end() || it->second.empty())
          throw CodegenError(file + ": <link name=\"" + f->link + "\">: frame '" + f->role +
                             "' is on a body without a collision mesh (its support rectangle comes from the mesh)");
        GenSole r{f->role, 1e300, -1e300, 1e300, -1e300, static_cast<int>(it->second.size())};
        const Eigen::Isometry3d inv = f->offset.inverse();
        for (const Eigen::Vector3d& v : it->second) {
          const Eigen::Vector3d p = inv * v;
          r.x_min = std::min(r.x_min, p.x());
          r.x_max = std::max(r.x_max, p.x());
          r.y_min = std::min(r.y_min, p.y());
          r.y_max = std::max(r.y_max, p.y());
        }
        robot.soles.push_back(r);
      }
    }
  }

  // Self-collision pairs: all capsule pairs minus same-body, adjacent (one is the
  // nearest capsule-carrying ancestor of the other), in contact at home, and
  // never within pair_distance over seeded random configurations (refined by a
  // local search from the closest sample, so near misses are not dropped).
  const int nc = static_cast<int>(robot.capsules.size());
  std::vector<int> capsule_of_body(robot.bodies.size(), -1);
  for (int i = 0; i < nc; ++i) capsule_of_body[static_cast<std::size_t>(robot.capsules[static_cast<std::size_t>(i)].body)] = i;
  auto nearestCapsuleAncestor = [&](int body) {
    for (int b = robot.bodies[static_cast<std::size_t>(body)].parent; b >= 0; b = robot.bodies[static_cast<std::size_t>(b)].parent)
      if (capsule_of_body[static_cast<std::size_t>(b)] >= 0) return b;
    return -1;
  };
  const int nq = static_cast<int>(robot.joints.size());
  auto pairDistance = [&](const std::vector<kinematics::Pose>& X, int a, int b) {
    const GenCapsule& A = robot.capsules[static_cast<std::size_t>(a)];
    const GenCapsule& B = robot.capsules[static_cast<std::size_t>(b)];
    const auto& XA = X[static_cast<std::size_t>(A.body)];
    const auto& XB = X[static_cast<std::size_t>(B.body)];
    auto world = [](const kinematics::Pose& P, const Eigen::Vector3d& x) -> Eigen::Vector3d { return P.R * x + P.p; };
    return segmentDistance(world(XA, A.p0), world(XA, A.p1), world(XB, B.p0), world(XB, B.p1)) - A.radius - B.radius;
  };
  const GenBodyTree tree = bodyTree(robot);
  Eigen::VectorXd home(nq);
  for (int i = 0; i < nq; ++i) home[i] = robot.joints[static_cast<std::size_t>(i)].home;
  std::vector<kinematics::Pose> X;
  forwardKinematics(tree, home, X);

  PairReport& rep = robot.pair_report;
  rep.samples = o.pair_samples;
  std::vector<std::pair<int, int>> candidates;
  for (int a = 0; a < nc; ++a) {
    for (int b = a + 1; b < nc; ++b) {
      ++rep.candidates;
      const int ba = robot.capsules[static_cast<std::size_t>(a)].body, bb = robot.capsules[static_cast<std::size_t>(b)].body;
      if (ba == bb) { ++rep.same_body; continue; }
      if (nearestCapsuleAncestor(ba) == bb || nearestCapsuleAncestor(bb) == ba) { ++rep.adjacent; continue; }
      if (pairDistance(X, a, b) <= 0) { ++rep.home_contact; continue; }
      candidates.push_back({a, b});
    }
  }
  Rng rng{o.seed};
  std::vector<double> best(candidates.size(), 1e300);
  std::vector<Eigen::VectorXd> best_q(candidates.size(), home);
  Eigen::VectorXd q(nq);
  for (int s = 0; s < o.pair_samples; ++s) {
    for (int i = 0; i < nq; ++i) {
      const GenJoint& j = robot.joints[static_cast<std::size_t>(i)];
      q[i] = j.lower + (j.upper - j.lower) * rng.uniform();
    }
    forwardKinematics(tree, q, X);
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      const double d = pairDistance(X, candidates[k].first, candidates[k].second);
      if (d < best[k]) { best[k] = d; best_q[k] = q; }
    }
  }
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (best[k] < o.pair_distance) {
      robot.pairs.push_back(candidates[k]);
      continue;
    }
    // Local search (seeded random descent) from the closest sample.
    Eigen::VectorXd x = best_q[k];
    double d = best[k], step = 0.3;
    for (int it = 0; it < 400 && d >= o.pair_distance; ++it) {
      Eigen::VectorXd y = x;
      for (int i = 0; i < nq; ++i) {
        const GenJoint& j = robot.joints[static_cast<std::size_t>(i)];
        y[i] = std::clamp(y[i] + step * (j.upper - j.lower) * (rng.uniform() - 0.5), j.lower, j.upper);
      }
      forwardKinematics(tree, y, X);
      const double dy = pairDistance(X, candidates[k].first, candidates[k].second);
      if (dy < d) { d = dy; x = y; } else if (it % 50 == 49) { step *= 0.5; }
    }
    if (d < o.pair_distance) robot.pairs.push_back(candidates[k]);
    else ++rep.never_close;
  }
  std::sort(robot.pairs.begin(), robot.pairs.end());
  rep.kept = static_cast<int>(robot.pairs.size());
  return robot;
}

}  // namespace prescient::codegen
