// `prescient-hil udp --dataset multiple_tasks --motion <index|name|file> --tau-f 750ms --tau-b 750ms
//    [--jitter 100ms] [--loss p] [--duplicate p] [--seed s] [--estimate-tau-b] [--duration s]
//    [--tau-b-link MEAN[,STD]] [--measure-tau-b]  (the relay delays the robot's feedback by the true return delay)
//    [--plant mujoco [--urdf U]]  (the robot process steps the replay's MuJoCo plant with its commands)
//    [--baseline replay|udp] [--no-rt] [--warm T (0.5ms; 0: off) [--warm-mode dry|touch]] [--probe on|off] [--early-receive on|off] [--huge-pages on|off] [--start-margin s] [--data <datasets dir>] [--out <dir>] [--quiet]`
// The real link over UDP (see udp/udp.hpp): operator, delay relay and robot as
// three processes on loopback; prints the Table S2-style report of the
// session, its comparison with the in-process replay, link counters, deadline
// misses and tick times, and writes it to <out>/report.txt.
// udp-operator, udp-relay, udp-robot: the roles, spawned by `udp` (internal).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "common/output.hpp"
#include "common/subcommand.hpp"
#include "udp/udp.hpp"

namespace prescient::hil::udp {
namespace {

double parseSeconds(const std::string& option, const std::string& v) {
  // "750ms", "0.75s", "0.75"
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  const std::string unit(end);
  if (end == v.c_str() || !(unit.empty() || unit == "s" || unit == "ms") || !std::isfinite(x) || x < 0)
    throw codegen::CodegenError(option + ": bad duration '" + v + "' (e.g. 750ms or 0.75s)");
  return unit == "ms" ? x / 1000.0 : x;
}

double parseProbability(const std::string& option, const std::string& v) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (end == v.c_str() || *end != '\0' || !(x >= 0 && x < 1)) throw codegen::CodegenError(option + ": a probability in [0, 1), not '" + v + "'");
  return x;
}

int runUdp(const std::vector<std::string>& args) {
  SessionOptions o;
  o.data_dir = PRESCIENT_DATASETS_DIR;
#ifdef PRESCIENT_NANCY_URDF
  o.urdf = PRESCIENT_NANCY_URDF;
#endif
  for (std::size_t i = 0; i < args.size(); ++i) {
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw codegen::CodegenError("option " + args[i] + " needs a value");
      return args[++i];
    };
    const std::string& a = args[i];
    if (a == "--dataset") o.dataset = value();
    else if (a == "--motion") o.motion = value();
    else if (a == "--tau-f") o.delay.tau_f = parseSeconds(a, value());
    else if (a == "--tau-b") o.delay.tau_b = parseSeconds(a, value());
    else if (a == "--jitter") o.delay.jitter = parseSeconds(a, value());
    else if (a == "--loss") o.delay.loss = parseProbability(a, value());
    else if (a == "--duplicate") o.delay.duplicate = parseProbability(a, value());
    else if (a == "--seed") {
      const std::string& v = value();
      char* end = nullptr;
      o.delay.seed = std::strtoull(v.c_str(), &end, 10);
      if (end == v.c_str() || *end != '\0') throw codegen::CodegenError("--seed: not an integer: '" + v + "'");
    } else if (a == "--estimate-tau-b") o.delay.estimate_tau_b = true;
    else if (a == "--measure-tau-b") o.delay.measure_tau_b = true;
    else if (a == "--tau-b-link") {
      const std::string& v = value();
      const std::size_t comma = v.find(',');
      o.delay.tau_b_link = parseSeconds(a, v.substr(0, comma));
      o.delay.tau_b_link_std = comma == std::string::npos ? 0.0 : parseSeconds(a, v.substr(comma + 1));
    }
    else if (a == "--duration") o.duration = parseSeconds(a, value());
    else if (a == "--baseline") {
      const std::string& v = value();
      if (v != "replay" && v != "udp") throw codegen::CodegenError("--baseline: replay or udp, not '" + v + "'");
      o.udp_baseline = v == "udp";
    } else if (a == "--no-rt") o.realtime = false;
    else if (a == "--warm") o.warm_us = parseSeconds(a, value()) * 1e6;
    else if (a == "--warm-mode") {
      o.warm_mode = value();
      if (o.warm_mode != "dry" && o.warm_mode != "touch") throw codegen::CodegenError("--warm-mode: dry or touch, not '" + o.warm_mode + "'");
    }
    else if (a == "--probe" || a == "--early-receive" || a == "--huge-pages") {
      const std::string& v = value();
      if (v != "on" && v != "off") throw codegen::CodegenError(a + ": on or off, not '" + v + "'");
      (a == "--probe" ? o.probe : a == "--early-receive" ? o.early_receive : o.huge_pages) = v == "on";
    }
    else if (a == "--start-margin") o.start_margin = parseSeconds(a, value());
    else if (a == "--data") o.data_dir = value();
    else if (a == "--out") o.out_dir = value();
    else if (a == "--quiet") o.progress = false;
    else if (a == "--plant") {
      o.plant = value();
      if (o.plant != "mujoco") throw codegen::CodegenError("--plant: unknown plant '" + o.plant + "' (known: mujoco)");
    } else if (a == "--urdf") o.urdf = value();
    else if (a == "--inject-crash") o.inject_crash = value();  // tests only
    else throw codegen::CodegenError("unknown option '" + a + "'");
  }
  if (o.duration == 0) throw codegen::CodegenError("--duration must be > 0");
  if (o.out_dir.empty()) o.out_dir = "udp-" + o.dataset;
  const SessionResult r = runSession(o);
  const std::string text = formatSession(r, o);
  std::printf("%s", text.c_str());
  const std::filesystem::path report = std::filesystem::path(o.out_dir) / "report.txt";
  std::ofstream out(report);
  out << text;
  if (!out) throw codegen::CodegenError(report.string() + ": cannot write");
  std::printf("wrote %s (and the roles' series, counters and logs next to it)\n", report.string().c_str());
  return 0;
}

const tools::Subcommand kUdp{"udp", "one test motion over a real UDP link in real time (operator, delay relay, robot processes)", &runUdp};
const tools::Subcommand kOperator{"udp-operator", "(internal, spawned by udp) streams the motion at 50 Hz", &operatorMain};
const tools::Subcommand kRelay{"udp-relay", "(internal, spawned by udp) the delay relay", &relayMain};
const tools::Subcommand kRobot{"udp-robot", "(internal, spawned by udp) the 100 Hz controller loop", &robotMain};

}  // namespace
}  // namespace prescient::hil::udp
