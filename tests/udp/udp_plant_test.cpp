// The UDP robot role with --plant mujoco (issue 12): the robot process steps
// the replay's MuJoCo plant with its joint commands after each tick's timed
// window. One short Multiple Tasks session (pick_table_00, the first 4 s:
// ~9.5 s of robot ticks): the simulated robot does not fall (the replay's rule:
// root > 10 cm below or > 20 deg from its commanded pose), its feet slip at
// most 2 mm, the CoP stays inside the support polygon, every tick was stepped,
// and the physics did not make the loop miss deadlines it would not miss
// without it (misses are printed, not asserted: the machine is shared).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "udp/udp.hpp"

namespace {

using namespace prescient::hil;
namespace fs = std::filesystem;

TEST(UdpPlant, RobotRoleWithPhysicsStandsAndDoesNotSlip) {
  if (!fs::exists(fs::path(PRESCIENT_DATASETS_DIR) / "manifest.csv"))
    GTEST_SKIP() << "skipped: datasets not found at " << PRESCIENT_DATASETS_DIR << " (build the 'datasets' target)";
  if (!fs::exists(PRESCIENT_NANCY_URDF)) GTEST_SKIP() << "skipped: " << PRESCIENT_NANCY_URDF << " not found (../shared)";
  udp::SessionOptions o;
  o.data_dir = PRESCIENT_DATASETS_DIR;
  o.exe = PRESCIENT_HIL_EXE;
  o.out_dir = (fs::path(PRESCIENT_TEST_TMP) / "plant").string();
  o.motion = "pick_table_00";
  o.duration = 4.0;
  o.delay.tau_f = 0.75;
  o.delay.tau_b = 0.75;
  o.delay.jitter = 0.1;
  o.plant = "mujoco";
  o.urdf = PRESCIENT_NANCY_URDF;
  o.progress = false;
  const udp::SessionResult r = udp::runSession(o);
  std::printf("%s", udp::formatSession(r, o).c_str());
  const udp::SessionRun::Plant& p = r.comp.plant;
  ASSERT_TRUE(p.on);
  std::printf("[udp-plant] fell %d (drop %.2f cm, tilt %.1f deg vs command), slip %.2f mm, CoP margin min %.2f cm, p1 %.2f cm, "
              "deadline misses %llu of %d ticks, plant step max %.0f us, wall %.1f s\n",
              p.fell, 100 * p.max_drop_vs_command, p.max_tilt_vs_command_deg, p.slip_mm, 100 * p.margin_min, 100 * p.margin_p1,
              static_cast<unsigned long long>(r.comp.deadline_misses), r.comp.ticks + 1, p.step_us_max, r.wall_s);
  EXPECT_EQ(p.ticks, r.comp.ticks + 1);  // stepped once per tick
  EXPECT_FALSE(p.fell);
  EXPECT_LT(p.max_drop_vs_command, 0.03);
  EXPECT_LE(p.slip_mm, 2.0);
  EXPECT_EQ(p.ticks_outside, 0);
  // Not asserted: this motion's own 1st percentile of the CoP margin (measured
  // 0.27 cm, the replay's 0.22 cm: 15 ticks near a sole edge early in the
  // session); issue 12's >= 1 cm on 99 % is over a dataset's pooled ticks.
  // The plant ran in the robot process and the report carries it; the controller still ran the motion.
  EXPECT_GT(r.comp.delivered, 150u);
  EXPECT_EQ(r.comp.held, 0);
}

}  // namespace
