#include "replay/phases.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace prescient::hil {

const char* toString(Phase p) {
  switch (p) {
    case Phase::kBeforeOnset: return "before onset";
    case Phase::kDetected: return "detected, not predicting";
    case Phase::kBlendIn: return "blend-in";
    case Phase::kRestart: return "restart transient";
    case Phase::kPredicting: return "predicting";
    case Phase::kBlendOut: return "blend-out";
    case Phase::kAfter: return "after (delayed, hold)";
  }
  return "?";
}

namespace {
Eigen::Vector3d handAt(const std::vector<controller::ChannelVector>& s, double u) {
  if (u <= 0) return s.front().segment<3>(controller::kRHandX);
  const std::size_t i = static_cast<std::size_t>(u);
  if (i + 1 >= s.size()) return s.back().segment<3>(controller::kRHandX);
  const double f = u - static_cast<double>(i);
  return (1 - f) * s[i].segment<3>(controller::kRHandX) + f * s[i + 1].segment<3>(controller::kRHandX);
}
}  // namespace

PhaseSplit splitByPhase(const Demonstration& d, const std::vector<unsigned char>& phase, const std::vector<controller::ChannelVector>& comp,
                        const std::vector<controller::ChannelVector>& none, const std::vector<controller::ChannelVector>& floor,
                        double tau_b, double tick) {
  PhaseSplit s;
  if (phase.empty() || comp.empty()) return s;
  for (std::size_t i = 0; i < d.time.size(); ++i) {
    const double u = (d.time[i] - tau_b) / tick;
    const long j = u <= 0 ? 0 : std::min(static_cast<long>(phase.size()) - 1, static_cast<long>(std::lround(u)));
    const int p = phase[static_cast<std::size_t>(j)];
    const Eigen::Vector3d y = d.reference[i].segment<3>(controller::kRHandX);
    s.comp[p] += (handAt(comp, u) - y).cwiseAbs2();
    s.none[p] += (handAt(none, u) - y).cwiseAbs2();
    s.floor[p] += (handAt(floor, u) - y).cwiseAbs2();
    ++s.samples[p];
    ++s.total;
  }
  return s;
}

std::string phaseBlock(const std::vector<const PhaseSplit*>& splits) {
  std::ostringstream o;
  char line[512];
  // Ratios as the report's: sum over motions of per-motion RMS / sum of the uncompensated RMS.
  auto ratioWith = [&](int replaced) {
    Eigen::Vector3d num = Eigen::Vector3d::Zero(), den = Eigen::Vector3d::Zero(), fl = Eigen::Vector3d::Zero();
    for (const PhaseSplit* s : splits) {
      if (s->total == 0) continue;
      Eigen::Vector3d c = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero(), f = Eigen::Vector3d::Zero();
      for (int p = 0; p < kPhases; ++p) {
        c += (p == replaced || replaced == kPhases) ? s->floor[p] : s->comp[p];
        n += s->none[p];
        f += s->floor[p];
      }
      num += (c / s->total).cwiseSqrt();
      den += (n / s->total).cwiseSqrt();
      fl += (f / s->total).cwiseSqrt();
    }
    return std::pair<Eigen::Vector3d, Eigen::Vector3d>{num.cwiseQuotient(den), fl.cwiseQuotient(den)};
  };
  const auto [ratio, floor] = ratioWith(-1);
  o << "the gap to the detection floor by phase of the compensated run (right hand; phase at robot time t - tau_b of each\n"
       "operator sample; MS = mean square over all samples of all motions [cm^2], x+y+z; 'ratio if at floor': the report's\n"
       "ratio with only that phase's error replaced by the detection floor's):\n";
  std::snprintf(line, sizeof line, "  %-26s %7s %9s %9s %9s   %-26s %-26s\n", "phase", "samples", "MS comp", "MS floor", "MS none",
                "ratio if at floor x y z", "gap closed x y z");
  o << line;
  long total = 0;
  for (const PhaseSplit* s : splits) total += s->total;
  for (int p = 0; p < kPhases; ++p) {
    long n = 0;
    double c = 0, f = 0, u = 0;
    for (const PhaseSplit* s : splits) {
      n += s->samples[p];
      c += s->comp[p].sum();
      f += s->floor[p].sum();
      u += s->none[p].sum();
    }
    const Eigen::Vector3d r = ratioWith(p).first;
    const Eigen::Vector3d gap = ratio - floor;
    Eigen::Vector3d closed;
    for (int k = 0; k < 3; ++k) closed[k] = gap[k] != 0 ? (ratio[k] - r[k]) / gap[k] : 0.0;
    const double scale = total > 0 ? 1e4 / static_cast<double>(total) : 0;  // m^2 -> cm^2, per sample
    std::snprintf(line, sizeof line, "  %-26s %6.1f%% %9.3f %9.3f %9.3f   %.3f %.3f %.3f        %5.0f%% %5.0f%% %5.0f%%\n",
                  toString(static_cast<Phase>(p)), total > 0 ? 100.0 * n / total : 0.0, c * scale, f * scale, u * scale, r.x(), r.y(),
                  r.z(), 100 * closed.x(), 100 * closed.y(), 100 * closed.z());
    o << line;
  }
  std::snprintf(line, sizeof line, "  %-26s ratio x %.3f y %.3f z %.3f, detection floor x %.3f y %.3f z %.3f (all phases at the floor)\n",
                "total", ratio.x(), ratio.y(), ratio.z(), floor.x(), floor.y(), floor.z());
  o << line;
  return o.str();
}

std::string phaseCsv(const std::vector<std::string>& motions, const std::vector<const PhaseSplit*>& splits) {
  std::ostringstream o;
  o << "file,phase,samples,total,comp_x,comp_y,comp_z,floor_x,floor_y,floor_z,none_x,none_y,none_z\n";
  for (std::size_t m = 0; m < splits.size() && m < motions.size(); ++m) {
    const PhaseSplit& s = *splits[m];
    for (int p = 0; p < kPhases; ++p) {
      o << motions[m] << "," << toString(static_cast<Phase>(p)) << "," << s.samples[p] << "," << s.total;
      for (const auto* v : {&s.comp[p], &s.floor[p], &s.none[p]})
        for (int k = 0; k < 3; ++k) o << "," << (*v)[k];
      o << "\n";
    }
  }
  return o.str();
}

}  // namespace prescient::hil
