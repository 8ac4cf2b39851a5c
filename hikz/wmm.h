#pragma once
// World Magnetic Model (WMM): the main field and its secular variation from a spherical-harmonic
// coefficient set (NOAA's .COF format). Supplies the declination of thesis eq. 2.58 and the
// reference field strength that magnetometer calibration is scaled to.
//
// Algorithm: "The US/UK World Magnetic Model for 2025-2030: Technical Report" (NOAA NCEI/BGS),
// section 1.2 (model equations): geodetic -> geocentric spherical coordinates, Schmidt
// semi-normalised associated Legendre functions, field in the spherical frame, rotated back to the
// ellipsoidal (geodetic) frame. Inside, everything is SI: tesla, radians, metres; time is the
// decimal year because the model itself is linear in decimal years.
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "hikz/types.h"

namespace hikz {

/// Malformed coefficient text. `line()` is 1-based (0 when the error is not tied to one line).
class WmmParseError : public std::runtime_error {
 public:
  WmmParseError(int line, const std::string& message);
  int line() const noexcept { return line_; }

 private:
  int line_;
};

/// A point on or above the WGS-84 ellipsoid.
struct GeodeticPosition {
  double latitude_rad = 0.0;   ///< geodetic latitude, rad, [-pi/2, pi/2]
  double longitude_rad = 0.0;  ///< longitude, rad, east positive (any range)
  double height_m = 0.0;       ///< height above the WGS-84 ellipsoid, m
};

/// Flags for an evaluation outside the model's stated domain (the result is still computed).
enum WmmFlag : unsigned {
  kWmmFlagNone = 0,
  kWmmFlagDateOutsideValidity = 1u << 0,    ///< decimal year outside [epoch, epoch + 5]
  kWmmFlagHeightOutsideValidity = 1u << 1,  ///< height outside [-1 km, 850 km] (WMM report 1.1)
};

/// Geomagnetic field elements at one place and time, in the local NED frame (X north, Y east,
/// Z down) of the geodetic position.
struct GeomagneticField {
  Vec3 B_n_T = Vec3::Zero();     ///< X, Y, Z: flux density in NED, T
  double horizontal_T = 0.0;     ///< H = |(X, Y)|, T
  double total_T = 0.0;          ///< F = |(X, Y, Z)|, T
  double declination_rad = 0.0;  ///< D = atan2(Y, X), east positive, rad in (-pi, pi]
  double inclination_rad = 0.0;  ///< I = atan2(Z, H), down positive, rad
  /// Grid variation (polar regions only, |latitude| >= 55 deg, as in NOAA's software):
  /// D - longitude in the north, D + longitude in the south, rad in (-pi, pi]; NaN elsewhere.
  double grid_variation_rad = 0.0;
  Vec3 B_n_dot_T_per_yr = Vec3::Zero();     ///< secular variation of X, Y, Z, T/yr
  double horizontal_dot_T_per_yr = 0.0;     ///< dH/dt, T/yr
  double total_dot_T_per_yr = 0.0;          ///< dF/dt, T/yr
  double declination_dot_rad_per_yr = 0.0;  ///< dD/dt, rad/yr
  double inclination_dot_rad_per_yr = 0.0;  ///< dI/dt, rad/yr
  unsigned flags = kWmmFlagNone;            ///< WmmFlag bits
};

/// The model: coefficients parsed from NOAA's COF text, evaluated anywhere.
class WorldMagneticModel {
 public:
  /// Parses COF text (header "epoch name release-date", then "n m g h g_dot h_dot" lines in nT
  /// and nT/yr, ended by a line of 9s). Throws WmmParseError naming the line on malformed text:
  /// wrong field count, non-numbers, n or m out of range, non-zero h for m = 0, duplicate or
  /// missing (n, m) terms.
  static WorldMagneticModel parse(std::string_view cof_text);

  /// Field at `position` and `decimal_year` (e.g. 2026.5). Outside the validity window the
  /// field is still extrapolated linearly and the result carries a WmmFlag.
  GeomagneticField evaluate(const GeodeticPosition& position, double decimal_year) const;

  double epoch_year() const noexcept { return epoch_year_; }
  double valid_until_year() const noexcept { return epoch_year_ + 5.0; }  ///< WMM report 1.1
  const std::string& model_name() const noexcept { return model_name_; }
  const std::string& release_date() const noexcept { return release_date_; }
  int max_degree() const noexcept { return max_degree_; }
  bool date_is_valid(double decimal_year) const noexcept;

 private:
  WorldMagneticModel() = default;
  static std::size_t index(int n, int m) noexcept;

  double epoch_year_ = 0.0;
  std::string model_name_;
  std::string release_date_;
  int max_degree_ = 0;
  // Triangular arrays indexed by index(n, m), n = 0..max_degree (n = 0 unused), in tesla.
  std::vector<double> g_T_, h_T_, g_dot_T_per_yr_, h_dot_T_per_yr_;
};

/// Decimal year of a Gregorian calendar date at 00:00 UTC, as NOAA's software computes it:
/// year + (day_of_year - 1) / days_in_year. Throws std::invalid_argument for impossible dates.
double decimal_year_from_date(int year, int month, int day);

}  // namespace hikz
