#pragma once
// A run's time base from the CLOCK replies of its two devices, the IMU streamer and the table
// controller (protocols/README.md section 9), fitted once at the end of the run over all of them.
//
// The recording keeps the IMU streamer's own stamps: the spacing of its samples is the spacing
// the streamer measured, whatever the host was doing when the frames arrived. Table events
// (MOTION_START/DONE, the stamps of the emulator's truth) carry the controller's stamps. The two
// clocks are tied by near-simultaneous pairs: the host queries both in one go (TableDriver's
// clock schedule), and a table reply and the IMU reply nearest to it in host time give one point
//   table_s = offset + rate * (imu_s + (host_mid_table - host_mid_imu))
// known to within half the sum of the two round trips. The host clock only pairs them; its load
// (late reads, a slow emulator) widens round trips, and the fit keeps the narrowest pair of each
// of `bins` stretches of the run, after Klipper's clocksync, which also prefers the lowest-RTT
// samples. A straight line per pair of clocks over the whole run: crystals and resonators drift
// by ppm over minutes, far below what the scores see.
//
// What the recording's seconds are then scaled to is the reference clock of the rig:
//  - the host's (real tables): the physics runs in real time, and a PC's clock is better than an
//    Uno's ceramic resonator (+-0.5 %, which would scale every integrated distance by 1 %);
//  - the table controller's (firmware-sim): the emulator's physics runs on the emulated clock,
//    which is the controller's by construction; the host's clock then measures only how fast the
//    emulator happened to run (30 % slow on a loaded machine), which must not enter a score.
// Pure: the pairs are passed in.
#include <cstdint>
#include <span>

#include "protocols/clock_sync.h"

namespace protocols {

/// y = offset_s + rate * x, with x and y in seconds of two clocks.
struct ClockLine {
  double offset_s = 0.0;
  double rate = 1.0;
  double residual_s = 0.0;  ///< rms of the fitted points about the line
  double bound_s = 0.0;     ///< largest half-uncertainty (half the round trips) among them
  std::size_t points = 0;   ///< points fitted (one per stretch of the run at most)
  double span_s = 0.0;      ///< x span of the fitted points
  double operator()(double x) const { return offset_s + rate * x; }
  double inverse(double y) const { return (y - offset_s) / rate; }
  double rate_ppm() const { return (rate - 1.0) * 1e6; }
};

enum class TimeReference {
  kHost,             ///< the host's monotonic clock (real tables)
  kTableController,  ///< the table controller's clock (the emulator's physics clock)
};
const char* time_reference_name(TimeReference r);

struct DeviceTimeBaseSettings {
  double device_hz = 1.0e6;
  /// The run is cut into this many equal stretches of device time; each gives its narrowest
  /// pair. 16 keeps a point every few seconds on a minute-long run and spreads the points over
  /// the whole baseline, which is what fixes the rate (error ~ jitter / baseline).
  std::size_t bins = 16;
  /// A table reply and an IMU reply farther apart than this in host time are not a pair: the
  /// host queries both in one go, a few ms apart even when loaded.
  double max_pair_gap_s = 0.1;
};

struct DeviceTimeBase {
  TimeReference reference = TimeReference::kHost;
  double device_hz = 1.0e6;
  ClockLine imu_to_host;          ///< host s of IMU s (its own replies)
  ClockLine table_to_host;        ///< host s of table s (its own replies)
  ClockLine imu_to_table;         ///< table s of IMU s, from near-simultaneous pairs
  std::size_t matched_pairs = 0;  ///< pairs found; 0: imu_to_table is the composition instead
  /// rms over the IMU replies of the direct map minus the composition through the host
  /// (table_to_host^-1 o imu_to_host): what the host's clock would have cost the recording.
  double composed_rms_s = 0.0;

  /// The recording's seconds (before the run's start is subtracted) of an IMU stamp, a table
  /// stamp, a table time in seconds and a host instant.
  double of_imu_ticks(std::int64_t ticks) const;
  double of_table_ticks(std::int64_t ticks) const;
  double of_table_s(double table_s) const;
  double of_host_s(double host_s) const;
};

/// Throws std::invalid_argument when either device has no reply.
DeviceTimeBase fit_device_time_base(std::span<const ClockPair> imu,
                                    std::span<const ClockPair> table, TimeReference reference,
                                    const DeviceTimeBaseSettings& s = {});

}  // namespace protocols
