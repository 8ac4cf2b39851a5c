#include "hikz/earth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "hikz/units.h"

using namespace hikz;
namespace {
using hikz::kRadPerDeg;

// Independent oracle: Somigliana's formula in its original form (Heiskanen & Moritz 2-78),
// gamma = (a ge cos^2 + b gp sin^2) / sqrt(a^2 cos^2 + b^2 sin^2), from a, b, ge, gp only.
double somigliana_original(double lat) {
  const double c2 = std::cos(lat) * std::cos(lat), s2 = std::sin(lat) * std::sin(lat);
  const double a = Wgs84::a_m, b = Wgs84::b_m;
  return (a * Wgs84::gamma_e_m_s2 * c2 + b * Wgs84::gamma_p_m_s2 * s2) /
         std::sqrt(a * a * c2 + b * b * s2);
}
}  // namespace

TEST(Earth, NormalGravityMatchesWgs84AtTheEquatorAndThePoles) {
  EXPECT_NEAR(normal_gravity(0.0, 0.0), 9.7803253359, 1e-10);
  EXPECT_NEAR(normal_gravity(90.0 * kRadPerDeg, 0.0), 9.8321849378, 1e-10);
  EXPECT_NEAR(normal_gravity(-90.0 * kRadPerDeg, 0.0), 9.8321849378, 1e-10);
}

TEST(Earth, NormalGravityOnTheEllipsoidAgreesWithSomiglianasOriginalForm) {
  // b is printed to 0.1 mm (TR8350.2 table 3.3), which bounds the agreement near 1e-10 m/s^2.
  for (double lat = -90.0; lat <= 90.0; lat += 7.5)
    EXPECT_NEAR(normal_gravity(lat * kRadPerDeg, 0.0), somigliana_original(lat * kRadPerDeg), 1e-9)
        << lat;
}

TEST(Earth, FreeAirGradientIsTheTextbook0_3086MilligalPerMetre) {
  // GIVEN 45 deg latitude WHEN rising 1 m THEN gravity falls by 0.3086 mGal (3.086e-6 m/s^2),
  // the standard free-air gradient; 0.3 % covers its variation with latitude (+-0.15 %).
  const double lat = 45.0 * kRadPerDeg;
  const double gradient = (normal_gravity(lat, 1.0) - normal_gravity(lat, -1.0)) / 2.0;
  EXPECT_NEAR(gradient, -3.086e-6, 3.086e-6 * 3e-3);
  // Gravity falls monotonically with height at every latitude (up to 20 km, the formula's range).
  for (double lat_deg : {0.0, 30.0, 60.0, 90.0})
    EXPECT_LT(normal_gravity(lat_deg * kRadPerDeg, 20e3),
              normal_gravity(lat_deg * kRadPerDeg, 0.0) - 0.06);
}

TEST(Earth, EarthRateIsOneTurnPerSiderealDayAndLiesInTheMeridianPlane) {
  // Independent oracle: 2 pi / sidereal day (86164.0905 s); WGS-84 rounds omega to 7 digits.
  EXPECT_NEAR(kEarthRate_rad_s, 2.0 * std::numbers::pi / 86164.0905, 1e-11);
  EXPECT_NEAR(kEarthRate_rad_s * 3600.0 / kRadPerDeg, 15.041,
              1e-3);  // the deg/h of the method notes
  const Vec3 w = earth_rate_n(32.62 * kRadPerDeg);
  EXPECT_NEAR(w.norm(), kEarthRate_rad_s, 1e-18);
  EXPECT_EQ(w.y(), 0.0);
  EXPECT_GT(w.x(), 0.0);  // points north...
  EXPECT_LT(w.z(), 0.0);  // ...and up in the northern hemisphere (NED z is down)
  EXPECT_NEAR(normal_gravity_n(0.3, 10.0).z(), normal_gravity(0.3, 10.0), 0.0);
}
