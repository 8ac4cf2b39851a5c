#include "protocols/clock_sync.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace protocols {

namespace {
constexpr std::int64_t kWrap = std::int64_t{1} << 32;
std::int64_t nearest(std::int64_t ref, std::uint32_t ticks) {
  // The value congruent to ticks mod 2^32 nearest to ref.
  const std::int64_t base = ref - (ref % kWrap + kWrap) % kWrap;
  std::int64_t v = base + ticks;
  if (v - ref > kWrap / 2) v -= kWrap;
  if (ref - v > kWrap / 2) v += kWrap;
  return v;
}
}  // namespace

std::int64_t TickUnwrapper::unwrap(std::uint32_t ticks) {
  const std::int64_t v = last_ ? nearest(*last_, ticks) : static_cast<std::int64_t>(ticks);
  last_ = v;
  return v;
}

std::int64_t TickUnwrapper::unwrap_near(std::uint32_t ticks) const {
  return last_ ? nearest(*last_, ticks) : static_cast<std::int64_t>(ticks);
}

void ClockSync::add(double host_send_s, double host_recv_s, std::uint32_t ticks) {
  if (host_recv_s < host_send_s)
    throw std::invalid_argument("clock pair received before it was sent");
  const std::int64_t unwrapped = unwrap_.unwrap(ticks);
  pairs_.push_back({0.5 * (host_send_s + host_recv_s), host_recv_s - host_send_s, unwrapped});
  history_.push_back({host_send_s, host_recv_s, unwrapped});
  while (pairs_.size() > s_.window) pairs_.pop_front();
}

std::optional<ClockFit> ClockSync::fit() const {
  if (pairs_.empty()) return std::nullopt;
  std::vector<Pair> p(pairs_.begin(), pairs_.end());
  std::sort(p.begin(), p.end(), [](const Pair& a, const Pair& b) { return a.rtt_s < b.rtt_s; });
  p.resize(std::min(p.size(), std::max<std::size_t>(s_.best, 1)));
  ClockFit f;
  f.pairs = p.size();
  f.min_rtt_s = p.front().rtt_s;
  // Centre both axes so that the normal equations stay well conditioned with 2^32-sized counts.
  const std::int64_t t0 = p.front().ticks;
  double mx = 0, my = 0;
  for (const auto& q : p)
    mx += static_cast<double>(q.ticks - t0) / s_.device_hz, my += q.host_mid_s;
  mx /= static_cast<double>(p.size());
  my /= static_cast<double>(p.size());
  double sxx = 0, sxy = 0;
  for (const auto& q : p) {
    const double x = static_cast<double>(q.ticks - t0) / s_.device_hz - mx;
    sxx += x * x;
    sxy += x * (q.host_mid_s - my);
  }
  // Pairs spanning less than 10 ms of device time cannot tell a drift from their jitter.
  const double slope =
      (p.size() >= 2 && sxx > 1e-4 * static_cast<double>(p.size())) ? sxy / sxx : 1.0;
  f.drift = slope - 1.0;
  // host = my + slope * (x_dev - t0/hz - mx)  =>  offset at unwrapped tick 0:
  f.offset_s = my - slope * (mx + static_cast<double>(t0) / s_.device_hz);
  double ss = 0;
  for (const auto& q : p) {
    const double pred = f.offset_s + slope * static_cast<double>(q.ticks) / s_.device_hz;
    ss += (q.host_mid_s - pred) * (q.host_mid_s - pred);
  }
  f.residual_s = std::sqrt(ss / static_cast<double>(p.size()));
  return f;
}

double ClockSync::to_host_s_unwrapped(std::int64_t ticks) const {
  const auto f = fit();
  if (!f) throw std::logic_error("clock mapping used before any CLOCK reply");
  return f->offset_s + (1.0 + f->drift) * static_cast<double>(ticks) / s_.device_hz;
}

double ClockSync::to_device_s(double host_s) const {
  const auto f = fit();
  if (!f) throw std::logic_error("clock mapping used before any CLOCK reply");
  return (host_s - f->offset_s) / (1.0 + f->drift);
}

double ClockSync::to_host_s(std::uint32_t ticks) const {
  return to_host_s_unwrapped(unwrap_.unwrap_near(ticks));
}

}  // namespace protocols
