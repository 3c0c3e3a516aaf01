// Downstream use of the installed prescient package: links prescient::runtime,
// calls into it, and uses a generated robot header when one is installed.
#include <cstdio>

#include <Eigen/Core>  // Eigen must come with the package (find_dependency).
#include <prescient/common/version.hpp>

#if __has_include(<prescient/icub_nancy01/robot.hpp>)
#include <prescient/icub_nancy01/robot.hpp>
#define CONSUMER_HAS_ROBOT_HEADER 1
#else
#define CONSUMER_HAS_ROBOT_HEADER 0
#endif

int main() {
  const Eigen::Matrix<double, 2, 2> m = Eigen::Matrix<double, 2, 2>::Identity();
  std::printf("%s\n", prescient::version());
  std::printf("robot header: %s\n", CONSUMER_HAS_ROBOT_HEADER ? "yes" : "no");
  return m.trace() == 2.0 ? 0 : 1;
}
