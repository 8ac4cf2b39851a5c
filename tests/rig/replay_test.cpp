// rig replay: format files, the log reader, and replays of real and of our own recordings.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>

#include "hikz/rest_detection.h"
#include "hikz/rotation.h"
#include "hikz/units.h"
#include "rig/io/csv_table.h"
#include "rig/replay/log_format.h"
#include "rig/replay/log_reader.h"
#include "rig/replay/replay_runner.h"
#include "rig/runner/scenario_runner.h"
#include "rig/sim/sim_rig.h"
#include "support/rig_command.h"

using namespace rig;
namespace fs = std::filesystem;

namespace {
using hikz::kRadPerDeg;

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("rig_replay_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

replay::LogFormat format_from(const std::string& yaml, const std::string& name = "fmt.yaml") {
  const auto f = replay::load_log_format_text(yaml, name);
  if (!f) {
    std::string all;
    for (const auto& d : f.errors()) all += d.to_string() + "\n";
    ADD_FAILURE() << all;
    return {};
  }
  return f.value();
}

std::string all_errors(const replay::FormatResult& r) {
  std::string all;
  for (const auto& d : r.errors()) all += d.to_string() + "\n";
  return all;
}

/// An estimate CSV as columns by header name.
struct Track {
  std::vector<std::string> header;
  std::vector<std::vector<double>> cols;
  const std::vector<double>& operator[](const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return cols[i];
    throw std::out_of_range(name);
  }
};

Track read_track(const fs::path& file) {
  const auto t = io::read_csv(file);
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().to_string());
  Track out;
  if (!t) return out;
  out.header = t.value().header();
  for (std::size_t c = 0; c < out.header.size(); ++c) {
    auto col = t.value().numeric_column(c);
    EXPECT_TRUE(col.ok());
    out.cols.push_back(col.ok() ? col.value() : std::vector<double>{});
  }
  return out;
}

/// Circular mean of yaw over [t0, t1], rad.
double mean_yaw(const Track& tr, double t0, double t1) {
  double s = 0.0, c = 0.0;
  const auto& t = tr["t"];
  const auto& yaw = tr["yaw"];
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < t0 || t[i] > t1) continue;
    s += std::sin(yaw[i]);
    c += std::cos(yaw[i]);
  }
  return std::atan2(s, c);
}

double wrap(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

const fs::path kXioCsv =
    fs::path(RIG_SHARED_DATA_DIR) / "xio_fusion_sensor_data" / "sensor_data.csv";
const fs::path kXioFormat =
    fs::path(RIG_SOURCE_DIR) / "scenarios" / "formats" / "xio_fusion_sensor_data.yaml";

}  // namespace

// ------------------------------------------------------------------ format files

TEST(LogFormat, SignedAxisPermutationsMapVectorsAsWritten) {
  // GIVEN [+y, -x, +z]: body x is sensor y, body y is minus sensor x
  std::string why;
  const auto c = replay::parse_axis_permutation({"+y", "-x", "+z"}, why);
  ASSERT_TRUE(c.has_value()) << why;
  // THEN a sensor vector (1, 2, 3) becomes (2, -1, 3), and the matrix is a rotation
  EXPECT_TRUE((*c * hikz::Vec3(1, 2, 3)).isApprox(hikz::Vec3(2, -1, 3)));
  EXPECT_NEAR(c->determinant(), 1.0, 1e-15);
  EXPECT_FALSE(replay::parse_axis_permutation({"+x", "+x", "+z"}, why).has_value());
  EXPECT_NE(why.find("used twice"), std::string::npos);
  EXPECT_FALSE(replay::parse_axis_permutation({"+x", "up", "+z"}, why).has_value());
  EXPECT_NE(why.find("'up'"), std::string::npos);
}

TEST(LogFormat, TheShippedFormatsLoad) {
  for (const char* name : {"xio_fusion_sensor_data.yaml", "mpu6050_static_10min.yaml",
                           "openshoe_walks.yaml", "repoimu.yaml"}) {
    const auto f =
        replay::load_log_format_file(fs::path(RIG_SOURCE_DIR) / "scenarios" / "formats" / name);
    EXPECT_TRUE(f.ok()) << name << "\n" << all_errors(f);
  }
  const auto f = replay::load_log_format_file(kXioFormat);
  ASSERT_TRUE(f.ok());
  EXPECT_NEAR(f.value().gyro.scale_to_si, kRadPerDeg, 1e-15);
  EXPECT_NEAR(f.value().accel.scale_to_si, 9.80665, 1e-12);
  EXPECT_NEAR(f.value().mag.sensor.scale_to_si, 1e-6, 1e-18);
  EXPECT_TRUE((f.value().C_bs * hikz::Vec3(1, 2, 3)).isApprox(hikz::Vec3(1, -2, -3)));
}

TEST(LogFormat, BadYamlIsReportedAtFileLineAndColumn) {
  // GIVEN a format with a wrong unit (line 4), a misspelt key (line 9) and a reflection (line 11)
  const std::string text =
      "schema_version: 1\n"
      "time:\n"
      "  column: t\n"
      "  unit: seconds\n"
      "gyroscope:\n"
      "  columns: [a, b, c]\n"
      "  unit: deg/s\n"
      "accelerometer:\n"
      "  colums: [d, e, f]\n"
      "  unit: g\n"
      "sensor_to_body: [+x, +y, -z]\n";
  const auto r = replay::load_log_format_text(text, "dev.yaml");
  ASSERT_FALSE(r.ok());
  const std::string all = all_errors(r);
  // THEN each is reported where it is, in file order, as a compiler would
  EXPECT_NE(all.find("dev.yaml:4:9: error: time: unit 'seconds' is not one of s, ms, us, ns"),
            std::string::npos)
      << all;
  EXPECT_NE(
      all.find(
          "dev.yaml:9:3: error: unknown key 'colums' in accelerometer; did you mean 'columns'?"),
      std::string::npos)
      << all;
  EXPECT_NE(all.find("dev.yaml:11:17: error: sensor_to_body [+x, +y, -z] is a reflection"),
            std::string::npos)
      << all;
  EXPECT_EQ(r.errors().front().line, 4);
}

