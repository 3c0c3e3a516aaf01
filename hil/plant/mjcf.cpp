#include "plant/mjcf.hpp"

#include <mujoco/mujoco.h>
#include <tinyxml.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <sstream>

#include "common/output.hpp"

namespace prescient::hil::plant {
namespace {

using codegen::CodegenError;
using codegen::formatDouble;

// ---- Physics parameters (each one documented where it is set) ----------------

// Physics step [s]: 1 ms, 10 steps per 100 Hz controller tick.
constexpr double kTimestep = 0.001;
// Lower bounds MuJoCo applies to bodies without mass (the URDF's joint-only
// links, e.g. torso_1, neck_1): 1 mg and 1e-10 kg m^2. ~30 such bodies add
// ~3e-5 kg, 1e-4 % of the robot: the mass check (0.1 %) is not affected.
constexpr const char* kBoundMass = "1e-06";
constexpr const char* kBoundInertia = "1e-10";
// Position gain rule: kp = effort / kSaturationError, i.e. the drive reaches
// its URDF torque limit at 0.05 rad (2.9 deg) of position error: a stiff,
// highly geared position servo like iCub's (these are not the iCub
// firmware's gains, which are not available here; the rule is ours).
constexpr double kSaturationError = 0.05;
// Armature (reflected rotor inertia through the gearbox) [kg m^2]: an
// order-of-magnitude estimate (a small brushless rotor, ~1e-6 kg m^2, through a
// ~100:1 harmonic drive), not a measured iCub value. 0.001 on the wrists
// (tiny motors: URDF effort < 1 N m), 0.01 elsewhere.
constexpr double kArmatureLarge = 0.01, kArmatureWrist = 0.001;
// Joint damping rule: critical damping (zeta = 1) of each joint alone at the
// home posture: d = 2 zeta sqrt(kp (M_ii + armature)), M_ii the joint-space
// inertia of the joint's subtree about its axis at home (MuJoCo's mass matrix).
constexpr double kZeta = 1.0;
// Sole contact: Coulomb friction 1.0 (rubber on a floor), torsional 0.005 m,
// rolling 1e-4 m (MuJoCo's defaults for the last two); contact time constant
// 4 ms (2 physics steps x 2, MuJoCo's minimum for stability), damping ratio 1.
constexpr const char* kSoleFriction = "1 0.005 0.0001";
constexpr const char* kSoleSolref = "0.004 1";
constexpr double kSoleThickness = 0.01;  // the box's height [m]; its bottom face is the sole plane

std::string fmt(double v) { return formatDouble(v); }

TiXmlElement* childNamed(TiXmlElement* parent, const char* tag, const std::string& name) {
  for (TiXmlElement* e = parent->FirstChildElement(tag); e; e = e->NextSiblingElement(tag)) {
    const char* n = e->Attribute("name");
    if (n && name == n) return e;
  }
  return nullptr;
}

// Depth-first search of an MJCF body tree for an element with tag and name.
TiXmlElement* findDeep(TiXmlElement* root, const char* tag, const std::string& name) {
  for (TiXmlElement* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const char* n = e->Attribute("name");
    if (std::strcmp(e->Value(), tag) == 0 && n && name == n) return e;
    if (TiXmlElement* f = findDeep(e, tag, name)) return f;
  }
  return nullptr;
}

void collect(TiXmlElement* root, const char* tag, std::vector<TiXmlElement*>& out) {
  for (TiXmlElement* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
    if (std::strcmp(e->Value(), tag) == 0) out.push_back(e);
    collect(e, tag, out);
  }
}

std::string print(const TiXmlDocument& doc) {
  TiXmlPrinter p;
  p.SetIndent("  ");
  doc.Accept(&p);
  return p.Str();
}

double attrDouble(const TiXmlElement* e, const char* name, const std::string& where) {
  const char* v = e ? e->Attribute(name) : nullptr;
  if (!v) throw CodegenError(where + ": missing attribute '" + name + "'");
  char* end = nullptr;
  const double x = std::strtod(v, &end);
  if (end == v || *end != 0 || !std::isfinite(x)) throw CodegenError(where + ": attribute " + name + "='" + v + "' is not a number");
  return x;
}

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
struct VfsDeleter {
  void operator()(mjVFS* v) const {
    mj_deleteVFS(v);
    delete v;
  }
};

}  // namespace

double sphereInertia(double mass) {
  constexpr double kRho = 1000.0;  // water [kg/m^3]
  const double r = std::cbrt(3.0 * mass / (4.0 * M_PI * kRho));
  return 0.4 * mass * r * r;
}

bool inertiaValid(const double (&I)[6], std::string* why) {
  for (double x : I)
    if (!std::isfinite(x)) {
      if (why) *why = "not finite";
      return false;
    }
  Eigen::Matrix3d M;
  M << I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2];
  const Eigen::Vector3d l = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(M).eigenvalues();
  if (l.minCoeff() < 1e-8) {
    if (why) *why = "principal moment " + fmt(l.minCoeff()) + " < 1e-8 kg m^2 (zero or not positive definite)";
    return false;
  }
  // Triangle inequality of the principal moments (with 1e-9 relative slack).
  for (int k = 0; k < 3; ++k)
    if (l[k] > (l[(k + 1) % 3] + l[(k + 2) % 3]) * (1 + 1e-9)) {
      if (why) *why = "principal moments " + fmt(l[0]) + ", " + fmt(l[1]) + ", " + fmt(l[2]) + " violate the triangle inequality";
      return false;
    }
  return true;
}

