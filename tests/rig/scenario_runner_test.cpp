#include "rig/runner/scenario_runner.h"

#include <gtest/gtest.h>

#include <fstream>
#include <numbers>

#include "hikz/units.h"
#include "rig/sim/sim_rig.h"

using namespace rig;
namespace fs = std::filesystem;
using hikz::kRadPerDeg;

namespace {
scenario::Scenario x_plus() {
  scenario::Scenario s;
  s.name = "test_x_plus";
  s.tables.linear.present = true;
  s.steps.push_back({"rest", scenario::RestStep{3.0}, {}});
  scenario::MoveStep m;
  m.distance_m = 0.2;
  s.steps.push_back({"X+", m, {}});
  s.steps.push_back({"rest", scenario::RestStep{3.0}, {}});
  return s;
}

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("rig_runner_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}
}  // namespace

TEST(ScenarioRunner, WritesARecordAndSeriesThatParse) {
  auto sc = x_plus();
  sc.limits.push_back({"final_position_error", "eskf", std::nullopt, 0.05, {}});
  sim::SimRig rig;
  runner::RunOptions opt;
  opt.results_dir = temp_dir("files");
  const auto r = runner::run_scenario(sc, rig, 0, opt);
  ASSERT_EQ(r.outcome, "PASS") << rig::record::to_text(r.record);
  std::ifstream f(r.dir / "record.json");
  const auto rec = nlohmann::json::parse(f);
  EXPECT_EQ(rec["schema_version"], runner::kRunRecordSchemaVersion);
  EXPECT_EQ(rec["rig"]["kind"], "sim");
  EXPECT_EQ(rec["steps"].size(), 3u);
  for (const auto& name : sc.algorithms) {
    ASSERT_TRUE(rec["algorithms"].contains(name)) << name;
    EXPECT_TRUE(rec["algorithms"][name]["metrics"].contains("final_position_error"));
    EXPECT_EQ(rec["algorithms"][name]["metrics"]["final_position_error"]["unit"], "m");
    EXPECT_TRUE(fs::exists(r.dir / ("estimates_" + name + ".csv")));
  }
  EXPECT_EQ(rec["algorithms"]["eskf"]["metrics"]["final_position_error"]["verdict"], "PASS");
  // One CSV row per IMU sample, plus the header
  std::ifstream est(r.dir / "estimates_hikz.csv");
  std::string header;
  std::getline(est, header);
  EXPECT_EQ(header.rfind("t,px,py,pz,vx,vy,vz,qw,qx,qy,qz,roll,pitch,yaw,stance,", 0), 0u);
  std::size_t rows = 0;
  for (std::string line; std::getline(est, line);) ++rows;
  EXPECT_EQ(rows, rec["recording"]["imu_samples"].get<std::size_t>());
  fs::remove_all(opt.results_dir);
}

TEST(ScenarioRunner, AMetricOutsideItsLimitFailsTheRunAndAnUnknownMetricIsNamed) {
  auto sc = x_plus();
  sc.algorithms = {"strapdown"};
  sc.limits.push_back({"final_position_error", "strapdown", std::nullopt, 0.001, {}});
  sc.limits.push_back({"no_such_metric", "*", std::nullopt, 1.0, {}});
  sim::SimRig rig;
  runner::RunOptions opt;
  opt.write_files = false;
  const auto r = runner::run_scenario(sc, rig, 0, opt);
  EXPECT_EQ(r.outcome, "FAIL");
  const auto& m = r.record.algorithms.value().at("strapdown").metrics;
  EXPECT_EQ(m.at("final_position_error").verdict, scoring::Verdict::kFail);
  EXPECT_EQ(m.at("no_such_metric").verdict, scoring::Verdict::kMissing);
  EXPECT_NE(r.record.reason.find("no_such_metric"), std::string::npos);
}

TEST(ScenarioRunner, ARigFaultIsAnErrorWithItsReason) {
  auto sc = x_plus();
  sc.steps.front().action = scenario::MoveStep{};  // no opening rest: the rig refuses
  sim::SimRig rig;
  runner::RunOptions opt;
  opt.write_files = false;
  const auto r = runner::run_scenario(sc, rig, 0, opt);
  EXPECT_EQ(r.outcome, "ERROR");
  EXPECT_NE(r.record.reason.find("rest"), std::string::npos);
}

TEST(ScenarioRunner, ScoresTurnsRestsAndZeroVelocityDetection) {
  scenario::Scenario sc;
  sc.name = "test_turn";
  sc.algorithms = {"eskf", "hikz"};
  sc.steps.push_back({"rest", scenario::RestStep{3.0}, {}});
  scenario::TurnStep t;
  t.angle_rad = 90 * kRadPerDeg;
  sc.steps.push_back({"Yaw+", t, {}});
  sc.steps.push_back({"rest", scenario::RestStep{3.0}, {}});
  sim::SimRig rig;
  runner::RunOptions opt;
  opt.write_files = false;
  const auto r = runner::run_scenario(sc, rig, 0, opt);
  const auto rec = rig::record::to_json(r.record);
  const auto& m = rec["algorithms"]["eskf"]["metrics"];
  for (const char* k : {"yaw_error_turn_1", "rest_drift_1", "rest_drift_2", "max_rest_drift",
                        "zero_velocity_precision", "zero_velocity_recall"})
    EXPECT_TRUE(m.contains(k)) << k;
  // A GLRT detector on a still table: it says "rest" only at rest, and most of the rest
  EXPECT_GT(m["zero_velocity_precision"]["value"].get<double>(), 0.95);
  EXPECT_GT(m["zero_velocity_recall"]["value"].get<double>(), 0.8);
  EXPECT_LT(std::abs(m["yaw_error_turn_1"]["value"].get<double>()), 2 * kRadPerDeg);
}

TEST(SimRig, TheStructureRingsDownThroughTheRestAfterAShakeWithoutAVelocityJump) {
  // GIVEN the thesis's 6.25 Hz dwell on the shaking table, then a rest
  scenario::Scenario sc;
  sc.tables.shaker.present = true;
  sc.mount.on = scenario::MountOn::kShaker;
  sc.steps.push_back({"rest", scenario::RestStep{1.0}, {}});
  scenario::SineStep sine;
  sine.frequency_hz = 6.25;
  sine.stroke_m = 0.012;
  sine.cycles = 31;
  sine.ramp_s = 0.3;
  sc.steps.push_back({"6.25 Hz", sine, {}});
  sc.steps.push_back({"rest", scenario::RestStep{5.0}, {}});
  std::vector<StepRecord> steps;
  const kinematics::Trajectory t = sim::trajectory_from_scenario(sc, &steps);
  // THEN the steps keep their commanded times: the sine ends when its command does, and the rest
  // that follows lasts what it was told
  ASSERT_EQ(steps.size(), 3u);
  EXPECT_EQ(steps[1].kind, "sine");
  EXPECT_NEAR(steps[1].end_s - steps[1].start_s, 31 / 6.25, 2e-3);
  EXPECT_EQ(steps[2].kind, "rest");
  EXPECT_NEAR(steps[2].start_s, steps[1].end_s, 1e-12);
  EXPECT_NEAR(steps[2].end_s - steps[2].start_s, 5.0, 2e-3);
  // and the truth is kinematically consistent across the end of the command: the velocity changes
  // only by the integral of the acceleration the IMU is made from. The top floor (first mode
  // 3.4 Hz, zeta 0.02) is still swinging at tens of mm/s when the command ends; stopping the
  // table's physics there made the truth drop that velocity in one sample while no accelerometer
  // sample saw it. The trapezoid over the 1 kHz table samples is good to h^2 |jerk| / 12, far
  // below 0.1 mm/s here.
  const double h = 1e-3;
  double worst = 0.0, swing = 0.0;
  for (double s = steps[1].end_s - 0.5; s < steps[2].start_s + 1.0; s += h) {
    const hikz::MotionState a = t.at(s), b = t.at(s + h);
    worst = std::max(worst, (b.v_n - a.v_n - 0.5 * h * (a.a_n + b.a_n)).norm());
    if (s > steps[2].start_s) swing = std::max(swing, b.v_n.norm());
  }
  EXPECT_LT(worst, 1e-4);
  // and the rest after the shake is a ring-down, not a stop
  EXPECT_GT(swing, 0.01);
}