TEST(LogFormat, SyntaxErrorsAndMissingSectionsNameTheirPlace) {
  const auto syntax = replay::load_log_format_text("time: [1, 2\ngyroscope: {}\n", "broken.yaml");
  ASSERT_FALSE(syntax.ok());
  EXPECT_EQ(syntax.errors().front().file, "broken.yaml");
  EXPECT_GT(syntax.errors().front().line, 0);
  EXPECT_NE(syntax.errors().front().message.find("YAML syntax error"), std::string::npos);

  const auto missing = replay::load_log_format_text("time:\n  rate_hz: 100\n", "short.yaml");
  ASSERT_FALSE(missing.ok());
  const std::string all = all_errors(missing);
  EXPECT_NE(all.find("short.yaml:1:1: error: the log format needs the key 'gyroscope'"),
            std::string::npos)
      << all;

  const auto matrix = replay::load_log_format_text(
      "time: {rate_hz: 100}\ngyroscope: {columns: [1, 2, 3], unit: rad/s}\n"
      "accelerometer: {columns: [4, 5, 6], unit: m/s^2}\n"
      "sensor_to_body: [[1, 0, 0], [0, 1, 0], [0, 0.5, 1]]\n",
      "m.yaml");
  ASSERT_FALSE(matrix.ok());
  EXPECT_NE(all_errors(matrix).find("m.yaml:4:17: error: sensor_to_body matrix is not a rotation"),
            std::string::npos)
      << all_errors(matrix);
}

// ------------------------------------------------------------------ the log reader

namespace {
const std::string kSiFormat =
    "time: {column: t, unit: s}\n"
    "gyroscope: {columns: [wx, wy, wz], unit: rad/s}\n"
    "accelerometer: {columns: [fx, fy, fz], unit: m/s^2}\n";
}

TEST(LogReader, ABadCellIsReportedWithFileLineAndColumn) {
  const fs::path dir = temp_dir("badcell");
  write(dir / "log.csv",
        "t,fx,fy,fz,wx,wy,wz\n"
        "0.00,0,0,-9.8,0,0,0\n"
        "0.01,0,0,-9.8,0,0,0\n"
        "\n"
        "0.02,0,0,-9.8,x,0,0\n");
  const auto r = replay::read_log(format_from(kSiFormat), dir / "log.csv", std::nullopt, 0.0);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().source, (dir / "log.csv").string());
  EXPECT_EQ(r.error().line, 5u);  // the blank line 4 still counts
  EXPECT_EQ(r.error().column, 5u);
  EXPECT_NE(r.error().to_string().find("line 5, column 5: 'x' in 'wx' is not a number"),
            std::string::npos)
      << r.error().to_string();

  write(dir / "short.csv", "t,fx,fy,fz,wx,wy,wz\n0.00,0,0,-9.8,0,0,0\n0.01,0,0,-9.8,0\n");
  const auto s = replay::read_log(format_from(kSiFormat), dir / "short.csv", std::nullopt, 0.0);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().line, 3u);
  EXPECT_EQ(s.error().column, 6u);
}

TEST(LogReader, ALastRowCutOffMidWriteIsDroppedAndCountedAnyOtherShortRowIsAnError) {
  const fs::path dir = temp_dir("truncated");
  // GIVEN a log whose writer stopped inside its last row: no line end, fewer cells
  write(dir / "cut.csv",
        "t,fx,fy,fz,wx,wy,wz\n0.00,0,0,-9.8,0,0,0\n0.01,0,0,-9.8,0,0,0\n0.02,0,0,-9.8,0.00");
  const auto cut = replay::read_log(format_from(kSiFormat), dir / "cut.csv", std::nullopt, 0.0);
  // THEN the row is dropped and counted, the others kept
  ASSERT_TRUE(cut.ok()) << cut.error().to_string();
  EXPECT_EQ(cut.value().imu.size(), 2u);
  EXPECT_EQ(cut.value().imu_rows.dropped_truncated_last, 1u);
  EXPECT_EQ(cut.value().imu_rows.dropped(), 1u);
  // AND a cut inside a cell that no longer reads as a number is the same cut
  write(dir / "cut_cell.csv", "t,fx,fy,fz,wx,wy,wz\n0.00,0,0,-9.8,0,0,0\n0.01,0,0,-9.8,0,0,1e");
  const auto cell =
      replay::read_log(format_from(kSiFormat), dir / "cut_cell.csv", std::nullopt, 0.0);
  ASSERT_TRUE(cell.ok()) << cell.error().to_string();
  EXPECT_EQ(cell.value().imu_rows.dropped_truncated_last, 1u);
  // AND the same short row written whole (with its line end) is an error, as is a short row
  // before the last
  write(dir / "whole.csv", "t,fx,fy,fz,wx,wy,wz\n0.00,0,0,-9.8,0,0,0\n0.01,0,0,-9.8,0\n");
  const auto whole = replay::read_log(format_from(kSiFormat), dir / "whole.csv", std::nullopt, 0.0);
  ASSERT_FALSE(whole.ok());
  EXPECT_EQ(whole.error().line, 3u);
  write(dir / "middle.csv", "t,fx,fy,fz,wx,wy,wz\n0.00,0,0,-9.8,0\n0.01,0,0,-9.8,0,0,0");
  const auto middle =
      replay::read_log(format_from(kSiFormat), dir / "middle.csv", std::nullopt, 0.0);
  ASSERT_FALSE(middle.ok());
  EXPECT_EQ(middle.error().line, 2u);
  // AND blank lines and stray CRs (\r\r\n) stay fine
  write(dir / "crlf.csv",
        "t,fx,fy,fz,wx,wy,wz\r\r\n0.00,0,0,-9.8,0,0,0\r\r\n\r\n0.01,0,0,-9.8,0,0,0\r\n");
  const auto crlf = replay::read_log(format_from(kSiFormat), dir / "crlf.csv", std::nullopt, 0.0);
  ASSERT_TRUE(crlf.ok()) << crlf.error().to_string();
  EXPECT_EQ(crlf.value().imu.size(), 2u);
  EXPECT_EQ(crlf.value().imu_rows.dropped(), 0u);
}

