// Capsule-capsule distances through FCL against the closed form (distance of
// two segments minus both radii), for a sysroot smoke test.
#include <cmath>
#include <cstdio>
#include <memory>

#include <fcl/fcl.h>

namespace {

// Two capsules of radius r and half-length h along z, centred at a and b.
// Parallel z segments: the gap along z beyond the overlap, and the xy offset.
double closedForm(const fcl::Vector3d& a, const fcl::Vector3d& b, double r, double h) {
  const double dxy = std::hypot(b.x() - a.x(), b.y() - a.y());
  const double dz = std::fmax(0.0, std::fabs(b.z() - a.z()) - 2.0 * h);
  return std::hypot(dxy, dz) - 2.0 * r;
}

}  // namespace

int main() {
  const double r = 0.1;
  const double len = 0.5;
  const fcl::Vector3d centres[][2] = {
      {{0, 0, 0}, {1, 0, 0}},
      {{0, 0, 0}, {0.3, 0, 2.0}},
      {{0.2, -0.1, 0.4}, {-0.5, 0.6, -1.3}},
  };
  auto shape = std::make_shared<fcl::Capsuled>(r, len);
  int failures = 0;
  for (const auto& c : centres) {
    fcl::CollisionObjectd o1(shape, fcl::Transform3d(Eigen::Translation3d(c[0])));
    fcl::CollisionObjectd o2(shape, fcl::Transform3d(Eigen::Translation3d(c[1])));
    fcl::DistanceRequestd request;
    fcl::DistanceResultd result;
    fcl::distance(&o1, &o2, request, result);
    const double expected = closedForm(c[0], c[1], r, len / 2.0);
    const bool ok = std::fabs(result.min_distance - expected) < 1e-6;
    std::printf("fcl %.9f closed form %.9f %s\n", result.min_distance, expected, ok ? "ok" : "MISMATCH");
    if (!ok) ++failures;
  }
  return failures == 0 ? 0 : 1;
}
