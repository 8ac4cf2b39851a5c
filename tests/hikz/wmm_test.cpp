#include "hikz/wmm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "hikz/units.h"

using namespace hikz;

namespace {
using hikz::kRadPerDeg;
constexpr double kNanoTesla = 1e-9;

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << "cannot open " << path;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string cof_text() { return read_text(std::string(RIG_SHARED_DATA_DIR) + "/WMM2025.COF"); }

const WorldMagneticModel& wmm2025() {
  static const WorldMagneticModel model = WorldMagneticModel::parse(cof_text());
  return model;
}

// One row of NOAA's WMM2025 test-value table (units as printed: years, km, deg, nT, nT/yr, deg/yr).
struct TestRow {
  double year, height_km, lat_deg, lon_deg, X, Y, Z, H, F, I_deg, D_deg, GV_deg;
  double Xdot, Ydot, Zdot, Hdot, Fdot, Idot_deg, Ddot_deg;
};

std::vector<TestRow> noaa_rows() {
  std::istringstream in(read_text(std::string(RIG_SHARED_DATA_DIR) + "/WMM2025_test_values.txt"));
  std::vector<TestRow> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::vector<double> v;
    for (std::string tok; ls >> tok;) v.push_back(tok == "NaN" ? std::nan("") : std::stod(tok));
    EXPECT_EQ(v.size(), 19u) << line;
    if (v.size() != 19u) continue;
    rows.push_back({v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11], v[12],
                    v[13], v[14], v[15], v[16], v[17], v[18]});
  }
  return rows;
}

// The table is printed to 0.1 nT (and nT/yr) and 0.01 deg (and deg/yr): a correct model must
// round to the printed value, i.e. differ by at most half a unit of the last digit. A small
// margin covers the binary representation of the printed decimals.
constexpr double kFieldTol_nT = 0.05 + 1e-6;
constexpr double kAngleTol_deg = 0.005 + 1e-6;

GeodeticPosition at(double lat_deg, double lon_deg, double height_m) {
  return {lat_deg * kRadPerDeg, lon_deg * kRadPerDeg, height_m};
}
}  // namespace

TEST(Wmm, ParsesTheNoaa2025CoefficientFile) {
  const WorldMagneticModel& m = wmm2025();
  EXPECT_DOUBLE_EQ(m.epoch_year(), 2025.0);
  EXPECT_DOUBLE_EQ(m.valid_until_year(), 2030.0);
  EXPECT_EQ(m.model_name(), "WMM-2025");
  EXPECT_EQ(m.release_date(), "11/13/2024");
  EXPECT_EQ(m.max_degree(), 12);
}

TEST(Wmm, ReproducesEveryRowOfNoaasTestValueTable) {
  const auto rows = noaa_rows();
  ASSERT_EQ(rows.size(), 12u);
  for (const TestRow& r : rows) {
    // GIVEN a NOAA test point WHEN the model is evaluated THEN every element rounds to the table
    const GeomagneticField f =
        wmm2025().evaluate(at(r.lat_deg, r.lon_deg, r.height_km * 1000.0), r.year);
    SCOPED_TRACE(testing::Message()
                 << r.year << " " << r.height_km << " km " << r.lat_deg << " " << r.lon_deg);
    EXPECT_NEAR(f.B_n_T.x() / kNanoTesla, r.X, kFieldTol_nT);
    EXPECT_NEAR(f.B_n_T.y() / kNanoTesla, r.Y, kFieldTol_nT);
    EXPECT_NEAR(f.B_n_T.z() / kNanoTesla, r.Z, kFieldTol_nT);
    EXPECT_NEAR(f.horizontal_T / kNanoTesla, r.H, kFieldTol_nT);
    EXPECT_NEAR(f.total_T / kNanoTesla, r.F, kFieldTol_nT);
    EXPECT_NEAR(f.inclination_rad / kRadPerDeg, r.I_deg, kAngleTol_deg);
    EXPECT_NEAR(f.declination_rad / kRadPerDeg, r.D_deg, kAngleTol_deg);
    if (std::isnan(r.GV_deg))
      EXPECT_TRUE(std::isnan(f.grid_variation_rad));
    else
      EXPECT_NEAR(f.grid_variation_rad / kRadPerDeg, r.GV_deg, kAngleTol_deg);
    EXPECT_NEAR(f.B_n_dot_T_per_yr.x() / kNanoTesla, r.Xdot, kFieldTol_nT);
    EXPECT_NEAR(f.B_n_dot_T_per_yr.y() / kNanoTesla, r.Ydot, kFieldTol_nT);
    EXPECT_NEAR(f.B_n_dot_T_per_yr.z() / kNanoTesla, r.Zdot, kFieldTol_nT);
    EXPECT_NEAR(f.horizontal_dot_T_per_yr / kNanoTesla, r.Hdot, kFieldTol_nT);
    EXPECT_NEAR(f.total_dot_T_per_yr / kNanoTesla, r.Fdot, kFieldTol_nT);
    EXPECT_NEAR(f.inclination_dot_rad_per_yr / kRadPerDeg, r.Idot_deg, kAngleTol_deg);
    EXPECT_NEAR(f.declination_dot_rad_per_yr / kRadPerDeg, r.Ddot_deg, kAngleTol_deg);
    EXPECT_EQ(f.flags, kWmmFlagNone);
  }
}

