#include "hikz/wmm.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>
#include <system_error>

#include "hikz/rotation.h"

namespace hikz {
namespace {

// WGS-84 ellipsoid (NIMA TR8350.2 table 3.1), used for the geodetic -> geocentric conversion.
constexpr double kWgs84A_m = 6378137.0;
constexpr double kWgs84F = 1.0 / 298.257223563;
constexpr double kWgs84E2 = kWgs84F * (2.0 - kWgs84F);
// Geomagnetic reference radius of the spherical-harmonic expansion (WMM report 1.2).
constexpr double kReferenceRadius_m = 6371200.0;
// Validity domain stated in WMM report 1.1.
constexpr double kValidityYears = 5.0;
constexpr double kMinHeight_m = -1000.0;
constexpr double kMaxHeight_m = 850000.0;
// Grid variation is defined by NOAA only in the polar stereographic regions.
constexpr double kPolarLatitude_rad = 55.0 * std::numbers::pi / 180.0;
// Far above any published model (WMM 12, WMMHR 133); guards memory against a corrupt file.
constexpr int kMaxSupportedDegree = 1000;
constexpr double kNanoTesla_T = 1e-9;

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
  return fields;
}

template <typename T>
bool parse_number(std::string_view text, T& value) {
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') ++first;  // from_chars rejects a leading '+'
  const auto [ptr, ec] = std::from_chars(first, last, value);
  return ec == std::errc() && ptr == last;
}

double parse_real(int line, std::string_view text, const char* what) {
  double value = 0.0;
  if (!parse_number(text, value) || !std::isfinite(value))
    throw WmmParseError(line,
                        std::string(what) + " is not a finite number: '" + std::string(text) + "'");
  return value;
}

int parse_integer(int line, std::string_view text, const char* what) {
  int value = 0;
  if (!parse_number(text, value))
    throw WmmParseError(line,
                        std::string(what) + " is not an integer: '" + std::string(text) + "'");
  return value;
}

struct Term {
  int n = 0, m = 0, line = 0;
  double g = 0.0, h = 0.0, g_dot = 0.0, h_dot = 0.0;  // nT, nT/yr as in the file
};

// Sums of the spherical-harmonic series for one coefficient set (field or secular variation),
// in the geocentric spherical frame: X' north, Y' east, Z' down (WMM report 1.2).
struct SphericalSums {
  double x = 0.0, y = 0.0, z = 0.0;
};

}  // namespace

WmmParseError::WmmParseError(int line, const std::string& message)
    : std::runtime_error(line > 0
                             ? "WMM coefficients, line " + std::to_string(line) + ": " + message
                             : "WMM coefficients: " + message),
      line_(line) {}

std::size_t WorldMagneticModel::index(int n, int m) noexcept {
  return static_cast<std::size_t>(n * (n + 1) / 2 + m);
}

bool WorldMagneticModel::date_is_valid(double decimal_year) const noexcept {
  return decimal_year >= epoch_year_ && decimal_year <= valid_until_year();
}

