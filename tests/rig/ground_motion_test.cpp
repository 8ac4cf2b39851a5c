// Ground-motion readers (CSV, PEER .AT2) and the record-to-table-command conversion.
#include "rig/io/ground_motion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

namespace rig::io {
namespace {

const std::string kElCentroDir = std::string(RIG_SHARED_DATA_DIR) + "/elcentro_1940";

CsvResult<GroundMotion> el_centro() {
  return read_ground_motion_csv(kElCentroDir + "/elcentro_1940_NS.csv");
}

std::filesystem::path temp_file(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "rig_ground_motion_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path;
}

// The record written the way PEER NGA files are: 4 header lines, 5 values a line in E format.
std::string as_at2(const GroundMotion& g, const std::string& npts_line) {
  std::ostringstream os;
  os << "PEER NGA STRONG MOTION DATABASE RECORD\nIMPERIAL VALLEY 5/19/40, EL CENTRO, 180\n"
     << "ACCELERATION TIME SERIES IN UNITS OF G\n"
     << npts_line << "\n";
  char buf[32];
  for (std::size_t i = 0; i < g.accel_mps2.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%15.7E", g.accel_mps2[i] / kStandardGravity);
    os << buf << ((i + 1) % 5 == 0 ? "\n" : "");
  }
  os << "\n";
  return os.str();
}

TEST(GroundMotion, ReadsElCentroFromCsv) {
  auto g = el_centro();
  ASSERT_TRUE(g.ok()) << g.error().to_string();
  // README: 1560 points, dt 0.02 s, PGA 0.31882 g at t = 2.04 s (the known value is 0.319 g).
  EXPECT_EQ(g.value().accel_mps2.size(), 1560u);
  EXPECT_NEAR(g.value().dt_s, 0.02, 1e-9);
  EXPECT_NEAR(g.value().pga_mps2() / kStandardGravity, 0.31882, 1e-9);
  EXPECT_NEAR(std::abs(g.value().accel_mps2[102]) / kStandardGravity, 0.31882, 1e-9);
  EXPECT_NEAR(g.value().duration_s(), 31.18, 1e-9);
}

TEST(GroundMotion, TheMetricColumnWithGivenDtReadsTheSameRecord) {
  GroundMotionCsvOptions o;
  o.accel_column = "acc_m_s2";
  o.unit = AccelUnit::kMetresPerSecond2;
  o.dt_s = 0.02;
  auto si = read_ground_motion_csv(kElCentroDir + "/elcentro_1940_NS.csv", o);
  auto g = el_centro();
  ASSERT_TRUE(si.ok() && g.ok());
  // The CSV's m/s^2 column is rounded to 5 decimals: 5e-6 m/s^2.
  for (std::size_t i = 0; i < g.value().accel_mps2.size(); ++i)
    ASSERT_NEAR(si.value().accel_mps2[i], g.value().accel_mps2[i], 6e-6) << i;
}

TEST(GroundMotion, ReadsPeerAt2InBothHeaderLayouts) {
  auto g = el_centro();
  ASSERT_TRUE(g.ok());
  for (const std::string head : {"NPTS=  1560, DT=   .0200 SEC", "  1560    0.0200    NPTS, DT"}) {
    const auto path = temp_file("elcentro.AT2", as_at2(g.value(), head));
    auto at2 = read_ground_motion(path);
    ASSERT_TRUE(at2.ok()) << at2.error().to_string();
    EXPECT_EQ(at2.value().accel_mps2.size(), 1560u);
    EXPECT_NEAR(at2.value().dt_s, 0.02, 1e-12);
    // %15.7E keeps 8 significant digits of values given with 5 decimals: exact to 1e-12 g.
    for (std::size_t i = 0; i < 1560; ++i)
      ASSERT_NEAR(at2.value().accel_mps2[i], g.value().accel_mps2[i], 1e-10) << i;
  }
}

TEST(GroundMotion, At2ErrorsNameTheLineAndColumn) {
  const std::string head = "A\nB\nACCELERATION IN G\nNPTS=     4, DT= .0100 SEC\n";
  auto bad = parse_peer_at2(head + "  0.1  0.2\n  0.3  x.4\n", "bad.AT2");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().line, 6u);
  EXPECT_EQ(bad.error().column, 8u);
  EXPECT_NE(bad.error().to_string().find("bad.AT2: line 6, column 8"), std::string::npos)
      << bad.error().to_string();

  auto short_file = parse_peer_at2(head + "  0.1  0.2  0.3\n", "short.AT2");
  ASSERT_FALSE(short_file.ok());
  EXPECT_NE(short_file.error().message.find("holds 3 values"), std::string::npos);

  auto no_npts = parse_peer_at2("A\nB\nC\nsomething else\n0.1\n", "h.AT2");
  ASSERT_FALSE(no_npts.ok());
  EXPECT_EQ(no_npts.error().line, 4u);

  auto velocity = parse_peer_at2(
      "A\nB\nVELOCITY TIME SERIES IN UNITS OF CM/S\nNPTS= 2, DT= .01\n0.1 0.2\n", "v.VT2");
  ASSERT_FALSE(velocity.ok());
  EXPECT_EQ(velocity.error().kind, ErrorKind::kNotSupported);

  auto missing = read_peer_at2("/nonexistent/record.AT2");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().kind, ErrorKind::kSystemFailure);
}