TEST(Wmm, MatchesTheReadmeNoteForMexicaliIn2026) {
  // README: "about +10.5 deg E, inclination 58.0 deg, total field 45.7 uT" in 2026, one printed
  // decimal. D and I agree to half a unit of it (0.05 deg). F falls by ~0.11 uT/yr here (45.75 uT
  // at 2025.0, 45.64 uT at 2026.0), so the note's "45.7" fits the year only to within 0.1 uT.
  const GeomagneticField f = wmm2025().evaluate(at(32.62, -115.45, 0.0), 2026.0);
  EXPECT_NEAR(f.declination_rad / kRadPerDeg, 10.5, 0.05);
  EXPECT_NEAR(f.inclination_rad / kRadPerDeg, 58.0, 0.05);
  EXPECT_NEAR(f.total_T * 1e6, 45.7, 0.1);
}

TEST(Wmm, SecularVariationEqualsTheTimeDerivativeOfTheField) {
  // Independent oracle: central finite difference of evaluate() over +-0.01 yr.
  const GeodeticPosition p = at(-33.9, 18.4, 1500.0);
  const double t = 2027.3, h = 0.01;
  const GeomagneticField f = wmm2025().evaluate(p, t);
  const GeomagneticField a = wmm2025().evaluate(p, t + h), b = wmm2025().evaluate(p, t - h);
  EXPECT_LT(((a.B_n_T - b.B_n_T) / (2 * h) - f.B_n_dot_T_per_yr).norm(), 1e-15);
  EXPECT_NEAR((a.horizontal_T - b.horizontal_T) / (2 * h), f.horizontal_dot_T_per_yr, 1e-14);
  EXPECT_NEAR((a.total_T - b.total_T) / (2 * h), f.total_dot_T_per_yr, 1e-14);
  EXPECT_NEAR((a.declination_rad - b.declination_rad) / (2 * h), f.declination_dot_rad_per_yr,
              1e-9);
  EXPECT_NEAR((a.inclination_rad - b.inclination_rad) / (2 * h), f.inclination_dot_rad_per_yr,
              1e-9);
}

TEST(Wmm, IsFiniteAndContinuousAtTheGeographicPoles) {
  // GIVEN the exact poles WHEN evaluated THEN finite and equal to the limit along the meridian
  for (double lat : {90.0, -90.0}) {
    const GeomagneticField pole = wmm2025().evaluate(at(lat, 30.0, 0.0), 2026.0);
    const GeomagneticField near =
        wmm2025().evaluate(at(lat - std::copysign(1e-7, lat), 30.0, 0.0), 2026.0);
    ASSERT_TRUE(pole.B_n_T.allFinite());
    EXPECT_LT((pole.B_n_T - near.B_n_T).norm(), 1e-12);  // 1 pT; 1e-7 deg is ~1 cm of ground
  }
}

TEST(Wmm, FlagsDatesAndHeightsOutsideTheValidityDomain) {
  const GeodeticPosition p = at(10.0, 20.0, 0.0);
  EXPECT_EQ(wmm2025().evaluate(p, 2025.0).flags, kWmmFlagNone);
  EXPECT_EQ(wmm2025().evaluate(p, 2030.0).flags, kWmmFlagNone);
  EXPECT_EQ(wmm2025().evaluate(p, 2024.99).flags, kWmmFlagDateOutsideValidity);
  EXPECT_EQ(wmm2025().evaluate(p, 2030.01).flags, kWmmFlagDateOutsideValidity);
  EXPECT_FALSE(wmm2025().date_is_valid(2031.0));
  EXPECT_EQ(wmm2025().evaluate(at(10.0, 20.0, 900e3), 2026.0).flags, kWmmFlagHeightOutsideValidity);
  EXPECT_EQ(wmm2025().evaluate(at(10.0, 20.0, -2000.0), 2035.0).flags,
            kWmmFlagHeightOutsideValidity | kWmmFlagDateOutsideValidity);
}