WorldMagneticModel WorldMagneticModel::parse(std::string_view text) {
  WorldMagneticModel model;
  std::vector<Term> terms;
  bool have_header = false, have_end = false;
  int line_number = 0, end_line = 0;
  std::size_t pos = 0;
  while (pos < text.size() && !have_end) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const auto fields = split_fields(line);
    if (fields.empty()) continue;  // blank lines carry nothing
    if (!have_header) {
      // Header: epoch, model name, release date (NOAA's COF layout).
      if (fields.size() < 2 || fields.size() > 3)
        throw WmmParseError(line_number,
                            "header must be 'epoch model-name [release-date]', found " +
                                std::to_string(fields.size()) + " fields");
      model.epoch_year_ = parse_real(line_number, fields[0], "epoch");
      model.model_name_ = std::string(fields[1]);
      if (fields.size() == 3) model.release_date_ = std::string(fields[2]);
      have_header = true;
      continue;
    }
    if (fields[0].starts_with("9999")) {  // end-of-coefficients marker
      have_end = true;
      end_line = line_number;
      break;
    }
    if (fields.size() != 6)
      throw WmmParseError(line_number, "expected 6 fields 'n m g h g_dot h_dot', found " +
                                           std::to_string(fields.size()));
    Term t;
    t.line = line_number;
    t.n = parse_integer(line_number, fields[0], "degree n");
    t.m = parse_integer(line_number, fields[1], "order m");
    t.g = parse_real(line_number, fields[2], "g");
    t.h = parse_real(line_number, fields[3], "h");
    t.g_dot = parse_real(line_number, fields[4], "g_dot");
    t.h_dot = parse_real(line_number, fields[5], "h_dot");
    if (t.n < 1 || t.n > kMaxSupportedDegree)
      throw WmmParseError(line_number, "degree n = " + std::to_string(t.n) + " outside [1, " +
                                           std::to_string(kMaxSupportedDegree) + "]");
    if (t.m < 0 || t.m > t.n)
      throw WmmParseError(line_number, "order m = " + std::to_string(t.m) +
                                           " outside [0, n = " + std::to_string(t.n) + "]");
    // sin(0 * lambda) = 0: an h for m = 0 has no meaning, so a non-zero one means a shifted column.
    if (t.m == 0 && (t.h != 0.0 || t.h_dot != 0.0))
      throw WmmParseError(line_number, "h and h_dot must be 0 for m = 0");
    terms.push_back(t);
  }
  if (!have_header) throw WmmParseError(0, "empty text: no header line");
  if (!have_end)
    throw WmmParseError(line_number, "missing end-of-coefficients line (9999...): text truncated?");
  if (terms.empty()) throw WmmParseError(end_line, "no coefficients before the end line");

  int max_degree = 0;
  for (const Term& t : terms) max_degree = std::max(max_degree, t.n);
  const std::size_t size = index(max_degree, max_degree) + 1;
  std::vector<int> seen_at(size, 0);
  model.max_degree_ = max_degree;
  model.g_T_.assign(size, 0.0);
  model.h_T_.assign(size, 0.0);
  model.g_dot_T_per_yr_.assign(size, 0.0);
  model.h_dot_T_per_yr_.assign(size, 0.0);
  for (const Term& t : terms) {
    const std::size_t k = index(t.n, t.m);
    if (seen_at[k] != 0)
      throw WmmParseError(t.line, "duplicate term n = " + std::to_string(t.n) +
                                      ", m = " + std::to_string(t.m) + " (first on line " +
                                      std::to_string(seen_at[k]) + ")");
    seen_at[k] = t.line;
    model.g_T_[k] = t.g * kNanoTesla_T;
    model.h_T_[k] = t.h * kNanoTesla_T;
    model.g_dot_T_per_yr_[k] = t.g_dot * kNanoTesla_T;
    model.h_dot_T_per_yr_[k] = t.h_dot * kNanoTesla_T;
  }
  for (int n = 1; n <= max_degree; ++n)
    for (int m = 0; m <= n; ++m)
      if (seen_at[index(n, m)] == 0)
        throw WmmParseError(end_line, "missing term n = " + std::to_string(n) +
                                          ", m = " + std::to_string(m) + " (model has degree " +
                                          std::to_string(max_degree) + ")");
  return model;
}

