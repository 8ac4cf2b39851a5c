// End to end on the `firmware-sim` rig: `rig run --rig firmware-sim` starts rig-firmware-sim,
// which runs the real table_controller and imu_streamer ELFs in simavr behind two ptys; the host
// drives them over the serial protocol exactly as on a bench. The same scenario and seed on the
// `sim` rig is the reference. Each run takes its real duration (the emulator is paced to the wall
// clock), about 10 s per scenario.
//
// The recording's time base is the devices' (protocols/device_time_base.h, docs/serial.md
// "Time base"): the IMU streamer's stamps, the table's events mapped onto them through
// near-simultaneous CLOCK pairs, in seconds of the table controller's clock, which is the
// emulator's physics clock. So the scores do not depend on how fast the emulator ran (it falls
// behind real time on a loaded machine or under a sanitizer); nothing here is gated on its pace.
//
// Why the two rigs' scores differ at all, and what stays:
// - the table controller plans trapezoids; the scenarios ask for S-curves, which the sim rig runs
//   (the record says so: rig.info table.executed_profile);
// - the truth on firmware-sim is what the firmware reports it executed (step counts between
//   MOTION_START and MOTION_DONE, stamped by its clock), and the carriage follows the steps
//   through the emulator's 20 Hz compliance; the virtual MPU-9250 averages that motion over each
//   1 ms internal sample (a point sample aliased the step staircase into a 0.1 m/s^2 bias);
// - the sensor noise falls on other samples (the motions start a few ms later on firmware-sim,
//   after the host's command), so single seeds are not paired: compared over five.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "support/rig_command.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json run_record(const std::string& scenario, const std::string& rig, const fs::path& out,
                int repetition = 0) {
  const auto r =
      rig_test::run_rig("run " + std::string(RIG_SOURCE_DIR) + "/scenarios/thesis/" + scenario +
                            " --rig " + rig + " --repetition " + std::to_string(repetition) +
                            " --results " + out.string() + " --no-db --json",
                        /*with_stderr=*/false);
  EXPECT_NE(r.exit_code, 3) << "the " << rig << " rig failed: " << r.output.substr(0, 2000);
  return json::parse(r.output.substr(r.output.find('{')));
}

/// A rate in ppm from one of the record's "rate_ppm X ..." facts.
double rate_ppm(const json& rec, const char* key) {
  const std::string line = rec["rig"]["info"][key].get<std::string>();
  return std::stod(line.substr(line.find("rate_ppm ") + 9));
}

/// The time of the first sample in the imu.csv of the one run under `out`.
double first_imu_time(const fs::path& out) {
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (e.path().filename() != "imu.csv") continue;
    std::ifstream in(e.path());
    std::string line;
    std::getline(in, line);  // header
    std::getline(in, line);
    return std::stod(line.substr(0, line.find(',')));
  }
  ADD_FAILURE() << "no imu.csv under " << out;
  return 0.0;
}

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
  EXPECT_EQ(info["table.firmware"], "table_controller 1.2.0");
  EXPECT_EQ(info["imu.firmware"], "imu_streamer 1.0.0");
  for (const char* link : {"table.link", "imu.link"}) {
    const std::string s = info[link].get<std::string>();
    EXPECT_NE(s.find("crc_errors 0 "), std::string::npos) << s;
    EXPECT_NE(s.find("lost 0 "), std::string::npos) << s;
  }
  EXPECT_EQ(info["imu.index_gaps"], "0");
  EXPECT_EQ(info["time_base.reference"], "table_controller");
}

/// Both cores busy while it lives: one spinning thread per core (the host's load on a bench PC
/// running other work; tests/tools/with_load.sh does the same for a whole suite).
class BusyCores {
 public:
  BusyCores() {
    const unsigned n = std::max(1u, std::thread::hardware_concurrency());
    for (unsigned i = 0; i < n; ++i)
      threads_.emplace_back([this] {
        volatile double x = 1.0;
        while (!stop_.load(std::memory_order_relaxed)) x = x * 1.0000001 + 1e-9;
      });
  }
  ~BusyCores() {
    stop_ = true;
    for (auto& t : threads_) t.join();
  }
  BusyCores(const BusyCores&) = delete;
  BusyCores& operator=(const BusyCores&) = delete;