namespace {

std::unique_ptr<mjModel, MjModelDeleter> compile(const std::string& xml, const char* vfs_name, const std::string& what) {
  std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), vfs_name, static_cast<int>(xml.size())) != 0)
    throw CodegenError(what + ": MuJoCo's virtual file system refused the model");
  const int f = mj_findFileVFS(vfs.get(), vfs_name);
  std::memcpy(vfs->filedata[f], xml.data(), xml.size());
  char err[1000] = "";
  mjModel* m = mj_loadXML(vfs_name, vfs.get(), err, sizeof err);
  if (!m) {
    std::string e(err);
    for (char& c : e)
      if (c == '\n') c = ' ';
    throw CodegenError(what + ": MuJoCo cannot compile it: " + e);
  }
  return std::unique_ptr<mjModel, MjModelDeleter>(m);
}

std::string saveCompiled(const mjModel* m, const std::string& what) {
  char path[] = "/tmp/prescient-mjcf-XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) throw CodegenError(what + ": cannot create a temporary file");
  close(fd);
  char err[1000] = "";
  const int ok = mj_saveLastXML(path, m, err, sizeof err);
  std::string text;
  if (ok) text = codegen::readFile(path);
  std::remove(path);
  if (!ok) throw CodegenError(what + ": MuJoCo cannot save the compiled model: " + err);
  return text;
}

}  // namespace

