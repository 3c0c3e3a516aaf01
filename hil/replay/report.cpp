// The replay's output (replay.hpp): the Table S2-style text report, the
// motions' CSV, the trace CSV and the SVG plots.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

#include "common/stats.hpp"
#include "replay/replay.hpp"

namespace prescient::hil {

using namespace controller;

const std::vector<ReportChannel>& reportChannels() {
  static const std::vector<ReportChannel> c = {
      {kNeckYaw, "head yaw", 1.0, "rad"},          {kTorsoPitch, "torso pitch", 1.0, "rad"},
      {kTorsoRoll, "torso roll", 1.0, "rad"},      {kTorsoYaw, "torso yaw", 1.0, "rad"},
      {kRShoulderYaw, "r. shoulder yaw", 1.0, "rad"}, {kRElbow, "r. elbow", 1.0, "rad"},
      {kRWristProsup, "r. wrist prosup.", 1.0, "rad"}, {kRHandX, "r. hand x", 100.0, "cm"},
      {kRHandY, "r. hand y", 100.0, "cm"},         {kRHandZ, "r. hand z", 100.0, "cm"},
      {kComX, "CoM x", 100.0, "cm"},               {kComY, "CoM y", 100.0, "cm"},
      {kWaistZ, "waist z", 100.0, "cm"}};
  return c;
}

namespace {
struct Agg {
  double mean = 0, std = 0;
};
Agg agg(const std::vector<double>& v) {
  Agg a;
  if (v.empty()) return a;
  for (double x : v) a.mean += x;
  a.mean /= static_cast<double>(v.size());
  for (double x : v) a.std += (x - a.mean) * (x - a.mean);
  a.std = std::sqrt(a.std / static_cast<double>(v.size()));
  return a;
}
std::string groupOf(const MotionReport& r) {
  if (r.info.dataset == "multiple_tasks") {
    if (r.info.task.rfind("bottle", 0) == 0) return "bottle (" + r.info.scenario + ")";
    return "box handling";
  }
  return r.info.scenario.rfind("scenario", 0) == 0 ? r.info.scenario : r.info.dataset;
}
}  // namespace

static double medianOf(const std::vector<double>& v) { return tools::quantile(v, 0.5); }
static double maxOf(const std::vector<double>& v) { return v.empty() ? 0 : *std::max_element(v.begin(), v.end()); }

// Smoothness block of one group of motions: median / worst over the motions.
static std::string smoothnessBlock(const std::vector<const MotionReport*>& rs) {
  std::ostringstream o;
  char line[512];
  o << "smoothness from the first packet (step per 10 ms tick; speed over 20 ms, acceleration and jerk over 50 ms;\n"
       "central differences of the hand position), median / worst over motions:\n";
  std::snprintf(line, sizeof line, "%-26s %15s %15s %17s %17s %12s\n", "series", "step [mm]", "speed [m/s]", "accel [m/s^2]", "jerk [m/s^3]",
                "ticks > 5 mm");
  o << line;
  const struct {
    const char* label;
    Smoothness (MotionReport::*member)[2];
  } series[] = {{"operator", &MotionReport::op},
                {"commanded (compensation)", &MotionReport::cmd_comp},
                {"commanded (none)", &MotionReport::cmd_none},
                {"executed (compensation)", &MotionReport::exec_comp},
                {"executed (none)", &MotionReport::exec_none}};
  for (int h = 1; h >= 0; --h) {
    for (const auto& s : series) {
      std::vector<double> step, speed, accel, jerk;
      int over = 0;
      for (const auto* r : rs) {
        const Smoothness& m = (r->*s.member)[h];
        step.push_back(1000 * m.step);
        speed.push_back(m.speed);
        accel.push_back(m.accel);
        jerk.push_back(m.jerk);
        over += m.ticks_over;
      }
      std::snprintf(line, sizeof line, "%-2s %-23s %6.2f / %6.2f %6.3f / %6.3f %7.2f / %7.2f %7.1f / %7.1f %12d\n", h ? "r." : "l.",
                    s.label, medianOf(step), maxOf(step), medianOf(speed), maxOf(speed), medianOf(accel), maxOf(accel), medianOf(jerk),
                    maxOf(jerk), over);
      o << line;
    }
  }
  for (int comp = 1; comp >= 0; --comp) {
    std::vector<double> ratio;
    for (const auto* r : rs) {
      const double op = std::max(r->op[1].accel, r->op[0].accel);
      const auto& c = comp ? r->cmd_comp : r->cmd_none;
      ratio.push_back(op > 0 ? std::max(c[1].accel, c[0].accel) / op : 0);
    }
    std::snprintf(line, sizeof line, "commanded hand peak acceleration / the operator's (%s): median %.2f, worst %.2f\n",
                  comp ? "compensation" : "none", medianOf(ratio), maxOf(ratio));
    o << line;
  }
  std::vector<double> jc, jn, jump, jump_late;
  int vc = 0, vn = 0, late = 0;
  for (const auto* r : rs) {
    jc.push_back(r->joint_step_ratio_comp);
    jn.push_back(r->joint_step_ratio_none);
    vc += r->joint_violations_comp;
    vn += r->joint_violations_none;
    jump.push_back(1000 * r->max_jump);
    jump_late.push_back(1000 * r->max_jump_late);
    late += r->restarts_late;
  }
  std::snprintf(line, sizeof line,
                "joint commands: largest step / (velocity limit x 10 ms) %.4f (compensation), %.4f (none); ticks above the limit: %d, %d\n",
                maxOf(jc), maxOf(jn), vc, vn);
  o << line;
  std::snprintf(line, sizeof line,
                "transitions: largest reference jump absorbed (hands) median %.1f mm, worst %.1f mm; (task, alpha) restarts past half "
                "the motion: %d (largest jump %.1f mm), each blended, none sent as a step\n",
                medianOf(jump), maxOf(jump), late, maxOf(jump_late));
  o << line;
  return o.str();
}
namespace {
// The paper's Table S2 layout: the 13 channels as rows; box handling and
// bottle reaching side by side, each with compensation / no compensation (RMS
// of what the operator sees against their own reference, mean +- std over the
// motions of the group). Box handling: every primitive that is not a bottle
// reach (pick/place, PutasideBox); bottle reaching: bottle_*.
std::string formatTableS2(const std::vector<MotionReport>& reports) {
  std::vector<const MotionReport*> box, bottle;
  for (const auto& r : reports) (r.info.task.rfind("bottle", 0) == 0 ? bottle : box).push_back(&r);
  std::ostringstream o;
  char line[512];
  std::snprintf(line, sizeof line, "\n== Table S2 layout ==  RMS of what the operator sees, mean +- std over motions\n%-17s %-4s | %-37s | %-37s\n",
                "", "", ("box handling (" + std::to_string(box.size()) + " motions)").c_str(),
                ("bottle reaching (" + std::to_string(bottle.size()) + " motions)").c_str());
  o << line;
  std::snprintf(line, sizeof line, "%-17s %-4s | %18s %18s | %18s %18s\n", "channel", "unit", "compensation", "no compensation",
                "compensation", "no compensation");
  o << line;
  auto cell = [](const std::vector<const MotionReport*>& g, const ReportChannel& c, bool comp) {
    char b[32];
    if (g.empty()) return std::string(18 - 1, ' ') + "-";
    std::vector<double> v;
    for (const auto* r : g) v.push_back((comp ? r->rms_comp : r->rms_nocomp)[c.channel] * c.scale);
    const Agg a = agg(v);
    std::snprintf(b, sizeof b, "%8.3f +- %6.3f", a.mean, a.std);
    return std::string(b);
  };
  for (const ReportChannel& c : reportChannels()) {
    std::snprintf(line, sizeof line, "%-17s %-4s | %s %s | %s %s\n", c.label, c.unit, cell(box, c, true).c_str(), cell(box, c, false).c_str(),
                  cell(bottle, c, true).c_str(), cell(bottle, c, false).c_str());
    o << line;
  }
  return o.str();
}
}  // namespace
std::string reportGroup(const MotionReport& r) { return groupOf(r); }

std::string formatReport(const std::string& title, const std::vector<MotionReport>& reports, const DelayModel& dm) {
  std::ostringstream o;
  char line[512];
  std::snprintf(line, sizeof line, "%s: %zu test motions, tau_f,D = %.0f ms, sigma = %.0f ms, tau_b = %.0f ms\n", title.c_str(),
                reports.size(), dm.tau_f * 1000, dm.sigma() * 1000, dm.tau_b * 1000);
  o << line;
  if (dm.tau_b_link >= 0 || dm.measure_tau_b) {
    double first = 0, first_echo = 0, err = 0, fin_lo = 1e9, fin_hi = -1e9, ntp_lo = 1e9, ntp_hi = -1e9;
    std::uint64_t acc = 0, drop = 0;
    int never = 0;
    for (const auto& r : reports) {
      if (r.tau_b_measured_from < 0) ++never;
      first = std::max(first, r.tau_b_measured_from);
      first_echo = std::max(first_echo, r.first_echo);
      err = std::max(err, r.tau_b_max_err_after_2s);
      fin_lo = std::min(fin_lo, r.tau_b_final);
      fin_hi = std::max(fin_hi, r.tau_b_final);
      ntp_lo = std::min(ntp_lo, r.tau_b_ntp);
      ntp_hi = std::max(ntp_hi, r.tau_b_ntp);
      acc += r.echoes_accepted;
      drop += r.echoes_dropped;
    }
    std::snprintf(line, sizeof line,
                  "tau_b: true return delay %.0f ms (std %.0f ms), robot configured %.0f ms, %s; in use at the end %.1f-%.1f ms, "
                  "max |tau_b in use - true| from 2 s after the first echo on %.1f ms (first echo at %.2f s at the latest), measurement in use from %.2f s at the latest (%d motions never); "
                  "NTP-style RTT/2 %.1f-%.1f ms; echoes accepted %llu, dropped %llu\n",
                  dm.trueTauB() * 1000, dm.tau_b_link_std * 1000, dm.tau_b * 1000,
                  dm.measure_tau_b ? "measured over the feedback channel" : (dm.estimate_tau_b ? "median of tau_f" : "configured"),
                  fin_lo * 1000, fin_hi * 1000, err * 1000, first_echo, first, never, ntp_lo * 1000, ntp_hi * 1000,
                  static_cast<unsigned long long>(acc), static_cast<unsigned long long>(drop));
    o << line;
  }
  std::map<std::string, std::vector<const MotionReport*>> groups;
  for (const auto& r : reports) groups[groupOf(r)].push_back(&r);
  groups["all"] = {};
  for (const auto& r : reports) groups["all"].push_back(&r);
  for (const auto& [g, rs] : groups) {
    std::snprintf(line, sizeof line, "\n== %s (%zu motions) ==  RMS of what the operator sees, mean +- std over motions\n", g.c_str(), rs.size());
    o << line;
    std::snprintf(line, sizeof line, "%-17s %-4s %17s %17s %7s | %17s %17s\n", "channel", "unit", "compensation", "no compensation",
                  "ratio", "executed (comp.)", "executed (none)");
    o << line;
    for (const ReportChannel& c : reportChannels()) {
      std::vector<double> a, b, ea, eb;
      for (const auto* r : rs) {
        a.push_back(r->rms_comp[c.channel] * c.scale);
        b.push_back(r->rms_nocomp[c.channel] * c.scale);
        ea.push_back(r->rms_exec_comp[c.channel] * c.scale);
        eb.push_back(r->rms_exec_nocomp[c.channel] * c.scale);
      }
      const Agg A = agg(a), B = agg(b), EA = agg(ea), EB = agg(eb);
      std::snprintf(line, sizeof line, "%-17s %-4s %8.3f +- %6.3f %8.3f +- %6.3f %7.2f | %8.3f +- %6.3f %8.3f +- %6.3f\n", c.label, c.unit,
                    A.mean, A.std, B.mean, B.std, B.mean > 0 ? A.mean / B.mean : 0.0, EA.mean, EA.std, EB.mean, EB.std);
      o << line;
    }
    o << smoothnessBlock(rs);
  }
  int recognised_ok = 0, fallbacks = 0;
  for (const auto& r : reports) {
    if (r.recognised == r.info.task) ++recognised_ok;
    fallbacks += r.fallbacks > 0;
  }
  std::snprintf(line, sizeof line, "\nrecognised as the right primitive: %d of %zu motions; fall-backs in %d motions\n", recognised_ok,
                reports.size(), fallbacks);
  o << line;
  const Eigen::Vector3d ratio = handRatio(reports);
  std::snprintf(line, sizeof line, "right hand RMS ratio compensated / uncompensated (mean over motions): x %.3f  y %.3f  z %.3f\n",
                ratio.x(), ratio.y(), ratio.z());
  o << line;
  const Eigen::Vector3d newest = handRatioOf(reports, &MotionReport::rms_nocomp_newest);
  std::snprintf(line, sizeof line,
                "baselines: plain delayed teleoperation through the jitter buffer (the 'no compensation' column) vs the newest packet "
                "(no jitter buffer): newest / jitter buffer x %.3f  y %.3f  z %.3f\n",
                newest.x(), newest.y(), newest.z());
  o << line;
  const Eigen::Vector3d fu = handRatioOf(reports, &MotionReport::rms_floor_unavoidable);
  const Eigen::Vector3d fd = handRatioOf(reports, &MotionReport::rms_floor_detect);
  const Eigen::Vector3d fh = handRatioOf(reports, &MotionReport::rms_floor_hold);
  const Eigen::Vector3d fs = handRatioOf(reports, &MotionReport::rms_floor_smooth);
  const Eigen::Vector3d floor = handFloorRatio(reports);
  o << "floors of that ratio, a perfect predictor from ...\n";
  const struct {
    const char* label;
    const Eigen::Vector3d* v;
  } floors[] = {{"the first packet after the true start arrives (unavoidable)", &fu},
                {"+ this robot's onset detection, zero hold", &fd},
                {"+ the former 0.2 s reorder hold", &fh},
                {"+ detection, entered through the transition limits (smooth)", &fs},
                {"the onset as this run's controller detected it", &floor}};
  for (const auto& f : floors) {
    std::snprintf(line, sizeof line, "  %-62s x %.3f  y %.3f  z %.3f\n", f.label, f.v->x(), f.v->y(), f.v->z());
    o << line;
  }
  std::snprintf(line, sizeof line,
                "compensated / floor: x %.2f y %.2f z %.2f times the detection floor, x %.2f y %.2f z %.2f times the unavoidable floor\n",
                ratio.x() / fd.x(), ratio.y() / fd.y(), ratio.z() / fd.z(), ratio.x() / fu.x(), ratio.y() / fu.y(), ratio.z() / fu.z());
  o << line;
  std::snprintf(line, sizeof line, "compensated / smooth detection floor: x %.2f y %.2f z %.2f\n", ratio.x() / fs.x(), ratio.y() / fs.y(),
                ratio.z() / fs.z());
  o << line;
  {  // the clairvoyant smooth floors (clairvoyant.hpp)
    const Eigen::Vector3d c2 = handRatioOf(reports, &MotionReport::rms_floor_clair2);
    const Eigen::Vector3d c4 = handRatioOf(reports, &MotionReport::rms_floor_clair4);
    const Eigen::Vector3d cm = clairvoyantMedianWorstRatio(reports);
    o << "clairvoyant smooth floors: delayed until this robot's detection, then the command that minimises this score knowing the\n"
         "whole future, within part 1's bounds relaxed per axis (|step| <= 5 mm per tick, |second difference over 50 ms| / (50 ms)^2\n"
         "<= k x the motion's operator peak acceleration): a true lower bound for any command that meets them\n";
    const struct {
      const char* label;
      const Eigen::Vector3d* v;
    } cf[] = {{"k = 2 in every motion", &c2},
              {"k = 4 in every motion (part 1's worst-motion bound)", &c4},
              {"part 1 exactly: k = 2 in the median motion, 4 in the worst", &cm}};
    for (const auto& f : cf) {
      std::snprintf(line, sizeof line, "  %-62s x %.3f  y %.3f  z %.3f\n", f.label, f.v->x(), f.v->y(), f.v->z());
      o << line;
    }
    std::snprintf(line, sizeof line,
                  "compensated / clairvoyant smooth floor (median 2x / worst 4x): x %.2f y %.2f z %.2f; that floor / the detection floor: "
                  "x %.2f y %.2f z %.2f\n",
                  ratio.x() / cm.x(), ratio.y() / cm.y(), ratio.z() / cm.z(), cm.x() / fd.x(), cm.y() / fd.y(), cm.z() / fd.z());
    o << line;
    MotionReport::ClairvoyantDiagnostics dg;
    for (const auto& r : reports) {
      dg.problems += r.clair.problems;
      dg.polished += r.clair.polished;
      dg.iterations += r.clair.iterations;
      dg.primal_residual = std::max(dg.primal_residual, r.clair.primal_residual);
      dg.dual_residual = std::max(dg.dual_residual, r.clair.dual_residual);
      dg.relative_gap = std::max(dg.relative_gap, r.clair.relative_gap);
      dg.seconds += r.clair.seconds;
    }
    std::snprintf(line, sizeof line,
                  "  (QPs: %d, %d polished to the KKT conditions, %d ADMM iterations; worst primal residual %.1e m, dual residual %.1e, "
                  "|cost - dual bound| / cost %.1e; %.1f s)\n",
                  dg.problems, dg.polished, dg.iterations, dg.primal_residual, dg.dual_residual, dg.relative_gap, dg.seconds);
    o << line;
  }
  {
    std::vector<const PhaseSplit*> splits;
    for (const auto& r : reports) splits.push_back(&r.phases);
    o << phaseBlock(splits);
  }
  o << formatTableS2(reports);
  return o.str();
}

std::string reportCsv(const std::vector<MotionReport>& reports) {
  std::ostringstream o;
  o << "dataset,split,task,scenario,file,recognised,fallbacks,held_ticks,min_distance_m";
  o << ",op_r_step_m,op_r_accel,cmd_comp_r_step_m,cmd_comp_r_speed,cmd_comp_r_accel,cmd_comp_r_jerk,cmd_comp_r_ticks_over_5mm"
       ",cmd_none_r_step_m,cmd_none_r_accel,exec_comp_r_step_m,exec_comp_r_accel,joint_step_ratio_comp,joint_step_ratio_none"
       ",max_jump_m,restarts_late";
  for (const ReportChannel& c : reportChannels()) {
    const std::string n = std::string(kChannelTable[c.channel].name);
    o << ",comp_" << n << ",nocomp_" << n << ",exec_comp_" << n << ",exec_nocomp_" << n;
  }
  o << "\n";
  for (const auto& r : reports) {
    o << r.info.dataset << "," << r.info.split << "," << r.info.task << "," << r.info.scenario << "," << r.info.file << ","
      << r.recognised << "," << r.fallbacks << "," << r.held_ticks << "," << r.min_distance;
    o << "," << r.op[1].step << "," << r.op[1].accel << "," << r.cmd_comp[1].step << "," << r.cmd_comp[1].speed << ","
      << r.cmd_comp[1].accel << "," << r.cmd_comp[1].jerk << "," << r.cmd_comp[1].ticks_over << "," << r.cmd_none[1].step << ","
      << r.cmd_none[1].accel << "," << r.exec_comp[1].step << "," << r.exec_comp[1].accel << "," << r.joint_step_ratio_comp << ","
      << r.joint_step_ratio_none << "," << r.max_jump << "," << r.restarts_late;
    for (const ReportChannel& c : reportChannels())
      o << "," << r.rms_comp[c.channel] << "," << r.rms_nocomp[c.channel] << "," << r.rms_exec_comp[c.channel] << ","
        << r.rms_exec_nocomp[c.channel];
    o << "\n";
  }
  return o.str();
}

std::string traceCsv(const Trace& tr) {
  std::ostringstream o;
  o << "t_s";
  for (const char* series : {"ideal", "delayed", "compensated", "executed"})
    for (int c = 0; c < kChannels; ++c) o << ',' << series << '_' << kChannelTable[c].name;
  o << '\n';
  char buf[32];
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.2f", tr.t[i]);
    o << buf;
    for (const auto* s : {&tr.ideal, &tr.delayed, &tr.compensated, &tr.executed})
      for (int c = 0; c < kChannels; ++c) {
        std::snprintf(buf, sizeof buf, ",%.6g", (*s)[i][c]);
        o << buf;
      }
    o << '\n';
  }
  return o.str();
}

