#pragma once
// The controller-tick sequence of one replayed test motion, for the
// controller benchmark and the callgrind driver: the compensated run of the
// HIL replay (hil/replay: its packet times, network draws, controller
// settings and number of ticks, with the main command's delay model
// tau_f = 750 ms, sigma = 100 ms, tau_b = 750 ms), the datagrams built once;
// run() replays them tick by tick into a freshly initialised controller and
// calls back around every tick. Deterministic: the same motion gives the
// same tick sequence every time.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "common/rng.hpp"
#include "prescient/multiple_tasks/promp_tables.hpp"
#include "prescient/controller/controller.hpp"
#include "replay/replay.hpp"

namespace prescient::test {

class ReplayTicks {
 public:
  using C = controller::Controller<generated::multiple_tasks::Sizes>;

  static hil::DelayModel delayModel() {
    hil::DelayModel dm;
    dm.tau_f = 0.75;
    dm.jitter = 0.1;
    dm.tau_b = 0.75;
    return dm;
  }

  explicit ReplayTicks(const hil::Demonstration& demo) : dm_(delayModel()), tick_s_(hil::replayTiming().tick) {
    tools::Rng rng{hil::motionSeed(dm_, demo.name)};
    const hil::OperatorStream stream(demo);
    for (std::size_t k = 0; k < stream.times.size(); ++k) {
      const double t = stream.times[k];
      const std::vector<std::uint8_t> b = hil::testKeyedDatagram(stream.packet(k));
      const hil::DatagramFate fate = hil::drawDatagramFate(rng, dm_);
      if (fate.lost) continue;
      net_.push_back({t + fate.tau, b});
      if (fate.duplicated) net_.push_back({t + fate.tau + fate.duplicate_extra, b});
    }
    std::stable_sort(net_.begin(), net_.end(), [](const Datagram& a, const Datagram& b) { return a.arrival < b.arrival; });
    ticks_ = hil::sessionTicks(demo, dm_) + 1;  // ticks 0..sessionTicks
  }

  int ticks() const { return ticks_; }

  /// Initialises `ctl` (the replay's compensated settings) and runs every
  /// tick: before(j) and after(j, out) around each tick() call (the packets
  /// of tick j are received before before(j)). False if init() or a tick fails.
  /// Any robot's controller on the Multiple Tasks tables (Ctl::RobotT: C's is
  /// iCubNancy01; the channel space is the same, its home posture is the robot's).
  /// PRESCIENT_LAZY_ALPHA=1 (0) in the environment: the lazy (eager) S18
  /// sums (Engine::Settings::lazy_alpha_sums), to measure both.
  template <class Ctl, class Before, class After>
  bool run(Ctl& ctl, typename Ctl::Output& out, Before&& before, After&& after) const {
    return run(ctl, out, before, after, [](typename Ctl::Settings& s) {
      if (const char* e = std::getenv("PRESCIENT_LAZY_ALPHA")) s.promp.lazy_alpha_sums = std::atoi(e) != 0;
    });
  }
  /// Same, with `tweak(settings)` applied to the replay's settings before init().
  template <class Ctl, class Before, class After, class Tweak>
  bool run(Ctl& ctl, typename Ctl::Output& out, Before&& before, After&& after, Tweak&& tweak) const {
    using Robot = typename Ctl::RobotT;
    typename Ctl::Settings settings = hil::replaySettings<generated::multiple_tasks::Sizes, Robot>(dm_, true);
    tweak(settings);
    if (ctl.init(generated::multiple_tasks::kSet, settings, kinematics::Pose{}, ik::homePostureOf<Robot>()) != controller::Status::kOk)
      return false;
    std::size_t next = 0;
    bool ok = true;
    for (int j = 0; j < ticks_; ++j) {
      const double now = j * tick_s_;
      while (next < net_.size() && net_[next].arrival <= now) {
        (void)ctl.receive(net_[next].bytes.data(), net_[next].bytes.size(), static_cast<std::int64_t>(std::llround(net_[next].arrival * 1e9)));
        ++next;
      }
      before(j);
      const controller::Status st = ctl.tick(static_cast<std::int64_t>(j) * 10'000'000LL, out);
      after(j, out);
      ok = ok && st == controller::Status::kOk;
    }
    return ok;
  }

 private:
  struct Datagram {
    double arrival;
    std::vector<std::uint8_t> bytes;
  };
  hil::DelayModel dm_;
  double tick_s_;
  std::vector<Datagram> net_;
  int ticks_ = 0;
};

}  // namespace prescient::test
