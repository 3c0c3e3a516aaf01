#pragma once
// Self-collision avoidance rows for the whole-body IK, from FCL capsule distances.
//
// One fcl::Capsuled per link capsule of the generated tables, built once in
// init(). Each tick, update() places the capsules with the current body poses,
// skips pairs whose bounding spheres are farther apart than the influence
// distance d_i, queries FCL for the distance and witness points of the rest,
// and for every pair closer than d_i writes one velocity-damper row
//     n^T (J_pB - J_pA) qdot >= min(0, -xi (d - d_s) / (d_i - d_s))
// (n: unit vector from A's witness point to B's; witness points fixed on
// their links for the Jacobians).
//
// Why fcl::detail::capsuleCapsuleDistance and not fcl::distance: for two
// capsules fcl::distance dispatches to exactly this closed-form routine
// (gjk_solver_libccd-inl.h), but its header <fcl/narrowphase/distance.h> also
// instantiates EPA code with `throw` and does not compile under the runtime's
// -fno-exceptions. The test compares both on the same poses. No FCL call here
// allocates (counting-allocator test).
#include <Eigen/Core>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/narrowphase/detail/primitive_shape_algorithm/capsule_capsule.h>
#include <new>  // placement new of the FCL capsules into member storage, in init() only (no heap)

#include "prescient/kinematics/kinematics.hpp"

namespace prescient::collision {

struct Settings {
  double influence_distance = 0.05;  // d_i [m]: pairs closer than this get a row
  // Skip pairs with both capsules on the support chains (root -> each sole)
  // while both feet are held: the legs then form a closed chain whose capsules
  // (over-approximations) nearly touch at the hips by construction (the thighs
  // of the standing iCub are 6 mm apart), and rows for them only lock the legs.
  bool skip_support_chain_pairs = true;
  int support_frames[2] = {-1, -1};  // frame indices of the soles (set by the IK)
  double safety_distance = 0.015;    // d_s [m]: the damper keeps d >= d_s
  double approach_gain = 0.5;        // xi [m/s]: max approach speed at d = d_i
};

enum class Status {
  kOk = 0,
  kNotInitialised,
  kKinematicsNotUpdated,
  kBadSettings,     // need 0 <= d_s < d_i, xi > 0
  kRowsTruncated,   // more close pairs than row capacity: the closest were kept
};
const char* toString(Status s) noexcept;

template <int kVelocities, int kMaxRows>
struct DamperRows {
  int count = 0;
  Eigen::Matrix<double, kMaxRows, kVelocities> A;  // rows 0..count-1 valid
  Eigen::Matrix<double, kMaxRows, 1> lower;        // A.row(i) qdot >= lower(i)
  Eigen::Matrix<int, kMaxRows, 1> pair;            // index into the pair table
  Eigen::Matrix<double, kMaxRows, 1> distance;
};

struct Stats {
  int pairs = 0;              // pairs in the table
  int queried = 0;            // FCL queries this tick (pairs past the sphere test)
  int close = 0;              // pairs closer than d_i
  int penetrating = 0;        // pairs with d <= 0
  double min_distance = 1e9;  // over the queried pairs [m] (1e9 when none)
  int min_pair = -1;
  int skipped_support = 0;    // pairs skipped as both-on-support-chain
};

template <class Robot, int kMaxRows>
class SelfCollision {
 public:
  static constexpr int kCapsules = Robot::kCapsules;
  static constexpr int kPairs = Robot::kCollisionPairs;
  using Kinematics = kinematics::Kinematics<Robot>;
  static constexpr int kVelocities = Kinematics::kVelocities;
  using Rows = DamperRows<kVelocities, kMaxRows>;

  SelfCollision() noexcept = default;
  ~SelfCollision() { destroy(); }
  SelfCollision(const SelfCollision&) = delete;
  SelfCollision& operator=(const SelfCollision&) = delete;

  /// Builds the FCL capsules (init-only; FCL's Capsule constructor does not allocate).
  [[nodiscard]] Status init(const Settings& settings) noexcept;

