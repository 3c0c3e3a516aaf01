#include "plant/plant_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "common/stats.hpp"
#include "prescient/kinematics/icub_nancy01.hpp"

namespace prescient::hil {
namespace {

using namespace controller;
namespace gen = generated::icub_nancy01;

using tools::quantile;

std::string runLine(const char* run, const PlantMetrics& m) {
  char line[640];
  int worst_sat = -1;
  for (int j = 0; j < kPlantJoints; ++j)
    if (m.saturated_joint_ticks[j] > 0 && (worst_sat < 0 || m.saturated_joint_ticks[j] > m.saturated_joint_ticks[worst_sat])) worst_sat = j;
  std::snprintf(line, sizeof line, "  %-5s %-14s vs cmd: drop %4.1f cm tilt %4.1f deg | abs: drop %4.1f cm tilt %4.1f deg%s | slip %5.2f/%5.2f mm lift %5.2f/%5.2f mm | CoP margin min %6.2f p1 %6.2f cm, <0: %d, <1cm: %d of %d | sat %4d (%s) | track rms %.3f max %.2f deg (%s)\n",
                run, m.fell ? (std::string("FELL ") + m.fall_rule + " " + std::to_string(m.fall_time).substr(0, 5) + "s").c_str() : "no fall",
                100 * m.max_drop_vs_command, m.max_tilt_vs_command_deg, 100 * m.max_root_drop, m.max_tilt_deg, m.fell_absolute ? " (abs rule: fall)" : "", m.slip_mm[0], m.slip_mm[1], m.lift_mm[0], m.lift_mm[1], 100 * m.marginMin(), 100 * m.marginQuantile(0.01), m.ticksOutside(),
                m.ticksBelow(0.01), m.ticks, m.saturated_ticks, worst_sat >= 0 ? gen::kJointTable[worst_sat].name : "-",
                m.trackRms() * 180 / M_PI, m.track_max * 180 / M_PI, m.track_max_joint >= 0 ? gen::kJointTable[m.track_max_joint].name : "-");
  return line;
}

struct Pool {
  int motions = 0, runs = 0, falls = 0, falls_absolute = 0, ticks = 0, outside = 0, below = 0, saturated = 0, no_contact = 0;
  double slip = 0, max_tilt = 0, max_tilt_cmd = 0, max_drop_cmd = 0, max_drop = 0, margin_min = 1e9, wall = 0, sim = 0, track_sq = 0, track_max = 0;
  std::vector<double> margins;
  void add(const PlantMetrics& m) {
    ++runs;
    falls += m.fell;
    falls_absolute += m.fell_absolute;
    max_tilt = std::max(max_tilt, m.max_tilt_deg);
    max_tilt_cmd = std::max(max_tilt_cmd, m.max_tilt_vs_command_deg);
    max_drop_cmd = std::max(max_drop_cmd, m.max_drop_vs_command);
    max_drop = std::max(max_drop, m.max_root_drop);
    ticks += m.ticks;
    outside += m.ticksOutside();
    below += m.ticksBelow(0.01);
    saturated += m.saturated_ticks;
    no_contact += m.no_contact_ticks;
    slip = std::max(slip, m.slipMax());
    margin_min = std::min(margin_min, m.marginMin());
    wall += m.wall_s;
    sim += 0.01 * m.ticks;
    track_sq += m.track_sq_sum;
    track_max = std::max(track_max, m.track_max);
    margins.insert(margins.end(), m.margins.begin(), m.margins.end());
  }
};

}  // namespace

std::string formatPlantReport(const std::vector<MotionReport>& reports, const PlantAcceptance& a, bool* ok) {
  std::ostringstream o;
  char line[512];
  o << "\n==== physics plant (MuJoCo): the executed posture simulated ====\n"
       "fall rule: the root more than 10 cm below its commanded height, or tilted > 20 deg away from its commanded orientation "
       "(the commanded root: FK of the tick's joint commands with the left sole where it stood after settling; a commanded lean is "
       "not a fall); abs: the same against the initial root (the absolute rule, printed next to it); slip: max horizontal displacement of "
       "each sole frame (left/right) from where it stood after settling; lift: the same, vertical; CoP from the sole-floor contact "
       "forces, margin = its distance inside the support polygon (hull of the loaded soles' boxes), worst of the 10 physics steps of a "
       "tick; sat: ticks with an actuator at its URDF torque limit (most saturated joint); track: command - simulated joint position "
       "at the end of each tick, RMS over ticks and joints and max (worst joint)\n";
  std::map<std::string, std::vector<const MotionReport*>> groups;
  for (const auto& r : reports)
    if (r.has_plant) groups[reportGroup(r)].push_back(&r);
  for (const auto& [g, rs] : groups) {
    std::snprintf(line, sizeof line, "\n== %s (%zu motions), physics ==\n", g.c_str(), rs.size());
    o << line;
    for (const auto* r : rs) {
      o << r->info.file << "\n" << runLine("comp", r->plant_comp) << runLine("none", r->plant_nocomp);
    }
    std::snprintf(line, sizeof line, "Table S2, executed posture: kinematic (the IK's state) vs physics (MuJoCo), mean over motions\n%-17s %-4s %12s %12s | %12s %12s\n",
                  "channel", "unit", "kin. (comp)", "phys. (comp)", "kin. (none)", "phys. (none)");
    o << line;
    for (const ReportChannel& c : reportChannels()) {
      double k1 = 0, s1 = 0, k2 = 0, s2 = 0;
      for (const auto* r : rs) {
        k1 += r->rms_exec_comp[c.channel] * c.scale;
        s1 += r->rms_sim_comp[c.channel] * c.scale;
        k2 += r->rms_exec_nocomp[c.channel] * c.scale;
        s2 += r->rms_sim_nocomp[c.channel] * c.scale;
      }
      const double n = static_cast<double>(rs.size());
      std::snprintf(line, sizeof line, "%-17s %-4s %12.3f %12.3f | %12.3f %12.3f\n", c.label, c.unit, k1 / n, s1 / n, k2 / n, s2 / n);
      o << line;
    }
  }
  // Acceptance over all motions.
  Pool pool;
  double worst_hand = 0;
  std::string worst_hand_motion;
  double kin_c = 0, sim_c = 0, kin_n = 0, sim_n = 0;
  for (const auto& r : reports) {
    if (!r.has_plant) continue;
    ++pool.motions;
    pool.add(r.plant_comp);
    pool.add(r.plant_nocomp);
    kin_c += handRms(r.rms_exec_comp);
    sim_c += handRms(r.rms_sim_comp);
    kin_n += handRms(r.rms_exec_nocomp);
    sim_n += handRms(r.rms_sim_nocomp);
    for (const auto& [k, s] : {std::pair<double, double>{handRms(r.rms_exec_comp), handRms(r.rms_sim_comp)},
                               {handRms(r.rms_exec_nocomp), handRms(r.rms_sim_nocomp)}})
      if (k > 0 && std::abs(s / k - 1) > worst_hand) {
        worst_hand = std::abs(s / k - 1);
        worst_hand_motion = r.info.file;
      }
  }
  if (pool.motions == 0) return o.str();
  const double p1 = quantile(pool.margins, 1.0 - a.margin_fraction);
  const double ratio_c = kin_c > 0 ? sim_c / kin_c : 0, ratio_n = kin_n > 0 ? sim_n / kin_n : 0;
  const bool pass_fall = pool.falls == 0, pass_slip = pool.slip <= a.max_slip_mm, pass_cop = pool.outside == 0,
             pass_margin = p1 >= a.margin_m, pass_hand = std::abs(ratio_c - 1) <= a.hand_rms_tolerance && std::abs(ratio_n - 1) <= a.hand_rms_tolerance;
  o << "\n== physics acceptance, all " << pool.motions << " motions x 2 runs (compensated, uncompensated) ==\n";
  std::snprintf(line, sizeof line,
                "falls (root > 10 cm below its commanded height or > 20 deg from its commanded orientation): %d of %d runs; max drop %.1f cm, "
                "max tilt %.1f deg vs command [%s: 0]\n",
                pool.falls, pool.runs, 100 * pool.max_drop_cmd, pool.max_tilt_cmd, pass_fall ? "PASS" : "FAIL");
  o << line;
  std::snprintf(line, sizeof line,
                "absolute rule (root > 10 cm below its initial height or tilted > 20 deg from its initial orientation): %d of %d runs; max "
                "drop %.1f cm, max absolute tilt %.1f deg\n",
                pool.falls_absolute, pool.runs, 100 * pool.max_drop, pool.max_tilt);
  o << line;
  std::snprintf(line, sizeof line, "foot slip: max %.3f mm                                    [%s: <= %.1f mm]\n", pool.slip, pass_slip ? "PASS" : "FAIL", a.max_slip_mm);
  o << line;
  std::snprintf(line, sizeof line, "CoP outside the support polygon: %d of %d ticks (min margin %.2f cm; ticks without sole contact %d) [%s: 0]\n",
                pool.outside, pool.ticks, 100 * pool.margin_min, pool.no_contact, pass_cop ? "PASS" : "FAIL");
  o << line;
  std::snprintf(line, sizeof line, "CoP margin 1st percentile (pooled ticks): %.2f cm; ticks below 1 cm: %d (%.2f %%) [%s: >= 1 cm on 99 %%]\n", 100 * p1,
                pool.below, 100.0 * pool.below / std::max(1, pool.ticks), pass_margin ? "PASS" : "FAIL");
  o << line;
  std::snprintf(line, sizeof line,
                "right-hand RMS, physics / kinematic (mean over motions): compensated %.3f (%.2f vs %.2f cm), uncompensated %.3f (%.2f vs "
                "%.2f cm); worst single motion |ratio - 1| = %.3f (%s) [%s: within %.0f %%]\n",
                ratio_c, 100 * sim_c / pool.motions, 100 * kin_c / pool.motions, ratio_n, 100 * sim_n / pool.motions, 100 * kin_n / pool.motions,
                worst_hand, worst_hand_motion.c_str(), pass_hand ? "PASS" : "FAIL", 100 * a.hand_rms_tolerance);
  o << line;
  std::snprintf(line, sizeof line, "torque saturation: %d of %d ticks; joint tracking RMS %.3f deg, max %.2f deg\n", pool.saturated, pool.ticks,
                std::sqrt(pool.track_sq / std::max(1.0, static_cast<double>(pool.ticks) * kPlantJoints)) * 180 / M_PI, pool.track_max * 180 / M_PI);
  o << line;
  std::snprintf(line, sizeof line, "physics speed: %.1f s simulated in %.2f s wall (real-time factor %.1f x, settling included in wall time)\n", pool.sim,
                pool.wall, pool.wall > 0 ? pool.sim / pool.wall : 0.0);
  o << line;
  if (ok) *ok = pass_fall && pass_slip && pass_cop && pass_margin && pass_hand;
  return o.str();
}

std::string formatAdversarial(const std::vector<MotionReport>& cases) {
  std::ostringstream o;
  o << "\n==== adversarial cases with physics ====\n";
  for (const auto& r : cases) {
    char line[512];
    std::snprintf(line, sizeof line, "%s: right-hand RMS kinematic %.2f / physics %.2f cm (comp), %.2f / %.2f cm (none); IK held ticks %d\n",
                  r.info.file.c_str(), 100 * handRms(r.rms_exec_comp), 100 * handRms(r.rms_sim_comp), 100 * handRms(r.rms_exec_nocomp),
                  100 * handRms(r.rms_sim_nocomp), r.held_ticks);
    o << line << runLine("comp", r.plant_comp) << runLine("none", r.plant_nocomp);
  }
  return o.str();
}

std::string plantCsv(const std::vector<MotionReport>& reports) {
  std::ostringstream o;
  o << "dataset,task,scenario,file,run,fell,fall_rule,fall_time_s,max_drop_vs_command_m,max_tilt_vs_command_deg,fell_absolute,max_root_drop_m,max_tilt_deg,slip_left_mm,slip_right_mm,lift_left_mm,"
       "lift_right_mm,cop_margin_min_m,cop_margin_p1_m,ticks_outside,ticks_below_1cm,ticks,no_contact_ticks,saturated_ticks,track_rms_rad,"
       "track_max_rad,track_max_joint,hand_rms_kin_m,hand_rms_sim_m,wall_s\n";
  for (const auto& r : reports) {
    if (!r.has_plant) continue;
    for (int run = 0; run < 2; ++run) {
      const PlantMetrics& m = run == 0 ? r.plant_comp : r.plant_nocomp;
      o << r.info.dataset << ',' << r.info.task << ',' << r.info.scenario << ',' << r.info.file << ',' << (run == 0 ? "comp" : "none") << ','
        << m.fell << ',' << m.fall_rule << ',' << m.fall_time << ',' << m.max_drop_vs_command << ',' << m.max_tilt_vs_command_deg << ',' << m.fell_absolute << ','
        << m.max_root_drop << ',' << m.max_tilt_deg << ',' << m.slip_mm[0] << ','
        << m.slip_mm[1] << ',' << m.lift_mm[0] << ',' << m.lift_mm[1] << ',' << m.marginMin() << ',' << m.marginQuantile(0.01) << ','
        << m.ticksOutside() << ',' << m.ticksBelow(0.01) << ',' << m.ticks << ',' << m.no_contact_ticks << ',' << m.saturated_ticks << ','
        << m.trackRms() << ',' << m.track_max << ',' << (m.track_max_joint >= 0 ? gen::kJointTable[m.track_max_joint].name : "") << ','
        << handRms(run == 0 ? r.rms_exec_comp : r.rms_exec_nocomp) << ',' << handRms(run == 0 ? r.rms_sim_comp : r.rms_sim_nocomp) << ','
        << m.wall_s << '\n';
    }
  }
  return o.str();
}

std::string plantTraceCsv(const Trace& tr) {
  std::ostringstream o;
  o << "t_s,root_x_m,root_y_m,root_z_m,tilt_deg,root_z_command_m,tilt_vs_command_deg,cop_valid,cop_x_m,cop_y_m,margin_m,polygon_size";
  for (int j = 0; j < kPlantJoints; ++j) o << ",q_" << gen::kJointTable[j].name;
  for (int j = 0; j < kPlantJoints; ++j) o << ",cmd_" << gen::kJointTable[j].name;
  o << ",slip_l_x_m,slip_l_y_m,slip_r_x_m,slip_r_y_m,f_l_x_n,f_l_y_n,f_l_z_n,f_r_x_n,f_r_y_n,f_r_z_n,com_x_m,com_y_m,com_z_m,com_command_x_m,com_command_y_m,com_command_z_m";
  for (int j = 0; j < kPlantJoints; ++j) o << ",tau_" << gen::kJointTable[j].name;
  o << '\n';
  char b[64];
  for (const PlantSample& s : tr.plant) {
    std::snprintf(b, sizeof b, "%.2f", s.t);
    o << b;
    for (double v : {s.base.p.x(), s.base.p.y(), s.base.p.z(), s.tilt_deg, s.root_z_command, s.tilt_vs_command_deg}) {
      std::snprintf(b, sizeof b, ",%.6g", v);
      o << b;
    }
    o << ',' << s.cop_valid;
    for (double v : {s.cop.x(), s.cop.y(), s.margin}) {
      std::snprintf(b, sizeof b, ",%.6g", v);
      o << b;
    }
    o << ',' << s.polygon_size;
    for (const PlantJoints* v : {&s.q, &s.command})
      for (int j = 0; j < kPlantJoints; ++j) {
        std::snprintf(b, sizeof b, ",%.6g", (*v)[j]);
        o << b;
      }
    for (int f = 0; f < 2; ++f)
      for (int k = 0; k < 2; ++k) {
        std::snprintf(b, sizeof b, ",%.6g", s.slip[f][k]);
        o << b;
      }
    for (int f = 0; f < 2; ++f)
      for (int k = 0; k < 3; ++k) {
        std::snprintf(b, sizeof b, ",%.6g", s.foot_force[f][k]);
        o << b;
      }
    for (const Eigen::Vector3d* v : {&s.com, &s.com_command})
      for (int k = 0; k < 3; ++k) {
        std::snprintf(b, sizeof b, ",%.6g", (*v)[k]);
        o << b;
      }
    for (int j = 0; j < kPlantJoints; ++j) {
      std::snprintf(b, sizeof b, ",%.6g", s.torque[j]);
      o << b;
    }
    o << '\n';
  }
  return o.str();
}

// ---- plots ----------------------------------------------------------------------

namespace {

std::string svgHead(int w, int h, const std::string& title) {
  std::ostringstream o;
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w << "' height='" << h
    << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n<text x='20' y='20' font-size='14'>" << title
    << "</text>\n";
  return o.str();
}

}  // namespace

std::string svgRootHeight(const Trace& tr, const std::string& title) {
  const int W = 900, H = 300, left = 70, top = 40, pw = W - left - 20, ph = H - top - 40;
  std::ostringstream o;
  o << svgHead(W, H, title + ": root height (physics, compensated run)");
  if (tr.plant.empty()) return o.str() + "</svg>\n";
  const double z0 = tr.plant.front().root_z;
  double lo = z0 - 0.005, hi = z0 + 0.005;
  for (const auto& s : tr.plant) {
    lo = std::min({lo, s.root_z, s.root_z_command});
    hi = std::max({hi, s.root_z, s.root_z_command});
  }
  const double t1 = tr.plant.back().t;
  auto X = [&](double t) { return left + pw * t / t1; };
  auto Y = [&](double z) { return top + ph - ph * (z - lo) / (hi - lo); };
  o << "<rect x='" << left << "' y='" << top << "' width='" << pw << "' height='" << ph << "' fill='none' stroke='#999'/>\n";
  o << "<polyline fill='none' stroke='#1f77b4' stroke-width='1.5' points='";
  for (const auto& s : tr.plant) o << X(s.t) << ',' << Y(s.root_z) << ' ';
  o << "'/>\n<polyline fill='none' stroke='#ff7f0e' stroke-width='1' stroke-dasharray='3 2' points='";
  for (const auto& s : tr.plant) o << X(s.t) << ',' << Y(s.root_z_command) << ' ';
  o << "'/>\n<line x1='" << left << "' x2='" << left + pw << "' y1='" << Y(z0) << "' y2='" << Y(z0) << "' stroke='#999' stroke-dasharray='4 3'/>\n";
  char buf[256];
  std::snprintf(buf, sizeof buf, "<text x='%d' y='%d'>root z [m]: %.4f .. %.4f (initial %.4f, dashed; orange: commanded; a fall is 0.1 m below the commanded); robot time 0 .. %.1f s</text>\n", left,
                H - 12, lo, hi, z0, t1);
  o << buf << "</svg>\n";
  return o.str();
}

std::string svgCop(const Trace& tr, const std::string& title) {
  const int W = 900, H = 760, left = 70, top = 40, side = 440;
  std::ostringstream o;
  o << svgHead(W, H, title + ": centre of pressure vs support polygon (physics, compensated run)");
  if (tr.plant.empty()) return o.str() + "</svg>\n";
  // Top view (x forward up the page, y left to the left), the polygon of the first tick and the CoP path.
  double cx = 0, cy = 0;
  int n = 0;
  for (const auto& s : tr.plant)
    for (int i = 0; i < s.polygon_size; ++i) {
      cx += s.polygon[i].x();
      cy += s.polygon[i].y();
      ++n;
    }
  if (n) {
    cx /= n;
    cy /= n;
  }
  const double span = 0.30;  // m across the panel
  auto PX = [&](double y) { return left + side / 2.0 - side * (y - cy) / span; };
  auto PY = [&](double x) { return top + side / 2.0 - side * (x - cx) / span; };
  o << "<rect x='" << left << "' y='" << top << "' width='" << side << "' height='" << side << "' fill='none' stroke='#999'/>\n";
  for (std::size_t k = 0; k < tr.plant.size(); k += std::max<std::size_t>(1, tr.plant.size() / 8)) {
    const PlantSample& s = tr.plant[k];
    o << "<polygon fill='none' stroke='#2ca02c' stroke-opacity='0.5' points='";
    for (int i = 0; i < s.polygon_size; ++i) o << PX(s.polygon[i].y()) << ',' << PY(s.polygon[i].x()) << ' ';
    o << "'/>\n";
  }
  o << "<polyline fill='none' stroke='#d62728' stroke-width='1' points='";
  for (const auto& s : tr.plant)
    if (s.cop_valid) o << PX(s.cop.y()) << ',' << PY(s.cop.x()) << ' ';
  o << "'/>\n<text x='" << left << "' y='" << top + side + 16
    << "'>top view, 30 cm across (x forward = up, y left = left): <tspan fill='#2ca02c'>support polygon (8 instants)</tspan>, <tspan "
       "fill='#d62728'>CoP</tspan></text>\n";
  // Margin over time.
  const int mt = top + side + 40, mh = H - mt - 40, mw = W - left - 20;
  double lo = 0, hi = 0.02;
  for (const auto& s : tr.plant) {
    lo = std::min(lo, s.margin);
    hi = std::max(hi, s.margin);
  }
  const double t1 = tr.plant.back().t;
  auto X = [&](double t) { return left + mw * t / t1; };
  auto Y = [&](double m) { return mt + mh - mh * (m - lo) / (hi - lo); };
  o << "<rect x='" << left << "' y='" << mt << "' width='" << mw << "' height='" << mh << "' fill='none' stroke='#999'/>\n";
  o << "<line x1='" << left << "' x2='" << left + mw << "' y1='" << Y(0.01) << "' y2='" << Y(0.01) << "' stroke='#ff7f0e' stroke-dasharray='4 3'/>\n";
  o << "<line x1='" << left << "' x2='" << left + mw << "' y1='" << Y(0) << "' y2='" << Y(0) << "' stroke='black'/>\n";
  o << "<polyline fill='none' stroke='#1f77b4' stroke-width='1.2' points='";
  for (const auto& s : tr.plant) o << X(s.t) << ',' << Y(s.margin) << ' ';
  char buf[256];
  std::snprintf(buf, sizeof buf, "'/>\n<text x='%d' y='%d'>CoP margin [cm] over robot time 0 .. %.1f s: %.2f .. %.2f; orange: 1 cm, black: the polygon's edge</text>\n",
                left, H - 12, t1, 100 * lo, 100 * hi);
  o << buf << "</svg>\n";
  return o.str();
}

std::string svgFilmstrip(const Trace& tr, const std::string& title, int instants) {
  const int cell = 180, W = 40 + instants * cell, H = 2 * cell + 90;
  std::ostringstream o;
  o << svgHead(W, H, title + ": filmstrip of the simulated robot (FK), side (x-z) and front (y-z)");
  if (tr.plant.empty()) return o.str() + "</svg>\n";
  auto kin = std::make_unique<kinematics::NancyKinematics>();
  const model::Body* bodies = gen::Robot::bodies();
  const double scale = cell / 1.1;  // px per m (1.1 m tall cells)
  for (int k = 0; k < instants; ++k) {
    const std::size_t i = instants > 1 ? k * (tr.plant.size() - 1) / (instants - 1) : 0;
    const PlantSample& s = tr.plant[i];
    (void)kin->update(s.base, s.q);
    const double floor = std::min(kin->framePose(gen::kFrameLeftSole).p.z(), kin->framePose(gen::kFrameRightSole).p.z());
    for (int view = 0; view < 2; ++view) {
      const double ox = 20 + k * cell + cell / 2.0, oy = 40 + (view + 1) * cell;
      auto P = [&](const Eigen::Vector3d& p) {
        const double h = view == 0 ? p.x() : -p.y();  // side: x to the right; front (seen from ahead): robot's left on the right
        char b[64];
        std::snprintf(b, sizeof b, "%.1f,%.1f", ox + scale * h, oy - scale * (p.z() - floor));
        return std::string(b);
      };
      o << "<line x1='" << 20 + k * cell + 5 << "' x2='" << 20 + (k + 1) * cell - 5 << "' y1='" << oy << "' y2='" << oy << "' stroke='#999'/>\n";
      for (int b = 1; b < gen::kBodies; ++b) {
        const std::string a = P(kin->bodyPose(bodies[b].parent).p), c = P(kin->bodyPose(b).p);
        o << "<polyline fill='none' stroke='#333' stroke-width='2' points='" << a << ' ' << c << "'/>\n";
      }
      for (int f : {gen::kFrameLeftHand, gen::kFrameRightHand}) {
        o << "<polyline fill='none' stroke='" << (f == gen::kFrameRightHand ? "#d62728" : "#1f77b4") << "' stroke-width='2' points='"
          << P(kin->bodyPose(gen::kFrameTable[f].body).p) << ' ' << P(kin->framePose(f).p) << "'/>\n";
      }
      const Eigen::Vector3d c = kin->com();
      o << "<circle cx='" << P(c).substr(0, P(c).find(',')) << "' cy='" << P(c).substr(P(c).find(',') + 1) << "' r='3' fill='#2ca02c'/>\n";
    }
    char buf[96];
    std::snprintf(buf, sizeof buf, "<text x='%d' y='%d'>t = %.2f s</text>\n", 20 + k * cell + 10, 40 + 2 * cell + 30, s.t);
    o << buf;
  }
  o << "<text x='20' y='" << H - 15
    << "'>top row: side view (x forward to the right); bottom row: front view; lines join body origins; red: right hand, blue: left hand, green: CoM</text>\n</svg>\n";
  return o.str();
}

// ---- adversarial motions -----------------------------------------------------------

namespace {
std::pair<DemoInfo, Demonstration> moveHand(const std::pair<DemoInfo, Demonstration>& src, double fraction, const Eigen::Vector3d& by,
                                           double duration, const std::string& scenario, const std::string& what) {
  auto [info, d] = src;
  info.scenario = scenario;
  info.file = info.file + " (" + what + ")";
  const std::size_t n = d.reference.size();
  const std::size_t s = static_cast<std::size_t>(fraction * static_cast<double>(n));
  const ChannelVector at = d.reference[s];
  for (std::size_t i = s; i < n; ++i) {
    const double u = duration > 0 ? std::min(1.0, static_cast<double>(i - s) * 0.01 / duration) : 1.0;
    const double m = u * u * u * (10 - 15 * u + 6 * u * u);
    d.reference[i].segment<3>(kRHandX) = at.segment<3>(kRHandX) + m * by;
  }
  for (int k = 0; k < 300; ++k) {  // then 3 s still there
    d.time.push_back(d.time.back() + 0.01);
    d.reference.push_back(d.reference.back());
    if (!d.joints.empty()) d.joints.push_back(d.joints.back());
  }
  return {info, d};
}
}  // namespace

std::pair<DemoInfo, Demonstration> handStep(const std::pair<DemoInfo, Demonstration>& demo, double fraction) {
  return moveHand(demo, fraction, Eigen::Vector3d(0, 0, 0.20), 0, "adv_step", "20 cm step of the right-hand reference, up");
}

std::pair<DemoInfo, Demonstration> outsideWorkspace(const std::pair<DemoInfo, Demonstration>& demo, double fraction) {
  return moveHand(demo, fraction, Eigen::Vector3d(0.6, 0, 0.2), 1.0, "adv_outside", "right-hand reference 0.6 m forward, 0.2 m up: out of reach");
}

}  // namespace prescient::hil