GeomagneticField WorldMagneticModel::evaluate(const GeodeticPosition& pos,
                                              double decimal_year) const {
  // Geodetic -> geocentric spherical (WMM report 1.2): radius and geocentric latitude phi'.
  const double sin_lat = std::sin(pos.latitude_rad), cos_lat = std::cos(pos.latitude_rad);
  const double rc = kWgs84A_m / std::sqrt(1.0 - kWgs84E2 * sin_lat * sin_lat);
  const double p = (rc + pos.height_m) * cos_lat;
  const double z = (rc * (1.0 - kWgs84E2) + pos.height_m) * sin_lat;
  const double r = std::hypot(p, z);
  const double lat_c = std::atan2(z, p);
  const double x = z / r;  // sin(phi')
  const double c = p / r;  // cos(phi'), >= 0; exactly 0 at the poles, which the series handles
  const double dt_yr = decimal_year - epoch_year_;

  // Schmidt semi-normalised P_n^m(sin phi') = cos^m(phi') * T_n^m(sin phi'). Keeping the cos^m
  // factor outside makes P/cos(phi') (needed for Y') and dP/dphi' regular at the poles, where
  // the textbook form divides by zero. T and its x-derivative dT obey the standard three-term
  // recursion in n at fixed m:
  //   T_m^m = sqrt(1 - 1/(2m)) T_{m-1}^{m-1} (m >= 2), T_0^0 = T_1^1 = 1,
  //   T_n^m = ((2n-1) x T_{n-1}^m - sqrt((n-1)^2 - m^2) T_{n-2}^m) / sqrt(n^2 - m^2).
  const int N = max_degree_;
  const std::size_t size = index(N, N) + 1;
  std::vector<double> T(size, 0.0), dT(size, 0.0);
  std::vector<double> cos_pow(static_cast<std::size_t>(N) + 2, 1.0);
  for (std::size_t m = 1; m < cos_pow.size(); ++m) cos_pow[m] = cos_pow[m - 1] * c;
  double diagonal = 1.0;
  for (int m = 0; m <= N; ++m) {
    if (m >= 2) diagonal *= std::sqrt(1.0 - 1.0 / (2.0 * m));
    T[index(m, m)] = diagonal;
    for (int n = std::max(m + 1, 1); n <= N; ++n) {
      const double prev = T[index(n - 1, m)], dprev = dT[index(n - 1, m)];
      const double k2 = (n - 1) * (n - 1) - m * m;
      const double prev2 = n - 2 >= m ? T[index(n - 2, m)] : 0.0;
      const double dprev2 = n - 2 >= m ? dT[index(n - 2, m)] : 0.0;
      const double norm = std::sqrt(static_cast<double>(n * n - m * m));
      T[index(n, m)] = ((2 * n - 1) * x * prev - std::sqrt(k2) * prev2) / norm;
      dT[index(n, m)] = ((2 * n - 1) * (prev + x * dprev) - std::sqrt(k2) * dprev2) / norm;
    }
  }

  std::vector<double> cos_ml(static_cast<std::size_t>(N) + 1),
      sin_ml(static_cast<std::size_t>(N) + 1);
  for (int m = 0; m <= N; ++m) {
    cos_ml[static_cast<std::size_t>(m)] = std::cos(m * pos.longitude_rad);
    sin_ml[static_cast<std::size_t>(m)] = std::sin(m * pos.longitude_rad);
  }

  // Field in the spherical frame (WMM report 1.2):
  //   X' = -sum (a/r)^(n+2) sum (g cos ml + h sin ml) dP/dphi'
  //   Y' =  sum (a/r)^(n+2) sum m (g sin ml - h cos ml) P / cos(phi')
  //   Z' = -sum (n+1) (a/r)^(n+2) sum (g cos ml + h sin ml) P
  auto sum_series = [&](const std::vector<double>& gc, const std::vector<double>& hc) {
    SphericalSums s;
    const double ratio = kReferenceRadius_m / r;
    double radius_power = ratio * ratio;
    for (int n = 1; n <= N; ++n) {
      radius_power *= ratio;  // (a/r)^(n+2)
      for (int m = 0; m <= n; ++m) {
        const std::size_t k = index(n, m);
        const auto um = static_cast<std::size_t>(m);
        const double t = T[k];
        const double P = cos_pow[um] * t;
        // d(cos^m T(sin phi'))/dphi' = -m cos^(m-1) sin T + cos^(m+1) T'
        const double dP = (m > 0 ? -m * cos_pow[um - 1] * x * t : 0.0) + cos_pow[um + 1] * dT[k];
        const double gh_cos = gc[k] * cos_ml[um] + hc[k] * sin_ml[um];
        s.x -= radius_power * gh_cos * dP;
        s.z -= (n + 1) * radius_power * gh_cos * P;
        if (m > 0)
          s.y += radius_power * m * (gc[k] * sin_ml[um] - hc[k] * cos_ml[um]) * cos_pow[um - 1] * t;
      }
    }
    return s;
  };

  std::vector<double> g_t(size), h_t(size);
  for (std::size_t k = 0; k < size; ++k) {  // time-adjusted coefficients, linear secular model
    g_t[k] = g_T_[k] + dt_yr * g_dot_T_per_yr_[k];
    h_t[k] = h_T_[k] + dt_yr * h_dot_T_per_yr_[k];
  }
  // Rotate from the geocentric to the geodetic (ellipsoidal) NED frame by phi' - phi.
  const double psi = lat_c - pos.latitude_rad;
  auto to_geodetic = [&](const SphericalSums& s) {
    return Vec3(s.x * std::cos(psi) - s.z * std::sin(psi), s.y,
                s.x * std::sin(psi) + s.z * std::cos(psi));
  };
  const Vec3 B = to_geodetic(sum_series(g_t, h_t));
  const Vec3 B_dot = to_geodetic(sum_series(g_dot_T_per_yr_, h_dot_T_per_yr_));

  GeomagneticField f;
  f.B_n_T = B;
  f.B_n_dot_T_per_yr = B_dot;
  f.horizontal_T = std::hypot(B.x(), B.y());
  f.total_T = B.norm();
  f.declination_rad = wrap_pi(std::atan2(B.y(), B.x()));
  f.inclination_rad = std::atan2(B.z(), f.horizontal_T);
  if (pos.latitude_rad >= kPolarLatitude_rad)
    f.grid_variation_rad = wrap_pi(f.declination_rad - pos.longitude_rad);
  else if (pos.latitude_rad <= -kPolarLatitude_rad)
    f.grid_variation_rad = wrap_pi(f.declination_rad + pos.longitude_rad);
  else
    f.grid_variation_rad = std::numeric_limits<double>::quiet_NaN();
  // Rates of the derived elements: time derivatives of their definitions.
  const double H = f.horizontal_T, F = f.total_T;
  if (H > 0.0) {
    f.horizontal_dot_T_per_yr = (B.x() * B_dot.x() + B.y() * B_dot.y()) / H;
    f.declination_dot_rad_per_yr = (B.x() * B_dot.y() - B.y() * B_dot.x()) / (H * H);
  }
  if (F > 0.0) {
    f.total_dot_T_per_yr = B.dot(B_dot) / F;
    f.inclination_dot_rad_per_yr = (H * B_dot.z() - B.z() * f.horizontal_dot_T_per_yr) / (F * F);
  }
  if (!date_is_valid(decimal_year)) f.flags |= kWmmFlagDateOutsideValidity;
  if (pos.height_m < kMinHeight_m || pos.height_m > kMaxHeight_m)
    f.flags |= kWmmFlagHeightOutsideValidity;
  return f;
}

double decimal_year_from_date(int year, int month, int day) {
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  static constexpr int kDaysInMonth[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (month < 1 || month > 12)
    throw std::invalid_argument("month outside 1..12: " + std::to_string(month));
  const int month_days = kDaysInMonth[month - 1] + (month == 2 && leap ? 1 : 0);
  if (day < 1 || day > month_days)
    throw std::invalid_argument("day outside 1.." + std::to_string(month_days) + ": " +
                                std::to_string(day));
  int day_of_year = day;
  for (int i = 0; i < month - 1; ++i) day_of_year += kDaysInMonth[i] + (i == 1 && leap ? 1 : 0);
  return year + (day_of_year - 1) / (leap ? 366.0 : 365.0);
}

}  // namespace hikz