TEST(LogReader, TheOpenShoeWalksReadWholeTheirCutLastRowsDropped) {
  // The shared walks: sets 31 and 32 end in a row cut off mid-write, sets 3 and 30 do not
  const auto f = replay::load_log_format_file(fs::path(RIG_SOURCE_DIR) / "scenarios" / "formats" /
                                              "openshoe_walks.yaml");
  ASSERT_TRUE(f.ok()) << all_errors(f);
  for (const auto& [set, cut] : {std::pair{3, 0}, {30, 0}, {31, 1}, {32, 1}}) {
    const fs::path file = fs::path(RIG_SHARED_DATA_DIR) / "openshoe_walks" /
                          ("data_inert_" + std::to_string(set) + ".txt");
    const auto log = replay::read_log(f.value(), file, std::nullopt, 0.0);
    ASSERT_TRUE(log.ok()) << log.error().to_string();
    EXPECT_EQ(log.value().imu_rows.dropped_truncated_last, static_cast<std::size_t>(cut)) << set;
    EXPECT_EQ(log.value().imu_rows.dropped(), static_cast<std::size_t>(cut)) << set;
    EXPECT_EQ(log.value().imu.size() + static_cast<std::size_t>(cut), log.value().imu_rows.read)
        << set;
    // 250 Hz, and at rest at the start: about 1 g of specific force, up (body z down: -g)
    const auto& first = log.value().imu.front();
    EXPECT_NEAR(first.specific_force_b.norm(), 9.81, 0.3) << set;
    EXPECT_LT(first.specific_force_b.z(), -9.0) << set;
    const double rate =
        static_cast<double>(log.value().imu.size() - 1) / (log.value().imu.back().t_s - first.t_s);
    EXPECT_NEAR(rate, 250.0, 1.0) << set;
  }
}

TEST(LogFormat, AnOldSiteDateIsRefusedOnlyWhereAMagnetometerNeedsTheField) {
  // GIVEN a 2010 site: without a magnetometer it reads (gravity is all the site gives then)
  const std::string site =
      "site: {name: KTH, latitude_deg: 59.35, longitude_deg: 18.07, date: 2010-05-21}\n";
  const auto no_mag = replay::load_log_format_text(kSiFormat + site, "old.yaml");
  ASSERT_TRUE(no_mag.ok()) << all_errors(no_mag);
  ASSERT_TRUE(no_mag.value().site.has_value());
  EXPECT_NEAR(no_mag.value().site->decimal_year, 2010.39, 0.01);
  // AND with one it is refused at the date, naming the models there are
  const auto with_mag = replay::load_log_format_text(
      kSiFormat + "magnetometer: {columns: [mx, my, mz], unit: uT}\n" + site, "old_mag.yaml");
  ASSERT_FALSE(with_mag.ok());
  const std::string e = all_errors(with_mag);
  EXPECT_NE(e.find("old_mag.yaml:5:"), std::string::npos) << e;
  EXPECT_NE(e.find("date 2010-05-21 is outside every built-in magnetic model (WMM-2015v2 "
                   "2015.0-2020.0, WMM-2020 "
                   "2020.0-2025.0, WMM-2025 2025.0-2030.0)"),
            std::string::npos)
      << e;
  // AND a 2016 log with a magnetometer uses WMM2015v2
  const auto y2016 = replay::load_log_format_text(
      kSiFormat + "magnetometer: {columns: [mx, my, mz], unit: uT}\nsite: {date: 2016-06-01}\n",
      "y2016.yaml");
  ASSERT_TRUE(y2016.ok()) << all_errors(y2016);
  EXPECT_EQ(env::make_environment(*y2016.value().site).magnetic_model, "WMM-2015v2");
}