std::string svgPlot(const Trace& tr, const std::string& title, double tau_b) {
  std::ostringstream o;
  const int W = 900, Hp = 200, top = 40, left = 60, gap = 30, panels = 4;
  const int channels[3] = {kRHandX, kRHandY, kRHandZ};
  const char* labels[panels] = {"right hand x [cm]", "right hand y [cm]", "right hand z [cm]",
                                "right hand speed [m/s] (over one 10 ms sample)"};
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << top + panels * (Hp + gap) + 20
    << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n";
  o << "<text x='" << left << "' y='20' font-size='14'>" << title << " (what the operator sees; tau_b = " << tau_b * 1000 << " ms)</text>\n";
  if (tr.t.empty()) return o.str() + "</svg>\n";
  const double t0 = tr.t.front(), t1 = tr.t.back();
  const std::vector<ChannelVector>* series[3] = {&tr.ideal, &tr.delayed, &tr.compensated};
  auto value = [&](int p, const std::vector<ChannelVector>& s, std::size_t i) {
    if (p < 3) return s[i][channels[p]] * 100;
    if (i == 0) return 0.0;
    return (s[i].segment<3>(kRHandX) - s[i - 1].segment<3>(kRHandX)).norm() / std::max(1e-9, tr.t[i] - tr.t[i - 1]);
  };
  for (int p = 0; p < panels; ++p) {
    double lo = 1e300, hi = -1e300;
    for (std::size_t i = 0; i < tr.t.size(); ++i)
      for (const auto* s : series) {
        lo = std::min(lo, value(p, *s, i));
        hi = std::max(hi, value(p, *s, i));
      }
    if (p == 3) lo = 0;
    if (hi - lo < 1e-6) hi = lo + 1;
    const int y0 = top + p * (Hp + gap);
    auto X = [&](double t) { return left + (W - left - 20) * (t - t0) / (t1 - t0); };
    auto Y = [&](double v) { return y0 + Hp - Hp * (v - lo) / (hi - lo); };
    o << "<rect x='" << left << "' y='" << y0 << "' width='" << W - left - 20 << "' height='" << Hp << "' fill='none' stroke='#999'/>\n";
    o << "<text x='" << left + 5 << "' y='" << y0 + 14 << "'>" << labels[p] << "  [" << lo << ", " << hi << "]</text>\n";
    const char* colors[3] = {"black", "#d62728", "#1f77b4"};
    for (int k = 0; k < 3; ++k) {
      o << "<polyline fill='none' stroke='" << colors[k] << "' stroke-width='" << (k == 0 ? 2 : 1.5) << "' points='";
      for (std::size_t i = 0; i < tr.t.size(); i += (p == 3 ? 1 : 2)) o << X(tr.t[i]) << "," << Y(value(p, *series[k], i)) << " ";
      o << "'/>\n";
    }
  }
  const int ly = top + panels * (Hp + gap) + 5;
  o << "<text x='" << left << "' y='" << ly << "'><tspan fill='black'>ideal (operator)</tspan>   <tspan fill='#d62728'>delayed (no "
    << "compensation)</tspan>   <tspan fill='#1f77b4'>compensated (prescient)</tspan>   time axis " << t0 << "-" << t1 << " s</text>\n";
  return o.str() + "</svg>\n";
}

