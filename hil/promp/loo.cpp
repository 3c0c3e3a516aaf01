#include "promp/loo.hpp"

#include <cstdio>

namespace prescient::hil::promp_eval {

std::string formatReport(const Report& r, double scale, const std::string& unit) {
  std::string o;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "ProMP set '%s', leave-one-out over %zu demonstrations (train on the others), %.0f Hz\n\n"
                "Table S1-style RMS error of the predicted motion vs the truth (%s), all trajectories:\n",
                r.set.c_str(), r.folds.size(), r.sample_rate_hz, unit.c_str());
  o += buf;
  o += "demo        no obs  recognition  1/4 motion  1/2 motion   t_rec(s)  alpha^  alpha_true  fallbacks\n";
  auto line1 = [&](const FoldResult& f, const std::string& name) {
    std::snprintf(buf, sizeof buf, "%-10s %7.1f %12.1f %11.1f %11.1f %10.2f %7.3f %11.3f %10d\n", name.c_str(),
                  f.rms[0] * scale, f.rms[1] * scale, f.rms[2] * scale, f.rms[3] * scale, f.recognitionTime, f.alphaHat,
                  f.alphaTrue, f.fallbacks);
    o += buf;
  };
  for (const FoldResult& f : r.folds) line1(f, f.demo);
  line1(r.mean, "mean");
  std::snprintf(buf, sizeof buf,
                "\nS30 prediction error, mean |pred - truth| over the motion (%s):\n"
                "demo       ProMP %.0fs  delayed %.0fs  ProMP %.0fs  delayed %.0fs\n",
                unit.c_str(), r.aheadSeconds[0], r.aheadSeconds[0], r.aheadSeconds[1], r.aheadSeconds[1]);
  o += buf;
  auto line2 = [&](const FoldResult& f, const std::string& name) {
    std::snprintf(buf, sizeof buf, "%-10s %8.1f %11.1f %9.1f %11.1f\n", name.c_str(), f.ahead[0] * scale,
                  f.delayed[0] * scale, f.ahead[1] * scale, f.delayed[1] * scale);
    o += buf;
  };
  for (const FoldResult& f : r.folds) line2(f, f.demo);
  line2(r.mean, "mean");
  return o;
}

}  // namespace prescient::hil::promp_eval
