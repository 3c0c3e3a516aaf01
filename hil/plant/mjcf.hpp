#pragma once
// URDF -> MJCF: the physics model of the robot, built by MuJoCo's own URDF
// import from the same URDF the generator reads (not from generated/), so it
// is an independent model of the robot. Host tool only (throws
// codegen::CodegenError with one line naming the file and what is wrong).
//
// Steps (every parameter is set, and documented, in mjcf.cpp):
//  1. The URDF is read and edited as XML: the massless parents of the base link
//     (base_link -> root_link, a fixed joint) are removed so that the base link
//     is the tree's root; every <visual>/<collision> element is removed (MuJoCo
//     reads STL/OBJ, not the COLLADA meshes; the plant's only collision
//     geometry is one box per sole, see mjcf.cpp); invalid inertias are
//     replaced by a documented rule (InertiaFix); a <mujoco><compiler/> element
//     is added (fusestatic off: the frames (soles, hands) stay bodies).
//  2. MuJoCo compiles it (mj_loadXML) and writes the compiled model as MJCF
//     (mj_saveLastXML).
//  3. That MJCF is edited: a free joint on the base link, a floor plane, the
//     sole boxes, joint damping and armature, one position actuator per joint
//     (in the caller's joint order) with torque limits = the URDF effort limits,
//     and the physics options (1 ms step). MuJoCo compiles the result once more
//     to check it.
#include <string>
#include <vector>

namespace prescient::hil::plant {

/// One joint's drive as written into the MJCF.
struct JointDrive {
  std::string name;
  double lower = 0, upper = 0;   // [rad], from the URDF
  double effort = 0;             // torque limit [N m], from the URDF
  double kp = 0;                 // position gain [N m / rad]
  double armature = 0;           // reflected rotor inertia [kg m^2]
  double damping = 0;            // joint damping [N m s / rad]
  double inertia_home = 0;       // joint-space inertia M_ii at the home posture [kg m^2] (damping rule)
};

/// A link whose URDF inertia tensor was replaced.
struct InertiaFix {
  std::string link;
  double mass = 0;
  double urdf[6] = {0, 0, 0, 0, 0, 0};  // ixx iyy izz ixy ixz iyz as in the URDF
  double replaced = 0;                  // the new principal moment (isotropic) [kg m^2]
  std::string reason;
};

struct MjcfOptions {
  std::string urdf;                      // path of the URDF
  std::string base_link = "root_link";   // the floating base (the IK's base body)
  std::vector<std::string> joints;       // actuator order (e.g. the generated joint table)
  std::vector<double> home;              // posture for the damping rule, in `joints` order (empty: zeros)
  std::string left_sole = "l_sole", right_sole = "r_sole";
  // Each sole's box (left, right), in its sole frame (x forward, y left, z up)
  // {x_min, x_max, y_min, y_max} [m]: the support rectangle the IK assumes
  // (ik::Settings::sole, the generated robot's, from its foot meshes).
  double sole[2][4] = {{-0.043, 0.113, -0.030, 0.031}, {-0.043, 0.113, -0.031, 0.030}};
};

struct Mjcf {
  std::string xml;                  // the final MJCF
  std::vector<InertiaFix> fixes;
  std::vector<JointDrive> drives;   // in `joints` order
  double urdf_mass = 0;             // sum of the URDF link masses [kg]
  std::string report() const;       // Markdown: every parameter and every replaced inertia
};

/// Builds the MJCF. Throws codegen::CodegenError (one line) on a missing or
/// malformed URDF, a URDF MuJoCo refuses, or a joint of `joints` it lacks.
Mjcf buildMjcf(const MjcfOptions& options);

/// The inertia replacement rule: a uniform solid sphere of the link's mass and
/// the density of water (1000 kg/m^3), about the URDF's CoM:
/// r = (3 m / (4 pi rho))^(1/3), I = 2/5 m r^2 on all three axes.
double sphereInertia(double mass);

/// Whether a URDF inertia tensor (ixx iyy izz ixy ixz iyz) is physically valid:
/// finite, positive definite with every principal moment >= 1e-8 kg m^2, and
/// the principal moments satisfy the triangle inequality. `why` says what fails.
bool inertiaValid(const double (&I)[6], std::string* why);

}  // namespace prescient::hil::plant
