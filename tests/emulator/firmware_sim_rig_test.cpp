// End to end on the `firmware-sim` rig: `rig run --rig firmware-sim` starts rig-firmware-sim,
// which runs the real table_controller and imu_streamer ELFs in simavr behind two ptys; the host
// drives them over the serial protocol exactly as on a bench. The same scenario and seed on the
// `sim` rig is the reference. Each run takes its real duration (the emulator is paced to the wall
// clock), about 10 s per scenario.
//
// How close the two scores are, and why they differ at all:
// - the table's ground truth on firmware-sim is what the firmware reports it executed (step
//   counts between MOTION_START and MOTION_DONE, stamped by its clock), not the sim's analytic
//   trajectory, and the carriage follows the steps through the emulator's 20 Hz compliance;
// - the IMU samples are stamped by the streamer's own clock (+50 ppm crystal) and mapped to the
//   host's time base by the fitted clock map; the emulator runs slower than real time on this
//   machine (1-3 % unloaded, more under load), and the time base of the recording is the
//   host's clock, so frequencies measured on firmware-sim read low by the fitted drift
//   (docs/emulator.md); the shaker test checks the error against that drift.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "support/rig_command.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json run_record(const std::string& scenario, const std::string& rig, const fs::path& out) {
  const auto r = rig_test::run_rig("run " + std::string(RIG_SOURCE_DIR) + "/scenarios/thesis/" + scenario +
                                       " --rig " + rig + " --results " + out.string() + " --no-db --json",
                                   /*with_stderr=*/false);
  EXPECT_NE(r.exit_code, 3) << "the " << rig << " rig failed: " << r.output.substr(0, 2000);
  return json::parse(r.output.substr(r.output.find('{')));
}

/// The table clock's fitted drift (host seconds per device second minus one) from the record.
double table_drift(const json& rec) {
  const std::string clock = rec["rig"]["info"]["table.clock"].get<std::string>();
  return std::stod(clock.substr(clock.find("drift_ppm ") + 10)) * 1e-6;
}

/// The scores are comparable only while the emulator keeps close to real time: the recording's
/// time base is the host clock (docs/roadmap.md), so a slower emulator stretches every interval
/// by the drift and the integrated positions by its square. Under a sanitizer or a loaded
/// machine it runs much slower; the link and recording checks still hold there.
constexpr double kComparableDrift = 0.05;

double metric(const json& rec, const char* algorithm, const char* name) {
  return rec["algorithms"][algorithm]["metrics"][name]["value"].get<double>();
}

