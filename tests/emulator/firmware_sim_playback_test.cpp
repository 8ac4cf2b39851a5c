// End to end, a ground-motion playback on the `firmware-sim` rig: the host streams the El
// Centro 1940 N-S command (its first 8 s, 20 mm peak to peak) as PLAY + PDATA to the real
// table_controller ELF in simavr, whose pulses drive the emulator's shaking-table physics; the
// same scenario and seed on the `sim` rig is the reference (the same stepper and structure
// models, driven by the command directly). About 12 s of wall-clock time (the emulator is paced).
//
// What may differ, and by how much:
// - the pulses: the firmware emits one pulse per crossing of k + 1/2 by the linear interpolation
//   of the samples (tests/firmware/table_playback_test.cpp), so its pulse count is exactly the
//   command's total variation in steps, an oracle computed here from the command;
// - the interpolation: the firmware interpolates the 20 ms samples linearly, the sim rig with
//   Catmull-Rom splines; the two differ by at most about a_max dt^2 / 8 on the platform (the
//   linear chord's sag), and the firmware starts one interval later (sample 0 is reached at dt);
// - the time base: the recording is on the host's clock and the emulator runs slower than real
//   time by the table clock's fitted drift (as in firmware_sim_rig_test.cpp); the strokes come
//   from each rig's physics in its own time and do not depend on it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "rig/io/ground_motion.h"
#include "support/rig_command.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kStepsPerM = 80000.0;  // the shaking table's drive (docs/shaking-table.md)
constexpr double kDurationS = 8.0;
constexpr double kStrokeM = 0.02;

fs::path elcentro_csv() {
#ifdef RIG_SHARED_DATA_DIR
  return fs::path(RIG_SHARED_DATA_DIR) / "elcentro_1940" / "elcentro_1940_NS.csv";
#else
  return {};
#endif
}

