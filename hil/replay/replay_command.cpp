// `prescient-hil replay --dataset multiple_tasks --tau-f 750ms --tau-b 750ms
//    [--jitter 100ms] [--loss p] [--duplicate p] [--seed s] [--estimate-tau-b]
//    [--tau-b-link MEAN[,STD]] [--measure-tau-b]
//   --tau-b-link: the true return delay of the feedback stream (default: = --tau-b);
//     the operator is scored at its mean. --measure-tau-b: the robot measures
//     tau_b over the feedback channel (until enough echoes: --tau-b).
//    [--data <datasets dir>] [--out <report dir>] [--limit N] [--trace index]
//    [--plant mujoco [--urdf <model.urdf>]] [--oracle none|recognition|timing [--oracle-alpha true|grid]] [--observation-std m]`
//   --oracle (a diagnostic, oracle.hpp): the compensated run's engine is given the
//     motion's labelled task and true alpha (timing: and t0 = its true start).
//   --observation-std <m> (diagnostic): the compensated run's ProMP conditions with this
//     observation std (S20) instead of the controller's 2 cm.
// Runs every test motion of the dataset through the simulated network into the
// real runtime controller (compensation and plain delayed teleoperation) and
// prints the Table S2-style report; writes CSV tables and SVG plots. With
// --plant mujoco a simulated iCub (hil/plant) plays the robot: its posture is
// the executed one, and the report adds the physics (plant_report.hpp).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "common/output.hpp"
#include "common/subcommand.hpp"
#include "prescient/multiple_tasks/promp_tables.hpp"
#include "plant/mujoco_plant.hpp"
#include "plant/plant_report.hpp"
#include "promp/training.hpp"
#include "replay/replay.hpp"