TEST(LogReader, RepeatedTimestampsAreAnErrorUnlessTheFormatDropsThem) {
  const fs::path dir = temp_dir("repeat");
  write(dir / "log.csv",
        "t,fx,fy,fz,wx,wy,wz\n"
        "0.00,0,0,-9.8,0,0,0\n"
        "0.01,0,0,-9.8,0,0,0\n"
        "0.01,0,0,-9.8,0,0,0\n"
        "0.02,0,0,-9.8,0,0,0\n");
  const auto strict = replay::read_log(format_from(kSiFormat), dir / "log.csv", std::nullopt, 0.0);
  ASSERT_FALSE(strict.ok());
  EXPECT_EQ(strict.error().line, 4u);
  EXPECT_NE(strict.error().message.find("drop_rows.repeated_time"), std::string::npos);

  const auto lenient =
      replay::read_log(format_from(kSiFormat + "drop_rows: {repeated_time: true}\n"),
                       dir / "log.csv", std::nullopt, 0.0);
  ASSERT_TRUE(lenient.ok()) << lenient.error().to_string();
  EXPECT_EQ(lenient.value().imu.size(), 3u);
  EXPECT_EQ(lenient.value().imu_rows.read, 4u);
  EXPECT_EQ(lenient.value().imu_rows.dropped_repeated_time, 1u);
}

TEST(LogReader, UnitsAndAxesBecomeSiInTheBodyFrame) {
  // GIVEN one row: gyro 90 deg/s about sensor z, accel 1 g on sensor z (up), mag 0.5 gauss on x
  const fs::path dir = temp_dir("units");
  write(dir / "log.csv",
        "time_ms;gz;gy;gx;az;ay;ax;mx;my;mz\n0;90;0;0;1;0;0;0.5;0;0\n10;90;0;0;1;0;0;0.5;0;0\n");
  const auto f = format_from(
      "delimiter: \";\"\n"
      "time: {column: time_ms, unit: ms}\n"
      "gyroscope: {columns: [gx, gy, gz], unit: deg/s}\n"
      "accelerometer: {columns: [ax, ay, az], unit: g}\n"
      "magnetometer: {columns: [mx, my, mz], unit: gauss}\n"
      "sensor_to_body: [+x, -y, -z]\n");
  const auto r = replay::read_log(f, dir / "log.csv", std::nullopt, 0.0);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  const auto& s = r.value().imu.at(1);
  // THEN time is in s, the rate is rad/s about body z (down), the force m/s^2 on body z
  EXPECT_DOUBLE_EQ(s.t_s, 0.01);
  EXPECT_TRUE(s.omega_b.isApprox(hikz::Vec3(0, 0, -std::numbers::pi / 2)));
  EXPECT_TRUE(s.specific_force_b.isApprox(hikz::Vec3(0, 0, -9.80665)));
  EXPECT_TRUE(r.value().mag.at(0).m_b.isApprox(hikz::Vec3(5e-5, 0, 0)));  // 1 gauss = 1e-4 T
}

// ------------------------------------------------------------------ replays

TEST(Replay, ANormalisedMagnetometerIsScaledToTheSitesFieldAndGivesTheHeading) {
  // GIVEN 20 s of a level IMU at rest, heading 40 deg, with a unit-less magnetometer that
  // reports the direction of the site's field in the body frame
  const env::Environment environment = env::make_environment(env::Site{});
  const double yaw = 40.0 * kRadPerDeg;
  const hikz::Vec3 m_b = hikz::quat_from_euler(hikz::Vec3(0, 0, yaw)).conjugate() *
                         environment.field.B_n_T.normalized();
  const fs::path dir = temp_dir("normalised");
  std::ostringstream csv;
  csv << "t,fx,fy,fz,wx,wy,wz,mx,my,mz\n";
  csv.precision(10);
  for (int k = 0; k < 2000; ++k)
    csv << k * 0.01 << ",0,0," << -environment.gravity_mps2 << ",0,0,0," << m_b.x() << ","
        << m_b.y() << "," << m_b.z() << "\n";
  write(dir / "log.csv", csv.str());
  replay::ReplaySource src;
  src.format = format_from(kSiFormat + "magnetometer: {columns: [mx, my, mz], unit: normalised}\n");
  src.input = dir / "log.csv";
  replay::ReplayOptions opt;
  opt.out_dir = dir / "out";
  opt.algorithms = {"hikz", "eskf"};
  const auto r = replay::run_replay(src, opt);
  ASSERT_FALSE(r.input_error) << r.input_error->to_string();
  ASSERT_EQ(r.outcome, "PASS") << rig::record::to_text(r.record);
  // THEN the samples the estimators saw are in tesla, at the site's total intensity (WMM)
  const Track mag = read_track(opt.out_dir / "mag.csv");
  ASSERT_EQ(mag["t"].size(), 2000u);
  const double F = environment.field.total_T;
  EXPECT_GT(F, 20e-6);
  for (std::size_t i = 0; i < mag["t"].size(); i += 100)
    EXPECT_NEAR(std::hypot(mag["mx"][i], mag["my"][i], mag["mz"][i]), F, 1e-9 * F);
  for (const std::string alg : {"hikz", "eskf"}) {
    const Track tr = read_track(opt.out_dir / ("estimates_" + alg + ".csv"));
    double rejected = 0.0;
    for (double v : tr["mag_rejected"]) rejected += v;
    // AND they pass the field-magnitude gates and the compass gives the heading (noise-free
    // input: only the filters' numerics separate the two)
    EXPECT_EQ(rejected, 0.0) << alg;
    EXPECT_NEAR(wrap(tr["yaw"].back() - yaw), 0.0, 0.1 * kRadPerDeg) << alg;
  }
}