Mjcf buildMjcf(const MjcfOptions& o) {
  Mjcf out;
  const std::string& U = o.urdf;
  const std::string text = codegen::readFile(U);  // throws "<path>: cannot read"
  TiXmlDocument urdf;
  urdf.Parse(text.c_str());
  if (urdf.Error())
    throw CodegenError(U + ":" + std::to_string(urdf.ErrorRow()) + ": malformed XML: " + urdf.ErrorDesc());
  TiXmlElement* robot = urdf.FirstChildElement("robot");
  if (!robot) throw CodegenError(U + ": no <robot> element (not a URDF)");

  // 1a. Make the base link the root: remove its (fixed) parent joints and
  // their massless parent links.
  for (;;) {
    TiXmlElement* pj = nullptr;
    for (TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
      const TiXmlElement* c = j->FirstChildElement("child");
      if (c && c->Attribute("link") && o.base_link == c->Attribute("link")) pj = j;
    }
    if (!pj) break;
    const char* type = pj->Attribute("type");
    const TiXmlElement* pe = pj->FirstChildElement("parent");
    const std::string parent = pe && pe->Attribute("link") ? pe->Attribute("link") : "";
    if (!type || std::string(type) != "fixed") throw CodegenError(U + ": the base link '" + o.base_link + "' has a moving parent joint");
    TiXmlElement* pl = childNamed(robot, "link", parent);
    if (!pl) throw CodegenError(U + ": joint '" + std::string(pj->Attribute("name") ? pj->Attribute("name") : "") + "' names a missing parent link");
    const TiXmlElement* in = pl->FirstChildElement("inertial");
    if (in && in->FirstChildElement("mass") && attrDouble(in->FirstChildElement("mass"), "value", U + ": link " + parent) > 0)
      throw CodegenError(U + ": the base link's parent '" + parent + "' has mass (cannot re-root)");
    int children = 0;
    for (TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
      const TiXmlElement* p = j->FirstChildElement("parent");
      if (p && p->Attribute("link") && parent == p->Attribute("link")) ++children;
    }
    if (children != 1) throw CodegenError(U + ": the base link's parent '" + parent + "' has other children (cannot re-root)");
    robot->RemoveChild(pj);
    robot->RemoveChild(pl);
  }
  if (!childNamed(robot, "link", o.base_link)) throw CodegenError(U + ": no link '" + o.base_link + "'");

  // 1b. Geometry out, inertias checked.
  for (TiXmlElement* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    const std::string name = l->Attribute("name") ? l->Attribute("name") : "";
    for (const char* tag : {"visual", "collision"})
      while (TiXmlElement* g = l->FirstChildElement(tag)) l->RemoveChild(g);
    TiXmlElement* in = l->FirstChildElement("inertial");
    if (!in) continue;
    const std::string where = U + ": link '" + name + "'";
    const double mass = attrDouble(in->FirstChildElement("mass"), "value", where + " <mass>");
    if (mass < 0) throw CodegenError(where + ": negative mass");
    out.urdf_mass += mass;
    if (mass == 0) {
      // A frame or joint-only link: massless in the URDF, so in the plant
      // (MuJoCo bounds it to 1 mg; any inertia it lists is dropped with the mass).
      l->RemoveChild(in);
      continue;
    }
    TiXmlElement* ie = in->FirstChildElement("inertia");
    if (!ie) throw CodegenError(where + ": <inertial> without <inertia>");
    double I[6];
    const char* keys[6] = {"ixx", "iyy", "izz", "ixy", "ixz", "iyz"};
    for (int k = 0; k < 6; ++k) I[k] = attrDouble(ie, keys[k], where + " <inertia>");
    std::string why;
    if (!inertiaValid(I, &why)) {
      InertiaFix fx;
      fx.link = name;
      fx.mass = mass;
      for (int k = 0; k < 6; ++k) fx.urdf[k] = I[k];
      fx.replaced = sphereInertia(mass);
      fx.reason = why;
      for (int k = 0; k < 6; ++k) ie->SetAttribute(keys[k], k < 3 ? fmt(fx.replaced) : std::string("0"));
      out.fixes.push_back(fx);
    }
  }
  {
    auto* mj = new TiXmlElement("mujoco");
    auto* c = new TiXmlElement("compiler");
    c->SetAttribute("angle", "radian");
    c->SetAttribute("discardvisual", "true");
    c->SetAttribute("fusestatic", "false");  // keep the frames (soles, hand frames) as bodies
    c->SetAttribute("balanceinertia", "false");  // invalid inertias were replaced above, not balanced
    c->SetAttribute("boundmass", kBoundMass);
    c->SetAttribute("boundinertia", kBoundInertia);
    mj->LinkEndChild(c);
    robot->LinkEndChild(mj);
  }

  // 2. MuJoCo's URDF import, then its MJCF.
  auto m1 = compile(print(urdf), "model.urdf", U);
  TiXmlDocument mjcf;
  const std::string saved = saveCompiled(m1.get(), U);
  mjcf.Parse(saved.c_str());
  if (mjcf.Error()) throw CodegenError(U + ": MuJoCo's MJCF does not parse: " + mjcf.ErrorDesc());
  TiXmlElement* root = mjcf.FirstChildElement("mujoco");
  TiXmlElement* world = root ? root->FirstChildElement("worldbody") : nullptr;
  if (!world) throw CodegenError(U + ": MuJoCo's MJCF has no <worldbody>");

  // 3. Edits.
  {
    // The compiled model's compiler settings: radians (MuJoCo writes them so),
    // the same mass bounds, and no inertia from the (contact-only) geoms.
    TiXmlElement* c = root->FirstChildElement("compiler");
    if (!c) c = static_cast<TiXmlElement*>(root->InsertBeforeChild(root->FirstChild(), TiXmlElement("compiler")));
    c->SetAttribute("angle", "radian");
    c->SetAttribute("boundmass", kBoundMass);
    c->SetAttribute("boundinertia", kBoundInertia);
    c->SetAttribute("inertiafromgeom", "false");
    c->SetAttribute("balanceinertia", "false");
    c->SetAttribute("fusestatic", "false");
  }
  {
    TiXmlElement* opt = root->FirstChildElement("option");
    if (!opt) opt = static_cast<TiXmlElement*>(root->InsertAfterChild(root->FirstChildElement("compiler"), TiXmlElement("option")));
    opt->SetAttribute("timestep", fmt(kTimestep));
    opt->SetAttribute("gravity", "0 0 -9.81");
    // Semi-implicit Euler: joint damping (and armature) integrated implicitly.
    opt->SetAttribute("integrator", "Euler");
    opt->SetAttribute("cone", "pyramidal");
    // Constraint and contact capacity: 2 soles x 4 box corners + 32 joint
    // limits need far fewer than these.
    TiXmlElement* size = root->FirstChildElement("size");
    if (!size) size = static_cast<TiXmlElement*>(root->InsertAfterChild(opt, TiXmlElement("size")));
    size->SetAttribute("njmax", "500");
    size->SetAttribute("nconmax", "100");
  }
  // MuJoCo's MJCF writer rounds to 6 significant digits (e.g. a quaternion
  // component 0.707108): the FK would then differ from the URDF by ~1e-6 m.
  // Every number of the tree (body frames, inertials, joint frames, axes,
  // limits) is written again from the model compiled from the URDF, as the
  // shortest decimal that reads back as the same double.
  {
    auto vec = [](const mjtNum* v, int n) {
      std::string s;
      for (int k = 0; k < n; ++k) s += (k ? " " : "") + fmt(v[k]);
      return s;
    };
    std::vector<TiXmlElement*> bodies, joints;
    collect(world, "body", bodies);
    collect(world, "joint", joints);
    for (TiXmlElement* b : bodies) {
      const int id = mj_name2id(m1.get(), mjOBJ_BODY, b->Attribute("name") ? b->Attribute("name") : "");
      if (id < 0) throw CodegenError(U + ": MuJoCo's MJCF has a body the compiled URDF lacks");
      b->SetAttribute("pos", vec(m1->body_pos + 3 * id, 3));
      b->SetAttribute("quat", vec(m1->body_quat + 4 * id, 4));
      if (TiXmlElement* in = b->FirstChildElement("inertial")) {
        in->SetAttribute("pos", vec(m1->body_ipos + 3 * id, 3));
        in->SetAttribute("quat", vec(m1->body_iquat + 4 * id, 4));
        in->SetAttribute("mass", fmt(m1->body_mass[id]));
        in->SetAttribute("diaginertia", vec(m1->body_inertia + 3 * id, 3));
      }
    }
    for (TiXmlElement* j : joints) {
      const int id = mj_name2id(m1.get(), mjOBJ_JOINT, j->Attribute("name") ? j->Attribute("name") : "");
      if (id < 0) throw CodegenError(U + ": MuJoCo's MJCF has a joint the compiled URDF lacks");
      j->SetAttribute("pos", vec(m1->jnt_pos + 3 * id, 3));
      j->SetAttribute("axis", vec(m1->jnt_axis + 3 * id, 3));
      j->SetAttribute("range", vec(m1->jnt_range + 2 * id, 2));
    }
  }
  TiXmlElement* base = childNamed(world, "body", o.base_link);
  if (!base) throw CodegenError(U + ": MuJoCo's MJCF has no top-level body '" + o.base_link + "'");
  {
    // The free joint of the floating base (the IK's base: root_link).
    TiXmlElement fj("freejoint");
    fj.SetAttribute("name", o.base_link + "_free");
    if (base->FirstChild()) base->InsertBeforeChild(base->FirstChild(), fj);
    else base->InsertEndChild(fj);
    // The floor: a plane through the world origin; the plant moves it under
    // the soles of the initial posture (geom_pos) at reset.
    TiXmlElement floor("geom");
    floor.SetAttribute("name", "floor");
    floor.SetAttribute("type", "plane");
    floor.SetAttribute("size", "5 5 0.1");
    floor.SetAttribute("contype", "0");
    floor.SetAttribute("conaffinity", "1");
    floor.SetAttribute("friction", kSoleFriction);
    world->InsertBeforeChild(world->FirstChild(), floor);
  }
  // Sole boxes: the soles are the only collision geometry (contype 1,
  // conaffinity 0: they touch the floor, not each other). Boxes rather than
  // converted meshes: the iCub sole is a flat plate; the collision meshes are
  // simplified hulls whose bottom is not a plane (mesh-plane contact would
  // rest on a few hull vertices that jump as the foot tilts), and the box is
  // exactly the support rectangle the IK's CoM constraint assumes, so the
  // CoP margin is measured against the same polygon.
  for (int f = 0; f < 2; ++f) {
    const std::string& sole = f == 0 ? o.left_sole : o.right_sole;
    const double(&r)[4] = o.sole[f];
    TiXmlElement* b = findDeep(world, "body", sole);
    if (!b) throw CodegenError(U + ": no link '" + sole + "' (the sole frame)");
    TiXmlElement g("geom");
    g.SetAttribute("name", sole + "_box");
    g.SetAttribute("type", "box");
    const double hx = 0.5 * (r[1] - r[0]), hy = 0.5 * (r[3] - r[2]);
    g.SetAttribute("size", fmt(hx) + " " + fmt(hy) + " " + fmt(0.5 * kSoleThickness));
    g.SetAttribute("pos", fmt(0.5 * (r[1] + r[0])) + " " + fmt(0.5 * (r[3] + r[2])) + " " +
                              fmt(0.5 * kSoleThickness));
    g.SetAttribute("contype", "1");
    g.SetAttribute("conaffinity", "0");
    g.SetAttribute("condim", "3");
    g.SetAttribute("friction", kSoleFriction);
    g.SetAttribute("solref", kSoleSolref);
    g.SetAttribute("mass", "0");  // contact geometry only: the URDF inertial stays the link's mass
    b->InsertEndChild(g);
  }
  // Joints: every hinge of the MJCF must be one of `joints` and vice versa.
  std::vector<TiXmlElement*> hinges;
  collect(world, "joint", hinges);
  std::map<std::string, TiXmlElement*> by_name;
  for (TiXmlElement* j : hinges) {
    const char* n = j->Attribute("name");
    if (n) by_name[n] = j;
  }
  if (hinges.size() != o.joints.size())
    throw CodegenError(U + ": MuJoCo's model has " + std::to_string(hinges.size()) + " joints, the joint table " +
                       std::to_string(o.joints.size()));
  std::map<std::string, double> effort;
  for (TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const TiXmlElement* lim = j->FirstChildElement("limit");
    if (lim && j->Attribute("name")) effort[j->Attribute("name")] = attrDouble(lim, "effort", U + ": joint " + j->Attribute("name") + " <limit>");
  }
  for (std::size_t i = 0; i < o.joints.size(); ++i) {
    const std::string& n = o.joints[i];
    auto it = by_name.find(n);
    if (it == by_name.end()) throw CodegenError(U + ": no joint '" + n + "' in MuJoCo's model");
    TiXmlElement* j = it->second;
    JointDrive d;
    d.name = n;
    const char* range = j->Attribute("range");
    if (!range || std::sscanf(range, "%lf %lf", &d.lower, &d.upper) != 2) throw CodegenError(U + ": joint '" + n + "' has no limits");
    if (!effort.count(n) || !(effort[n] > 0)) throw CodegenError(U + ": joint '" + n + "' has no positive effort limit");
    d.effort = effort[n];
    d.kp = d.effort / kSaturationError;
    d.armature = d.effort < 1.0 ? kArmatureWrist : kArmatureLarge;
    j->SetAttribute("limited", "true");
    j->SetAttribute("armature", fmt(d.armature));
    out.drives.push_back(d);
  }
  TiXmlElement* act = static_cast<TiXmlElement*>(root->InsertEndChild(TiXmlElement("actuator")));
  for (const JointDrive& d : out.drives) {
    TiXmlElement p("position");
    p.SetAttribute("name", d.name);
    p.SetAttribute("joint", d.name);
    p.SetAttribute("kp", fmt(d.kp));
    p.SetAttribute("ctrllimited", "true");
    p.SetAttribute("ctrlrange", fmt(d.lower) + " " + fmt(d.upper));
    p.SetAttribute("forcelimited", "true");
    p.SetAttribute("forcerange", fmt(-d.effort) + " " + fmt(d.effort));
    act->InsertEndChild(p);
  }

  // Damping rule: M_ii at home from the undamped model.
  {
    auto m2 = compile(print(mjcf), "model.xml", U + " (edited MJCF)");
    std::unique_ptr<mjData, MjDataDeleter> d(mj_makeData(m2.get()));
    for (std::size_t i = 0; i < out.drives.size(); ++i) {
      const int jid = mj_name2id(m2.get(), mjOBJ_JOINT, out.drives[i].name.c_str());
      d->qpos[m2->jnt_qposadr[jid]] = i < o.home.size() ? o.home[i] : 0.0;
    }
    mj_forward(m2.get(), d.get());
    std::vector<mjtNum> M(static_cast<std::size_t>(m2->nv) * m2->nv);
    mj_fullM(m2.get(), M.data(), d->qM);
    for (JointDrive& dr : out.drives) {
      const int jid = mj_name2id(m2.get(), mjOBJ_JOINT, dr.name.c_str());
      const int v = m2->jnt_dofadr[jid];
      dr.inertia_home = M[static_cast<std::size_t>(v) * m2->nv + v] - dr.armature;  // mj_fullM includes the armature
      dr.damping = 2.0 * kZeta * std::sqrt(dr.kp * (dr.inertia_home + dr.armature));
      by_name[dr.name]->SetAttribute("damping", fmt(dr.damping));
    }
  }
  TiXmlComment note(" Built by prescient-hil (hil/plant/mjcf.cpp) from the URDF via MuJoCo's URDF import; see plant_model.md. ");
  root->InsertBeforeChild(root->FirstChild(), note);
  out.xml = print(mjcf);
  (void)compile(out.xml, "model.xml", U + " (final MJCF)");
  return out;
}