namespace prescient::hil {
namespace {

namespace fs = std::filesystem;

double parseDuration(const std::string& v) {
  // "750ms", "0.75s", "0.75"
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  const std::string unit(end);
  if (end == v.c_str() || !(unit.empty() || unit == "s" || unit == "ms") || !std::isfinite(x) || x < 0)
    throw codegen::CodegenError("bad duration '" + v + "' (e.g. 750ms or 0.75s)");
  return unit == "ms" ? x / 1000.0 : x;
}


void writeFile(const fs::path& p, const std::string& text) {
  std::ofstream o(p);
  o << text;
  if (!o) throw codegen::CodegenError(p.string() + ": cannot write");
}

// The adversarial cases of the physics replay, on one test motion: a 20 cm
// step of the hand reference, a 1 s link freeze followed by the burst, and a
// reference out of the arm's reach.
template <class Sizes>
std::vector<MotionReport> runAdversarial(const promp::PrimitiveSet<Sizes>& set, const char* const* names,
                                         const std::pair<DemoInfo, Demonstration>& demo, const ReplayOptions& o) {
  std::vector<MotionReport> out;
  ReplayStats ignore;
  for (const auto& d : {handStep(demo, 0.5), outsideWorkspace(demo, 0.5)}) {
    auto r = replay(set, names, {d}, o, ignore, nullptr);
    out.insert(out.end(), r.begin(), r.end());
  }
  ReplayOptions f = o;
  f.delay.freeze_at = 0.5 * demo.second.time.back() + o.delay.tau_f;  // mid-motion, robot time
  f.delay.freeze_s = 1.0;
  auto frozen = demo;
  frozen.first.scenario = "adv_freeze";
  frozen.first.file += " (1 s link freeze mid-motion, then the burst)";
  auto r = replay(set, names, {frozen}, f, ignore, nullptr);
  out.insert(out.end(), r.begin(), r.end());
  return out;
}

int runReplay(const std::vector<std::string>& args) {
  ReplayOptions o;
  std::string dataset = "multiple_tasks", dir = PRESCIENT_DATASETS_DIR, out_dir;
  int limit = 0;
  std::string plant_name, urdf = PRESCIENT_NANCY_URDF;
  for (std::size_t i = 0; i < args.size(); ++i) {
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw codegen::CodegenError("option " + args[i] + " needs a value");
      return args[++i];
    };
    const std::string& a = args[i];
    if (a == "--dataset") dataset = value();
    else if (a == "--tau-f") o.delay.tau_f = parseDuration(value());
    else if (a == "--tau-b") o.delay.tau_b = parseDuration(value());
    else if (a == "--jitter") o.delay.jitter = parseDuration(value());
    else if (a == "--loss") o.delay.loss = std::stod(value());
    else if (a == "--duplicate") o.delay.duplicate = std::stod(value());
    else if (a == "--seed") o.delay.seed = std::stoull(value());
    else if (a == "--estimate-tau-b") o.delay.estimate_tau_b = true;
    else if (a == "--measure-tau-b") o.delay.measure_tau_b = true;
    else if (a == "--tau-b-link") {
      const std::string v = value();
      const std::size_t comma = v.find(',');
      o.delay.tau_b_link = parseDuration(v.substr(0, comma));
      o.delay.tau_b_link_std = comma == std::string::npos ? 0.0 : parseDuration(v.substr(comma + 1));
    }
    else if (a == "--data") dir = value();
    else if (a == "--out") out_dir = value();
    else if (a == "--limit") limit = std::stoi(value());
    else if (a == "--trace") o.trace_index = std::stoi(value());
    else if (a == "--quiet") o.progress = false;
    else if (a == "--plant") plant_name = value();
    else if (a == "--urdf") urdf = value();
    else if (a == "--oracle") {
      const std::string v = value();
      if (v == "none") o.oracle.mode = Oracle::kNone;
      else if (v == "recognition") o.oracle.mode = Oracle::kRecognition;
      else if (v == "timing") o.oracle.mode = Oracle::kTiming;
      else throw codegen::CodegenError("unknown --oracle '" + v + "' (known: none, recognition, timing)");
    } else if (a == "--oracle-alpha") {
      const std::string v = value();
      if (v != "true" && v != "grid") throw codegen::CodegenError("unknown --oracle-alpha '" + v + "' (known: true, grid)");
      o.oracle.grid_alpha = v == "grid";
    } else if (a == "--observation-std") {
      o.oracle.observation_std = std::stod(value());
      if (!(o.oracle.observation_std > 0 && std::isfinite(o.oracle.observation_std)))
        throw codegen::CodegenError("--observation-std is a std > 0 (m, rad)");
    }
    else throw codegen::CodegenError("unknown option '" + a + "'");
  }
  if (!(o.delay.loss >= 0 && o.delay.loss < 1) || !(o.delay.duplicate >= 0 && o.delay.duplicate < 1))
    throw codegen::CodegenError("--loss and --duplicate are probabilities in [0, 1)");
  if (out_dir.empty()) out_dir = "replay-" + dataset;
  if (!plant_name.empty() && plant_name != "mujoco") throw codegen::CodegenError("unknown plant '" + plant_name + "' (known: mujoco)");
  std::unique_ptr<MujocoPlant> plant;
  if (!plant_name.empty()) {
    plant = std::make_unique<MujocoPlant>(plant::buildMjcf(nancyMjcfOptions(urdf)));
    o.plant = plant.get();
  }
  if (const fs::path spec = fs::path(dir) / (dataset + ".spec"); fs::exists(spec)) {
    // The oracle's true start and duration of a motion: the trainer's rule with its spec's settings.
    const promp::training::Spec sp = promp::training::parseSpec(spec.string());
    o.oracle.onset_speed = sp.onset_speed;
    o.oracle.onset_window = sp.onset_window;
    o.oracle.sample_rate_hz = sp.sample_rate_hz;
  }
  auto tests = loadDatasetSplit(dir, dataset, "test");
  if (limit > 0 && static_cast<int>(tests.size()) > limit) tests.resize(static_cast<std::size_t>(limit));
  ReplayStats stats;
  Trace trace;
  std::vector<MotionReport> reports, mind, adversarial;
  std::vector<std::string> small_names;
  std::vector<const char*> small_cnames;
  std::unique_ptr<promp::PrimitiveSet<SmallSizes>> small;
  if (dataset == "multiple_tasks") {
    namespace mt = generated::multiple_tasks;
    reports = replay(mt::kSet, mt::kTaskNames, tests, o, stats, &trace);
    // The operator changes their mind halfway through a bottle reach.
    for (const auto& t : tests)
      if (t.first.task == "bottle_table" && t.first.scenario == "free") {
        ReplayOptions q = o;
        q.trace_index = -1;
        ReplayStats ignore;
        mind = replay(mt::kSet, mt::kTaskNames, {changeOfMind(t, 0.45)}, q, ignore, nullptr);
        if (plant) adversarial = runAdversarial(mt::kSet, mt::kTaskNames, t, q);
        break;
      }
  } else {
    small = trainOneTaskSet(dir, dataset, small_names);
    for (const auto& n : small_names) small_cnames.push_back(n.c_str());
    reports = replay(*small, small_cnames.data(), tests, o, stats, &trace);
    if (plant) {
      ReplayOptions q = o;
      q.trace_index = -1;
      adversarial = runAdversarial(*small, small_cnames.data(), tests.front(), q);
    }
  }
  const std::string title = "prescient HIL replay, dataset " + dataset;
  std::string text = formatReport(title, reports, o.delay);
  text += formatReachability(reports, o.oracle);
  char line[1024];
  if (!mind.empty()) {
    const MotionReport& m = mind.front();
    std::snprintf(line, sizeof line,
                  "\noperator changes their mind (%s): fall-backs %d (at robot t = %.2f s); right-hand RMS from it (blend back "
                  "included): compensation %.2f cm, no compensation %.2f cm (ratio %.2f); settled (blend done at t = %.2f s): "
                  "%.2f cm vs %.2f cm (ratio %.2f)\n",
                  m.info.file.c_str(), m.fallbacks, m.fallback_time, 100 * m.tail_hand_rms_comp, 100 * m.tail_hand_rms_nocomp,
                  m.tail_hand_rms_nocomp > 0 ? m.tail_hand_rms_comp / m.tail_hand_rms_nocomp : 0.0, m.settled_time,
                  100 * m.settled_hand_rms_comp, 100 * m.settled_hand_rms_nocomp,
                  m.settled_hand_rms_nocomp > 0 ? m.settled_hand_rms_comp / m.settled_hand_rms_nocomp : 0.0);
    text += line;
  }
  std::snprintf(line, sizeof line,
                "\nlink (compensated runs): %llu packets received, %llu delivered (in order or late), %llu of them late (overtaken by jitter: to the "
                "ProMP, not dropped), %llu dropped; ProMP used %llu late observations\ntick (compensated runs, %llu ticks, this machine): "
                "median %.1f us, p99 %.1f us, max %.1f us; overruns (> 1 ms): %llu\n",
                static_cast<unsigned long long>(stats.received), static_cast<unsigned long long>(stats.delivered),
                static_cast<unsigned long long>(stats.late), static_cast<unsigned long long>(stats.dropped),
                static_cast<unsigned long long>(stats.promp_late_used), static_cast<unsigned long long>(stats.ticks), stats.stage[4].quantile(0.5),
                stats.stage[4].quantile(0.99), stats.stage[4].max(), static_cast<unsigned long long>(stats.overruns));
  text += line;
  const char* stage_names[4] = {"link", "promp", "blend", "ik"};
  for (int i = 0; i < 4; ++i) {
    std::snprintf(line, sizeof line, "  stage %-6s median %7.2f us  p99 %7.2f us  max %8.1f us\n", stage_names[i], stats.stage[i].quantile(0.5),
                  stats.stage[i].quantile(0.99), stats.stage[i].max());
    text += line;
  }
  bool plant_ok = true;
  if (plant) {
    text += formatPlantReport(reports, PlantAcceptance{}, &plant_ok);
    text += formatAdversarial(adversarial);
  }
  std::printf("%s", text.c_str());
  fs::create_directories(out_dir);
  writeFile(fs::path(out_dir) / "report.txt", text);
  std::vector<MotionReport> all = reports;
  all.insert(all.end(), mind.begin(), mind.end());
  writeFile(fs::path(out_dir) / "motions.csv", reportCsv(all));
  {
    std::vector<std::string> files;
    std::vector<const PhaseSplit*> splits;
    for (const auto& r : reports) {
      files.push_back(r.info.file);
      splits.push_back(&r.phases);
    }
    writeFile(fs::path(out_dir) / "phases.csv", phaseCsv(files, splits));
  }
  writeFile(fs::path(out_dir) / "hand_xyz.svg", svgPlot(trace, title + ": " + (tests.empty() ? "" : tests.front().first.file), o.delay.tau_b));
  writeFile(fs::path(out_dir) / "trace.csv", traceCsv(trace));
  writeFile(fs::path(out_dir) / "tick_histogram.svg", svgHistogram(stats.tick_us, "per-tick time of the controller [us]"));
  std::printf("wrote %s/{report.txt, motions.csv, hand_xyz.svg, trace.csv, tick_histogram.svg}\n", out_dir.c_str());
  if (plant) {
    std::vector<MotionReport> with_adv = reports;
    with_adv.insert(with_adv.end(), adversarial.begin(), adversarial.end());
    const std::string first = tests.empty() ? "" : tests[static_cast<std::size_t>(std::max(0, o.trace_index)) % tests.size()].first.file;
    writeFile(fs::path(out_dir) / "plant.csv", plantCsv(with_adv));
    writeFile(fs::path(out_dir) / "plant_trace.csv", plantTraceCsv(trace));
    writeFile(fs::path(out_dir) / "root_height.svg", svgRootHeight(trace, first));
    writeFile(fs::path(out_dir) / "cop.svg", svgCop(trace, first));
    writeFile(fs::path(out_dir) / "filmstrip.svg", svgFilmstrip(trace, first));
    std::printf("wrote %s/{plant.csv, plant_trace.csv, root_height.svg, cop.svg, filmstrip.svg}; physics acceptance: %s\n", out_dir.c_str(),
                plant_ok ? "PASS" : "FAIL");
  }
  return 0;
}

const tools::Subcommand kReplay{"replay", "replay a dataset's test motions through the delayed link into the runtime (Table S2)", &runReplay};

}  // namespace
}  // namespace prescient::hil
