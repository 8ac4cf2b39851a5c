#include "rig/report/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>

namespace rig::report {

namespace {

constexpr int kMarginLeft = 72;
constexpr int kMarginRight = 170;  // legend column
constexpr int kMarginTop = 28;
constexpr int kMarginBottom = 44;
/// A flag row of more intervals than this is drawn as one path rather than one rect each.
constexpr std::size_t kMaxRectsPerRow = 64;

/// Coordinates in the SVG are written to a tenth of a pixel (sub-pixel enough, and
/// deterministic), without a trailing ".0".
std::string px(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  std::string s = buf;
  if (s.size() > 2 && s.compare(s.size() - 2, 2, ".0") == 0) s.resize(s.size() - 2);
  if (s == "-0") s = "0";
  return s;
}

/// Maps data values to pixels along one axis.
struct Scale {
  double d0 = 0.0, d1 = 1.0;  // data range (log10 of it for log axes)
  double p0 = 0.0, p1 = 1.0;  // pixel range
  bool log = false;
  double operator()(double v) const {
    const double d = log ? std::log10(v) : v;
    return p0 + (d - d0) / (d1 - d0) * (p1 - p0);
  }
};

std::pair<double, double> padded_range(double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {0.0, 1.0};
  if (hi - lo <= 1e-12 * std::max(1.0, std::abs(hi))) {
    const double pad = std::max(std::abs(hi) * 0.1, 1e-9);
    return {lo - pad, hi + pad};
  }
  return {lo, hi};
}

std::string svg_open(int w, int h, const std::string& id, const std::string& title) {
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h
    << "\" viewBox=\"0 0 " << w << ' ' << h << "\" id=\"" << xml_escape(id)
    << "\" class=\"figure\" font-family=\"sans-serif\" font-size=\"11\">\n"
    << "<title>" << xml_escape(title) << "</title>\n"
    << "<rect x=\"0\" y=\"0\" width=\"" << w << "\" height=\"" << h << "\" fill=\"#ffffff\"/>\n"
    << "<text x=\"" << kMarginLeft << "\" y=\"17\" font-size=\"13\" font-weight=\"bold\">"
    << xml_escape(title) << "</text>\n";
  return o.str();
}

std::string tick_label(double v, double step) {
  if (std::abs(v) < step * 1e-6) return "0";
  return format_number(v, 4);
}

/// The x axis (ticks, grid lines and label) along the bottom of the plot area. The grid lines
/// are one path, the tick marks another and the labels one group.
void draw_x_axis(std::ostringstream& o, const Scale& sx, double y_top, double y_bottom,
                 const std::string& label) {
  const Ticks t = nice_ticks(sx.d0, sx.d1, 8);
  std::string grid, marks, labels;
  for (double v : t.values) {
    const double x = sx(v);
    grid += 'M' + px(x) + ' ' + px(y_top) + 'V' + px(y_bottom);
    marks += 'M' + px(x) + ' ' + px(y_bottom) + "v4";
    labels += "<text x=\"" + px(x) + "\" y=\"" + px(y_bottom + 15) + "\">" +
              xml_escape(tick_label(v, t.step)) + "</text>";
  }
  if (!t.values.empty())
    o << "<path class=\"grid\" d=\"" << grid << "\" fill=\"none\" stroke=\"#e4e4e4\"/>\n"
      << "<path class=\"ticks\" d=\"" << marks << "\" fill=\"none\" stroke=\"#000\"/>\n"
      << "<g class=\"tick-labels\" text-anchor=\"middle\">" << labels << "</g>\n";
  o << "<text x=\"" << px((sx.p0 + sx.p1) / 2) << "\" y=\"" << px(y_bottom + 32)
    << "\" text-anchor=\"middle\">" << xml_escape(label) << "</text>\n";
}

void draw_y_axis(std::ostringstream& o, const Scale& sy, double x_left, double x_right,
                 const std::string& label) {
  const Ticks t = sy.log ? log_ticks(std::pow(10.0, sy.d0), std::pow(10.0, sy.d1))
                         : nice_ticks(sy.d0, sy.d1, 6);
  std::string grid, marks, labels;
  for (double v : t.values) {
    const double y = sy(v);
    grid += 'M' + px(x_left) + ' ' + px(y) + 'H' + px(x_right);
    marks += 'M' + px(x_left - 4) + ' ' + px(y) + "h4";
    labels += "<text x=\"" + px(x_left - 6) + "\" y=\"" + px(y + 4) + "\">" +
              xml_escape(sy.log ? format_number(v, 3) : tick_label(v, t.step)) + "</text>";
  }
  if (!t.values.empty())
    o << "<path class=\"grid\" d=\"" << grid << "\" fill=\"none\" stroke=\"#e4e4e4\"/>\n"
      << "<path class=\"ticks\" d=\"" << marks << "\" fill=\"none\" stroke=\"#000\"/>\n"
      << "<g class=\"tick-labels\" text-anchor=\"end\">" << labels << "</g>\n";
  const double yc = (sy.p0 + sy.p1) / 2;
  o << "<text x=\"14\" y=\"" << px(yc) << "\" text-anchor=\"middle\" transform=\"rotate(-90 14 "
    << px(yc) << ")\">" << xml_escape(label) << "</text>\n";
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

std::string format_number(double v, int significant) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  std::string s = buf;
  if (s == "-0") s = "0";
  return s;
}

std::string series_colour(const std::string& name, std::size_t index) {
  static const std::map<std::string, std::string> known = {
      {"truth", "#000000"},  {"strapdown", "#8c8c8c"},     {"ikz", "#1f77b4"},
      {"ikz_cf", "#ff7f0e"}, {"hikz", "#2ca02c"},          {"eskf", "#d62728"},
      {"shm", "#9467bd"},    {"commanded rest", "#555555"}};
  const auto it = known.find(name);
  if (it != known.end()) return it->second;
  static const char* palette[] = {"#17becf", "#bcbd22", "#e377c2", "#8c564b", "#7f7f7f",
                                  "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd"};
  return palette[index % (sizeof palette / sizeof palette[0])];
}

Ticks nice_ticks(double lo, double hi, int target) {
  Ticks t;
  if (!std::isfinite(lo) || !std::isfinite(hi) || hi <= lo || target < 2) return t;
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  t.step = step;
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (int k = 0;; ++k) {
    const double v = first + k * step;
    if (v > hi + step * 1e-9) break;
    t.values.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
    if (k > 1000) break;
  }
  return t;
}

Ticks log_ticks(double lo, double hi) {
  Ticks t;
  if (!(lo > 0) || !(hi > lo)) return t;
  const int k0 = static_cast<int>(std::ceil(std::log10(lo) - 1e-9));
  const int k1 = static_cast<int>(std::floor(std::log10(hi) + 1e-9));
  const int stride = std::max(1, (k1 - k0 + 1) / 8 + 1);
  for (int k = k0; k <= k1; k += stride) t.values.push_back(std::pow(10.0, k));
  t.step = stride;
  return t;
}

std::vector<std::size_t> minmax_decimate(const std::vector<double>& y, std::size_t buckets) {
  std::vector<std::size_t> idx;
  const std::size_t n = y.size();
  if (buckets == 0 || n <= 3 * buckets) {
    idx.reserve(n);
    for (std::size_t i = 0; i < n; ++i) idx.push_back(i);
    return idx;
  }
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t i0 = b * n / buckets, i1 = (b + 1) * n / buckets;
    std::size_t lo = i0, hi = i0;
    for (std::size_t i = i0; i < i1; ++i) {
      if (y[i] < y[lo]) lo = i;
      if (y[i] > y[hi]) hi = i;
    }
    std::size_t pick[3] = {i0, std::min(lo, hi), std::max(lo, hi)};
    for (std::size_t p : pick)
      if (idx.empty() || idx.back() < p) idx.push_back(p);
  }
  if (idx.back() != n - 1) idx.push_back(n - 1);
  return idx;
}

std::vector<std::size_t> simplify_polyline(const std::vector<std::pair<double, double>>& pts,
                                           double tolerance_px) {
  const std::size_t n = pts.size();
  std::vector<std::size_t> out;
  if (n <= 2 || !(tolerance_px > 0)) {
    for (std::size_t i = 0; i < n; ++i) out.push_back(i);
    return out;
  }
  std::vector<bool> keep(n, false);
  keep[0] = keep[n - 1] = true;
  std::vector<std::pair<std::size_t, std::size_t>> stack{{0, n - 1}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    if (b <= a + 1) continue;
    const double ax = pts[a].first, ay = pts[a].second;
    const double dx = pts[b].first - ax, dy = pts[b].second - ay;
    const double len = std::hypot(dx, dy);
    double worst = -1;
    std::size_t at = a;
    for (std::size_t i = a + 1; i < b; ++i) {
      const double px_ = pts[i].first - ax, py_ = pts[i].second - ay;
      const double d = len > 0 ? std::abs(px_ * dy - py_ * dx) / len : std::hypot(px_, py_);
      if (d > worst) worst = d, at = i;
    }
    if (worst > tolerance_px) {
      keep[at] = true;
      stack.push_back({a, at});
      stack.push_back({at, b});
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    if (keep[i]) out.push_back(i);
  return out;
}

bool spans_decades(double lo, double hi) { return lo > 0 && std::isfinite(hi) && hi > 10.0 * lo; }

std::size_t max_drawn_points(const LinePlot& plot) {
  return 3 * std::max<std::size_t>(1, plot.max_points_per_series / 3) + 1;
}

std::string render_line_plot(const LinePlot& plot) {
  const double left = kMarginLeft, right = plot.width - kMarginRight;
  const double top = kMarginTop, bottom = plot.height - kMarginBottom;
  const bool log_y = plot.y_scale == AxisScale::kLog10;

  // Data ranges; on a log axis only positive values count.
  auto usable = [&](double v) { return std::isfinite(v) && (!log_y || v > 0); };
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo;
  std::vector<double> spans;
  std::vector<std::pair<double, double>> y_ranges;
  for (const auto& s : plot.series) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t i = 0; i < s.y.size() && i < s.x.size(); ++i) {
      if (plot.x_range && (s.x[i] < plot.x_range->first || s.x[i] > plot.x_range->second)) continue;
      if (std::isfinite(s.x[i])) x_lo = std::min(x_lo, s.x[i]), x_hi = std::max(x_hi, s.x[i]);
      if (!usable(s.y[i])) continue;
      const double v = log_y ? std::log10(s.y[i]) : s.y[i];
      lo = std::min(lo, v), hi = std::max(hi, v);
    }
    y_ranges.emplace_back(lo, hi);
    if (hi >= lo) spans.push_back(hi - lo);
  }
  if (plot.x_range) x_lo = plot.x_range->first, x_hi = plot.x_range->second;
  const double median_span = median_of(spans);
  std::vector<bool> clipped(plot.series.size(), false);
  double y_lo = std::numeric_limits<double>::infinity(), y_hi = -y_lo;
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const auto [lo, hi] = y_ranges[k];
    if (!(hi >= lo)) continue;
    if (!log_y && plot.clip_span_ratio > 0 && median_span > 0 &&
        hi - lo > plot.clip_span_ratio * median_span) {
      clipped[k] = true;
      continue;
    }
    y_lo = std::min(y_lo, lo), y_hi = std::max(y_hi, hi);
  }
  for (const auto& m : plot.markers) {
    if (!std::isfinite(m.x) || !usable(m.y)) continue;
    const double v = log_y ? std::log10(m.y) : m.y;
    y_lo = std::min(y_lo, v), y_hi = std::max(y_hi, v);
    if (!plot.x_range) x_lo = std::min(x_lo, m.x), x_hi = std::max(x_hi, m.x);
  }
  if (log_y && plot.log_decades > 0 && y_hi >= y_lo) y_lo = std::max(y_lo, y_hi - plot.log_decades);
  if (plot.y_range && !log_y) y_lo = plot.y_range->first, y_hi = plot.y_range->second;
  std::tie(x_lo, x_hi) = padded_range(x_lo, x_hi);
  std::tie(y_lo, y_hi) = padded_range(y_lo, y_hi);
  if (!log_y) {
    const double pad = 0.04 * (y_hi - y_lo);
    y_lo -= pad, y_hi += pad;
  }
  if (plot.equal_aspect && !log_y) {
    // One data unit per pixel scale for both axes: widen the narrower range about its centre.
    const double per_px = std::max((x_hi - x_lo) / (right - left), (y_hi - y_lo) / (bottom - top));
    const double xc = (x_lo + x_hi) / 2, yc = (y_lo + y_hi) / 2;
    x_lo = xc - per_px * (right - left) / 2, x_hi = xc + per_px * (right - left) / 2;
    y_lo = yc - per_px * (bottom - top) / 2, y_hi = yc + per_px * (bottom - top) / 2;
  }
  const Scale sx{x_lo, x_hi, left, right, false};
  const Scale sy{y_lo, y_hi, bottom, top, log_y};

