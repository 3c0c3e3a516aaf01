// The replay (replay.hpp): every test motion simulated twice (simulate.hpp,
// with and without compensation) and scored (score.hpp); report.cpp writes
// the output, dataset.cpp reads the inputs, scenarios.cpp makes the
// change-of-mind motion.
#include "replay/replay.hpp"

#include <cstdio>

#include "prescient/multiple_tasks/promp_tables.hpp"
#include "replay/score.hpp"

namespace prescient::hil {

template <class Sizes>
std::vector<MotionReport> replay(const promp::PrimitiveSet<Sizes>& set, const char* const* names,
                                 const std::vector<std::pair<DemoInfo, Demonstration>>& tests, const ReplayOptions& o,
                                 ReplayStats& stats, Trace* trace) {
  std::vector<MotionReport> reports;
  int k = 0;
  for (const auto& [info, demo] : tests) {
    if (o.progress) std::fprintf(stderr, "\r[replay %d/%zu] %-48s", k + 1, tests.size(), info.file.c_str());
    const bool traced = trace && k == o.trace_index;
    const MotionTruth truth = motionTruth(set, names, info, demo, o.oracle);
    const sim::Run comp = sim::simulate(set, names, demo, o.delay, true, &stats, o.plant, traced, &o.oracle, &truth);
    const sim::Run none = sim::simulate(set, names, demo, o.delay, false, nullptr, o.plant);
    const auto settings = replaySettings<Sizes>(o.delay, true);
    const double promp_hold = static_cast<double>(settings.receiver.hold_ns) * 1e-9;
    // The oracle posterior (oracle.hpp) at the operator time each robot tick commands (now + tau_b),
    // and at the motion's own samples (how well it represents the recording).
    std::vector<double> at_ticks(none.reference.size()), at_samples;
    for (std::size_t j = 0; j < at_ticks.size(); ++j) at_ticks[j] = static_cast<double>(j) * sim::kTick + o.delay.trueTauB();
    for (int i = truth.first; truth.task >= 0 && i <= truth.last; ++i) at_samples.push_back(demo.time[static_cast<std::size_t>(i)]);
    const auto posterior = posteriorSeries(set, truth, demo, settings.promp.observation_std, at_ticks);
    MotionReport r = sim::scoreMotion(info, demo, comp, none, o, promp_hold, posterior);
    const auto fit = posteriorSeries(set, truth, demo, settings.promp.observation_std, at_samples);
    for (std::size_t i = 0; i < fit.size(); ++i) {
      const controller::ChannelVector d = fit[i] - demo.reference[static_cast<std::size_t>(truth.first) + i];
      const Eigen::Vector3d e = d.segment<3>(controller::kRHandX);
      r.posterior_fit_sq += e.cwiseProduct(e);
      ++r.posterior_fit_samples;
    }
    r.truth = truth;
    reports.push_back(std::move(r));
    if (traced) sim::traceMotion(trace, demo, comp, none, o);
    ++k;
  }
  if (o.progress) std::fprintf(stderr, "\r%-70s\r", "");
  return reports;
}

template std::vector<MotionReport> replay<generated::multiple_tasks::Sizes>(
    const promp::PrimitiveSet<generated::multiple_tasks::Sizes>&, const char* const*,
    const std::vector<std::pair<DemoInfo, Demonstration>>&, const ReplayOptions&, ReplayStats&, Trace*);
template std::vector<MotionReport> replay<SmallSizes>(const promp::PrimitiveSet<SmallSizes>&, const char* const*,
                                                      const std::vector<std::pair<DemoInfo, Demonstration>>&,
                                                      const ReplayOptions&, ReplayStats&, Trace*);

}  // namespace prescient::hil