TEST(Replay, TheXioLogsHeadingReturnsToItsStartAfterTheThreeTurns) {
  // GIVEN the x-io log: still for ~14 s, tilts and +-60 deg swings (15-57 s), three fast turns
  // (66-72 s, ~200 deg/s, 1035 deg) finished slowly (80-90 s, to 1081.5 deg of raw gyro z),
  // a magnetic disturbance at 101-117 s without rotation, and still from 117 s to the end.
  replay::ReplaySource src;
  const auto f = replay::load_log_format_file(kXioFormat);
  ASSERT_TRUE(f.ok()) << all_errors(f);
  src.format = f.value();
  src.input = kXioCsv;
  replay::ReplayOptions opt;
  opt.out_dir = temp_dir("xio") / "out";
  const auto r = replay::run_replay(src, opt);
  ASSERT_FALSE(r.input_error) << r.input_error->to_string();
  ASSERT_EQ(r.outcome, "PASS") << rig::record::to_text(r.record);
  const auto record = rig::record::to_json(r.record);
  EXPECT_EQ(record["rig"]["kind"], "replay");
  EXPECT_EQ(record["replay"]["rows"]["imu"]["read"], 13514);
  EXPECT_EQ(record["replay"]["rows"]["imu"]["dropped"], 0);
  // The detector finds the opening rest (the log is still until the first tilt at ~14 s).
  const auto& rest = record["replay"]["rest_window"];
  EXPECT_EQ(rest["source"], "detected");
  EXPECT_LT(rest["begin_s"].get<double>(), 1.0);
  EXPECT_GT(rest["end_s"].get<double>(), 8.0);
  EXPECT_LT(rest["end_s"].get<double>(), 15.0);

  // The bound, from the data itself. (1) The pipelines remove the gyro bias measured in the
  // opening rest, so what is left to integrate is the bias's change over the log: the raw z rate
  // averaged over the opening rest (0-10 s) and the closing rest (120-135 s); their difference
  // times the log's length bounds the heading drift (a bias that changed at once right after the
  // opening rest). (2) The gyro's scale factor is not known: 0.1 % (x-io's factory calibration
  // is specified tighter) of the 1080 deg turned adds 1.1 deg. (3) A pipeline whose vertical is
  // off by delta during the turns integrates the turn rate about a tilted axis: its yaw rate is
  // off by a factor within cos(delta) .. 1/cos(delta), i.e. by at most delta^2 (first order)
  // times the 1080 deg. delta is measured against gravity in the still interval 60-65 s, just
  // before the turns: the estimated down direction against the mean specific force.
  const auto raw = io::read_csv(kXioCsv);
  ASSERT_TRUE(raw.ok());
  const auto t = raw.value().numeric_column(0).value();
  const auto gz = raw.value().numeric_column(3).value();
  double b0 = 0.0, b1 = 0.0;
  int n0 = 0, n1 = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] <= 10.0) b0 += gz[i], ++n0;
    if (t[i] >= 120.0) b1 += gz[i], ++n1;
  }
  const double drift_deg = std::abs(b1 / n1 - b0 / n0) * (t.back() - t.front());
  const double scale_deg = 0.001 * 1080.0;
  EXPECT_GT(drift_deg, 2.0);  // 0.024 deg/s over 135 s: the bound is not vacuous ...
  EXPECT_LT(drift_deg, 4.0);  // ... nor loose
  const Track imu = read_track(opt.out_dir / "imu.csv");
  hikz::Vec3 f_b = hikz::Vec3::Zero();
  for (std::size_t i = 0; i < imu["t"].size(); ++i)
    if (imu["t"][i] >= 60.0 && imu["t"][i] <= 65.0)
      f_b += hikz::Vec3(imu["fx"][i], imu["fy"][i], imu["fz"][i]);
  const hikz::Vec3 down_measured_b = -f_b.normalized();

  for (const std::string alg : {"strapdown", "ikz", "ikz_cf", "hikz", "eskf"}) {
    const Track tr = read_track(opt.out_dir / ("estimates_" + alg + ".csv"));
    ASSERT_EQ(tr["t"].size(), 13514u) << alg;
    hikz::Vec3 down_b = hikz::Vec3::Zero();
    for (std::size_t i = 0; i < tr["t"].size(); ++i) {
      if (tr["t"][i] < 60.0 || tr["t"][i] > 65.0) continue;
      const hikz::Quat q(tr["qw"][i], tr["qx"][i], tr["qy"][i], tr["qz"][i]);
      down_b += q.conjugate() * hikz::Vec3(0, 0, 1);
    }
    const double delta = std::acos(std::clamp(down_b.normalized().dot(down_measured_b), -1.0, 1.0));
    const double coupling_deg = delta * delta * 1080.0;
    const double bound_deg = drift_deg + scale_deg + coupling_deg;
    const double change = wrap(mean_yaw(tr, 122.0, 134.0) - mean_yaw(tr, 1.0, 9.0));
    EXPECT_LT(std::abs(change), bound_deg * kRadPerDeg)
        << alg << ": heading changed by " << change / kRadPerDeg << " deg; bound " << drift_deg
        << " + " << scale_deg << " + " << coupling_deg << " deg (tilt error " << delta / kRadPerDeg
        << " deg)";
    RecordProperty(alg + "_heading_change_deg", std::to_string(change / kRadPerDeg));
    RecordProperty(alg + "_bound_deg", std::to_string(bound_deg));
    std::printf(
        "%-9s heading change %+6.2f deg, bound %.2f deg (drift %.2f + scale %.2f + tilt %.2f "
        "deg^2-term, "
        "tilt error %.2f deg)\n",
        alg.c_str(), change / kRadPerDeg, bound_deg, drift_deg, scale_deg, coupling_deg,
        delta / kRadPerDeg);
  }
}

