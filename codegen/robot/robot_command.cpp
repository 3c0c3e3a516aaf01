// `prescient-codegen robot --urdf <model.urdf> --package-root <dir> --out <dir>
//   [--name <ns>] [--joint-table <tsv>] [--frame-table <tsv>] [--channel-table <tsv>]
//   [--posture-table <tsv>] [--floating-base <link>] [--pair-samples N] [--seed S]`
// The channel and posture tables (the controller's configuration) default to
// the iCub ones with the default joint table; with another joint table they
// are read only when given (without a channel table the header has no channels).
#include <cctype>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "common/output.hpp"
#include "common/subcommand.hpp"
#include "robot/robot_gen.hpp"

namespace prescient::codegen {
namespace {

int runRobot(const std::vector<std::string>& args) {
  RobotGenOptions o;
  o.joint_table = PRESCIENT_CODEGEN_DATA_DIR "/icub_joints.tsv";
  o.frame_table = PRESCIENT_CODEGEN_DATA_DIR "/icub_frames.tsv";
  std::string out, name;
  bool joint_table_given = false, channel_table_given = false, posture_table_given = false;
  // A whole non-negative decimal number, at most `max`.
  auto count = [](const std::string& opt, const std::string& v, long long max) -> long long {
    long long x = -1;
    const auto res = std::from_chars(v.data(), v.data() + v.size(), x);
    if (res.ec != std::errc() || res.ptr != v.data() + v.size() || x < 0 || x > max)
      throw CodegenError("option " + opt + ": '" + v + "' is not a whole number in [0, " + std::to_string(max) + "]");
    return x;
  };
  for (std::size_t i = 0; i < args.size(); ++i) {
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw CodegenError("option " + args[i] + " needs a value");
      return args[++i];
    };
    const std::string& a = args[i];
    if (a == "--urdf") o.urdf = value();
    else if (a == "--package-root") o.package_root = value();
    else if (a == "--out") out = value();
    else if (a == "--name") name = value();
    else if (a == "--joint-table") { o.joint_table = value(); joint_table_given = true; }
    else if (a == "--channel-table") { o.channel_table = value(); channel_table_given = true; }
    else if (a == "--posture-table") { o.posture_table = value(); posture_table_given = true; }
    else if (a == "--frame-table") o.frame_table = value();
    else if (a == "--floating-base") o.floating_base = value();
    else if (a == "--pair-samples") o.pair_samples = static_cast<int>(count(a, value(), 10000000));
    else if (a == "--seed") o.seed = static_cast<unsigned long long>(count(a, value(), std::numeric_limits<long long>::max()));
    else throw CodegenError("unknown option '" + a + "' (see --help of prescient-codegen)");
  }
  if (o.urdf.empty() || out.empty())
    throw CodegenError("usage: prescient-codegen robot --urdf <model.urdf> --package-root <dir> --out generated/<name>/");
  if (!joint_table_given && !channel_table_given) o.channel_table = PRESCIENT_CODEGEN_DATA_DIR "/icub_channels.tsv";
  if (!joint_table_given && !posture_table_given) o.posture_table = PRESCIENT_CODEGEN_DATA_DIR "/icub_posture.tsv";
  if (o.package_root.empty()) o.package_root = std::filesystem::path(o.urdf).parent_path().string();
  const bool name_given = !name.empty();
  if (name.empty()) name = std::filesystem::path(out).lexically_normal().filename().string();
  if (name.empty()) name = std::filesystem::path(out).lexically_normal().parent_path().filename().string();
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  // The namespace prescient::generated::<name> (F9): "--out gen/int" or "--out 3d" must not get through.
  if (!isCppIdentifier(name))
    throw CodegenError("namespace '" + name + "' (from " + (name_given ? "--name" : "--out") +
                       ") is not a usable C++ identifier: letters, digits and '_', not starting with a digit, no '__', not a keyword");

  GenRobot robot = buildRobot(o);
  std::vector<InputFile> inputs;
  for (const auto& [n, sha] : robot.inputs) inputs.push_back({n, sha});
  const std::string header = emitRobotHeader(robot, name, banner("prescient-codegen robot", inputs));
  const std::string report = emitRobotReport(robot);
  writeOutputAtomically(out, {{"robot.hpp", header}, {"report.md", report}});
  const PairReport& p = robot.pair_report;
  std::printf("%s: %zu joints, %zu bodies, %zu frames, %zu capsules; collision pairs: %d candidates, removed %d same-body, "
              "%d adjacent, %d in contact at home, %d never within %.0f cm; kept %d\n",
              robot.name.c_str(), robot.joints.size(), robot.bodies.size(), robot.frames.size(), robot.capsules.size(),
              p.candidates, p.same_body, p.adjacent, p.home_contact, p.never_close, o.pair_distance * 100, p.kept);
  return 0;
}

const tools::Subcommand kRobot{"robot", "URDF + meshes -> generated/<name>/robot.hpp (kinematics, capsules, pairs)", &runRobot};

}  // namespace
}  // namespace prescient::codegen
