// End-to-end: the built `rig` binary on generated CSV files.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/rig_command.h"
#include "support/shaking_table.h"

namespace fs = std::filesystem;

namespace {

using rig_test::CommandRun;

CommandRun run_rig(const std::string& args, bool with_stderr = false) {
  return rig_test::run_rig(args, with_stderr);
}

class AnalyzeShm : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rig_analyze_shm_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  fs::path dir_;
};

// A thesis-like log: time in s and the x-axis accelerometer in g, as the MPU-9250 reports it.
std::string shaking_table_csv(double f_hz, double stroke_m) {
  test_support::ShakingTableOptions o;
  o.frequency_hz = f_hz;
  o.stroke_m = stroke_m;
  const auto rec = test_support::make_shaking_table_record(o);
  std::string csv = "t_s, ax_g, ay_g\n";
  char line[96];
  for (std::size_t i = 0; i < rec.t_s.size(); ++i) {
    std::snprintf(line, sizeof line, "%.4f, %.9f, 0.0\n", rec.t_s[i],
                  rec.acceleration_mps2[i] / 9.80665);
    csv += line;
  }
  return csv;
}

}  // namespace

TEST_F(AnalyzeShm, JsonReportHasTheFrequencyAndStrokeOfTheRecordedRun) {
  // GIVEN a 6.94 Hz, 11.3 mm run logged in g WHEN analysed with --json THEN the numbers are back
  const fs::path csv = write("run.csv", shaking_table_csv(6.94, 0.0113));
  const CommandRun r =
      run_rig("analyze shm --input " + csv.string() + " --accel-column ax_g --unit g --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j.at("status"), "ok");
  EXPECT_NEAR(j.at("sample_rate_hz").get<double>(), 500.0, 1e-6);
  EXPECT_EQ(j.at("samples").get<int>(), 5000);
  EXPECT_LT(std::abs(j.at("dominant_frequency_hz").get<double>() - 6.94) / 6.94, 5e-4);
  EXPECT_LT(std::abs(j.at("peak_to_peak_m").get<double>() - 0.0113) / 0.0113, 0.01);
  EXPECT_GE(j.at("cycles").size(), 33u);
  EXPECT_TRUE(j.at("cycles").at(0).contains("peak_to_peak_m"));
}

TEST_F(AnalyzeShm, SampleRateStandsInForAMissingTimeColumnAndColumnsGoByIndex) {
  std::string csv;
  const auto rec = test_support::make_shaking_table_record({});
  for (double a : rec.acceleration_mps2) csv += "7;" + std::to_string(a) + "\n";
  const fs::path p = write("no_time.csv", csv);
  const CommandRun r =
      run_rig("analyze shm -i " + p.string() +
              " --delimiter ';' --time-column none --accel-column 2 --sample-rate 500 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_LT(std::abs(j.at("dominant_frequency_hz").get<double>() - 6.25) / 6.25, 5e-4);
  // Without --sample-rate there is no way to know the time base.
  EXPECT_EQ(
      run_rig("analyze shm -i " + p.string() + " --delimiter ';' --time-column none").exit_code, 2);
}

TEST_F(AnalyzeShm, TextReportIsTheDefault) {
  const fs::path csv = write("run.csv", shaking_table_csv(8.92, 0.0104));
  const CommandRun r = run_rig("analyze shm --input " + csv.string() + " --unit g");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("dominant frequency:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("peak-to-peak:"), std::string::npos);
}

TEST_F(AnalyzeShm, NonNumericCellIsReportedWithFileLineAndColumn) {
  // GIVEN a header on line 1 and a bad cell in the acceleration column of data line 5 (line 6)
  std::string csv = shaking_table_csv(6.25, 0.0116);
  std::size_t pos = 0;
  for (int i = 0; i < 5; ++i) pos = csv.find('\n', pos) + 1;
  const std::size_t comma = csv.find(',', pos);
  csv.replace(comma + 1, csv.find(',', comma + 1) - comma - 1, " 0.0x1");
  const fs::path p = write("bad.csv", csv);
  // WHEN analysed THEN exit code 2 and the message names the file, line 6 and column 2
  const CommandRun r = run_rig("analyze shm --input " + p.string(), true);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find(p.string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("line 6"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("column 2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0.0x1"), std::string::npos) << r.output;
}

TEST_F(AnalyzeShm, OtherBadInputExitsWith2AndSaysWhy) {
  const fs::path good = write("good.csv", shaking_table_csv(6.25, 0.0116));
  struct Case {
    std::string args, expected;
  };
  // Time goes back on line 5 (header on line 1); a whitespace-only line must not shift the count.
  std::string back = "t,a\n0.000,1\n0.002,2\n0.004,3\n0.003,4\n   \n";
  for (int i = 5; i < 30; ++i) back += std::to_string(0.002 * i) + ",0\n";
  const fs::path backwards = write("backwards.csv", back);
  const fs::path short_file = write("short.csv", "t,a\n0,1\n0.002,2\n0.004,3\n");
  const Case cases[] = {
      {"--input " + (dir_ / "missing.csv").string(), "no such file"},
      {"--input " + good.string() + " --accel-column az_g", "no column named 'az_g'"},
      {"--input " + backwards.string(), "line 5, column 1"},
      {"--input " + short_file.string(), "at least 16"},
      {"--input " + good.string() + " --sample-rate 100", "disagrees with the time column"},
  };
  for (const Case& c : cases) {
    const CommandRun r = run_rig("analyze shm " + c.args, true);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expected), std::string::npos) << c.args << "\n" << r.output;
  }
}

// ------------------------------------------------------------------ one description of a log

TEST_F(AnalyzeShm, AFormatFileDescribesTheLogAsItDoesForReplayAndCalibration) {
  // GIVEN a 6.94 Hz, 11.3 mm run logged by a device of its own: semicolons, time in ms, the
  // three accelerometer axes in mg, the shaking along the sensor's y (its x and z at rest),
  // and a format file that maps sensor y to body x
  test_support::ShakingTableOptions o;
  o.frequency_hz = 6.94;
  o.stroke_m = 0.0113;
  const auto rec = test_support::make_shaking_table_record(o);
  std::string csv = "# logger v2\nms;gyr_x_dps;gyr_y_dps;gyr_z_dps;acc_x_mg;acc_y_mg;acc_z_mg\n";
  char line[160];
  for (std::size_t i = 0; i < rec.t_s.size(); ++i) {
    std::snprintf(line, sizeof line, "%.3f;0.1;-0.2;0.05;0.5;%.9f;1000\n", rec.t_s[i] * 1e3,
                  rec.acceleration_mps2[i] / 9.80665e-3);
    csv += line;
  }
  const fs::path log = write("device.csv", csv);
  const fs::path format =
      write("device.yaml",
            "delimiter: semicolon\n"
            "time: {column: ms, unit: ms}\n"
            "gyroscope: {columns: [gyr_x_dps, gyr_y_dps, gyr_z_dps], unit: deg/s}\n"
            "accelerometer: {columns: [acc_x_mg, acc_y_mg, acc_z_mg], unit: mg}\n"
            "sensor_to_body: [+y, +x, -z]\n");
  // WHEN analysed along body x
  const CommandRun r =
      run_rig("analyze shm --format " + format.string() + " --input " + log.string() + " --json");
  // THEN the numbers are back
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j.at("status"), "ok");
  EXPECT_NEAR(j.at("sample_rate_hz").get<double>(), 500.0, 1e-6);  // 2 ms steps: the format's ms
  EXPECT_EQ(j.at("samples").get<int>(), 5000);
  EXPECT_LT(std::abs(j.at("dominant_frequency_hz").get<double>() - 6.94) / 6.94, 5e-4);
  EXPECT_LT(std::abs(j.at("peak_to_peak_m").get<double>() - 0.0113) / 0.0113,
            0.01);  // mg read as mg
  // AND along body y (the sensor's x, which reads a constant) there is no stroke
  const CommandRun y = run_rig("analyze shm --format " + format.string() + " --input " +
                               log.string() + " --axis y --json");
  ASSERT_EQ(y.exit_code, 0) << y.output;
  EXPECT_LT(nlohmann::json::parse(y.output).at("peak_to_peak_m").get<double>(), 1e-6);
  // AND the column options, which build the same description, say so too
  const CommandRun c =
      run_rig("analyze shm --input " + log.string() +
              " --delimiter semicolon --time-column none --sample-rate 500 --accel-column acc_y_mg"
              " --unit mg --json");
  ASSERT_EQ(c.exit_code, 0) << c.output;
  const nlohmann::json jc = nlohmann::json::parse(c.output);
  // (to the rounding of the ms time steps, which the options' fixed rate does not have)
  EXPECT_NEAR(jc.at("dominant_frequency_hz").get<double>(),
              j.at("dominant_frequency_hz").get<double>(), 1e-6 * 6.94);
  EXPECT_NEAR(jc.at("peak_to_peak_m").get<double>(), j.at("peak_to_peak_m").get<double>(),
              1e-6 * 0.0113);
}

TEST_F(AnalyzeShm, TheXioLogReadThroughItsReplayFormatHasItsTimeGapNamedByLine) {
  // GIVEN the x-io log (100 Hz, time in s, acceleration in g) and the format `rig replay` reads it
  // with
  const fs::path log = fs::path(RIG_SHARED_DATA_DIR) / "xio_fusion_sensor_data" / "sensor_data.csv";
  const fs::path format =
      fs::path(RIG_SOURCE_DIR) / "scenarios/formats/xio_fusion_sensor_data.yaml";
  ASSERT_TRUE(fs::exists(log)) << "missing data set " << log << " (RIG_SHARED_DATA_DIR)";
  // WHEN analysed along body z through the format
  const CommandRun r = run_rig(
      "analyze shm --format " + format.string() + " --input " + log.string() + " --axis z", true);
  // THEN the log is read and its 30 ms gap (line 1738: 17.349 s to 17.379 s), which a spectrum of
  // uniform samples cannot represent, is refused at its line and the time column
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(log.string() +
                          ": line 1738, column 1: time step 0.030238 s differs from the mean step"),
            std::string::npos)
      << r.output;
  // AND the column options on the same file find the same
  const CommandRun c = run_rig(
      "analyze shm --input " + log.string() + " --accel-column 'Accelerometer Z (g)' --unit g",
      true);
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_EQ(r.output, c.output);
}