TEST(Replay, ReplayingARigRunReproducesItsEstimates) {
  // GIVEN a run of the simulated rig: rest, a 0.2 m move, a 90 deg turn, rest
  scenario::Scenario sc;
  sc.name = "replay_source";
  sc.tables.linear.present = true;
  sc.tables.rotary.present = true;
  sc.mount.on = scenario::MountOn::kRotaryOnLinear;
  sc.steps.push_back({"rest", scenario::RestStep{3.0}, {}});
  scenario::MoveStep m;
  m.distance_m = 0.2;
  sc.steps.push_back({"X+", m, {}});
  scenario::TurnStep turn;
  turn.angle_rad = std::numbers::pi / 2;
  sc.steps.push_back({"yaw+", turn, {}});
  sc.steps.push_back({"rest", scenario::RestStep{2.0}, {}});
  sim::SimRig rig;
  runner::RunOptions ro;
  ro.results_dir = temp_dir("rigrun");
  const auto run = runner::run_scenario(sc, rig, 0, ro);
  ASSERT_EQ(run.outcome, "PASS") << rig::record::to_text(run.record);

  // WHEN its folder is replayed without a format file
  replay::ReplayOptions opt;
  opt.out_dir = ro.results_dir / "replayed";
  const auto r = replay::run_replay(replay::rig_run_source(run.dir), opt);
  ASSERT_EQ(r.outcome, "PASS") << rig::record::to_text(r.record);
  EXPECT_EQ(r.record.replay->rest_window.source, "record");
  EXPECT_EQ(r.record.recording->imu_samples, run.record.recording->imu_samples);
  EXPECT_EQ(r.record.recording->mag_samples, run.record.recording->mag_samples);

  // THEN every estimate CSV matches the run's: imu.csv and mag.csv hold the samples to the bit
  // (shortest round-trip printing), the site and rest window come from the record, so the
  // estimators see what they saw. Numbers agree to the estimate CSV's printing (a unit in its 9th
  // significant digit) and every flag is the same: a detector sitting at its threshold would flip
  // on any rounding of its input, so this also checks that nothing was rounded.
  for (const auto& alg : hikz::pipeline_names()) {
    const Track a = read_track(run.dir / ("estimates_" + alg + ".csv"));
    const Track b = read_track(opt.out_dir / ("estimates_" + alg + ".csv"));
    ASSERT_EQ(a.header, b.header);
    ASSERT_EQ(a.cols.at(0).size(), b.cols.at(0).size()) << alg;
    double worst = 0.0;
    std::string worst_col;
    std::size_t flag_mismatches = 0;
    for (std::size_t c = 0; c < a.header.size(); ++c) {
      const bool flag = c >= 14;
      for (std::size_t i = 0; i < a.cols[c].size(); ++i) {
        if (flag) {
          flag_mismatches += a.cols[c][i] != b.cols[c][i] ? 1u : 0u;
          continue;
        }
        const double d =
            std::abs(a.cols[c][i] - b.cols[c][i]) / std::max(1.0, std::abs(a.cols[c][i]));
        if (d > worst) worst = d, worst_col = a.header[c];
      }
    }
    RecordProperty(alg + "_max_relative_difference", std::to_string(worst));
    EXPECT_LE(worst, 1e-8) << alg << ": largest difference " << worst << " in " << worst_col;
    EXPECT_EQ(flag_mismatches, 0u) << alg;
  }
}

