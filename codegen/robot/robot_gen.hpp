#pragma once
// In-memory robot built by the generator from a URDF (host side, dynamic sizes).
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "prescient/kinematics/kinematics.hpp"

namespace prescient::codegen {

struct JointSpec {           // one row of the joint table
  std::string name;
  double max_velocity;       // rad/s
  double home;               // rad
};

struct FrameSpec {           // one row of the frame table
  std::string role;
  std::string link;
};

struct GenBody {
  std::string name;          // link defining the body frame
  int parent = -1;
  int dof = -1;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};

struct GenJoint {
  std::string name;
  int body = -1;
  double lower = 0, upper = 0, max_velocity = 0, max_effort = 0, home = 0;
};

struct GenFrame {
  std::string role;
  std::string link;
  int body = -1;
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
};

struct GenChannel {         // one row of the channel table
  std::string name;
  std::string unit;
  std::string source;        // com.x, com.y, Root.z, LeftHand.x ... RightHand.z, or a joint name
  bool cartesian = false;
  int joint = -1;            // index in q of a postural channel's joint, else -1
};

struct GenSole {             // support rectangle of a sole, in its sole frame [m]
  std::string role;          // LeftSole / RightSole
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0;
  int vertices = 0;          // collision-mesh vertices of the sole's body it spans
};

struct GenCapsule {
  std::string link;
  std::string mesh;          // mesh name relative to the package root
  int body = -1;
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero(), p1 = Eigen::Vector3d::Zero();
  double radius = 0;
  int vertices = 0;          // how many vertices it encloses (all of the mesh's)
  double max_vertex_excess = 0;  // max(dist(v, segment) - radius) over vertices, <= 0
};

struct PairReport {
  int candidates = 0;        // all capsule pairs
  int same_body = 0;
  int adjacent = 0;
  int home_contact = 0;
  int never_close = 0;
  int kept = 0;
  int samples = 0;
};

struct GenRobot {
  std::string source;        // the URDF file (for messages)
  std::string frame_table;   // the frame table (for messages)
  std::string name;          // URDF robot name
  std::vector<GenBody> bodies;   // topological order, body 0 = floating base
  std::vector<GenJoint> joints;  // in the joint table's order
  std::vector<GenFrame> frames;
  std::vector<GenCapsule> capsules;
  std::vector<std::pair<int, int>> pairs;
  PairReport pair_report;
  // The controller's configuration (empty without a channel table).
  std::string channel_table, posture_table;
  std::vector<GenChannel> channels;
  std::vector<double> posture_weights;        // per joint (0 for joints of no role)
  std::vector<std::pair<std::string, double>> posture_roles;  // role, weight (report)
  std::vector<std::string> posture_role_joints;               // each role's joints, space-separated (report)
  std::vector<GenSole> soles;                 // LeftSole, RightSole (when both frames exist)
  std::vector<std::pair<std::string, std::string>> inputs;  // portable name, sha256
};

struct RobotGenOptions {
  std::string urdf;
  std::string package_root;
  std::string joint_table;
  std::string frame_table;
  std::string channel_table;     // reference channels (empty: no controller configuration)
  std::string posture_table;     // IK posture weights by role (empty: all 0)
  std::string floating_base = "root_link";
  double pair_distance = 0.05;   // pairs never closer than this are dropped [m]
  int pair_samples = 50000;      // random configurations for pair pruning
  unsigned long long seed = 20240613ull;
};

/// Parses, merges fixed joints, fits capsules and prunes pairs. Throws CodegenError.
GenRobot buildRobot(const RobotGenOptions& options);

/// The generated header's text (deterministic).
std::string emitRobotHeader(const GenRobot& robot, const std::string& ns, const std::string& banner);

/// A human-readable report (deterministic) of the generated robot.
std::string emitRobotReport(const GenRobot& robot);

// --- geometry shared with tests -------------------------------------------------
/// Vertices of a COLLADA mesh in the file's root coordinates (node transforms
/// and <unit> applied). Throws CodegenError naming the file and element.
std::vector<Eigen::Vector3d> readColladaVertices(const std::string& path);

/// Smallest capsule found (over PCA axes) that encloses every point.
GenCapsule fitCapsule(const std::vector<Eigen::Vector3d>& points);

/// Closed-form distance between segments [p0,p1] and [q0,q1]; closest points out.
double segmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                       const Eigen::Vector3d& q1, Eigen::Vector3d* cp = nullptr, Eigen::Vector3d* cq = nullptr);

/// The parsed robot's body tree in the form the runtime's forward pass reads
/// (kinematics::bodyPoses, the project's one FK), filled once at run time.
struct GenBodyTree {
  std::vector<int> parent, dof;
  std::vector<Eigen::Matrix3d> origin_R;
  std::vector<Eigen::Vector3d> origin_p, axis;
};
GenBodyTree bodyTree(const GenRobot& robot);

/// Poses of all bodies (world, base at the origin) for joint positions q:
/// kinematics::bodyPoses over the tree.
void forwardKinematics(const GenBodyTree& tree, const Eigen::VectorXd& q, std::vector<kinematics::Pose>& poses);

}  // namespace prescient::codegen
