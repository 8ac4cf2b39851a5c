#include "hikz/heading.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "hikz/rotation.h"
#include "hikz/units.h"
#include "hikz/wmm.h"

using namespace hikz;
namespace {
using hikz::kRadPerDeg;

// A WMM-like field for Mexicali 2026 (D = +10.5 deg, I = 58.0 deg, F = 45.7 uT), NED, tesla.
Vec3 field_n(double declination_rad, double inclination_rad = 58.0 * kRadPerDeg,
             double total_T = 45.7e-6) {
  const double H = total_T * std::cos(inclination_rad);
  return {H * std::cos(declination_rad), H * std::sin(declination_rad),
          total_T * std::sin(inclination_rad)};
}

// The body sees m_b = C_bn m_n = C_nb^T m_n, with C_nb from the independent rotation module.
Vec3 body_field(const Vec3& rpy, const Vec3& m_n) { return dcm_from_euler(rpy).transpose() * m_n; }
}  // namespace

TEST(Heading, LevelFieldUndoesRollAndPitchButKeepsYaw) {
  // GIVEN any attitude WHEN levelled THEN m_h = Rz(yaw)^T m_n (oracle: dcm_from_euler)
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> tilt(-60.0 * kRadPerDeg, 60.0 * kRadPerDeg),
      yaw(-std::numbers::pi, std::numbers::pi);
  const Vec3 m_n = field_n(10.5 * kRadPerDeg);
  for (int i = 0; i < 200; ++i) {
    const Vec3 rpy(tilt(rng), tilt(rng), yaw(rng));
    const Vec3 expected = dcm_from_euler(Vec3(0, 0, rpy.z())).transpose() * m_n;
    EXPECT_LT((level_magnetic_field(body_field(rpy, m_n), rpy.x(), rpy.y()) - expected).norm(),
              1e-18);
  }
}

TEST(Heading, IsRightInAllFourQuadrantsWhenLevel) {
  const Vec3 m_n = field_n(0.0);
  for (double yaw_deg :
       {0.0, 30.0, 89.0, 90.0, 91.0, 135.0, 179.0, 180.0, -179.0, -135.0, -90.0, -45.0, -1.0}) {
    const double h =
        heading_from_magnetometer(body_field(Vec3(0, 0, yaw_deg * kRadPerDeg), m_n), 0.0, 0.0, 0.0);
    EXPECT_NEAR(wrap_pi(h - yaw_deg * kRadPerDeg), 0.0, 1e-12) << yaw_deg;
    EXPECT_GT(h, -std::numbers::pi);
    EXPECT_LE(h, std::numbers::pi);
  }
  // Body x pointing east: the field comes from the body's left, m_y < 0, heading +90 deg.
  const Vec3 m_b_east = body_field(Vec3(0, 0, 90.0 * kRadPerDeg), m_n);
  EXPECT_LT(m_b_east.y(), 0.0);
  EXPECT_NEAR(heading_from_magnetometer(m_b_east, 0, 0, 0), 90.0 * kRadPerDeg, 1e-12);
}

TEST(Heading, IsRightWithRollAndPitchUpTo60DegreesInEveryQuadrant) {
  const double declination = 10.5 * kRadPerDeg;
  const Vec3 m_n = field_n(declination);
  for (double roll = -60.0; roll <= 60.0; roll += 15.0)
    for (double pitch = -60.0; pitch <= 60.0; pitch += 15.0)
      for (double yaw = -180.0 + 22.5; yaw <= 180.0; yaw += 45.0) {
        const Vec3 rpy(roll * kRadPerDeg, pitch * kRadPerDeg, yaw * kRadPerDeg);
        const double h =
            heading_from_magnetometer(body_field(rpy, m_n), rpy.x(), rpy.y(), declination);
        EXPECT_NEAR(wrap_pi(h - rpy.z()), 0.0, 1e-12) << roll << " " << pitch << " " << yaw;
      }
}

TEST(Heading, DeclinationIsAddedWithEastPositiveSign) {
  // GIVEN D = +10 deg (magnetic north 10 deg east of true north) and a body pointing at
  // magnetic north WHEN heading is computed THEN true heading is +10 deg
  const double D = 10.0 * kRadPerDeg;
  const Vec3 m_n = field_n(D);
  const Vec3 m_b = body_field(Vec3(0, 0, D), m_n);  // body x along magnetic north
  EXPECT_NEAR(m_b.y(), 0.0, 1e-18);                 // no sideways field: it is pointing at it
  EXPECT_NEAR(heading_from_magnetometer(m_b, 0.0, 0.0, D), 10.0 * kRadPerDeg, 1e-12);
  EXPECT_NEAR(heading_from_magnetometer(m_b, 0.0, 0.0, 0.0), 0.0, 1e-12);  // magnetic heading
  // West declination, and wrapping across +-180 deg.
  const Vec3 m_n_w = field_n(-15.0 * kRadPerDeg);
  const Vec3 m_b_s = body_field(Vec3(0.2, -0.3, 170.0 * kRadPerDeg), m_n_w);
  EXPECT_NEAR(heading_from_magnetometer(m_b_s, 0.2, -0.3, -15.0 * kRadPerDeg), 170.0 * kRadPerDeg,
              1e-12);
  const Vec3 m_b_w = body_field(Vec3(0.0, 0.0, -175.0 * kRadPerDeg), field_n(10.0 * kRadPerDeg));
  EXPECT_NEAR(heading_from_magnetometer(m_b_w, 0.0, 0.0, 10.0 * kRadPerDeg), -175.0 * kRadPerDeg,
              1e-12);
}

TEST(Heading, IgnoringTiltGivesTheErrorThatCompensationRemoves) {
  // GIVEN 30 deg roll at I = 58 deg WHEN the tilt is not compensated THEN the heading is far off:
  // the large vertical field leaks into m_y. This guards against a no-op level_magnetic_field.
  const Vec3 m_n = field_n(0.0);
  const Vec3 rpy(30.0 * kRadPerDeg, 0.0, 0.0);
  const Vec3 m_b = body_field(rpy, m_n);
  EXPECT_GT(std::abs(heading_from_magnetometer(m_b, 0.0, 0.0, 0.0)), 30.0 * kRadPerDeg);
  EXPECT_NEAR(heading_from_magnetometer(m_b, rpy.x(), rpy.y(), 0.0), 0.0, 1e-12);
}

TEST(Heading, GivesTrueHeadingFromTheWmmFieldAndDeclinationAtMexicali) {
  // GIVEN the WMM2025 field at Mexicali in 2026 seen by a tilted body WHEN the heading uses the
  // model's declination THEN it is the true yaw of the body
  std::ifstream in(std::string(RIG_SHARED_DATA_DIR) + "/WMM2025.COF", std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  const WorldMagneticModel wmm = WorldMagneticModel::parse(text.str());
  const GeomagneticField f = wmm.evaluate({32.62 * kRadPerDeg, -115.45 * kRadPerDeg, 0.0}, 2026.0);
  for (double yaw = -170.0; yaw <= 180.0; yaw += 20.0) {
    const Vec3 rpy(-25.0 * kRadPerDeg, 40.0 * kRadPerDeg, yaw * kRadPerDeg);
    const double h =
        heading_from_magnetometer(body_field(rpy, f.B_n_T), rpy.x(), rpy.y(), f.declination_rad);
    EXPECT_NEAR(wrap_pi(h - rpy.z()), 0.0, 1e-12) << yaw;
  }
}