  std::ostringstream o;
  o << svg_open(plot.width, plot.height, plot.id, plot.title);
  const std::string clip_id = plot.id + "-area";
  o << "<defs><clipPath id=\"" << xml_escape(clip_id) << "\"><rect x=\"" << px(left) << "\" y=\""
    << px(top) << "\" width=\"" << px(right - left) << "\" height=\"" << px(bottom - top)
    << "\"/></clipPath></defs>\n";
  for (const auto& b : plot.bands) {
    const double b0 = std::clamp(sx(b.x0), left, right), b1 = std::clamp(sx(b.x1), left, right);
    if (b1 <= b0) continue;
    o << "<rect class=\"band\" x=\"" << px(b0) << "\" y=\"" << px(top) << "\" width=\""
      << px(b1 - b0) << "\" height=\"" << px(bottom - top) << "\" fill=\"#f3efe0\"><title>"
      << xml_escape(b.label) << "</title></rect>\n";
    // The step's boundaries, and its label when there is room for it.
    for (double e : {b0, b1})
      if (e > left && e < right)
        o << "<line class=\"step-edge\" x1=\"" << px(e) << "\" y1=\"" << px(top) << "\" x2=\""
          << px(e) << "\" y2=\"" << px(bottom)
          << "\" stroke=\"#c9b98a\" stroke-dasharray=\"2 2\"/>\n";
    if (b1 - b0 > 6.0 * static_cast<double>(b.label.size()) + 4)
      o << "<text class=\"step-label\" x=\"" << px(b0 + 3) << "\" y=\"" << px(top + 11)
        << "\" font-size=\"9\" fill=\"#7a6a3a\">" << xml_escape(b.label) << "</text>\n";
  }
  draw_x_axis(o, sx, top, bottom, plot.x_label);
  draw_y_axis(o, sy, left, right, plot.y_label);
  o << "<rect x=\"" << px(left) << "\" y=\"" << px(top) << "\" width=\"" << px(right - left)
    << "\" height=\"" << px(bottom - top) << "\" fill=\"none\" stroke=\"#000\"/>\n";