class FirmwareSimRig : public ::testing::Test {
 protected:
  void SetUp() override {
#ifndef RIG_HAVE_FIRMWARE_ELFS
    GTEST_SKIP() << "the firmware ELFs are not built here (avr-gcc or arduino-core-avr missing)";
#endif
    dir_ = fs::temp_directory_path() / ("rig-fwsim-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

void expect_clean_link(const json& rec) {
  const auto& info = rec["rig"]["info"];
  EXPECT_EQ(rec["rig"]["kind"], "firmware-sim");
  EXPECT_EQ(info["table.firmware"], "table_controller 1.1.0");
  EXPECT_EQ(info["imu.firmware"], "imu_streamer 1.0.0");
  for (const char* link : {"table.link", "imu.link"}) {
    const std::string s = info[link].get<std::string>();
    EXPECT_NE(s.find("crc_errors 0 "), std::string::npos) << s;
    EXPECT_NE(s.find("lost 0 "), std::string::npos) << s;
  }
  EXPECT_EQ(info["imu.index_gaps"], "0");
}

TEST_F(FirmwareSimRig, LinearTableMoveScoresLikeTheSimRig) {
  const json fw = run_record("exp1_x_plus.yaml", "firmware-sim", dir_ / "fw");
  const json sim = run_record("exp1_x_plus.yaml", "sim", dir_ / "sim");
  expect_clean_link(fw);
  ASSERT_NE(fw["outcome"], "ERROR") << fw["reason"];
  // the table executed the commanded 0.2 m: 16000 microsteps at 80 000 per metre
  EXPECT_EQ(fw["steps"][1]["executed"]["step_count"].get<double>(), 16000.0);
  // IMU at 500 Hz of the device's clock over the whole run: no sample missing from the
  // streamer's own counter (expect_clean_link), and the count matches the run's length in
  // device time to 20 % (the drift is a linear fit; the emulator's speed varies within a run)
  const double drift = table_drift(fw);
  const double duration = fw["steps"].back()["end_s"].get<double>() / (1.0 + drift);
  EXPECT_GT(fw["recording"]["imu_samples"].get<double>(), 0.8 * 500.0 * duration);
  if (std::abs(drift) > kComparableDrift)
    GTEST_SKIP() << "the emulator ran " << drift * 100 << " % slower than real time: scores not compared";
  // hikz's final error is the move's length on both rigs (ZVOB zeroes the whole move,
  // docs/thesis-results.md): within 1 cm of each other
  EXPECT_NEAR(metric(fw, "hikz", "final_position_error"), metric(sim, "hikz", "final_position_error"), 1e-2);
  // eskf tracks the move on both: 5 mm on sim; on firmware-sim within 5 cm (the time base)
  EXPECT_LT(metric(sim, "eskf", "final_position_error"), 0.02);
  EXPECT_LT(metric(fw, "eskf", "final_position_error"), 0.05);
  // and beats hikz on both
  EXPECT_LT(metric(fw, "eskf", "final_position_error"), metric(fw, "hikz", "final_position_error"));
}

TEST_F(FirmwareSimRig, ShakingTableDwellScoresLikeTheSimRig) {
  const json fw = run_record("shaker_6_25hz.yaml", "firmware-sim", dir_ / "fw");
  const json sim = run_record("shaker_6_25hz.yaml", "sim", dir_ / "sim");
  expect_clean_link(fw);
  ASSERT_NE(fw["outcome"], "ERROR") << fw["reason"];
  // the structural-monitoring chain finds the dwell's frequency on both rigs; on firmware-sim
  // the host's time base stretches by the emulator's slowdown, which the record reports as the
  // table clock's fitted drift: the frequency reads f / (1 + drift), and must agree with that
  // within 0.05 Hz (the spectrum's resolution over the dwell is about 0.03 Hz)
  EXPECT_LT(std::abs(metric(sim, "shm", "dominant_frequency_error_1")), 0.05);
  const double drift = table_drift(fw);
  if (std::abs(drift) > kComparableDrift)
    GTEST_SKIP() << "the emulator ran " << drift * 100 << " % slower than real time: frequency and strokes not compared";
  const double f = 6.25, expected_error = f / (1.0 + drift) - f;
  EXPECT_NEAR(metric(fw, "shm", "dominant_frequency_error_1"), expected_error, 0.05) << drift;
  // and the estimators' peak-to-peak displacement is within 2 mm of the truth's on both
  for (const char* alg : {"eskf", "ikz_cf"}) {
    EXPECT_LT(std::abs(metric(sim, alg, "peak_to_peak_error_1")), 2e-3) << alg;
    EXPECT_LT(std::abs(metric(fw, alg, "peak_to_peak_error_1")), 2e-3) << alg;
  }
}

TEST_F(FirmwareSimRig, HistoryGroupsItsRunsByTheFirmwareTheBoardsReported) {
  // GIVEN a firmware-sim run written to a results database (the record as the rig wrote it)
  const fs::path db = dir_ / "results.sqlite";
  const auto r = rig_test::run_rig("run " + std::string(RIG_SOURCE_DIR) + "/scenarios/faults/short_move.yaml --rig firmware-sim --results " +
                                       (dir_ / "runs").string() + " --db " + db.string(),
                                   /*with_stderr=*/false);
  ASSERT_NE(r.exit_code, 3) << r.output.substr(0, 2000);
  // WHEN the history is grouped by firmware (the default)
  const auto h = rig_test::run_rig("history -s fault_short_move -a ikz_cf -m final_position_error --db " + db.string());
  EXPECT_EQ(h.exit_code, 0) << h.output;
  // THEN the group is what both boards said in their HELLO, not "(no firmware: ...)"
  EXPECT_NE(h.output.find("table_controller 1.1.0 + imu_streamer 1.0.0"), std::string::npos) << h.output;
  EXPECT_EQ(h.output.find("no firmware"), std::string::npos) << h.output;
}

}  // namespace