class FirmwareSimPlayback : public ::testing::Test {
 protected:
  void SetUp() override {
#ifndef RIG_HAVE_FIRMWARE_ELFS
    GTEST_SKIP() << "the firmware ELFs are not built here (avr-gcc or arduino-core-avr missing)";
#endif
    if (elcentro_csv().empty() || !fs::exists(elcentro_csv()))
      GTEST_SKIP() << "the El Centro record is in the shared data folder (configure with "
                      "-DRIG_SHARED_DATA_DIR=...)";
    dir_ = fs::temp_directory_path() / ("rig-fwsim-play-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    scenario_ = dir_ / "shaker_elcentro_8s.yaml";
    std::ofstream(scenario_)
        << "schema_version: 1\n"
           "name: shaker_elcentro_8s\n"
           "description: \"shaking table: El Centro 1940 N-S, first 8 s, 20 mm peak-to-peak\"\n"
           "tables:\n  shaker: {stroke_limit_mm: 30}\n"
           "mount: {on: shaker}\n"
           "imu: {accel_range_g: 8, rate_hz: 500}\n"
           "steps:\n"
           "  - rest: {duration_s: 2}\n"
           "  - label: El Centro 1940 N-S\n"
           "    playback:\n"
           "      file: "
        << elcentro_csv().string()
        << "\n"
           "      column: acc_g\n"
           "      unit: g\n"
           "      scale_to_stroke_mm: 20\n"
           "      highpass_hz: 0.1\n"
           "      duration_s: 8\n"
           "  - rest: {duration_s: 1}\n";
  }
  void TearDown() override { fs::remove_all(dir_); }

  json run_record(const std::string& rig, const std::string& out) {
    const auto r = rig_test::run_rig("run " + scenario_.string() + " --rig " + rig + " --results " +
                                         (dir_ / out).string() + " --no-db --json",
                                     /*with_stderr=*/false);
    EXPECT_NE(r.exit_code, 3) << "the " << rig << " rig failed: " << r.output.substr(0, 2000);
    const auto brace = r.output.find('{');
    if (brace == std::string::npos) return json::object();
    return json::parse(r.output.substr(brace));
  }

  fs::path dir_, scenario_;
};

double table_drift(const json& rec) {
  const std::string clock = rec["rig"]["info"]["table.clock"].get<std::string>();
  return std::stod(clock.substr(clock.find("drift_ppm ") + 10)) * 1e-6;
}

const json& playback_step(const json& rec) {
  for (const auto& s : rec["steps"])
    if (s["kind"] == "playback") return s;
  throw std::runtime_error("no playback step in the record");
}

TEST_F(FirmwareSimPlayback, ElCentroPlaybackMovesTheShakerAsOnTheSimRig) {
  // the command as the host computes it (rig/serial/serial_rig.cpp): steps relative to the start
  rig::io::GroundMotionCsvOptions csv;
  csv.accel_column = "acc_g";
  csv.unit = rig::io::AccelUnit::kG;
  const auto record = rig::io::read_ground_motion(elcentro_csv(), csv);
  ASSERT_TRUE(record) << record.error().to_string();
  rig::io::TableCommandSettings cs;
  cs.stroke_m = kStrokeM;
  cs.highpass_hz = 0.1;
  cs.duration_s = kDurationS;
  const auto command = rig::io::to_table_command(record.value(), cs);
  ASSERT_TRUE(command) << command.error().to_string();
  long total_variation = 0, previous = 0;
  for (double x : command.value().x_m) {
    const long s = std::lround((x - command.value().x_m.front()) * kStepsPerM);
    total_variation += std::labs(s - previous);
    previous = s;
  }

  const json fw = run_record("firmware-sim", "fw");
  const json sim = run_record("sim", "sim");
  ASSERT_EQ(fw.value("outcome", "ERROR") == "ERROR", false)
      << fw.value("reason", std::string("no record"));
  ASSERT_EQ(sim.value("outcome", "ERROR") == "ERROR", false)
      << sim.value("reason", std::string("no record"));
  EXPECT_EQ(fw["rig"]["info"]["table.firmware"], "table_controller 1.2.0");
  const std::string link = fw["rig"]["info"]["table.link"].get<std::string>();
  EXPECT_NE(link.find("crc_errors 0 "), std::string::npos) << link;
  EXPECT_NE(link.find("lost 0 "), std::string::npos) << link;

  const json& pf = playback_step(fw);
  const json& ps = playback_step(sim);
  // the firmware executed one pulse per step of the interpolated command, no more, no fewer
  EXPECT_EQ(pf["executed"]["step_count"].get<double>(), static_cast<double>(total_variation));
  // both rigs were given the same command
  EXPECT_NEAR(pf["commanded"]["stroke_m"].get<double>(), ps["commanded"]["stroke_m"].get<double>(),
              1e-9);
  const double fw_stroke = pf["executed"]["stroke_m"].get<double>();
  const double sim_stroke = ps["executed"]["stroke_m"].get<double>();
  const double drift = table_drift(fw);
  std::printf(
      "El Centro 8 s: %ld pulses; top-floor stroke %.3f mm on firmware-sim, %.3f mm on sim "
      "(command %.3f mm); "
      "table clock drift %.0f ppm\n",
      total_variation, fw_stroke * 1e3, sim_stroke * 1e3,
      pf["commanded"]["stroke_m"].get<double>() * 1e3, drift * 1e6);
  // The strokes come from each rig's own physics in its own (device or simulated) time, so the
  // emulator running slower than real time (the drift) does not enter them; it only stretches the
  // host's time base. The structure's top floor moves with the same physics on both rigs; what
  // differs is the platform command, by the linear chord's sag a dt^2 / 8 (a <= the command's
  // peak acceleration) plus one step, and a delay of one interval (no effect on a stroke). The
  // structure is linear, so the top floors differ by its response to that difference: bound the
  // stroke difference by twice the difference (both extremes) times an amplification taken as
  // 1 + the top floor's stroke over the command's (conservative: the sag's content sits at the
  // 50 Hz sample rate and above, far above the structure's modes, where it is attenuated).
  const double dt = command.value().dt_s;
  const double sag = command.value().peak_accel_mps2 * dt * dt / 8.0 + 1.0 / kStepsPerM;
  const double gain = 1.0 + sim_stroke / pf["commanded"]["stroke_m"].get<double>();
  const double bound = 2.0 * sag * gain;
  std::printf("bound %.3f mm (chord sag %.3f mm at %.2f m/s^2, gain %.2f)\n", bound * 1e3,
              sag * 1e3, command.value().peak_accel_mps2, gain);
  EXPECT_NEAR(fw_stroke, sim_stroke, bound);
}

}  // namespace