TEST(GroundMotion, TheSharedQStringCopyIsNotAPeerFileAndSaysSo) {
  // elCentro_qstring_orig.AT2 is a C++ string literal holding the data (README), two lines long.
  auto q = read_peer_at2(kElCentroDir + "/elCentro_qstring_orig.AT2");
  ASSERT_FALSE(q.ok());
  EXPECT_NE(q.error().message.find("4 header lines"), std::string::npos) << q.error().to_string();
}

TEST(GroundMotion, UnevenTimeInCsvNamesTheLine) {
  const auto path =
      temp_file("uneven.csv", "time_s,acc_g\n0,0\n0.01,0.1\n0.02,0.2\n0.05,0.1\n0.06,0\n");
  auto g = read_ground_motion_csv(path);
  ASSERT_FALSE(g.ok());
  // The first step (0.01 s) sets dt; the step into line 5 is 0.03 s.
  EXPECT_EQ(g.error().line, 5u);
  EXPECT_EQ(g.error().column, 1u);
}

TEST(GroundMotion, ElCentroBecomesATableCommandThatFitsTheStrokeAndStartsAndEndsAtRest) {
  auto g = el_centro();
  ASSERT_TRUE(g.ok());
  TableCommandSettings s;
  s.stroke_m = 0.020;
  auto c = to_table_command(g.value(), s);
  ASSERT_TRUE(c.ok()) << c.error().to_string();
  const TableCommand& cmd = c.value();
  EXPECT_EQ(cmd.x_m.size(), 1560u);
  EXPECT_NEAR(cmd.peak_abs_m, 0.010, 1e-12);
  EXPECT_LE(cmd.peak_to_peak_m, 0.020 + 1e-12);
  EXPECT_GT(cmd.peak_to_peak_m, 0.010);
  EXPECT_EQ(cmd.x_m.front(), 0.0);
  EXPECT_EQ(cmd.x_m.back(), 0.0);
  // Next to the ends the taper w = (1 - cos(pi i / 25)) / 2 holds the speed below
  // peak |x| w(2) / (2 dt) = 0.01 x 0.0157 / 0.04 = 4 mm/s.
  EXPECT_LT(std::abs(cmd.v_mps[1]), 0.004);
  EXPECT_LT(std::abs(cmd.v_mps[cmd.v_mps.size() - 2]), 0.004);
  // The raw record's PGD is 0.212 m (README); high-passed at 0.1 Hz it is smaller, so fitting
  // +-10 mm needs a scale of at least 0.01 / 0.212 = 0.047, and below 1 for any real quake.
  EXPECT_GT(cmd.scale, 0.047);
  EXPECT_LT(cmd.scale, 1.0);
  // Within the default shaking table's limits (30 mm travel, 0.5 m/s, ~20 m/s^2).
  TableLimits limits;
  EXPECT_TRUE(check_table_limits(cmd, limits).empty());
  limits.max_speed_mps = 0.01;
  const auto v = check_table_limits(cmd, limits);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_NE(v.front().find("peak speed"), std::string::npos) << v.front();
}

TEST(GroundMotion, DoubleIntegrationRecoversTheGroundDisplacement) {
  // GIVEN the exact acceleration of a ground displacement that starts and ends at rest,
  // d(t) = A sin(w t) e(t), e = sin^2(pi t / T): a 1 Hz shake under a 20 s envelope. Its content
  // lies within 1 +- 0.05 Hz, in the passband of the 0.1 Hz high-pass (three zero-phase passes
  // of 0.05 dB ripple: at most 0.3 dB, 3.5 %, which the scaling absorbs); what must survive
  // is the shape.
  GroundMotion g;
  g.source = "enveloped sine";
  g.dt_s = 0.01;
  const double w = 2.0 * std::numbers::pi, A = 0.05, T = 20.0, p = std::numbers::pi / T;
  auto d = [&](double t) { return A * std::sin(w * t) * std::pow(std::sin(p * t), 2); };
  for (int i = 0; i <= 2000; ++i) {
    const double t = i * g.dt_s;
    const double e = std::pow(std::sin(p * t), 2), e1 = p * std::sin(2.0 * p * t),
                 e2 = 2.0 * p * p * std::cos(2.0 * p * t);
    g.accel_mps2.push_back(
        A * (-w * w * std::sin(w * t) * e + 2.0 * w * std::cos(w * t) * e1 + std::sin(w * t) * e2));
  }
  TableCommandSettings s;
  s.stroke_m = 0.02;
  auto c = to_table_command(g, s);
  ASSERT_TRUE(c.ok()) << c.error().to_string();
  // THEN the command is d scaled to +-10 mm (peak |d| = A at t = 10.25 s), within 3 % of it.
  for (int i = 0; i <= 2000; ++i) {
    const double expected = 0.01 * d(i * g.dt_s) / A;
    ASSERT_NEAR(c.value().x_m[static_cast<std::size_t>(i)], expected, 0.03 * 0.01) << i;
  }
  EXPECT_NEAR(c.value().scale, 0.01 / A, 0.04 * 0.01 / A);
}

TEST(GroundMotion, BadConversionSettingsAreRejected) {
  auto g = el_centro();
  ASSERT_TRUE(g.ok());
  TableCommandSettings s;
  s.highpass_hz = 30.0;  // above the 25 Hz Nyquist
  EXPECT_FALSE(to_table_command(g.value(), s).ok());
  s = {};
  s.stroke_m = 0.0;
  EXPECT_FALSE(to_table_command(g.value(), s).ok());
}

}  // namespace
}  // namespace rig::io
