#pragma once
// Plain-data views of a generated robot (generated/<robot>/robot.hpp).
//
// The code generator (prescient-codegen robot) merges fixed joints into their
// parent bodies, so a body is the floating base (body 0) or the child of one
// actuated revolute joint. All tables are `inline constexpr` arrays of these
// structs: read-only data, no static constructors.
//
// Conventions (all SI: m, rad, kg):
//  - Rotations are row-major 3x3 arrays, `r[3*i + j]` = R(i, j).
//  - A body's frame is the URDF frame of its (first) link. Its joint rotates
//    about `axis` (unit, in the body frame) and the body frame at q = 0 is
//    `origin` relative to the parent body frame:
//        X_parent_body(q) = origin * Rot(axis, q).
//  - Inertia is about the body's CoM, expressed in the body frame, as
//    {xx, xy, xz, yy, yz, zz}.
//  - Velocity vectors of the whole body are [v_base (3, world), w_base (3, world),
//    qdot (kDofs)]: the base's linear velocity at its origin and its angular
//    velocity, both in world coordinates.
#include <cstdint>

namespace prescient::model {

/// Capacities of the runtime; the generator refuses robots that exceed them.
inline constexpr int kMaxDofs = 64;
inline constexpr int kMaxBodies = kMaxDofs + 1;

struct Transform {
  double rotation[9];     // row-major
  double translation[3];
};

struct Body {
  const char* name;        // URDF link that defines the body frame
  std::int16_t parent;     // parent body index, -1 for the floating base
  std::int16_t dof;        // index of the body's joint in q, -1 for the base
  Transform origin;        // body frame at q = 0 in the parent body frame
  double axis[3];          // joint axis in the body frame (unit)
  double mass;             // merged mass of the body and its fixed children
  double com[3];           // CoM in the body frame
  double inertia[6];       // about the CoM, body frame: xx xy xz yy yz zz
};

struct Joint {
  const char* name;        // URDF joint name
  std::int16_t body;       // body this joint moves
  double lower;            // position limits [rad]
  double upper;
  double max_velocity;     // [rad/s], from the generator's documented table
  double max_effort;       // [N m], from the URDF
  double home;             // home posture [rad]
};

/// A named frame the controller needs (hands, soles, head, chest, root).
struct Frame {
  const char* name;        // URDF link name of the frame
  std::int16_t body;
  Transform offset;        // frame in its body's frame
};

/// A capsule enclosing every vertex of a link's collision mesh, in the body frame:
/// the set of points within `radius` of the segment [p0, p1].
struct Capsule {
  const char* link;        // URDF link whose mesh it encloses
  std::int16_t body;
  double p0[3];
  double p1[3];
  double radius;
};

/// A reference channel (the packets', the ProMPs' and the IK's channel space).
/// The first nine are Cartesian in the runtime's fixed layout (CoM x, y, waist
/// z, left hand xyz, right hand xyz; controller/reference_channels.hpp); the
/// others postural, each driving one joint.
enum class ChannelKind : std::uint8_t { kCartesian, kPostural };
struct Channel {
  const char* name;
  const char* unit;
  ChannelKind kind;
  std::int16_t joint;      // index in q of a postural channel's joint, -1 for Cartesian ones
};

/// Support rectangle of a sole in its sole frame [m] (x forward, y left).
struct SoleRectangle {
  double x_min, x_max, y_min, y_max;
};

/// A pair of capsules checked for self-collision (indices into the capsule table).
struct CollisionPair {
  std::int16_t a;
  std::int16_t b;
};

}  // namespace prescient::model