  /// Distances for the current poses of `kin` and the damper rows.
  [[nodiscard]] Status update(const Kinematics& kin, Rows& rows, Stats& stats) noexcept;

  /// Distance of one pair at the current poses (for tests and reports); d and
  /// world witness points out. Requires a prior update() (capsules placed).
  void pairDistance(int pair, double& d, Eigen::Vector3d& pa, Eigen::Vector3d& pb) const noexcept;

  /// World segment of capsule c at the last update (for tests).
  void segment(int c, Eigen::Vector3d& a, Eigen::Vector3d& b) const noexcept {
    a = seg_a_[c];
    b = seg_b_[c];
  }
  const Settings& settings() const noexcept { return settings_; }

 private:
  void destroy() noexcept {
    if (!initialised_) return;
    for (int c = 0; c < kCapsules; ++c) capsule(c).~Capsule();
    initialised_ = false;
  }
  fcl::Capsuled& capsule(int c) noexcept { return *std::launder(reinterpret_cast<fcl::Capsuled*>(storage_[c])); }
  const fcl::Capsuled& capsule(int c) const noexcept {
    return *std::launder(reinterpret_cast<const fcl::Capsuled*>(storage_[c]));
  }

  Settings settings_;
  bool initialised_ = false;
  alignas(fcl::Capsuled) unsigned char storage_[kCapsules][sizeof(fcl::Capsuled)];
  // Capsule frame (z along the segment, origin at its middle) in its body frame.
  Eigen::Matrix3d local_R_[kCapsules];
  Eigen::Vector3d local_p_[kCapsules];
  double half_length_[kCapsules];
  bool skip_pair_[kPairs > 0 ? kPairs : 1] = {};
  // World placement at the last update.
  fcl::Transform3d world_[kCapsules];
  Eigen::Vector3d seg_a_[kCapsules], seg_b_[kCapsules];
  typename Kinematics::PointJacobian Ja_, Jb_;
  Eigen::Matrix<double, 1, kVelocities> row_;
};

// ---------------------------------------------------------------------------

template <class Robot, int kMaxRows>
Status SelfCollision<Robot, kMaxRows>::init(const Settings& s) noexcept {
  if (!(s.safety_distance >= 0 && s.influence_distance > s.safety_distance && s.approach_gain > 0)) return Status::kBadSettings;
  destroy();
  settings_ = s;
  const model::Capsule* caps = Robot::capsules();
  for (int c = 0; c < kCapsules; ++c) {
    const Eigen::Vector3d p0(caps[c].p0[0], caps[c].p0[1], caps[c].p0[2]);
    const Eigen::Vector3d p1(caps[c].p1[0], caps[c].p1[1], caps[c].p1[2]);
    const Eigen::Vector3d d = p1 - p0;
    const double len = d.norm();
    half_length_[c] = 0.5 * len;
    local_p_[c] = 0.5 * (p0 + p1);
    // Rotation taking z to the segment direction (any, for a sphere-like capsule).
    const Eigen::Vector3d z = len > 1e-12 ? Eigen::Vector3d(d / len) : Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d x = z.unitOrthogonal();
    local_R_[c].col(0) = x;
    local_R_[c].col(1) = z.cross(x);
    local_R_[c].col(2) = z;
    new (storage_[c]) fcl::Capsuled(caps[c].radius, len);  // placement new into member storage: init-only, no heap
    world_[c].setIdentity();
    seg_a_[c] = p0;
    seg_b_[c] = p1;
  }
  // Support chains: bodies between the root and each sole frame's body.
  bool support[Robot::kBodies] = {};
  for (int f : s.support_frames) {
    if (f < 0 || f >= Robot::kFrames) continue;
    for (int b = Robot::frames()[f].body; b > 0; b = Robot::bodies()[b].parent) support[b] = true;
  }
  for (int k = 0; k < kPairs; ++k) {
    const model::CollisionPair& p = Robot::collisionPairs()[k];
    skip_pair_[k] = s.skip_support_chain_pairs && support[caps[p.a].body] && support[caps[p.b].body];
  }
  initialised_ = true;
  return Status::kOk;
}

template <class Robot, int kMaxRows>
void SelfCollision<Robot, kMaxRows>::pairDistance(int pair, double& d, Eigen::Vector3d& pa, Eigen::Vector3d& pb) const noexcept {
  const model::CollisionPair& p = Robot::collisionPairs()[pair];
  fcl::detail::capsuleCapsuleDistance(capsule(p.a), world_[p.a], capsule(p.b), world_[p.b], &d, &pa, &pb);
}

template <class Robot, int kMaxRows>
Status SelfCollision<Robot, kMaxRows>::update(const Kinematics& kin, Rows& rows, Stats& stats) noexcept {
  rows.count = 0;
  stats = Stats{};
  stats.pairs = kPairs;
  if (!initialised_) return Status::kNotInitialised;
  if (!kin.updated()) return Status::kKinematicsNotUpdated;
  const model::Capsule* caps = Robot::capsules();
  for (int c = 0; c < kCapsules; ++c) {
    const kinematics::Pose& X = kin.bodyPose(caps[c].body);
    world_[c].linear().noalias() = X.R * local_R_[c];
    world_[c].translation() = X.p + X.R * local_p_[c];
    const Eigen::Vector3d axis = world_[c].linear().col(2) * half_length_[c];
    seg_a_[c] = world_[c].translation() - axis;
    seg_b_[c] = world_[c].translation() + axis;
  }
  const double di = settings_.influence_distance, ds = settings_.safety_distance, xi = settings_.approach_gain;
  bool truncated = false;
  for (int k = 0; k < kPairs; ++k) {
    const model::CollisionPair& p = Robot::collisionPairs()[k];
    if (skip_pair_[k]) {
      ++stats.skipped_support;
      continue;
    }
    // Cheap reject: bounding spheres farther apart than d_i.
    const double ra = half_length_[p.a] + caps[p.a].radius, rb = half_length_[p.b] + caps[p.b].radius;
    const double centres = (world_[p.a].translation() - world_[p.b].translation()).norm();
    if (centres - ra - rb > di) continue;
    ++stats.queried;
    double d = 0;
    Eigen::Vector3d pa, pb;
    fcl::detail::capsuleCapsuleDistance(capsule(p.a), world_[p.a], capsule(p.b), world_[p.b], &d, &pa, &pb);
    if (d < stats.min_distance) {
      stats.min_distance = d;
      stats.min_pair = k;
    }
    if (d >= di) continue;
    ++stats.close;
    if (d <= 0) ++stats.penetrating;
    // Unit normal from A to B: the witness points differ by n * d.
    Eigen::Vector3d n = pb - pa;
    if (std::abs(d) > 1e-12) n /= d;
    else n = (world_[p.b].translation() - world_[p.a].translation()).normalized();
    // The pair's distance rate as a row: nothing the QP can act on when the
    // row vanishes (the pair moves rigidly to first order), so no row then.
    (void)kin.pointJacobian(caps[p.a].body, pa, Ja_);
    (void)kin.pointJacobian(caps[p.b].body, pb, Jb_);
    row_.noalias() = n.transpose() * (Jb_ - Ja_);
    if (row_.squaredNorm() < 1e-18) continue;
    int slot = rows.count;
    if (slot == kMaxRows) {
      // Full: replace the farthest row if this pair is closer.
      int far = 0;
      for (int r = 1; r < kMaxRows; ++r)
        if (rows.distance[r] > rows.distance[far]) far = r;
      truncated = true;
      if (rows.distance[far] <= d) continue;
      slot = far;
    } else {
      ++rows.count;
    }
    rows.A.row(slot) = row_;
    // Below d_s the damper only forbids approaching (rate >= 0) instead of
    // demanding separation: pairs that start closer than d_s (e.g. the thighs
    // of the standing iCub, 6 mm apart, on a closed chain through the fixed
    // feet) could not separate, and demanding it would make the QP infeasible.
    rows.lower[slot] = std::min(0.0, -xi * (d - ds) / (di - ds));
    rows.pair[slot] = k;
    rows.distance[slot] = d;
  }
  return truncated ? Status::kRowsTruncated : Status::kOk;
}

}  // namespace prescient::collision
