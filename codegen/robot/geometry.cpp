// Capsule fitting, segment distance, and the body tree the pair pruning runs
// the runtime's forward pass on.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "common/output.hpp"
#include "robot/robot_gen.hpp"

namespace prescient::codegen {

double segmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                       const Eigen::Vector3d& q1, Eigen::Vector3d* cp, Eigen::Vector3d* cq) {
  // Closest points of P(s) = p0 + s d1 and Q(t) = q0 + t d2, s, t in [0, 1]:
  // minimise over s for the clamped t, then re-clamp (the classic closed form).
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kEps = 1e-300;
  double s = 0, t = 0;
  if (a <= kEps && e <= kEps) {
    s = t = 0;
  } else if (a <= kEps) {
    s = 0;
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEps) {
      t = 0;
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 1e-18 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  const Eigen::Vector3d x = p0 + s * d1, y = q0 + t * d2;
  if (cp) *cp = x;
  if (cq) *cq = y;
  return (x - y).norm();
}

namespace {

double pointSegmentDistance(const Eigen::Vector3d& x, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double len2 = d.squaredNorm();
  const double s = len2 > 0 ? std::clamp((x - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (x - (a + s * d)).norm();
}

// Capsule around `axis` (unit) through the points: radius from the largest
// distance to the axis line, end points as tight as the hemispherical caps allow.
GenCapsule capsuleAlong(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& axis) {
  Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
  // Centre the line at the middle of the points' extent across the axis.
  double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
  for (const auto& p : pts) {
    umin = std::min(umin, p.dot(u)); umax = std::max(umax, p.dot(u));
    vmin = std::min(vmin, p.dot(v)); vmax = std::max(vmax, p.dot(v));
  }
  const Eigen::Vector3d centre = 0.5 * (umin + umax) * u + 0.5 * (vmin + vmax) * v;
  double r2 = 0;
  for (const auto& p : pts) {
    const Eigen::Vector3d w = p - centre;
    r2 = std::max(r2, (w - w.dot(axis) * axis).squaredNorm());
  }
  const double r = std::sqrt(r2);
  double lo = 1e300, hi = -1e300;  // segment [lo, hi] along the axis
  for (const auto& p : pts) {
    const Eigen::Vector3d w = p - centre;
    const double t = w.dot(axis);
    const double h = std::sqrt(std::max(0.0, r2 - (w - t * axis).squaredNorm()));
    hi = std::max(hi, t - h);
    lo = std::min(lo, t + h);
  }
  if (lo > hi) lo = hi = 0.5 * (lo + hi);
  GenCapsule c;
  c.p0 = centre + lo * axis;
  c.p1 = centre + hi * axis;
  c.radius = r;
  return c;
}

}  // namespace

GenCapsule fitCapsule(const std::vector<Eigen::Vector3d>& pts) {
  if (pts.empty()) throw CodegenError("fitCapsule: no points");
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  std::vector<Eigen::Vector3d> axes = {es.eigenvectors().col(2), es.eigenvectors().col(1), es.eigenvectors().col(0),
                                       Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
  GenCapsule best;
  double best_volume = 1e300;
  for (const auto& a : axes) {
    GenCapsule c = capsuleAlong(pts, a.normalized());
    const double len = (c.p1 - c.p0).norm();
    const double volume = M_PI * c.radius * c.radius * (len + 4.0 / 3.0 * c.radius);
    if (volume < best_volume - 1e-15) {
      best_volume = volume;
      best = c;
    }
  }
  // Guard against rounding: grow the radius so every vertex is inside, and check.
  double excess = -1e300;
  for (const auto& p : pts) excess = std::max(excess, pointSegmentDistance(p, best.p0, best.p1) - best.radius);
  if (excess > 0) best.radius += excess * (1 + 1e-9) + 1e-15;
  best.max_vertex_excess = -1e300;
  for (const auto& p : pts)
    best.max_vertex_excess = std::max(best.max_vertex_excess, pointSegmentDistance(p, best.p0, best.p1) - best.radius);
  if (best.max_vertex_excess > 0) throw CodegenError("fitCapsule: a vertex is outside the fitted capsule");
  best.vertices = static_cast<int>(pts.size());
  return best;
}

GenBodyTree bodyTree(const GenRobot& robot) {
  GenBodyTree t;
  for (const GenBody& b : robot.bodies) {
    t.parent.push_back(b.parent);
    t.dof.push_back(b.dof);
    t.origin_R.push_back(b.origin.linear());
    t.origin_p.push_back(b.origin.translation());
    t.axis.push_back(b.axis);
  }
  return t;
}

void forwardKinematics(const GenBodyTree& tree, const Eigen::VectorXd& q, std::vector<kinematics::Pose>& poses) {
  poses.resize(tree.parent.size());
  const kinematics::BodyTreeView view{static_cast<int>(tree.parent.size()), tree.parent.data(), tree.dof.data(),
                                      tree.origin_R.data(), tree.origin_p.data(), tree.axis.data()};
  kinematics::bodyPoses(view, kinematics::Pose{}, q.data(), poses.data(), nullptr);
}

}  // namespace prescient::codegen
