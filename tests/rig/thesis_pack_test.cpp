// End to end on the sim rig: every scenario of the thesis pack validates, runs, is scored, and
// its files are written and parse.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "rig/runner/scenario_runner.h"
#include "rig/scenario/scenario_loader.h"
#include "rig/sim/sim_rig.h"

namespace fs = std::filesystem;

namespace {
std::vector<std::string> pack() {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(fs::path(RIG_SOURCE_DIR) / "scenarios" / "thesis"))
    if (e.path().extension() == ".yaml") files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  return files;
}
}  // namespace

class ThesisPack : public ::testing::TestWithParam<std::string> {};

TEST_P(ThesisPack, RunsOnTheSimRigAndWritesRecordsThatParse) {
  const fs::path file = fs::path(RIG_SOURCE_DIR) / "scenarios" / "thesis" / GetParam();
  const auto loaded = rig::scenario::load_scenario_file(file);
  ASSERT_TRUE(loaded.ok()) << (loaded.errors().empty() ? "" : loaded.errors().front().to_string());
  const auto& sc = loaded.value();
  rig::sim::SimRig rig;
  rig::runner::RunOptions opt;
  opt.results_dir = fs::temp_directory_path() / ("rig_pack_test_" + std::to_string(::getpid()));
  const auto r = rig::runner::run_scenario(sc, rig, 0, opt);
  EXPECT_NE(r.outcome, "ERROR") << r.record.reason;
  std::ifstream in(r.dir / "record.json");
  const auto rec = nlohmann::json::parse(in);
  for (const auto& alg : sc.algorithms) {
    ASSERT_TRUE(rec["algorithms"].contains(alg)) << alg;
    EXPECT_FALSE(rec["algorithms"][alg]["metrics"].empty()) << alg;
    if (alg != "shm") {
      EXPECT_TRUE(fs::exists(r.dir / ("estimates_" + alg + ".csv")));
    }
  }
  // Every thesis number beside ours names a metric the run produced.
  for (const auto& ref : rec["references"]) {
    const std::string alg = ref["algorithm"], metric = ref["metric"];
    EXPECT_TRUE(rec["algorithms"][alg]["metrics"].contains(metric)) << alg << " " << metric;
  }
  fs::remove_all(r.dir);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, ThesisPack, ::testing::ValuesIn(pack()),
                         [](const auto& param_info) {
                           std::string n = param_info.param.substr(0, param_info.param.size() - 5);
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

namespace {
/// Runs repetitions 0..n-1 of the pack's scenario `name` on the sim rig (no files) and returns
/// |metric| of each of the algorithms asked, per repetition.
std::vector<std::vector<double>> metric_per_repetition(const std::string& name, int n,
                                                       const std::string& metric,
                                                       const std::vector<std::string>& algs) {
  const auto loaded =
      rig::scenario::load_scenario_file(fs::path(RIG_SOURCE_DIR) / "scenarios" / "thesis" / name);
  EXPECT_TRUE(loaded.ok()) << name;
  if (!loaded.ok()) return {};
  const rig::scenario::Scenario& sc = loaded.value();
  rig::runner::RunOptions opt;
  opt.write_files = false;
  std::vector<std::vector<double>> out(algs.size());
  for (int rep = 0; rep < n; ++rep) {
    rig::sim::SimRig rig;
    const auto r = rig::runner::run_scenario(sc, rig, rep, opt);
    EXPECT_NE(r.outcome, "ERROR") << r.record.reason;
    for (std::size_t i = 0; i < algs.size(); ++i)
      out[i].push_back(std::abs(r.record.metric_value(algs[i], metric).value_or(1e9)));
  }
  return out;
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}
}  // namespace

// The shaking table at 4.87 Hz, the frequency closest to the frame's 3.4 Hz first mode: the top
// floor rings through the 5 s rest after the shake, so there is no zero-velocity instant from the
// shake's start to the end of the recording (docs/thesis-results.md). eskf's zero-mean-velocity
// update over windows of that vibration (docs/vibration.md) keeps its final position error below
// hikz's, whose ZVOB calls part of the ring-down rest; without it eskf navigated the 10 s unaided
// and ended 0.14 m off (30-seed mean; hikz 0.07 m).
TEST(ThesisPackShaker, EskfEndsCloserThanHikzAtFourPointEightSevenHertz) {
  const auto m =
      metric_per_repetition("shaker_4_87hz.yaml", 4, "final_position_error", {"eskf", "hikz"});
  ASSERT_EQ(m.size(), 2u);
  for (std::size_t rep = 0; rep < m[0].size(); ++rep) {
    std::printf(
        "[measured] shaker_4_87hz repetition %zu: final position error eskf %.1f mm, hikz "
        "%.1f mm\n",
        rep, 1e3 * m[0][rep], 1e3 * m[1][rep]);
  }
  // Measured over repetitions 0-3: eskf 15.8 mm, hikz 53.7 mm (before the update: eskf 179 mm).
  EXPECT_LT(mean(m[0]), mean(m[1]));
  EXPECT_LT(mean(m[0]), 0.05);
}

// The rotary plate's 90 deg turns with the sim's default compass, which carries a unit's residual
// iron (rig/scenario/imu_error_settings.h): a heading error of about 2 deg that depends on the
// pose and stays while the pose stays, as on real parts. The gyro alone turns to about 8 mrad
// (its 0.5 % scale error), so a compass of that kind cannot make the turn better, and a filter
// that takes its readings as white noise makes it worse: eskf's compass model (hikz/eskf.cpp
// on_mag, correlated error) must keep the turn at the gyro's. Measured over repetitions 0-9:
// eskf 7.85 / 8.05 mrad, strapdown 7.88 / 8.11; with the compass taken as white 12.1 / 11.4.
TEST(ThesisPackPlate, EskfsCompassDoesNotMakeATurnWorseThanTheGyroAlone) {
  for (const char* name : {"exp5_yaw_plus.yaml", "exp6_yaw_minus.yaml"}) {
    const auto m =
        metric_per_repetition(name, 10, "max_abs_yaw_error_turns", {"eskf", "strapdown"});
    ASSERT_EQ(m.size(), 2u);
    const double eskf = mean(m[0]), gyro = mean(m[1]);
    std::printf("[measured] %s repetitions 0-9: turn error eskf %.2f mrad, strapdown %.2f mrad\n",
                name, 1e3 * eskf, 1e3 * gyro);
    EXPECT_LT(eskf, 1.1 * gyro) << name;
  }
}
