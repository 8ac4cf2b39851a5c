#include "rig/io/ground_motion.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "hikz/chebyshev.h"
#include "hikz/iir_filter.h"

namespace rig::io {
namespace {

CsvError invalid(std::string source, std::size_t line, std::size_t column, std::string message) {
  return CsvError{ErrorKind::kInvalidInput, std::move(source), line, column, std::move(message)};
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](char c) {
    return static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  });
  return out;
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

/// A token of a whitespace-separated line with its 1-based column.
struct Token {
  std::string_view text;
  std::size_t column;
};

std::vector<Token> tokens(std::string_view line, bool commas_are_blanks) {
  std::vector<Token> out;
  std::size_t i = 0;
  auto blank = [&](char c) { return is_space(c) || (commas_are_blanks && c == ','); };
  while (i < line.size()) {
    while (i < line.size() && blank(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !blank(line[i])) ++i;
    if (i > start) out.push_back({line.substr(start, i - start), start + 1});
  }
  return out;
}

/// The number after `key` (e.g. "NPTS=") in a header line, case-insensitive.
std::optional<double> keyed_number(std::string_view line, std::string_view key) {
  const std::string l = lower(line);
  const std::size_t at = l.find(lower(key));
  if (at == std::string::npos) return std::nullopt;
  std::size_t i = at + key.size();
  while (i < line.size() && is_space(line[i])) ++i;
  std::size_t j = i;
  while (j < line.size() && !is_space(line[j]) && line[j] != ',') ++j;
  return parse_number(line.substr(i, j - i));
}

std::vector<double> zero_phase(const hikz::IirDesign& design, std::vector<double> x) {
  for (int pass = 0; pass < 2; ++pass) {
    hikz::IirFilter f(design);
    for (double& v : x) v = f.step(v);
    std::reverse(x.begin(), x.end());
  }
  return x;
}

std::vector<double> integrate_trapezoid(const std::vector<double>& y, double dt) {
  std::vector<double> out(y.size(), 0.0);
  for (std::size_t i = 1; i < y.size(); ++i) out[i] = out[i - 1] + 0.5 * dt * (y[i - 1] + y[i]);
  return out;
}

void remove_line(std::vector<double>& y) {
  const auto n = static_cast<double>(y.size());
  double st = 0, sy = 0, stt = 0, sty = 0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    const auto t = static_cast<double>(i);
    st += t;
    sy += y[i];
    stt += t * t;
    sty += t * y[i];
  }
  const double den = n * stt - st * st;
  const double slope = den != 0.0 ? (n * sty - st * sy) / den : 0.0;
  const double offset = (sy - slope * st) / n;
  for (std::size_t i = 0; i < y.size(); ++i) y[i] -= offset + slope * static_cast<double>(i);
}

std::vector<double> central_difference(const std::vector<double>& y, double dt) {
  std::vector<double> d(y.size(), 0.0);
  for (std::size_t i = 1; i + 1 < y.size(); ++i) d[i] = (y[i + 1] - y[i - 1]) / (2.0 * dt);
  return d;
}

double peak_abs(const std::vector<double>& y) {
  double m = 0.0;
  for (double v : y) m = std::max(m, std::abs(v));
  return m;
}

CsvResult<std::string> read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    return CsvError{ErrorKind::kSystemFailure, file.string(), 0, 0,
                    "cannot open the file for reading"};
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

double GroundMotion::pga_mps2() const { return peak_abs(accel_mps2); }

std::optional<AccelUnit> parse_accel_unit(std::string_view text) {
  const std::string u = lower(text);
  if (u == "g") return AccelUnit::kG;
  if (u == "m/s^2" || u == "m/s2" || u == "mps2" || u == "m/s/s")
    return AccelUnit::kMetresPerSecond2;
  return std::nullopt;
}

CsvResult<GroundMotion> read_ground_motion_csv(const std::filesystem::path& file,
                                               const GroundMotionCsvOptions& options) {
  auto table = read_csv(file);
  if (!table) return table.error();
  const CsvTable& t = table.value();
  const std::size_t ncols = t.row_count() == 0 ? t.header().size() : t.width(0);
  const std::string_view default_accel = ncols >= 2 ? "2" : "1";
  auto accel_col = t.find_column(
      options.accel_column.empty() ? default_accel : std::string_view(options.accel_column));
  if (!accel_col) return accel_col.error();
  auto accel = t.numeric_column(accel_col.value());
  if (!accel) return accel.error();
  if (accel.value().size() < 2)
    return invalid(t.source(), 0, 0, "a ground motion record needs at least 2 samples");

  GroundMotion g;
  g.source = t.source();
  if (options.dt_s) {
    if (!(*options.dt_s > 0.0)) return invalid(t.source(), 0, 0, "dt must be > 0");
    g.dt_s = *options.dt_s;
  } else {
    auto time_col = t.find_column(options.time_column.empty() ? "1" : options.time_column);
    if (!time_col) return time_col.error();
    if (time_col.value() == accel_col.value())
      return invalid(t.source(), 0, 0, "the time and acceleration columns are the same; give dt");
    auto time = t.numeric_column(time_col.value());
    if (!time) return time.error();
    const std::vector<double>& ts = time.value();
    const double first = ts[1] - ts[0];
    if (!(first > 0.0))
      return invalid(t.source(), t.line(1), time_col.value() + 1, "time does not increase");
    for (std::size_t i = 1; i < ts.size(); ++i) {
      if (std::abs(ts[i] - ts[i - 1] - first) > options.dt_tolerance * first)
        return invalid(t.source(), t.line(i), time_col.value() + 1,
                       "uneven time step " + std::to_string(ts[i] - ts[i - 1]) +
                           " s (the first is " + std::to_string(first) +
                           " s); resample the record first");
    }
    g.dt_s = (ts.back() - ts.front()) / static_cast<double>(ts.size() - 1);
  }
  const double k = options.unit == AccelUnit::kG ? kStandardGravity : 1.0;
  g.accel_mps2 = accel.value();
  for (double& a : g.accel_mps2) a *= k;
  return g;
}

CsvResult<GroundMotion> parse_peer_at2(std::string_view text, std::string source) {
  // Split into lines, keeping 1-based numbers.
  std::vector<std::string_view> lines;
  for (std::size_t start = 0; start <= text.size();) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  if (lines.size() < 4)
    return invalid(source, lines.size(), 0,
                   "a PEER .AT2 file has 4 header lines; the file ends early");
  const std::string_view head = lines[3];
  std::optional<double> npts = keyed_number(head, "NPTS=");
  std::optional<double> dt = keyed_number(head, "DT=");
  if (!npts || !dt) {
    // Older NGA layout: "  4000    0.0050    NPTS, DT".
    const auto tk = tokens(head, true);
    if (tk.size() >= 2) {
      npts = parse_number(tk[0].text);
      dt = parse_number(tk[1].text);
    }
  }
  const std::string units = lower(lines[2]);
  if (units.find("cm/s") != std::string::npos || units.find("velocity") != std::string::npos ||
      units.find("displacement") != std::string::npos)
    return CsvError{ErrorKind::kNotSupported, source, 3, 0,
                    "only acceleration records in g are supported (header says: " +
                        std::string(lines[2]) + ")"};
  if (!npts || !dt || !(*npts >= 2.0) || std::floor(*npts) != *npts || !(*dt > 0.0))
    return invalid(source, 4, 0,
                   "expected 'NPTS= <count>, DT= <seconds> SEC' (or '<count> <dt> NPTS, DT')");
  const auto n = static_cast<std::size_t>(*npts);
  GroundMotion g;
  g.source = std::move(source);
  g.dt_s = *dt;
  g.accel_mps2.reserve(n);
  for (std::size_t li = 4; li < lines.size(); ++li) {
    for (const Token& tk : tokens(lines[li], false)) {
      const auto v = parse_number(tk.text);
      if (!v || !std::isfinite(*v))
        return invalid(g.source, li + 1, tk.column,
                       "'" + std::string(tk.text) + "' is not a number");
      if (g.accel_mps2.size() == n)
        return invalid(g.source, li + 1, tk.column, "more values than NPTS = " + std::to_string(n));
      g.accel_mps2.push_back(*v * kStandardGravity);
    }
  }
  if (g.accel_mps2.size() != n)
    return invalid(g.source, lines.size(), 0,
                   "NPTS = " + std::to_string(n) + " but the file holds " +
                       std::to_string(g.accel_mps2.size()) + " values");
  return g;
}

CsvResult<GroundMotion> read_peer_at2(const std::filesystem::path& file) {
  auto text = read_text(file);
  if (!text) return text.error();
  return parse_peer_at2(text.value(), file.string());
}

CsvResult<GroundMotion> read_ground_motion(const std::filesystem::path& file,
                                           const GroundMotionCsvOptions& csv_options) {
  if (lower(file.extension().string()) == ".at2") return read_peer_at2(file);
  return read_ground_motion_csv(file, csv_options);
}

CsvResult<TableCommand> to_table_command(const GroundMotion& record,
                                         const TableCommandSettings& s) {
  const double dt = record.dt_s;
  std::size_t n = record.accel_mps2.size();
  if (s.duration_s > 0.0)
    n = std::min(n, static_cast<std::size_t>(std::floor(s.duration_s / dt)) + 1);
  if (n < 8 || !(dt > 0.0))
    return invalid(record.source, 0, 0, "record too short for a table command");
  if (!(s.stroke_m > 0.0)) return invalid(record.source, 0, 0, "stroke must be > 0");
  if (!(s.highpass_hz > 0.0) || s.highpass_hz >= 0.5 / dt)
    return invalid(record.source, 0, 0, "high-pass corner must be in (0, Nyquist)");
  if (!(s.taper_s >= 0.0) || 2.0 * s.taper_s > dt * static_cast<double>(n - 1))
    return invalid(record.source, 0, 0, "the tapers are longer than the record");

  // Zero pads let the acausal filter's response spread without wrapping onto the record
  // (PEER's processing pads 1.5 order / f_c each side).
  const auto pad = static_cast<std::size_t>(std::ceil(1.5 * s.highpass_order / s.highpass_hz / dt));
  std::vector<double> a(n + 2 * pad, 0.0);
  std::copy(record.accel_mps2.begin(), record.accel_mps2.begin() + static_cast<std::ptrdiff_t>(n),
            a.begin() + static_cast<std::ptrdiff_t>(pad));
  hikz::ChebyshevSettings hp;
  hp.order = s.highpass_order;
  hp.ripple_db = s.highpass_ripple_db;
  hp.cutoff_hz = s.highpass_hz;
  hp.sample_rate_hz = 1.0 / dt;
  hp.band = hikz::FilterBand::kHighPass;
  // Each integration turns what is left below the corner into drift (it gains 1 / (2 pi f)), so
  // the velocity and the displacement are high-passed again, all zero phase.
  const hikz::IirDesign design = hikz::design_chebyshev1(hp);
  a = zero_phase(design, std::move(a));
  std::vector<double> v = zero_phase(design, integrate_trapezoid(a, dt));
  std::vector<double> d = zero_phase(design, integrate_trapezoid(v, dt));
  d = std::vector<double>(d.begin() + static_cast<std::ptrdiff_t>(pad),
                          d.begin() + static_cast<std::ptrdiff_t>(pad + n));
  remove_line(d);
  // Raised-cosine taper: the command starts and ends at home with zero speed.
  const auto nt = static_cast<std::size_t>(std::round(s.taper_s / dt));
  for (std::size_t i = 0; i < nt && nt > 0; ++i) {
    const double w =
        0.5 * (1.0 - std::cos(std::numbers::pi * static_cast<double>(i) / static_cast<double>(nt)));
    d[i] *= w;
    d[n - 1 - i] *= w;
  }
  if (nt > 0) d.front() = d.back() = 0.0;
  const double peak = peak_abs(d);
  if (!(peak > 0.0))
    return invalid(record.source, 0, 0, "the corrected record has no displacement");

  TableCommand c;
  c.source = record.source;
  c.dt_s = dt;
  c.scale = 0.5 * s.stroke_m / peak;
  c.x_m = std::move(d);
  for (double& x : c.x_m) x *= c.scale;
  c.v_mps = central_difference(c.x_m, dt);
  c.a_mps2 = central_difference(c.v_mps, dt);
  const auto [lo, hi] = std::minmax_element(c.x_m.begin(), c.x_m.end());
  c.peak_to_peak_m = *hi - *lo;
  c.peak_abs_m = peak_abs(c.x_m);
  c.peak_speed_mps = peak_abs(c.v_mps);
  c.peak_accel_mps2 = peak_abs(c.a_mps2);
  return c;
}

std::vector<std::string> check_table_limits(const TableCommand& c, const TableLimits& limits) {
  std::vector<std::string> out;
  auto fmt = [](double v) {
    std::ostringstream os;
    os.precision(4);
    os << v;
    return os.str();
  };
  if (c.peak_abs_m > 0.5 * limits.stroke_m)
    out.push_back("peak displacement " + fmt(c.peak_abs_m) + " m exceeds the half stroke " +
                  fmt(0.5 * limits.stroke_m) + " m");
  if (c.peak_speed_mps > limits.max_speed_mps)
    out.push_back("peak speed " + fmt(c.peak_speed_mps) + " m/s exceeds the table's " +
                  fmt(limits.max_speed_mps) + " m/s");
  if (c.peak_accel_mps2 > limits.max_accel_mps2)
    out.push_back("peak acceleration " + fmt(c.peak_accel_mps2) + " m/s^2 exceeds the table's " +
                  fmt(limits.max_accel_mps2) + " m/s^2");
  return out;
}

}  // namespace rig::io