std::string Mjcf::report() const {
  std::ostringstream o;
  char line[512];
  o << "# Physics plant (MuJoCo " << mj_versionString() << ") built from the URDF\n\n";
  std::snprintf(line, sizeof line, "- physics step %.3f s, 10 steps per 10 ms controller tick; semi-implicit Euler; pyramidal friction cone\n", kTimestep);
  o << line;
  o << "- floating base: free joint on the base link; floor: the plane z = 0, the robot placed on it at reset\n";
  o << "- collision geometry: one box per sole (the IK's support rectangle, 1 cm thick, bottom face = sole plane), friction "
    << kSoleFriction << ", solref " << kSoleSolref << "; nothing else collides\n";
  std::snprintf(line, sizeof line,
                "- position actuators: kp = effort / %.2f rad; torque limit = URDF effort; armature %.3g (wrists %.3g) kg m^2; "
                "damping = 2 * %.1f * sqrt(kp (M_ii(home) + armature))\n",
                kSaturationError, kArmatureLarge, kArmatureWrist, kZeta);
  o << line;
  std::snprintf(line, sizeof line, "- massless URDF links bounded to %s kg / %s kg m^2 (MuJoCo's boundmass/boundinertia); URDF mass %.5f kg\n\n",
                kBoundMass, kBoundInertia, urdf_mass);
  o << line;
  o << "## Replaced inertias (rule: solid sphere of the link's mass at water density, I = 2/5 m r^2, r = (3m/(4 pi 1000))^(1/3))\n\n"
    << "| link | mass [kg] | URDF ixx iyy izz ixy ixz iyz [kg m^2] | replaced by [kg m^2] | why |\n|---|---|---|---|---|\n";
  for (const InertiaFix& f : fixes) {
    std::snprintf(line, sizeof line, "| %s | %.4g | %.4g %.4g %.4g %.3g %.3g %.3g | %.4g | %s |\n", f.link.c_str(), f.mass, f.urdf[0], f.urdf[1],
                  f.urdf[2], f.urdf[3], f.urdf[4], f.urdf[5], f.replaced, f.reason.c_str());
    o << line;
  }
  o << "\n## Joint drives\n\n| joint | lower [rad] | upper [rad] | effort [N m] | kp [N m/rad] | armature [kg m^2] | M_ii(home) [kg m^2] | damping [N m s/rad] |\n"
       "|---|---|---|---|---|---|---|---|\n";
  for (const JointDrive& d : drives) {
    std::snprintf(line, sizeof line, "| %s | %.6g | %.6g | %.3g | %.4g | %.3g | %.4g | %.4g |\n", d.name.c_str(), d.lower, d.upper, d.effort, d.kp,
                  d.armature, d.inertia_home, d.damping);
    o << line;
  }
  return o.str();
}

}  // namespace prescient::hil::plant
