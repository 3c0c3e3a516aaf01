// Fuzz target: the robot generator on a URDF (codegen/robot/robot_gen.cpp,
// buildRobot + emitRobotHeader). The input is the URDF; the harness writes a
// joint table naming the URDF's revolute joints (so inputs get past the
// table check), an empty frame table, and a package root holding one small
// valid mesh (package://m.dae). Pair pruning runs on 20 samples.
// Invariants: only CodegenError naming the file; a robot built has finite,
// non-negative masses and finite inertias, joint limits lower <= upper, and
// names that cannot break out of the generated header's string literals (F9).
#include <tinyxml.h>

#include <cmath>
#include <fstream>

#include "common/output.hpp"
#include "fuzz_common.hpp"
#include "host_reader.hpp"
#include "robot/robot_gen.hpp"

using namespace prescient;

namespace {
const char kMesh[] =
    "<?xml version=\"1.0\"?><COLLADA><library_geometries><geometry id=\"g\"><mesh>"
    "<source id=\"p\"><float_array>0 0 0 0.01 0 0 0 0.02 0 0 0 0.03</float_array></source>"
    "<vertices id=\"v\"><input semantic=\"POSITION\" source=\"#p\"/></vertices>"
    "</mesh></geometry></library_geometries></COLLADA>";

void writeFile(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::trunc) << text;
}

bool safeName(const std::string& s) {
  for (const char c : s)
    if (c == '"' || c == '\\' || static_cast<unsigned char>(c) < 0x20) return false;
  return true;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string dir = fuzz::scratchDir();
  static const bool ready = [&] {
    writeFile(dir + "/m.dae", kMesh);
    writeFile(dir + "/frames.tsv", "# none\n");
    return true;
  }();
  (void)ready;
  const std::string text(reinterpret_cast<const char*>(data), size);
  // F7: the URDF's meshes are all the harness's own m.dae, so COLLADA
  // recursion is fuzzed by fuzz_collada, not here.
  const std::string urdf = fuzz::writeInputFile(".urdf", data, size);
  // The joint table: every <joint name=... type="revolute"> of the input, as
  // tinyxml reads it (malformed XML gets an empty table and fails in buildRobot).
  std::string table;
  {
    TiXmlDocument doc;
    doc.Parse(text.c_str());
    if (const TiXmlElement* robot = doc.RootElement())
      for (const TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
        const char* name = j->Attribute("name");
        const char* type = j->Attribute("type");
        if (name && type && std::string(type) == "revolute" && *name && std::string(name).find_first_of(" \t\n\r#") == std::string::npos)
          table += std::string(name) + " 100 0\n";
      }
  }
  writeFile(dir + "/joints.tsv", table);
  codegen::RobotGenOptions o;
  o.urdf = urdf;
  o.package_root = dir;
  o.joint_table = dir + "/joints.tsv";
  o.frame_table = dir + "/frames.tsv";
  o.pair_samples = 20;
  codegen::GenRobot r;
  if (!fuzz::expectOnlyDocumentedErrors<codegen::CodegenError>(urdf, [&] { r = codegen::buildRobot(o); })) return 0;
  for (const auto& b : r.bodies) {
    FUZZ_CHECK(std::isfinite(b.mass) && b.mass >= 0, "body %s mass %g", b.name.c_str(), b.mass);
    FUZZ_CHECK(b.inertia.allFinite() && b.com.allFinite() && b.origin.matrix().allFinite() && b.axis.allFinite(), "body %s",
               b.name.c_str());
  }
  for (const auto& j : r.joints) FUZZ_CHECK(j.lower <= j.upper && std::isfinite(j.lower) && std::isfinite(j.upper), "joint %s", j.name.c_str());
  // F9: names are pasted into the header's string literals unescaped.
  if (!fuzz::masked("F9")) {
    FUZZ_CHECK(safeName(r.name), "robot name '%s' would break the header", r.name.c_str());
    for (const auto& b : r.bodies) FUZZ_CHECK(safeName(b.name), "link name '%s' would break the header", b.name.c_str());
    for (const auto& j : r.joints) FUZZ_CHECK(safeName(j.name), "joint name '%s' would break the header", j.name.c_str());
  }
  std::string header;
  (void)fuzz::expectOnlyDocumentedErrors<codegen::CodegenError>(
      "", [&] { header = codegen::emitRobotHeader(r, "fuzz_robot", "fuzz") + codegen::emitRobotReport(r); });
  return 0;
}
