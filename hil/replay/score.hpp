#pragma once
// The replay's scoring: a motion's two runs (simulate.hpp, with and without
// compensation) against the operator's own reference, as the operator sees
// them tau_b later (replay.hpp: MotionReport, Smoothness).
#include "replay/simulate.hpp"

namespace prescient::hil::sim {

/// The report of one motion from its compensated and uncompensated runs.
/// `promp_hold` [s]: the receiver's reorder hold of the compensated run.
/// `posterior`: the oracle posterior (oracle.hpp) at the operator time each
/// robot tick commands (tick j: j x kTick + tau_b), or empty.
MotionReport scoreMotion(const DemoInfo& info, const Demonstration& demo, const Run& comp, const Run& none, const ReplayOptions& o,
                         double promp_hold, const std::vector<ChannelVector>& posterior = {});

/// The plotted time series of one motion (operator time grid) into `trace`.
void traceMotion(Trace* trace, const Demonstration& demo, const Run& comp, const Run& none, const ReplayOptions& o);

}  // namespace prescient::hil::sim