  const std::size_t buckets = std::max<std::size_t>(1, plot.max_points_per_series / 3);
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const auto& s = plot.series[k];
    std::vector<double> xs, ys;
    for (std::size_t i = 0; i < s.y.size() && i < s.x.size(); ++i) {
      // A path leaves the area through the clip path; a time series is cut to the x range.
      if (!std::isfinite(s.x[i]) || (!plot.equal_aspect && (s.x[i] < x_lo || s.x[i] > x_hi)))
        continue;
      xs.push_back(s.x[i]);
      ys.push_back(s.y[i]);
    }
    o << "<g class=\"series\" data-name=\"" << xml_escape(s.name) << "\" data-run=\""
      << xml_escape(s.run_id) << "\" data-source=\"" << xml_escape(s.source)
      << "\" clip-path=\"url(#" << xml_escape(clip_id) << ")\">";
    // A non-finite (or, on a log axis, non-positive) value breaks the line into pieces.
    std::vector<std::pair<double, double>> piece;
    auto flush = [&] {
      if (piece.empty()) return;
      std::string points;
      auto kept = simplify_polyline(piece, plot.simplify_px);
      // Never more than the plot's point budget: coarsen the tolerance until it fits.
      for (double tol = std::max(plot.simplify_px, 0.25); kept.size() > max_drawn_points(plot);
           tol *= 1.5)
        kept = simplify_polyline(piece, tol);
      for (std::size_t i : kept) {
        if (!points.empty()) points += ' ';
        points += px(piece[i].first) + ',' + px(piece[i].second);
      }
      o << "<polyline fill=\"none\" stroke=\""
        << (k < plot.colours.size() && !plot.colours[k].empty() ? plot.colours[k]
                                                                : series_colour(s.name, k))
        << "\" stroke-width=\"1.3\"" << (s.dashed ? " stroke-dasharray=\"5 3\"" : "")
        << " points=\"" << points << "\"/>";
      piece.clear();
    };
    // A path (x not monotonic) is not decimated by index: simplify_polyline alone thins it.
    std::vector<std::size_t> drawn;
    if (plot.equal_aspect)
      for (std::size_t i = 0; i < ys.size(); ++i) drawn.push_back(i);
    else
      drawn = minmax_decimate(ys, buckets);
    for (std::size_t i : drawn) {
      if (!usable(ys[i])) {
        flush();
        continue;
      }
      // Keep clipped values near the area so the line leaves it at the right angle.
      const double yp = std::clamp(sy(ys[i]), top - 1e4, bottom + 1e4);
      piece.emplace_back(std::clamp(sx(xs[i]), left - 1e4, right + 1e4), yp);
    }
    flush();
    o << "</g>\n";
  }

  for (const auto& m : plot.markers) {
    if (!std::isfinite(m.x) || !usable(m.y)) continue;
    const double mx = sx(m.x), my = sy(m.y);
    o << "<g class=\"marker\"><circle cx=\"" << px(mx) << "\" cy=\"" << px(my)
      << "\" r=\"4\" fill=\"" << (m.filled ? m.colour : std::string("#ffffff")) << "\" stroke=\""
      << m.colour << "\" stroke-width=\"1.5\"/><text x=\"" << px(mx + 6) << "\" y=\"" << px(my - 5)
      << "\" font-size=\"10\" fill=\"" << m.colour << "\">" << xml_escape(m.label)
      << "</text></g>\n";
  }

  // Legend, one line per series, in the right margin.
  double ly = top + 8;
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const auto& s = plot.series[k];
    const std::string colour =
        (k < plot.colours.size() && !plot.colours[k].empty() ? plot.colours[k]
                                                             : series_colour(s.name, k));
    o << "<line x1=\"" << px(right + 10) << "\" y1=\"" << px(ly) << "\" x2=\"" << px(right + 30)
      << "\" y2=\"" << px(ly) << "\" stroke=\"" << colour << "\" stroke-width=\"2\""
      << (s.dashed ? " stroke-dasharray=\"5 3\"" : "") << "/>"
      << "<text class=\"legend\" x=\"" << px(right + 35) << "\" y=\"" << px(ly + 4) << "\">"
      << xml_escape(s.name + (clipped[k] ? " (clipped)" : "")) << "</text>\n";
    ly += 16;
  }
  o << "</svg>\n";
  return o.str();
}

