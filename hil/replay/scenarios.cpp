// The replay's scenarios beyond the recorded test motions (replay.hpp).
#include <algorithm>
#include <string>

#include "replay/simulate.hpp"

namespace prescient::hil {

using namespace controller;
using sim::kTick;

std::pair<DemoInfo, Demonstration> changeOfMind(const std::pair<DemoInfo, Demonstration>& src, double switch_fraction) {
  auto [info, d] = src;
  info.scenario = "change_of_mind";
  info.file = info.file + " (changes mind at " + std::to_string(static_cast<int>(100 * switch_fraction)) + "%)";
  const std::size_t n = d.reference.size();
  const std::size_t s = static_cast<std::size_t>(switch_fraction * static_cast<double>(n));
  const ChannelVector at = d.reference[s];
  // From the switch on, the right hand leaves the primitive: 2 s minimum-jerk
  // move 20 cm up and 15 cm outwards, then stays there.
  const Eigen::Vector3d away(0.05, 0.15, 0.20);
  for (std::size_t i = s; i < n; ++i) {
    const double u = std::min(1.0, static_cast<double>(i - s) * kTick / 2.0);
    const double m = u * u * u * (10 - 15 * u + 6 * u * u);
    ChannelVector y = d.reference[i];
    y.segment<3>(kRHandX) = at.segment<3>(kRHandX) + m * away;
    d.reference[i] = y;
  }
  // The operator then stays there for 4 s (time for the fall-back to settle).
  for (int k = 0; k < 400; ++k) {
    d.time.push_back(d.time.back() + kTick);
    d.reference.push_back(d.reference.back());
    if (!d.joints.empty()) d.joints.push_back(d.joints.back());
  }
  return {info, d};
}

}  // namespace prescient::hil