 private:
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

TEST_F(FirmwareSimRig, LinearTableMoveScoresLikeTheSimRig) {
  const json fw = run_record("exp1_x_plus.yaml", "firmware-sim", dir_ / "fw");
  const json sim = run_record("exp1_x_plus.yaml", "sim", dir_ / "sim");
  expect_clean_link(fw);
  ASSERT_NE(fw["outcome"], "ERROR") << fw["reason"];
  // the table executed the commanded 0.2 m: 16000 microsteps at 80 000 per metre
  EXPECT_EQ(fw["steps"][1]["executed"]["step_count"].get<double>(), 16000.0);
  // IMU at 500 Hz of the device's clock over the whole run: no sample missing from the
  // streamer's own counter (expect_clean_link), and the count is the run's length on the
  // controller's clock at 500 Hz, plus the tail after the last step (50 ms of the host's before
  // STREAM 0, and its round trip: at most 0.15 s)
  const double duration = fw["steps"].back()["end_s"].get<double>();
  EXPECT_GE(fw["recording"]["imu_samples"].get<double>(), 500.0 * duration - 2.0);
  EXPECT_LE(fw["recording"]["imu_samples"].get<double>(), 500.0 * (duration + 0.15));
  // each rest lasts what the scenario says on the controller's clock (3 s): the first ends where
  // the move is scheduled to start, the last is waited for on that clock
  for (std::size_t k : {0u, 2u}) {
    const double rest =
        fw["steps"][k]["end_s"].get<double>() - fw["steps"][k]["start_s"].get<double>();
    EXPECT_NEAR(rest, 3.0, 1e-6);
  }
  // the IMU streamer's +50 ppm crystal against the table controller's, found through the pairs:
  // over the 8.5 s run the map's drift stays within what its widest kept pair is known to
  // (bound_us: the IMU's CLOCK reply queues behind its 500 Hz frames; measured 2-8 ms, the drift
  // error 0.1-0.4 ms)
  const double rate_error_ppm =
      rate_ppm(fw, "time_base.imu_to_table") - (1e6 / (1.0 + 50e-6) - 1e6);
  const std::string map = fw["rig"]["info"]["time_base.imu_to_table"].get<std::string>();
  const double bound_s = std::stod(map.substr(map.find("bound_us ") + 9)) * 1e-6;
  EXPECT_LT(std::abs(rate_error_ppm) * 1e-6 * duration, std::max(0.5e-3, bound_s))
      << rate_error_ppm << " ppm; " << map;
  // hikz's final error is the move's length on both rigs (ZVOB zeroes the whole move,
  // docs/thesis-results.md): within 1 cm of each other
  EXPECT_NEAR(metric(fw, "hikz", "final_position_error"),
              metric(sim, "hikz", "final_position_error"), 1e-2);
  // eskf tracks the move on both (the five-seed comparison is below), and beats hikz on both
  EXPECT_LT(metric(sim, "eskf", "final_position_error"), 0.02);
  EXPECT_LT(metric(fw, "eskf", "final_position_error"), 0.02);
  EXPECT_LT(metric(fw, "eskf", "final_position_error"), metric(fw, "hikz", "final_position_error"));
}

TEST_F(FirmwareSimRig, TheRecordingDoesNotDependOnTheHostsLoad) {
  // GIVEN exp1 with the same seed on firmware-sim, once on an idle machine and once with every
  // core busy (the emulator then falls behind real time and the host reads its frames late)
  const json idle = run_record("exp1_x_plus.yaml", "firmware-sim", dir_ / "idle");
  json loaded;
  {
    BusyCores load;
    loaded = run_record("exp1_x_plus.yaml", "firmware-sim", dir_ / "loaded");
  }
  ASSERT_NE(idle["outcome"], "ERROR") << idle["reason"];
  ASSERT_NE(loaded["outcome"], "ERROR") << loaded["reason"];
  // THEN every rest lasts its 3 s of the controller's clock in both
  for (const json* r : std::initializer_list<const json*>{&idle, &loaded})
    for (std::size_t k : {0u, 2u}) {
      const double rest =
          (*r)["steps"][k]["end_s"].get<double>() - (*r)["steps"][k]["start_s"].get<double>();
      EXPECT_NEAR(rest, 3.0, 1e-6);
    }
  // AND the move starts where the timeline puts it in both: at the first rest's end, scheduled
  // on the controller's clock (table_controller 1.2.0), its first pulse 11 ms later (the first
  // step from rest at 16 000 steps/s^2, plus the planner's first segment, about 3 ms), whatever
  // the host's latency in sending it
  for (const json* r : std::initializer_list<const json*>{&idle, &loaded}) {
    const double gap =
        (*r)["steps"][1]["start_s"].get<double>() - (*r)["steps"][0]["end_s"].get<double>();
    EXPECT_GE(gap, 0.0);
    EXPECT_LT(gap, 0.025);
  }
  // and the same in both to 0.5 ms: the controller polls a scheduled start from its main loop,
  // so it starts up to one loop iteration late, longer when that iteration handles a command
  // line the host sent at that moment (a CLOCK query) and its housekeeping (measured under
  // ASan with a concurrent build: 0.12 ms apart; under 0.1 ms in the runs without sanitizers)
  EXPECT_NEAR(
      idle["steps"][1]["start_s"].get<double>() - idle["steps"][0]["end_s"].get<double>(),
      loaded["steps"][1]["start_s"].get<double>() - loaded["steps"][0]["end_s"].get<double>(),
      5e-4);
  // AND the move lasts the same on the controller's clock in both (the firmware executed it: to
  // 1 ms), and each recording is its steps on that clock plus the 50 ms tail at 500 Hz: the same
  // samples in both, to the phase of the sample grid against the run's start
  EXPECT_NEAR(
      idle["steps"][1]["end_s"].get<double>() - idle["steps"][1]["start_s"].get<double>(),
      loaded["steps"][1]["end_s"].get<double>() - loaded["steps"][1]["start_s"].get<double>(),
      1e-3);
  // from the recording's first sample (no frame lost, none kept past the cut); that first sample
  // comes within a few sample periods of the run's start: the IMU stream starts at the host's
  // command, and its time is mapped onto the controller's clock by the fitted time base (idle:
  // 2 ms; once under ASan with every core busy and a concurrent test, 4271 samples where
  // 500 Hz times the steps and tail from t = 0 gave 4273.3)
  for (const char* name : {"idle", "loaded"}) {
    const json& r = std::string(name) == "idle" ? idle : loaded;
    const double t0 = first_imu_time(dir_ / name);
    EXPECT_NEAR(r["recording"]["imu_samples"].get<double>(),
                500.0 * (r["steps"].back()["end_s"].get<double>() + 0.05 - t0), 1.0)
        << name;
    EXPECT_GE(t0, 0.0) << name;
    EXPECT_LT(t0, 0.02) << name;
  }
  EXPECT_NEAR(idle["recording"]["imu_samples"].get<double>(),
              loaded["recording"]["imu_samples"].get<double>(), 10.0);
  // AND both score the same: the emulated chip draws its noise afresh at every stream the
  // streamer starts (VirtualMpu9250::restart_noise), so the samples carry the same draw wherever
  // the host's setup put the run's start (before that, the two runs' noise was 36-50 ms apart on
  // the chip's sampling and eskf's errors 0.03-6 mm apart, where seeds span 1.7-8.4 mm). eskf to
  // 1 mm (measured 0.01-0.12 mm apart, 0.43 once under ASan). hikz to 5 mm: its threshold
  // decides to the sample, and the phase of the IMU's sample grid against the move's start is
  // whatever two free-running devices make it, idle or not (six idle runs: 197.0-199.0 mm; idle
  // against loaded 0.2-1.4 mm in the release build, 3.27 mm once under ASan with both cores busy:
  // 197.0 against 200.3)
  EXPECT_NEAR(metric(idle, "eskf", "final_position_error"),
              metric(loaded, "eskf", "final_position_error"), 1e-3);
  EXPECT_NEAR(metric(idle, "hikz", "final_position_error"),
              metric(loaded, "hikz", "final_position_error"), 5e-3);
  for (const json* r : std::initializer_list<const json*>{&idle, &loaded}) {
    EXPECT_LT(metric(*r, "eskf", "final_position_error"), 0.02);
    EXPECT_NEAR(metric(*r, "hikz", "final_position_error"), 0.2, 0.01);
  }
  std::cout << "eskf idle " << metric(idle, "eskf", "final_position_error") * 1e3 << " mm, loaded "
            << metric(loaded, "eskf", "final_position_error") * 1e3 << " mm; hikz idle "
            << metric(idle, "hikz", "final_position_error") * 1e3 << " mm, loaded "
            << metric(loaded, "hikz", "final_position_error") * 1e3 << " mm\n";
  std::cout << "time base idle:   " << idle["rig"]["info"]["time_base.imu_to_table"]
            << ", host map cost " << idle["rig"]["info"]["time_base.composed_rms_us"] << " us\n"
            << "time base loaded: " << loaded["rig"]["info"]["time_base.imu_to_table"]
            << ", host map cost " << loaded["rig"]["info"]["time_base.composed_rms_us"] << " us\n";
}

TEST_F(FirmwareSimRig, EskfAgreesWithTheSimRigOverFiveSeeds) {
  // GIVEN the linear move and the move with a turn, five seeds each, on both rigs
  for (const char* scenario : {"exp1_x_plus.yaml", "exp7_move_turn.yaml"}) {
    double sim_sum = 0.0, fw_sum = 0.0;
    for (int rep = 0; rep < 5; ++rep) {
      const json fw = run_record(scenario, "firmware-sim", dir_ / "fw", rep);
      const json sim = run_record(scenario, "sim", dir_ / "sim", rep);
      ASSERT_NE(fw["outcome"], "ERROR") << fw["reason"];
      const double f = metric(fw, "eskf", "final_position_error"),
                   s = metric(sim, "eskf", "final_position_error");
      std::cout << scenario << " r" << rep << ": eskf sim " << s * 1e3 << " mm, firmware-sim "
                << f * 1e3 << " mm\n";
      // every seed within 2 cm (the worst seen over 10 seeds of each: 8.4 mm)
      EXPECT_LT(f, 0.02) << scenario << " repetition " << rep;
      sim_sum += s;
      fw_sum += f;
    }
    // THEN eskf's mean final error on firmware-sim is within 1.5x or 3 mm of the sim rig's,
    // whichever is larger (measured: exp1 5.0 vs 4.6 mm, exp7 4.5 vs 3.6 mm)
    const double sim_mean = sim_sum / 5.0, fw_mean = fw_sum / 5.0;
    EXPECT_LE(fw_mean, std::max(1.5 * sim_mean, sim_mean + 3e-3)) << scenario;
  }
}

TEST_F(FirmwareSimRig, ShakingTableDwellScoresLikeTheSimRig) {
  const json fw = run_record("shaker_6_25hz.yaml", "firmware-sim", dir_ / "fw");
  const json sim = run_record("shaker_6_25hz.yaml", "sim", dir_ / "sim");
  expect_clean_link(fw);
  ASSERT_NE(fw["outcome"], "ERROR") << fw["reason"];
  // the structural-monitoring chain finds the dwell's frequency on both rigs within 0.05 Hz (the
  // spectrum's resolution over the dwell is about 0.03 Hz), at whatever pace the emulator ran:
  // the recording is on the controller's clock, which the shaker's frequency is made on
  EXPECT_LT(std::abs(metric(sim, "shm", "dominant_frequency_error_1")), 0.05);
  EXPECT_LT(std::abs(metric(fw, "shm", "dominant_frequency_error_1")), 0.05)
      << "table against host: " << rate_ppm(fw, "time_base.table_to_host") << " ppm";
  // and the estimators' peak-to-peak displacement is within 2 mm of the truth's on both
  for (const char* alg : {"eskf", "ikz_cf"}) {
    EXPECT_LT(std::abs(metric(sim, alg, "peak_to_peak_error_1")), 2e-3) << alg;
    EXPECT_LT(std::abs(metric(fw, alg, "peak_to_peak_error_1")), 2e-3) << alg;
  }
}

TEST_F(FirmwareSimRig, HistoryGroupsItsRunsByTheFirmwareTheBoardsReported) {
  // GIVEN a firmware-sim run written to a results database (the record as the rig wrote it)
  const fs::path db = dir_ / "results.sqlite";
  const auto r =
      rig_test::run_rig("run " + std::string(RIG_SOURCE_DIR) +
                            "/scenarios/faults/short_move.yaml --rig firmware-sim --results " +
                            (dir_ / "runs").string() + " --db " + db.string(),
                        /*with_stderr=*/false);
  ASSERT_NE(r.exit_code, 3) << r.output.substr(0, 2000);
  // WHEN the history is grouped by firmware (the default)
  const auto h = rig_test::run_rig(
      "history -s fault_short_move -a ikz_cf -m final_position_error --db " + db.string());
  EXPECT_EQ(h.exit_code, 0) << h.output;
  // THEN the group is what both boards said in their HELLO, not "(no firmware: ...)"
  EXPECT_NE(h.output.find("table_controller 1.2.0 + imu_streamer 1.0.0"), std::string::npos)
      << h.output;
  EXPECT_EQ(h.output.find("no firmware"), std::string::npos) << h.output;
}

}  // namespace
