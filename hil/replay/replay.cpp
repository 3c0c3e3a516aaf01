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
    const sim::Run comp = sim::simulate(set, names, demo, o.delay, true, &stats, o.plant, traced);
    const sim::Run none = sim::simulate(set, names, demo, o.delay, false, nullptr, o.plant);
    const double promp_hold = static_cast<double>(replaySettings<Sizes>(o.delay, true).receiver.hold_ns) * 1e-9;
    reports.push_back(sim::scoreMotion(info, demo, comp, none, o, promp_hold));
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
