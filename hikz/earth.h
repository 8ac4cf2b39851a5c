#pragma once
// Earth model for strapdown navigation: WGS-84 normal gravity and Earth rotation rate
// (thesis eqs. 2.61-2.65 use g and the Earth rate Omega; the thesis gives neither a model nor a
// value, so we take them from WGS-84, NIMA TR8350.2 3rd ed., tables 3.1-3.4 and eqs. 4-1 to 4-3).
#include "hikz/types.h"

namespace hikz {

/// WGS-84 defining and derived constants (NIMA TR8350.2, tables 3.1, 3.3 and 3.4).
struct Wgs84 {
  static constexpr double a_m = 6378137.0;              ///< semi-major axis, m
  static constexpr double f = 1.0 / 298.257223563;      ///< flattening
  static constexpr double b_m = 6356752.3142;           ///< semi-minor axis, m
  static constexpr double e2 = 6.69437999014e-3;        ///< first eccentricity squared
  static constexpr double gm_m3_s2 = 3.986004418e14;    ///< geocentric gravitational constant
  static constexpr double omega_rad_s = 7.292115e-5;    ///< Earth rotation rate, rad/s
  static constexpr double gamma_e_m_s2 = 9.7803253359;  ///< normal gravity at the equator
  static constexpr double gamma_p_m_s2 = 9.8321849378;  ///< normal gravity at the poles
  static constexpr double k = 0.00193185265241;         ///< Somigliana constant b*gp/(a*ge) - 1
  static constexpr double m = 0.00344978650684;         ///< omega^2 a^2 b / GM
};

/// Earth rotation rate (WGS-84), rad/s: 15.041 deg/h.
inline constexpr double kEarthRate_rad_s = Wgs84::omega_rad_s;

/// Magnitude of normal gravity (gravitation + centrifugal), m/s^2, at geodetic latitude (rad)
/// and height above the ellipsoid (m): Somigliana's closed formula on the ellipsoid (TR8350.2
/// eq. 4-1) times the second-order free-air correction (eq. 4-3), which TR8350.2 recommends
/// for heights up to about 20 km.
double normal_gravity(double latitude_rad, double height_m);

/// Normal gravity vector in the local NED frame, m/s^2: (0, 0, +g), since it points down.
/// The deflection of the normal from the plumb line (< 1 arcmin) is ignored.
Vec3 normal_gravity_n(double latitude_rad, double height_m);

/// Earth rotation vector in the local NED frame, rad/s: Omega * (cos(lat), 0, -sin(lat)).
Vec3 earth_rate_n(double latitude_rad);

}  // namespace hikz