TEST(ReplayCommand, ReplaysAFolderAndReportsABadRowWithFileAndLine) {
  const fs::path dir = temp_dir("cli");
  write(dir / "log.csv",
        "t,fx,fy,fz,wx,wy,wz\n0,0,0,-9.8,0,0,0\n0.01,0,0,-9.8,0,0,0\n0.02,0,0,-9.8,0,oops,0\n");
  write(dir / "fmt.yaml", kSiFormat);
  const auto bad =
      rig_test::run_rig("replay --input " + (dir / "log.csv").string() + " --format " +
                        (dir / "fmt.yaml").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find((dir / "log.csv").string() +
                            ": line 4, column 6: 'oops' in 'wy' is not a number"),
            std::string::npos)
      << bad.output;
  EXPECT_FALSE(fs::exists(dir / "out" / "record.json"));  // nothing half-written

  write(dir / "bad.yaml",
        "time: {column: t, unit: s}\ngyroscope: {columns: [wx, wy, wz], unit: rpm}\n");
  const auto fmt =
      rig_test::run_rig("replay --input " + (dir / "log.csv").string() + " --format " +
                        (dir / "bad.yaml").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(fmt.exit_code, 2);
  EXPECT_NE(fmt.output.find((dir / "bad.yaml").string() + ":2:42: error: gyroscope: unit 'rpm'"),
            std::string::npos)
      << fmt.output;
}

TEST(Replay, TheMpu6050FormatPutsGravityAndTheFieldWhereTheBodyFrameExpectsThem) {
  // GIVEN the MPU6050 + HMC5883L log (655 s at rest, two files) and its format
  const fs::path dir = fs::path(RIG_SHARED_DATA_DIR) / "mpu6050_static_10min";
  const auto f = replay::load_log_format_file(fs::path(RIG_SOURCE_DIR) / "scenarios" / "formats" /
                                              "mpu6050_static_10min.yaml");
  ASSERT_TRUE(f.ok()) << all_errors(f);
  const auto r =
      replay::read_log(f.value(), dir / "unmoved-with-x-pointing-forward-10min_mpu6050.csv",
                       dir / "unmoved-with-x-pointing-forward-10min_hmc5883l.csv", 0.0);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  // THEN every row is read (the README: 65,067 IMU samples)
  EXPECT_EQ(r.value().imu.size(), 65067u);
  EXPECT_EQ(r.value().mag.size(), 50401u);
  EXPECT_EQ(r.value().imu_rows.dropped(), 0u);
  // AND at rest the specific force points up, i.e. along -z of the FRD body (the device reports
  // gravity, -1 g up, which the format's accelerometer axes undo), with the README's 1.037 g
  hikz::Vec3 f_mean = hikz::Vec3::Zero(), m_mean = hikz::Vec3::Zero();
  for (const auto& s : r.value().imu) f_mean += s.specific_force_b;
  for (const auto& s : r.value().mag) m_mean += s.m_b;
  f_mean /= static_cast<double>(r.value().imu.size());
  m_mean /= static_cast<double>(r.value().mag.size());
  EXPECT_LT(f_mean.z(), -0.99 * f_mean.norm());
  EXPECT_NEAR(f_mean.norm() / 9.80665, 1.037, 0.005);
  // AND the field dips down (+z of the body) as it does in the northern hemisphere, at the
  // README's 0.47-0.485 gauss
  EXPECT_GT(m_mean.z(), 0.5 * m_mean.norm());
  EXPECT_NEAR(m_mean.norm() * 1e4, 0.478, 0.01);
  // AND the rest detector takes (nearly) the whole log, starting at its first second
  const auto rest = hikz::detect_rest_window(r.value().imu);
  ASSERT_TRUE(rest.has_value());
  EXPECT_LT(rest->interval.begin_s, 1.0);
  EXPECT_GT(rest->interval.end_s - rest->interval.begin_s, 600.0);
}

// ------------------------------------------------------------------ one description of a log

TEST(LogFormat, OneUnitTableServesTheFormatFileAndTheCommandLines) {
  // GIVEN every unit name of the table the command lines read (`rig calibrate --accel-unit`,
  // `rig analyze shm --unit`), each written into a format file at its quantity's key
  const std::pair<replay::Quantity, std::string> keys[] = {
      {replay::Quantity::kTime, "time"},
      {replay::Quantity::kAngularRate, "gyroscope"},
      {replay::Quantity::kSpecificForce, "accelerometer"},
      {replay::Quantity::kMagneticField, "magnetometer"}};
  for (const auto& [q, key] : keys) {
    for (const auto& u : replay::units_of(q)) {
      const std::string unit(u.name);
      const auto at = [&](const std::string& k, const std::string& dflt) {
        return k == key ? unit : dflt;
      };
      const std::string text =
          "time: {column: t, unit: " + at("time", "s") + "}\n" +
          "gyroscope: {columns: [a, b, c], unit: " + at("gyroscope", "rad/s") + "}\n" +
          "accelerometer: {columns: [d, e, f], unit: " + at("accelerometer", "m/s^2") + "}\n" +
          "magnetometer: {columns: [g, h, i], unit: " + at("magnetometer", "T") + "}\n";
      // THEN the format file reads it with the same factor to SI
      const auto f = replay::load_log_format_text(text, "u.yaml");
      ASSERT_TRUE(f.ok()) << unit << "\n" << all_errors(f);
      const double si = key == "time"            ? f.value().time.scale_to_s
                        : key == "gyroscope"     ? f.value().gyro.scale_to_si
                        : key == "accelerometer" ? f.value().accel.scale_to_si
                                                 : f.value().mag.sensor.scale_to_si;
      EXPECT_EQ(si, u.to_si) << key << " " << unit;
      EXPECT_EQ(replay::unit_to_si(q, unit).value_or(0.0), u.to_si);
    }
  }
  // AND the names the command lines have always taken are in it, with their factors
  EXPECT_EQ(replay::unit_list(replay::Quantity::kMagneticField), "T, mT, uT, nT, G, gauss, mG");
  EXPECT_EQ(replay::unit_list(replay::Quantity::kSpecificForce), "m/s^2, mps2, g, mg");
  EXPECT_EQ(replay::unit_list(replay::Quantity::kAngularRate), "rad/s, radps, deg/s, dps");
  EXPECT_DOUBLE_EQ(replay::unit_to_si(replay::Quantity::kSpecificForce, "mg").value_or(0.0),
                   9.80665e-3);
  EXPECT_DOUBLE_EQ(replay::unit_to_si(replay::Quantity::kMagneticField, "mG").value_or(0.0), 1e-7);
  EXPECT_DOUBLE_EQ(replay::unit_to_si(replay::Quantity::kTime, "us").value_or(0.0), 1e-6);
  EXPECT_FALSE(replay::unit_to_si(replay::Quantity::kMagneticField, "tesla").has_value());
  // AND `normalised` is a magnetometer's word of the format file only (not a factor)
  const auto n =
      format_from(kSiFormat + "magnetometer: {columns: [mx, my, mz], unit: normalised}\n");
  EXPECT_TRUE(n.mag.normalised);
  EXPECT_EQ(n.mag.sensor.scale_to_si, 1.0);
  const auto bad = replay::load_log_format_text(
      "time: {column: t, unit: s}\ngyroscope: {columns: [a, b, c], unit: rad/s}\n"
      "accelerometer: {columns: [d, e, f], unit: normalised}\n",
      "n.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(all_errors(bad).find("n.yaml:3:"), std::string::npos) << all_errors(bad);
  EXPECT_NE(all_errors(bad).find("unit 'normalised' is not one of m/s^2, mps2, g, mg"),
            std::string::npos)
      << all_errors(bad);
}

TEST(LogReader, ReadsOnlyTheSensorsACommandAsksFor) {
  // GIVEN the two-file MPU6050 log and its format
  const fs::path dir = fs::path(RIG_SHARED_DATA_DIR) / "mpu6050_static_10min";
  const fs::path imu = dir / "unmoved-with-x-pointing-forward-10min_mpu6050.csv";
  const fs::path mag = dir / "unmoved-with-x-pointing-forward-10min_hmc5883l.csv";
  const auto f = replay::load_log_format_file(fs::path(RIG_SOURCE_DIR) / "scenarios" / "formats" /
                                              "mpu6050_static_10min.yaml");
  ASSERT_TRUE(f.ok()) << all_errors(f);
  // WHEN a replay (everything) is given the IMU file alone THEN it asks for the magnetometer file
  const auto all = replay::read_log(f.value(), imu, std::nullopt, 0.0);
  ASSERT_FALSE(all.ok());
  EXPECT_NE(all.error().message.find("magnetometer is in a second file"), std::string::npos)
      << all.error().message;
  // WHEN an IMU calibration asks for the gyroscope and accelerometer THEN the IMU file alone is the
  // log
  replay::LogParts imu_only;
  imu_only.magnetometer = false;
  const auto i = replay::read_log(f.value(), imu, std::nullopt, 0.0, imu_only);
  ASSERT_TRUE(i.ok()) << i.error().to_string();
  EXPECT_EQ(i.value().imu.size(), 65067u);
  EXPECT_EQ(i.value().imu_line.size(), 65067u);
  EXPECT_EQ(i.value().imu_line.front(), 2u);  // after the header
  EXPECT_EQ(i.value().imu_time_column, 1u);
  EXPECT_TRUE(i.value().mag.empty());
  // WHEN a magnetometer calibration asks for the magnetometer alone THEN only its file is read:
  // the IMU file is not even opened
  replay::LogParts mag_only;
  mag_only.gyroscope = mag_only.accelerometer = mag_only.reference = false;
  const auto m = replay::read_log(f.value(), dir / "no-such-imu-file.csv", mag, 0.0, mag_only);
  ASSERT_TRUE(m.ok()) << m.error().to_string();
  EXPECT_EQ(m.value().mag.size(), 50401u);
  EXPECT_TRUE(m.value().imu.empty());
  EXPECT_EQ(m.value().mag_rows.read, 50401u);
}

TEST(LogReader, EveryMissingColumnIsNamedAtOnceAndAColumnReadTwiceIsRefused) {
  const fs::path dir = temp_dir("columns");
  // GIVEN a log with a foreign header
  write(dir / "log.csv", "time,a,b,c,d,e,f\n0,0,0,-9.8,0,0,0\n0.01,0,0,-9.8,0,0,0\n");
  const auto r = replay::read_log(format_from(kSiFormat), dir / "log.csv", std::nullopt, 0.0);
  ASSERT_FALSE(r.ok());
  // THEN the first missing column is the error, at the header line, and every other follows on
  // a line of its own
  const std::string file = (dir / "log.csv").string();
  EXPECT_EQ(r.error().line, 1u);
  const std::string all = r.error().to_string();
  EXPECT_EQ(all.rfind(file + ": line 1: time: no column named 't' (header: 'time', 'a',", 0), 0u)
      << all;
  EXPECT_NE(all.find("\n" + file + ": line 1: gyroscope: no column named 'wx' (header:"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("\n" + file + ": line 1: accelerometer: no column named 'fz' (header:"),
            std::string::npos)
      << all;
  EXPECT_EQ(std::count(all.begin(), all.end(), '\n'), 6);
  // AND a column that two readings name is refused, naming both
  write(dir / "ok.csv", "t,fx,fy,fz,wx,wy,wz\n0,0,0,-9.8,0,0,0\n0.01,0,0,-9.8,0,0,0\n");
  const auto twice = replay::read_log(
      format_from("time: {column: t, unit: s}\ngyroscope: {columns: [wx, wy, wz], unit: rad/s}\n"
                  "accelerometer: {columns: [fx, fy, 1], unit: m/s^2}\n"),
      dir / "ok.csv", std::nullopt, 0.0);
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.error().message.find("time and accelerometer z are the same column ('t')"),
            std::string::npos)
      << twice.error().message;
}

TEST(LogReader, TimeThatDoesNotIncreaseQuotesBothRowsAsWritten) {
  const fs::path dir = temp_dir("backwards");
  write(dir / "log.csv",
        "t_ms,fx,fy,fz,wx,wy,wz\n10,0,0,-9.8,0,0,0\n20,0,0,-9.8,0,0,0\n15,0,0,-9.8,0,0,0\n");
  const auto r = replay::read_log(
      format_from(
          "time: {column: t_ms, unit: ms}\ngyroscope: {columns: [wx, wy, wz], unit: rad/s}\n"
          "accelerometer: {columns: [fx, fy, fz], unit: m/s^2}\n"),
      dir / "log.csv", std::nullopt, 0.0);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().to_string().find(
                "line 4, column 1: time 15 does not increase (previous 20 on line 3): it is "
                "before the previous row's; set drop_rows.backwards_time: true"),
            std::string::npos)
      << r.error().to_string();
}