TEST_F(AnalyzeShm, AFormatIsTheWholeDescriptionAndItsErrorsNameTheirPlace) {
  // GIVEN the thesis-like log (t_s, ax_g, ay_g) with a third accelerometer column
  std::string text = shaking_table_csv(6.94, 0.0113);
  std::string with_z;
  for (std::size_t b = 0, e = text.find('\n'); e != std::string::npos;
       b = e + 1, e = text.find('\n', b))
    with_z += text.substr(b, e - b) + (b == 0 ? ", az_g\n" : ", 1.0\n");
  const fs::path csv = write("run.csv", with_z);
  // AND a format that names gyroscope columns the file does not have: the analysis reads the
  // accelerometer only, so they are not looked up
  const fs::path format = write("f.yaml",
                                "time: {column: t_s, unit: s}\n"
                                "gyroscope: {columns: [gx, gy, gz], unit: rad/s}\n"
                                "accelerometer: {columns: [ax_g, ay_g, az_g], unit: g}\n");
  const CommandRun ok =
      run_rig("analyze shm --format " + format.string() + " --input " + csv.string() + " --json");
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_LT(
      std::abs(nlohmann::json::parse(ok.output).at("dominant_frequency_hz").get<double>() - 6.94) /
          6.94,
      5e-4);
  // A format with the column options would be two descriptions of the log
  const CommandRun both = run_rig(
      "analyze shm --format " + format.string() + " --input " + csv.string() + " --unit g", true);
  EXPECT_NE(both.exit_code, 0);
  EXPECT_NE(both.output.find("--format excludes --unit"), std::string::npos) << both.output;
  // A bad format file: its file, line and column
  const fs::path bad = write("bad.yaml",
                             "time: {column: t_s, unit: s}\n"
                             "gyroscope: {columns: [gx, gy, gz], unit: rad/s}\n"
                             "accelerometer: {columns: [ax_g, ay_g, az_g], unit: gee}\n");
  const CommandRun b =
      run_rig("analyze shm --format " + bad.string() + " --input " + csv.string(), true);
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_NE(b.output.find(bad.string() + ":3:"), std::string::npos) << b.output;
  EXPECT_NE(b.output.find("unit 'gee' is not one of m/s^2, mps2, g, mg"), std::string::npos)
      << b.output;
  // A column the file does not have: the log's file and its header
  const fs::path missing = write("missing.yaml",
                                 "time: {column: t_s, unit: s}\n"
                                 "gyroscope: {columns: [gx, gy, gz], unit: rad/s}\n"
                                 "accelerometer: {columns: [ax_g, ay_g, a_z], unit: g}\n");
  const CommandRun m =
      run_rig("analyze shm --format " + missing.string() + " --input " + csv.string(), true);
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_NE(m.output.find(csv.string() + ": line 1: accelerometer: no column named 'a_z'"),
            std::string::npos)
      << m.output;
  // The column options' unit names are the format file's: mg is accepted, a name not in the table
  // listed
  const CommandRun u = run_rig("analyze shm --input " + csv.string() + " --unit gee", true);
  EXPECT_EQ(u.exit_code, 2);
  EXPECT_NE(u.output.find("--unit: unknown unit 'gee' (known: m/s^2, mps2, g, mg)"),
            std::string::npos)
      << u.output;
}