std::string svgHistogram(const std::vector<double>& v, const std::string& title) {
  std::ostringstream o;
  const int W = 700, H = 300, left = 60, bins = 50;
  const double hi = v.empty() ? 1 : tools::quantile(v, 0.999);
  std::vector<int> h(bins, 0);
  for (double x : v) h[static_cast<std::size_t>(std::min(bins - 1.0, std::floor(x / hi * bins)))]++;
  const int mx = *std::max_element(h.begin(), h.end());
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H + 60 << "' font-family='sans-serif' font-size='12'>\n"
    << "<rect width='100%' height='100%' fill='white'/>\n<text x='" << left << "' y='20' font-size='14'>" << title << "</text>\n";
  for (int b = 0; b < bins; ++b) {
    const double bh = mx ? static_cast<double>(H - 40) * h[b] / mx : 0;
    o << "<rect x='" << left + b * (W - left - 20) / bins << "' y='" << 30 + (H - 40) - bh << "' width='" << (W - left - 20) / bins - 1
      << "' height='" << bh << "' fill='#1f77b4'/>\n";
  }
  const double med = tools::quantile(v, 0.5);
  o << "<text x='" << left << "' y='" << H + 10 << "'>0 us</text><text x='" << W - 120 << "' y='" << H + 10 << "'>" << hi
    << " us (p99.9)</text>\n<text x='" << left << "' y='" << H + 35 << "'>" << v.size() << " ticks, median " << med << " us, max "
    << tools::quantile(v, 1.0) << " us</text>\n</svg>\n";
  return o.str();
}

}  // namespace prescient::hil