TEST(Wmm, DecimalYearFollowsNoaasDayOfYearRule) {
  EXPECT_DOUBLE_EQ(decimal_year_from_date(2025, 1, 1), 2025.0);
  EXPECT_DOUBLE_EQ(decimal_year_from_date(2025, 7, 2), 2025.0 + 182.0 / 365.0);
  EXPECT_DOUBLE_EQ(decimal_year_from_date(2028, 12, 31), 2028.0 + 365.0 / 366.0);
  EXPECT_THROW(decimal_year_from_date(2025, 2, 29), std::invalid_argument);
  EXPECT_THROW(decimal_year_from_date(2025, 13, 1), std::invalid_argument);
}

namespace {
// Replaces line `line_number` (1-based) of the real file, or erases it when `replacement` is null.
std::string edit_line(const std::string& text, int line_number, const char* replacement) {
  std::istringstream in(text);
  std::string out;
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (n == line_number) {
      if (replacement != nullptr) out += std::string(replacement) + "\n";
    } else {
      out += line + "\n";
    }
  }
  return out;
}

int parse_error_line(const std::string& text, const std::string& expected_fragment) {
  try {
    (void)WorldMagneticModel::parse(text);
  } catch (const WmmParseError& e) {
    EXPECT_NE(std::string(e.what()).find(expected_fragment), std::string::npos) << e.what();
    return e.line();
  }
  ADD_FAILURE() << "no WmmParseError for a text expected to contain '" << expected_fragment << "'";
  return -1;
}
}  // namespace

TEST(Wmm, RejectsMalformedCoefficientTextNamingTheLine) {
  const std::string good = cof_text();
  // Line 1 is the header; line 2 is "1 0 ...", line 5 is "2 1 ...".
  EXPECT_EQ(parse_error_line(edit_line(good, 5, "  2  1   2951.1   -3133.6       -5.2"),
                             "expected 6 fields"),
            5);
  EXPECT_EQ(parse_error_line(edit_line(good, 5, "  2  1   2951.1   -3133.6       -5.2  x"),
                             "h_dot is not"),
            5);
  EXPECT_EQ(
      parse_error_line(edit_line(good, 5, "  2  3   2951.1   -3133.6  -5.2  -27.7"), "order m = 3"),
      5);
  EXPECT_EQ(parse_error_line(edit_line(good, 5, "  2.5 1   2951.1   -3133.6  -5.2  -27.7"),
                             "degree n is not"),
            5);
  EXPECT_EQ(parse_error_line(
                edit_line(good, 4, "  2  0   -2556.6       7.0       -11.6        0.0"), "m = 0"),
            4);
  EXPECT_EQ(parse_error_line(edit_line(good, 5, "  1  1   2951.1   -3133.6  -5.2  -27.7"),
                             "first on line 3"),
            5);
  EXPECT_EQ(parse_error_line(edit_line(good, 1, "2025.0"), "header"), 1);
  EXPECT_EQ(parse_error_line(edit_line(good, 1, "abc WMM-2025 11/13/2024"), "epoch"), 1);
  // A missing term is reported at the end-of-coefficients line (line 91 after erasing one).
  EXPECT_EQ(parse_error_line(edit_line(good, 5, nullptr), "missing term n = 2, m = 1"), 91);
  // A truncated file has no end marker.
  const std::string truncated = good.substr(0, good.find("999999"));
  EXPECT_GT(parse_error_line(truncated, "missing end-of-coefficients"), 0);
  EXPECT_EQ(parse_error_line("", "empty"), 0);
}

TEST(Wmm, AcceptsWindowsLineEndingsAndBlankLines) {
  std::string crlf;
  for (char ch : cof_text()) {
    if (ch == '\n')
      crlf += "\r\n\r\n";
    else
      crlf += ch;
  }
  const WorldMagneticModel m = WorldMagneticModel::parse(crlf);
  const GeodeticPosition p = at(45.0, 7.0, 300.0);
  EXPECT_EQ(m.evaluate(p, 2026.0).B_n_T, wmm2025().evaluate(p, 2026.0).B_n_T);
}
