// The built-in World Magnetic Models (rig/data/WMM*.COF, embedded at build time): the model valid
// at each date, checked against NOAA's published test values, and the refusal of a date outside
// all of them only where a magnetometer needs the field.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "hikz/units.h"
#include "rig/env/site.h"

namespace {

using hikz::kRadPerDeg;
constexpr double kNanoTesla = 1e-9;

struct Row {
  double year, height_km, lat_deg, lon_deg, X, Y, Z, H, F, I_deg, D_deg;
};

std::vector<Row> csv_rows(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot open " << path;
  std::vector<Row> rows;
  std::string line;
  std::getline(in, line);  // date,alt,lat,lon,x,y,z,h,f,incl,decl,gv
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<double> v;
    for (std::string cell; std::getline(ss, cell, ',');) v.push_back(std::stod(cell));
    EXPECT_EQ(v.size(), 12u) << line;
    if (v.size() == 12u)
      rows.push_back({v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10]});
  }
  return rows;
}

TEST(MagneticModels, TheThreeBuiltInModelsCover2015To2030InOrder) {
  const auto models = rig::env::magnetic_models();
  ASSERT_EQ(models.size(), 3u);
  EXPECT_EQ(models[0].model_name(), "WMM-2015v2");
  EXPECT_EQ(models[1].model_name(), "WMM-2020");
  EXPECT_EQ(models[2].model_name(), "WMM-2025");
  EXPECT_EQ(rig::env::magnetic_model_at(2016.4)->model_name(), "WMM-2015v2");
  EXPECT_EQ(rig::env::magnetic_model_at(2020.0)->model_name(),
            "WMM-2020");  // the newer wins the overlap
  EXPECT_EQ(rig::env::magnetic_model_at(2024.99)->model_name(), "WMM-2020");
  EXPECT_EQ(rig::env::magnetic_model_at(2026.5)->model_name(), "WMM-2025");
  EXPECT_EQ(rig::env::magnetic_model_at(2014.99), nullptr);
  EXPECT_EQ(rig::env::magnetic_model_at(2030.01), nullptr);
  EXPECT_EQ(rig::env::magnetic_model_list(),
            "WMM-2015v2 2015.0-2020.0, WMM-2020 2020.0-2025.0, WMM-2025 2025.0-2030.0");
}

TEST(MagneticModels, EachDateUsesItsModelAndReproducesNoaasTestValues) {
  // GIVEN NOAA's test points for WMM2015, WMM2020 and WMM2025 (printed to 0.1 nT and 0.01 deg)
  const auto rows = csv_rows(std::string(RIG_SHARED_DATA_DIR) + "/WMM2015_2020_test_values.csv");
  ASSERT_GT(rows.size(), 100u);
  int checked = 0;
  for (const Row& r : rows) {
    // WHEN the site's date picks its model
    const rig::env::Site site{"test point", r.lat_deg, r.lon_deg, r.height_km * 1000.0, r.year};
    SCOPED_TRACE(testing::Message()
                 << r.year << " " << r.height_km << " km " << r.lat_deg << " " << r.lon_deg);
    const auto env = rig::env::make_environment(site);
    const hikz::GeomagneticField f = env.field;
    EXPECT_EQ(env.magnetic_model, r.year < 2020.0   ? "WMM-2015v2"
                                  : r.year < 2025.0 ? "WMM-2020"
                                                    : "WMM-2025");
    // THEN every element rounds to the printed value. The rows before 2020 are NOAA's test
    // values of the original WMM2015; WMM2015v2 (an out-of-cycle revision, 2019) changed its
    // coefficients, by up to 47 nT at these points (measured), far inside the model's own error
    // budget (about 150 nT) and far from what another model gives there (WMM2020 run back to
    // 2015 is hundreds of nT off): those rows are held to 60 nT, and the angles to what 60 nT
    // turns the horizontal field by.
    const bool v1_row = r.year < 2020.0;
    const double field_tol = v1_row ? 60.0 : 0.05 + 1e-6;
    const double angle_tol = v1_row ? 60.0 / r.H / kRadPerDeg : 0.005 + 1e-6;
    EXPECT_NEAR(f.B_n_T.x() / kNanoTesla, r.X, field_tol);
    EXPECT_NEAR(f.B_n_T.y() / kNanoTesla, r.Y, field_tol);
    EXPECT_NEAR(f.B_n_T.z() / kNanoTesla, r.Z, field_tol);
    EXPECT_NEAR(f.total_T / kNanoTesla, r.F, field_tol);
    EXPECT_NEAR(f.declination_rad / kRadPerDeg, r.D_deg, angle_tol);
    EXPECT_NEAR(f.inclination_rad / kRadPerDeg, r.I_deg, angle_tol);
    ++checked;
  }
  EXPECT_EQ(checked, static_cast<int>(rows.size()));
}

TEST(MagneticModels, ADateOutsideEveryModelGetsTheNearestOneFlagged) {
  // a 2010 log (no magnetometer): gravity is all it needs, the field is the nearest model's
  const auto env = rig::env::make_environment({"Stockholm", 59.35, 18.07, 20.0, 2010.4});
  EXPECT_EQ(env.magnetic_model, "WMM-2015v2");
  EXPECT_NE(env.field.flags & hikz::kWmmFlagDateOutsideValidity, 0u);
  EXPECT_NEAR(env.gravity_mps2, 9.8186, 1e-3);  // normal gravity at 59.35 N
}

}  // namespace
