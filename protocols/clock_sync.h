#pragma once
// Device clock -> host clock (protocols/README.md section 9), after Klipper's clocksync: the
// host keeps (send time, receive time, device time) of its CLOCK queries, takes the round
// trip's midpoint as the host time of the device stamp, and fits
//   host = offset + (1 + drift) * device
// by least squares over the recent pairs with the smallest round trips (their midpoint is the
// least uncertain: the stamp lies within +-RTT/2 of it). Device stamps are 32-bit microsecond
// counters; the estimator unwraps them. Pure: times are passed in.
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

namespace protocols {

/// Extends 32-bit wrapping device stamps to 64 bits, assuming successive stamps are less than
/// half a wrap (35.8 min at 1 MHz) apart in either direction.
class TickUnwrapper {
 public:
  std::int64_t unwrap(std::uint32_t ticks);
  /// Unwraps a stamp near the last one without moving the reference (late or early stamps).
  std::int64_t unwrap_near(std::uint32_t ticks) const;
  bool started() const { return last_.has_value(); }
  /// Sets the reference to an already unwrapped count.
  void seed(std::int64_t unwrapped) { last_ = unwrapped; }

 private:
  std::optional<std::int64_t> last_;
};

struct ClockSyncSettings {
  std::size_t window = 32;  ///< recent pairs kept
  std::size_t best = 12;    ///< of which the lowest-RTT ones are fitted
  double device_hz = 1.0e6;
};

/// One CLOCK reply as the host saw it, with the device stamp unwrapped.
struct ClockPair {
  double host_send_s = 0.0;
  double host_recv_s = 0.0;
  std::int64_t ticks = 0;
  double host_mid_s() const { return 0.5 * (host_send_s + host_recv_s); }
  double rtt_s() const { return host_recv_s - host_send_s; }
};

struct ClockFit {
  double offset_s = 0.0;    ///< host time at device tick 0 (of the unwrapped count)
  double drift = 0.0;       ///< host seconds per device second minus one
  double residual_s = 0.0;  ///< rms residual of the fitted pairs
  double min_rtt_s = 0.0;   ///< smallest round trip among them
  std::size_t pairs = 0;    ///< pairs fitted
};

class ClockSync {
 public:
  explicit ClockSync(ClockSyncSettings s = {}) : s_(s) {}

  /// A CLOCK reply: the host sent the query at host_send_s and received the frame at
  /// host_recv_s; the device stamped it `ticks`.
  void add(double host_send_s, double host_recv_s, std::uint32_t ticks);
  /// The fit over the lowest-RTT recent pairs (drift 0 with a single pair); nullopt before any.
  std::optional<ClockFit> fit() const;
  /// Host time of a device stamp near the recent ones (unwrapped around the last query).
  double to_host_s(std::uint32_t ticks) const;
  /// Host time of an already unwrapped device count.
  double to_host_s_unwrapped(std::int64_t ticks) const;
  /// The device's time (s of its unwrapped count) at a host instant, by the current fit.
  double to_device_s(double host_s) const;
  /// Unwraps a stream of stamps (IMU samples, events) that arrive in order.
  /// The first stamp of the stream is unwrapped near the CLOCK replies, so both agree.
  std::int64_t unwrap_stream(std::uint32_t ticks) {
    if (!stream_.started()) stream_.seed(unwrap_.unwrap_near(ticks));
    return stream_.unwrap(ticks);
  }
  std::size_t size() const { return pairs_.size(); }
  /// Every pair since the start, in arrival order: what a whole run's time base is fitted on
  /// (protocols/device_time_base.h). One per CLOCK reply (about one a second).
  const std::vector<ClockPair>& history() const { return history_; }
  /// The device's time at its newest CLOCK reply, s of its own clock (unwrapped); nullopt
  /// before any. What a deadline on the device's own work is judged against: it advances as
  /// fast as the device does, whatever the host's load.
  std::optional<double> latest_device_s() const {
    if (pairs_.empty()) return std::nullopt;
    return static_cast<double>(pairs_.back().ticks) / s_.device_hz;
  }

 private:
  struct Pair {
    double host_mid_s, rtt_s;
    std::int64_t ticks;
  };
  ClockSyncSettings s_;
  TickUnwrapper unwrap_, stream_;
  std::deque<Pair> pairs_;
  std::vector<ClockPair> history_;
};

}  // namespace protocols
