#include "protocols/device_time_base.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace protocols {

namespace {

struct Point {
  double x, y, u;  ///< u: half-width of the interval the point is known to lie in
};

/// The narrowest point of each of `bins` equal stretches of x, then least squares over them.
/// Fewer than two points, or points spanning under 10 ms, cannot tell a rate from their jitter:
/// rate 1 through their mean.
ClockLine fit_line(std::vector<Point> pts, std::size_t bins) {
  ClockLine l;
  if (pts.empty()) return l;
  std::sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) { return a.x < b.x; });
  const double x0 = pts.front().x, x1 = pts.back().x;
  bins = std::max<std::size_t>(bins, 1);
  std::vector<const Point*> best(bins, nullptr);
  for (const auto& p : pts) {
    const double f = x1 > x0 ? (p.x - x0) / (x1 - x0) : 0.0;
    const auto b = std::min(bins - 1, static_cast<std::size_t>(f * static_cast<double>(bins)));
    if (!best[b] || p.u < best[b]->u) best[b] = &p;
  }
  std::vector<Point> sel;
  for (const auto* p : best)
    if (p) sel.push_back(*p);
  const double n = static_cast<double>(sel.size());
  double mx = 0, my = 0;
  for (const auto& p : sel) mx += p.x, my += p.y;
  mx /= n;
  my /= n;
  double sxx = 0, sxy = 0;
  for (const auto& p : sel) sxx += (p.x - mx) * (p.x - mx), sxy += (p.x - mx) * (p.y - my);
  l.points = sel.size();
  l.span_s = sel.back().x - sel.front().x;
  l.rate = (sel.size() >= 2 && l.span_s > 0.01) ? sxy / sxx : 1.0;
  l.offset_s = my - l.rate * mx;
  double ss = 0;
  for (const auto& p : sel) {
    const double r = p.y - l(p.x);
    ss += r * r;
    l.bound_s = std::max(l.bound_s, p.u);
  }
  l.residual_s = std::sqrt(ss / n);
  return l;
}

std::vector<Point> host_points(std::span<const ClockPair> pairs, double hz) {
  std::vector<Point> pts;
  pts.reserve(pairs.size());
  for (const auto& p : pairs)
    pts.push_back({static_cast<double>(p.ticks) / hz, p.host_mid_s(), 0.5 * p.rtt_s()});
  return pts;
}

}  // namespace

const char* time_reference_name(TimeReference r) {
  return r == TimeReference::kHost ? "host" : "table_controller";
}

DeviceTimeBase fit_device_time_base(std::span<const ClockPair> imu,
                                    std::span<const ClockPair> table, TimeReference reference,
                                    const DeviceTimeBaseSettings& s) {
  if (imu.empty() || table.empty())
    throw std::invalid_argument(imu.empty()
                                    ? "no CLOCK reply from the IMU streamer: no time base"
                                    : "no CLOCK reply from the table controller: no time base");
  DeviceTimeBase tb;
  tb.reference = reference;
  tb.device_hz = s.device_hz;
  tb.imu_to_host = fit_line(host_points(imu, s.device_hz), s.bins);
  tb.table_to_host = fit_line(host_points(table, s.device_hz), s.bins);

  // Pair each table reply with the IMU reply nearest to it in host time. Both lists are in
  // arrival order, so one forward walk finds them (an hour at four queries a second is 14 400
  // replies each).
  std::vector<Point> matched;
  std::size_t j = 0;
  for (const auto& t : table) {
    while (j + 1 < imu.size() && imu[j + 1].host_mid_s() <= t.host_mid_s()) ++j;
    const ClockPair* near = nullptr;
    double gap = std::numeric_limits<double>::infinity();
    for (std::size_t k = j; k < std::min(j + 2, imu.size()); ++k) {
      const double g = std::abs(t.host_mid_s() - imu[k].host_mid_s());
      if (g < gap) gap = g, near = &imu[k];
    }
    if (!near || gap > s.max_pair_gap_s) continue;
    // The IMU's time at the table's stamp: its own stamp plus the host-time gap in IMU seconds,
    // at the run's mean rate. An emulator's pace varies (0.6-1.0 of real time on a loaded
    // machine), so the gap's conversion is uncertain by up to half of it: that enters the point's
    // uncertainty, and the fit prefers the pairs queried closest together.
    const double host_gap = t.host_mid_s() - near->host_mid_s();
    const double x =
        static_cast<double>(near->ticks) / s.device_hz + host_gap / tb.imu_to_host.rate;
    matched.push_back({x, static_cast<double>(t.ticks) / s.device_hz,
                       0.5 * (t.rtt_s() + near->rtt_s()) + 0.5 * std::abs(host_gap)});
  }
  tb.matched_pairs = matched.size();
  if (!matched.empty()) {
    tb.imu_to_table = fit_line(std::move(matched), s.bins);
  } else {  // no simultaneous queries: through the host, and said so (matched_pairs 0)
    const ClockLine& a = tb.imu_to_host;
    const ClockLine& b = tb.table_to_host;
    tb.imu_to_table.rate = a.rate / b.rate;
    tb.imu_to_table.offset_s = (a.offset_s - b.offset_s) / b.rate;
    tb.imu_to_table.points = 0;
    tb.imu_to_table.bound_s = a.bound_s + b.bound_s;
  }
  double ss = 0;
  for (const auto& i : imu) {
    const double x = static_cast<double>(i.ticks) / s.device_hz;
    const double d = tb.imu_to_table(x) - tb.table_to_host.inverse(tb.imu_to_host(x));
    ss += d * d;
  }
  tb.composed_rms_s = std::sqrt(ss / static_cast<double>(imu.size()));
  return tb;
}

double DeviceTimeBase::of_table_s(double table_s) const {
  return reference == TimeReference::kHost ? table_to_host(table_s) : table_s;
}
double DeviceTimeBase::of_table_ticks(std::int64_t ticks) const {
  return of_table_s(static_cast<double>(ticks) / device_hz);
}
double DeviceTimeBase::of_imu_ticks(std::int64_t ticks) const {
  return of_table_s(imu_to_table(static_cast<double>(ticks) / device_hz));
}
double DeviceTimeBase::of_host_s(double host_s) const {
  return reference == TimeReference::kHost ? host_s : table_to_host.inverse(host_s);
}

}  // namespace protocols
