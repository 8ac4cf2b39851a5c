#include "hikz/earth.h"

#include <cmath>

namespace hikz {

double normal_gravity(double latitude_rad, double height_m) {
  const double s2 = std::sin(latitude_rad) * std::sin(latitude_rad);
  // TR8350.2 eq. 4-1 (Somigliana): exact normal gravity on the ellipsoid.
  const double gamma0 =
      Wgs84::gamma_e_m_s2 * (1.0 + Wgs84::k * s2) / std::sqrt(1.0 - Wgs84::e2 * s2);
  // TR8350.2 eq. 4-3: Taylor expansion in h to second order of the normal field above it.
  const double h = height_m, a = Wgs84::a_m;
  const double factor =
      1.0 - 2.0 / a * (1.0 + Wgs84::f + Wgs84::m - 2.0 * Wgs84::f * s2) * h + 3.0 * h * h / (a * a);
  return gamma0 * factor;
}

Vec3 normal_gravity_n(double latitude_rad, double height_m) {
  return {0.0, 0.0, normal_gravity(latitude_rad, height_m)};
}

Vec3 earth_rate_n(double latitude_rad) {
  return kEarthRate_rad_s * Vec3(std::cos(latitude_rad), 0.0, -std::sin(latitude_rad));
}

}  // namespace hikz
