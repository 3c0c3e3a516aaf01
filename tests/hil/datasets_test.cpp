// The generated datasets have the paper's structure (Appendix II): counts per
// dataset/split/primitive, mean durations, test motions that differ from the
// training ones, the IK tracked them; the demonstration reader rejects bad
// files with the file, line and channel named.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>

#include "common/output.hpp"
#include "datasets/datasets.hpp"
#include "prescient/ik/icub_nancy01.hpp"
#include "support/shared_data.hpp"

namespace {

using namespace prescient::hil;
namespace fs = std::filesystem;

const std::vector<std::pair<DemoInfo, Demonstration>>& demos() {
  static const auto all = generateDatasets({});
  return all;
}

TEST(Datasets, CountsMatchThePaper) {
  std::map<std::string, int> n;
  for (const auto& [i, d] : demos()) ++n[i.dataset + "/" + i.split + "/" + i.task];
  for (const char* t : {"bottle_table", "bottle_box"}) {
    EXPECT_EQ(n[std::string("multiple_tasks/train/") + t], 6);
    EXPECT_EQ(n[std::string("multiple_tasks/test/") + t], 10);
  }
  for (const char* t : {"pick_low", "pick_mid", "pick_table", "place_floor", "place_table", "place_container", "place_person"}) {
    EXPECT_EQ(n[std::string("multiple_tasks/train/") + t], 6) << t;
    EXPECT_EQ(n[std::string("multiple_tasks/test/") + t], 3) << t;
  }
  EXPECT_EQ(n["obstacles/train/bottle_reach"], 6);
  EXPECT_EQ(n["obstacles/test/bottle_reach"], 9);
  EXPECT_EQ(n["goals/train/bottle_reach"], 7);
  EXPECT_EQ(n["goals/test/bottle_reach"], 10);
  // Obstacle splits: 3 of 6 training and 5 of 10 test bottle demos with the obstacle.
  int obst_train = 0, obst_test = 0;
  for (const auto& [i, d] : demos())
    if (i.dataset == "multiple_tasks" && i.scenario == "obstacle") (i.split == "train" ? obst_train : obst_test)++;
  EXPECT_EQ(obst_train, 6);   // 3 per bottle primitive
  EXPECT_EQ(obst_test, 10);   // 5 per bottle primitive
}

TEST(Datasets, MeanDurationsNearThePaper) {
  std::map<std::string, std::pair<double, int>> m;
  for (const auto& [i, d] : demos()) {
    std::string group = i.dataset;
    if (i.dataset == "multiple_tasks") group += i.task.rfind("bottle", 0) == 0 ? "/bottle" : (i.task.rfind("pick", 0) == 0 ? "/pick" : "/place");
    if (i.split == "train") {
      m[group].first += i.duration;
      ++m[group].second;
    }
    EXPECT_NEAR(i.duration, (d.time.size() - 1) * 0.01, 1e-9);
  }
  const std::map<std::string, double> paper = {{"multiple_tasks/bottle", 6.1}, {"multiple_tasks/pick", 7.2},
                                               {"multiple_tasks/place", 5.8}, {"obstacles", 6.9}, {"goals", 6.1}};
  for (const auto& [g, want] : paper) {
    const double mean = m[g].first / m[g].second;
    std::printf("[datasets] %-22s mean training duration %.2f s (paper %.1f s)\n", g.c_str(), mean, want);
    EXPECT_NEAR(mean, want, 0.1 * want) << g;
  }
}

TEST(Datasets, TestMotionsDifferFromTrainingAndTheIkTrackedThem) {
  double min_gap = 1e9;
  for (const auto& [ti, td] : demos()) {
    if (ti.split != "test") continue;
    for (const auto& [ri, rd] : demos()) {
      if (ri.split != "train" || ri.dataset != ti.dataset || ri.task != ti.task) continue;
      // Largest difference of the right hand over the common length.
      double gap = 0;
      const std::size_t n = std::min(td.reference.size(), rd.reference.size());
      for (std::size_t k = 0; k < n; ++k)
        gap = std::max(gap, (td.reference[k].segment<3>(6) - rd.reference[k].segment<3>(6)).norm());
      min_gap = std::min(min_gap, gap);
    }
    EXPECT_EQ(ti.held_ticks, 0) << ti.file;
    EXPECT_LT(ti.max_hand_error, 0.03) << ti.file;
  }
  std::printf("[datasets] smallest max-difference between a test motion and a training motion: %.1f mm\n", 1000 * min_gap);
  EXPECT_GT(min_gap, 0.005);
  // Measured 17.40 mm (place_floor test 02 vs train 05) before and after the
  // posture layer: it draws from its own generator, so the right hand's
  // references are bit-identical to what they were without it.
  EXPECT_GE(min_gap, 0.0174);
}

// Every one of the 20 reference channels moves in every synthetic dataset:
// over a dataset's demos, the median of the per-demo ranges (max - min) is
// more than 5x the range that the sensor noise alone gives a demo (~6 sigma
// for ~600 samples: measured 5-8 sigma on the channels that used to be still),
// and no demo's range is below 5 sigma.
TEST(Datasets, EveryChannelMovesWellAboveTheNoise) {
  using namespace prescient::controller;
  const DatasetRanges ranges = channelRanges(demos());
  ASSERT_EQ(ranges.size(), 3u);
  for (const auto& [name, rows] : ranges) {
    ASSERT_EQ(rows.size(), static_cast<std::size_t>(kChannels));
    for (int c = 0; c < kChannels; ++c) {
      const ChannelRange& r = rows[static_cast<std::size_t>(c)];
      // An independent count of the same medians from the raw references.
      std::vector<double> own;
      for (const auto& [i, d] : demos()) {
        if (i.dataset != name) continue;
        double lo = 1e300, hi = -1e300;
        for (const auto& y : d.reference) {
          lo = std::min(lo, y[c]);
          hi = std::max(hi, y[c]);
        }
        own.push_back(hi - lo);
      }
      std::sort(own.begin(), own.end());
      EXPECT_EQ(r.median_range, own[own.size() / 2]) << name << " " << kChannelTable[c].name;
      EXPECT_EQ(r.noise, channelNoise(c));
      std::printf("[datasets] %-15s %-15s median range %8.4f = %5.0f sigma (min %6.0f sigma)\n", name.c_str(), kChannelTable[c].name,
                  r.median_range, r.median_range / r.noise, r.min_range / r.noise);
      EXPECT_GT(r.median_range, 5 * 6 * r.noise) << name << " " << kChannelTable[c].name;
      EXPECT_GT(r.min_range, 5 * r.noise) << name << " " << kChannelTable[c].name;
    }
  }
}

// The joint references stay inside the robot's joint limits with a margin,
// and the IK realises them (and the hands, and CoM x): its RMS error per
// channel is a small fraction of how much the channel moves. (CoM y is not an
// IK task, only the support polygon bounds it; waist z is a soft task.)
TEST(Datasets, JointReferencesInsideTheLimitsAndRealisedByTheIk) {
  using namespace prescient::controller;
  namespace gen = prescient::generated::icub_nancy01;
  int joint_of[kChannels];
  ASSERT_TRUE(postureJointMap<prescient::kinematics::NancyRobot>(joint_of));
  constexpr double kMargin = 0.05;  // [rad]
  for (const auto& [i, d] : demos())
    for (const auto& y : d.reference)
      for (int c = 0; c < kChannels; ++c) {
        if (joint_of[c] < 0) continue;
        const auto& J = gen::kJointTable[joint_of[c]];
        ASSERT_GE(y[c], J.lower + kMargin) << i.file << " " << kChannelTable[c].name;
        ASSERT_LE(y[c], J.upper - kMargin) << i.file << " " << kChannelTable[c].name;
      }
  for (const auto& [name, rows] : channelRanges(demos()))
    for (int c = 0; c < kChannels; ++c) {
      if (c == kComY || c == kWaistZ) continue;
      const ChannelRange& r = rows[static_cast<std::size_t>(c)];
      EXPECT_LT(r.median_ik_rms, 0.2 * r.median_range) << name << " " << kChannelTable[c].name;
    }
}

TEST(Datasets, WrittenFilesReadBackAndSpecsListTrainingOnly) {
  const fs::path out = fs::path(PRESCIENT_TEST_TMP) / "ds";
  fs::remove_all(out);
  std::vector<std::pair<DemoInfo, Demonstration>> some(demos().begin(), demos().begin() + 6);
  writeDatasets(out.string(), some);
  const Demonstration back = readDemo((out / some[0].first.file).string());
  ASSERT_EQ(back.time.size(), some[0].second.time.size());
  EXPECT_EQ(back.reference.back(), some[0].second.reference.back());  // round-trip exact
  EXPECT_EQ(back.joints.back(), some[0].second.joints.back());
  std::ifstream spec(out / "multiple_tasks.spec");
  std::string text((std::istreambuf_iterator<char>(spec)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("task bottle_table multiple_tasks/train/bottle_table_00.csv"), std::string::npos) << text;
  EXPECT_EQ(text.find("/test/"), std::string::npos);
  std::ifstream report(out / "report.txt");
  const std::string r((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
  EXPECT_NE(r.find("== multiple_tasks =="), std::string::npos) << r;
  EXPECT_NE(r.find("r_shoulder_yaw"), std::string::npos) << r;
}

void expectBadFile(const std::string& name, const std::string& contents, const std::string& must_contain) {
  const fs::path d = fs::path(PRESCIENT_TEST_TMP) / "bad";
  fs::create_directories(d);
  const fs::path f = d / (name + ".csv");
  std::ofstream(f) << contents;
  try {
    readDemo(f.string());
    ADD_FAILURE() << name << ": accepted";
  } catch (const prescient::codegen::CodegenError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(f.string()), std::string::npos) << what;
    EXPECT_NE(what.find(must_contain), std::string::npos) << name << ": " << what;
    std::printf("[bad demo] %-12s -> %s\n", name.c_str(), what.c_str());
  }
}

TEST(Datasets, ReaderRejectsBadFilesNamingFileLineAndChannel) {
  const Demonstration& good = demos().front().second;
  Demonstration two = good;
  two.time.resize(2);
  two.reference.resize(2);
  two.joints.resize(2);
  const std::string ok = formatDemo(two);
  const std::string header = ok.substr(0, ok.find('\n') + 1);
  std::string row = ok.substr(header.size());
  row = row.substr(0, row.find('\n') + 1);
  // Missing channel: drop "waist_z[m]," from the header.
  std::string missing = ok;
  missing.replace(missing.find("waist_z[m],"), 11, "");
  expectBadFile("missing", missing, "waist_z");
  // Ragged: a row with one field fewer.
  std::string ragged = header + row + row.substr(0, row.rfind(',')) + "\n";
  expectBadFile("ragged", ragged, ":3: ragged row");
  // NaN in l_hand_x (column 5).
  std::string nan_row = row;
  std::size_t pos = 0;
  for (int c = 0; c < 4; ++c) pos = nan_row.find(',', pos) + 1;
  nan_row.replace(pos, nan_row.find(',', pos) - pos, "nan");
  expectBadFile("nan", header + nan_row, ":2: column 4 'l_hand_x[m]': non-finite value 'nan'");
  // Joint outside its limits: r_elbow far past its upper limit.
  std::string limit_row = row;
  const std::string col = "q_r_elbow[rad]";
  int index = 0;
  for (std::size_t p = 0; p < header.find(col); ++p) index += header[p] == ',';
  pos = 0;
  for (int c = 0; c < index; ++c) pos = limit_row.find(',', pos) + 1;
  limit_row.replace(pos, limit_row.find(',', pos) - pos, "3.0");
  expectBadFile("limits", header + limit_row, ":2: column " + std::to_string(index) + " 'q_r_elbow[rad]': 3.0 rad is outside the joint limits");
  expectBadFile("empty", "", ":1:");
}

}  // namespace

// ---- retargeting (S2) on a synthetic human with a known answer ----
#include "datasets/retarget.hpp"
#include "prescient/ik/icub_nancy01.hpp"

namespace {

XsensFrame standingHuman() {
  XsensFrame f;
  const double z[23] = {1.00, 1.10, 1.20, 1.30, 1.40, 1.55, 1.65, 1.50, 1.50, 1.20, 0.95, 1.50, 1.50, 1.20, 0.95,
                        1.00, 0.55, 0.10, 0.02, 1.00, 0.55, 0.10, 0.02};
  for (int s = 0; s < 23; ++s) {
    double y = 0;
    if (s >= kRightShoulder && s <= kRightHand) y = s == kRightShoulder ? -0.05 : -0.20;
    if (s >= kLeftShoulder && s <= kLeftHand) y = s == kLeftShoulder ? 0.05 : 0.20;
    if (s >= kRightUpperLeg && s <= kRightToe) y = -0.10;
    if (s >= kLeftUpperLeg && s <= kLeftToe) y = 0.10;
    f.position[s] = Eigen::Vector3d(0, y, z[s]);
    f.orientation[s] = Eigen::Quaterniond::Identity();
  }
  return f;
}

TEST(Retargeting, SyntheticPoseGivesTheKnownAnswer) {
  namespace gen = prescient::generated::icub_nancy01;
  using namespace prescient::controller;
  const XsensFrame f0 = standingHuman();
  XsensFrame f1 = f0;
  // Trunk bends forward 20 deg (about the human's left axis, +y): T8 and
  // everything above it rotate with it, so the neck angle is unchanged.
  const Eigen::Quaterniond bend(Eigen::AngleAxisd(20 * M_PI / 180, Eigen::Vector3d::UnitY()));
  for (int s : {kT8, kNeck, kHead, kRightShoulder, kRightUpperArm, kLeftShoulder, kLeftUpperArm, kLeftForeArm, kLeftHand})
    f1.orientation[s] = bend;
  // Right forearm flexes 30 deg more than its upper arm (about the right axis, -y).
  f1.orientation[kRightUpperArm] = bend;
  f1.orientation[kRightForeArm] = bend * Eigen::Quaterniond(Eigen::AngleAxisd(30 * M_PI / 180, -Eigen::Vector3d::UnitY()));
  f1.orientation[kRightHand] = f1.orientation[kRightForeArm];
  // The right hand moves 10 cm forward.
  f1.position[kRightHand] += Eigen::Vector3d(0.10, 0, 0);
  const std::vector<XsensFrame> frames = {f0, f1, f1};
  RetargetOptions o;
  o.rate_in_hz = 100;
  const auto y = retarget(frames, o);
  ASSERT_GE(y.size(), 2u);
  const ChannelVector& a = y.front();
  const ChannelVector& b = y[1];
  const double deg = 180 / M_PI;
  std::printf("[retarget] torso_pitch %+.2f deg, r_elbow %+.2f deg, neck_pitch %+.2f deg, r_hand d = (%+.4f %+.4f %+.4f) m\n",
              (b[kTorsoPitch] - a[kTorsoPitch]) * deg, (b[kRElbow] - a[kRElbow]) * deg, (b[kNeckPitch] - a[kNeckPitch]) * deg,
              b[kRHandX] - a[kRHandX], b[kRHandY] - a[kRHandY], b[kRHandZ] - a[kRHandZ]);
  EXPECT_NEAR((b[kTorsoPitch] - a[kTorsoPitch]) * deg, 20.0, 0.01);  // forward flexion is +torso_pitch on iCub
  EXPECT_NEAR((b[kNeckPitch] - a[kNeckPitch]) * deg, 0.0, 1e-9);
  EXPECT_NEAR((b[kTorsoRoll] - a[kTorsoRoll]) * deg, 0.0, 1e-3);  // URDF rpy 1.5708 ~ pi/2
  // The elbow axis of the iCub at home is not exactly lateral (the arm is
  // abducted 30 deg): the flexion projects onto it with cos(angle) > 0.8.
  EXPECT_GT((b[kRElbow] - a[kRElbow]) * deg, 24.0);
  EXPECT_LE((b[kRElbow] - a[kRElbow]) * deg, 30.0 + 1e-9);
  // Hands: 0.4 x 10 cm forward = 4 cm along the robot's -x.
  EXPECT_NEAR(b[kRHandX] - a[kRHandX], -0.04, 1e-12);
  EXPECT_NEAR(b[kRHandY] - a[kRHandY], 0.0, 1e-12);
  EXPECT_NEAR(b[kLHandX] - a[kLHandX], 0.0, 1e-12);
  // A symmetric human puts the CoM between the robot's feet.
  prescient::kinematics::NancyKinematics k;
  (void)k.update({}, prescient::ik::homePosture());
  const double mid_y = 0.5 * (k.framePose(gen::kFrameLeftSole).p.y() + k.framePose(gen::kFrameRightSole).p.y());
  EXPECT_NEAR(a[kComY], mid_y, 1e-9);
}

TEST(Retargeting, HumanComIsMassWeighted) {
  XsensFrame f = standingHuman();
  const Eigen::Vector3d c = humanCom(f);
  EXPECT_NEAR(c.y(), 0.0, 1e-12);      // symmetric
  EXPECT_GT(c.z(), 0.8);               // around the pelvis for a standing human
  EXPECT_LT(c.z(), 1.2);
  for (auto& p : f.position) p += Eigen::Vector3d(0.3, 0.0, 0.0);
  EXPECT_NEAR(humanCom(f).x(), c.x() + 0.3, 1e-12);
}

TEST(Retargeting, RealRecordingsRetargetAndTrack) {
  const std::string dir = prescient::test::sharedPath("demos/PutasideBox");
  if (dir.empty()) GTEST_SKIP() << "skipped: model not found: demos/PutasideBox";
  DatasetOptions o;
  o.xsens_dir = dir;
  // Only the real dataset: filter the (cached) synthetic ones out by generating it alone.
  const auto frames = readXsensSegments(dir + "/p1.csv");
  const auto refs = retarget(frames, {});
  EXPECT_NEAR((refs.size() - 1) / 100.0, (frames.size() - 1) / 60.0, 0.011);
  for (const auto& y : refs) ASSERT_TRUE(y.allFinite());
}

}  // namespace