std::vector<std::pair<double, double>> flag_intervals(const std::vector<double>& t,
                                                      const std::vector<double>& flag) {
  std::vector<std::pair<double, double>> out;
  const std::size_t n = std::min(t.size(), flag.size());
  bool on = false;
  double t_on = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const bool f = flag[i] > 0.5;
    if (f && !on) on = true, t_on = t[i];
    if (!f && on) on = false, out.emplace_back(t_on, t[i]);
  }
  if (on && n > 0) out.emplace_back(t_on, t[n - 1]);
  return out;
}

std::string render_flag_strips(const FlagStrips& strips) {
  const double left = kMarginLeft + 78, right = strips.width - kMarginRight + 60;
  const double top = kMarginTop;
  const double bottom = top + strips.row_height * static_cast<double>(strips.rows.size());
  const int height = static_cast<int>(bottom) + kMarginBottom;
  const auto [x_lo, x_hi] = padded_range(strips.x_min, strips.x_max);
  const Scale sx{x_lo, x_hi, left, right, false};
  std::ostringstream o;
  o << svg_open(strips.width, height, strips.id, strips.title);
  draw_x_axis(o, sx, top, bottom, strips.x_label);
  for (std::size_t r = 0; r < strips.rows.size(); ++r) {
    const auto& row = strips.rows[r];
    const double y = top + strips.row_height * static_cast<double>(r);
    const std::string alg = row.name.substr(0, row.name.find(' '));
    o << "<text x=\"" << px(left - 6) << "\" y=\"" << px(y + strips.row_height * 0.7)
      << "\" text-anchor=\"end\">" << xml_escape(row.name) << "</text>\n"
      << "<g class=\"flag-row\" data-name=\"" << xml_escape(row.name) << "\" data-run=\""
      << xml_escape(row.run_id) << "\" data-source=\"" << xml_escape(row.source) << "\" fill=\""
      << series_colour(alg, r) << "\">";
    // Intervals less than a pixel apart are drawn as one: at this width the gap would not show,
    // and a flag that flickers at the sample rate would otherwise give thousands.
    std::vector<std::pair<double, double>> spans;
    for (const auto& [a, b] : row.intervals) {
      const double x0 = std::clamp(sx(a), left, right), x1 = std::clamp(sx(b), left, right);
      if (!spans.empty() && x0 - spans.back().second < 1.0)
        spans.back().second = std::max(spans.back().second, x1);
      else
        spans.emplace_back(x0, x1);
    }
    const double h = strips.row_height - 4;
    if (spans.size() <= kMaxRectsPerRow) {
      for (const auto& [x0, x1] : spans)
        o << "<rect x=\"" << px(x0) << "\" y=\"" << px(y + 2) << "\" width=\""
          << px(std::max(x1 - x0, 0.8)) << "\" height=\"" << px(h) << "\"/>";
    } else {
      // Many intervals: one path, a single element for the browser to lay out, each interval a
      // horizontal segment stroked as wide as the row's bar is high (butt ends: the same
      // rectangle as above).
      o << "<path d=\"";
      for (const auto& [x0, x1] : spans)
        o << 'M' << px(x0) << ' ' << px(y + 2 + h / 2) << 'h' << px(std::max(x1 - x0, 0.8));
      o << "\" fill=\"none\" stroke=\"" << series_colour(alg, r) << "\" stroke-width=\"" << px(h)
        << "\"/>";
    }
    o << "</g>\n";
    o << "<line x1=\"" << px(left) << "\" y1=\"" << px(y + strips.row_height) << "\" x2=\""
      << px(right) << "\" y2=\"" << px(y + strips.row_height) << "\" stroke=\"#e4e4e4\"/>\n";
  }
  o << "<rect x=\"" << px(left) << "\" y=\"" << px(top) << "\" width=\"" << px(right - left)
    << "\" height=\"" << px(bottom - top) << "\" fill=\"none\" stroke=\"#000\"/>\n</svg>\n";
  return o.str();
}

std::string render_box_plot(const BoxPlot& plot) {
  const double left = kMarginLeft, right = plot.width - 20.0;
  const double top = kMarginTop, bottom = plot.height - kMarginBottom;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& g : plot.groups) {
    for (double v : g.values)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    for (double v : {g.p05, g.p95})
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  const bool log_y = plot.y_scale == AxisScale::kLog10;
  if (log_y) {
    // Only positive values have a place on a log axis.
    lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& g : plot.groups) {
      for (double v : g.values)
        if (std::isfinite(v) && v > 0) lo = std::min(lo, v), hi = std::max(hi, v);
      for (double v : {g.p05, g.p95})
        if (std::isfinite(v) && v > 0) lo = std::min(lo, v), hi = std::max(hi, v);
    }
    lo = std::log10(lo), hi = std::log10(hi);
  }
  std::tie(lo, hi) = padded_range(lo, hi);
  const double pad = 0.05 * (hi - lo);
  const Scale sy{lo - pad, hi + pad, bottom, top, log_y};
  // A non-positive quantile on a log axis sits at the bottom edge.
  auto y_of = [&](double v) { return log_y && !(v > 0) ? bottom : sy(v); };
  std::ostringstream o;
  o << svg_open(plot.width, plot.height, plot.id, plot.title);
  draw_y_axis(o, sy, left, right, plot.y_label);
  o << "<rect x=\"" << px(left) << "\" y=\"" << px(top) << "\" width=\"" << px(right - left)
    << "\" height=\"" << px(bottom - top) << "\" fill=\"none\" stroke=\"#000\"/>\n";
  const double slot =
      (right - left) / std::max<double>(1.0, static_cast<double>(plot.groups.size()));
  for (std::size_t k = 0; k < plot.groups.size(); ++k) {
    const auto& g = plot.groups[k];
    const double xc = left + slot * (static_cast<double>(k) + 0.5);
    const double half = std::min(slot * 0.3, 40.0);
    const std::string colour = series_colour(g.name, k);
    o << "<g class=\"box\" data-name=\"" << xml_escape(g.name) << "\" data-source=\""
      << xml_escape(g.source) << "\" fill=\"" << colour << "\">"
      << "<line x1=\"" << px(xc) << "\" y1=\"" << px(y_of(g.p05)) << "\" x2=\"" << px(xc)
      << "\" y2=\"" << px(y_of(g.p95)) << "\" stroke=\"" << colour << "\"/>"
      << "<rect x=\"" << px(xc - half) << "\" y=\"" << px(y_of(g.p75)) << "\" width=\""
      << px(2 * half) << "\" height=\"" << px(std::max(0.5, y_of(g.p25) - y_of(g.p75)))
      << "\" fill=\"" << colour << "\" fill-opacity=\"0.18\" stroke=\"" << colour << "\"/>"
      << "<line x1=\"" << px(xc - half) << "\" y1=\"" << px(y_of(g.median)) << "\" x2=\""
      << px(xc + half) << "\" y2=\"" << px(y_of(g.median)) << "\" stroke=\"" << colour
      << "\" stroke-width=\"2\"/>";
    for (std::size_t i = 0; i < g.values.size(); ++i) {
      if (!std::isfinite(g.values[i]) || (log_y && !(g.values[i] > 0))) continue;
      // Golden-ratio jitter: deterministic, evenly spread across the box width.
      const double frac = std::fmod(static_cast<double>(i) * 0.6180339887498949, 1.0);
      o << "<circle cx=\"" << px(xc - half * 0.8 + 1.6 * half * frac) << "\" cy=\""
        << px(sy(g.values[i])) << "\" r=\"2.5\" data-run=\""
        << xml_escape(i < g.run_ids.size() ? g.run_ids[i] : "") << "\" data-value=\""
        << format_number(g.values[i], 17) << "\"/>";
    }
    o << "</g>\n<text x=\"" << px(xc) << "\" y=\"" << px(bottom + 15)
      << "\" text-anchor=\"middle\">" << xml_escape(g.name) << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace rig::report
