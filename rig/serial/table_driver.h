#pragma once
// The table controller over a DeviceLink (protocols/README.md section 6): axis configuration,
// motions (MOVE, SINE, HOME, PLAY with PDATA), their EVENTs on the host time base, heartbeats
// while anything moves, and the safe stop (ESTOP) on any fault.
#include <boost/asio/steady_timer.hpp>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "protocols/device_time_base.h"
#include "rig/serial/device_link.h"

namespace rig::serial {

/// One axis of the controller in SI (metres or radians) and its step scale.
struct AxisMechanics {
  int device_axis = 0;              ///< 0 or 1
  double steps_per_unit = 80000.0;  ///< steps per metre (linear) or per radian (rotary)
  double min = -0.3, max = 0.3;     ///< soft limits from home, m or rad
  double max_rate = 0.2;            ///< m/s or rad/s
  double max_accel = 1.0;           ///< m/s^2 or rad/s^2
  double home_rate = 0.0;           ///< HOME seek rate, m/s or rad/s (0: max_rate / 4)
  bool invert_dir = false, has_home = false, has_limits = false;
  std::int32_t to_steps(double x) const;
  double to_units(std::int64_t steps) const { return static_cast<double>(steps) / steps_per_unit; }
};

/// What the table reported for one motion command.
struct MotionReport {
  std::string verb;
  int device_axis = 0;
  std::uint8_t cmd_seq = 0;
  std::int32_t start_position_steps = 0;  ///< where the axis was when the command was sent
  std::optional<protocols::EventPayload> start, done;
  double start_s = 0.0, done_s = 0.0;  ///< the run's time base (finalize_times, at the end)
  std::int64_t start_ticks = 0, done_ticks = 0;  ///< unwrapped device stamps
  bool aborted = false;
  bool from_status = false;  ///< its MOTION_DONE was lost on the line: completed from a STATUS
  /// The device stamp it was scheduled to start at (section 6), if it was: until then the
  /// controller reports IDLE with the motion pending.
  std::optional<std::uint32_t> scheduled_start_us;
};

struct TableDriverSettings {
  double heartbeat_interval_s = 0.200;  ///< section 6
  double event_margin_s = 2.0;          ///< bound on waiting past a motion's nominal duration
  /// Section 9. Four a second: the run's time base pairs the two devices' replies, each known to
  /// a round trip that queueing behind the IMU's 500 Hz frames widens by ~1 ms; at one a second
  /// an 8 s run gave 9 pairs and the IMU -> table rate to 60-120 ppm (the emulator's is exact).
  double clock_query_interval_s = 0.25;
  /// What configure() does with an alarm the controller still holds from before the run (the
  /// e-stop that ended the last one, a dead-man, a limit): clears it (UNLOCK) only when this
  /// says yes, with the alarm's name; otherwise the run is refused before anything moves.
  /// Unset: refuse. Clearing a latched stop is the operator's decision, never the next run's.
  std::function<bool(const std::string& alarm)> clear_latched_alarm;
};

class TableDriver {
 public:
  TableDriver(DeviceLink& link, std::vector<AxisMechanics> axes, TableDriverSettings s = {});
  ~TableDriver();

  /// CONFIG of every axis, ENABLE 1, STATUS for the positions. An alarm the controller still
  /// holds from before (the e-stop that ended the last run, a dead-man) is cleared with UNLOCK
  /// only when settings.clear_latched_alarm says so (`--clear-alarm`, or the operator's yes at a
  /// terminal); it is kept in alarm_before_run() and the axes with a home switch are homed again
  /// (an e-stop can lose steps). Throws RigError when the alarm may not be cleared, LinkError on
  /// a refusal (UNLOCK too, while a limit switch is still closed).
  void configure();
  /// The alarm latched when the run began, cleared by configure().
  std::optional<std::uint8_t> alarm_before_run() const { return alarm_before_run_; }
  /// Starts motions; each returns the command's seq. Throws LinkError when refused (code named).
  /// `start_s`: the controller's time (s of its unwrapped clock) to start at, when the firmware
  /// can schedule (can_schedule()); unset: at once.
  std::uint8_t move(int device_axis, std::int32_t target_steps, std::int32_t rate_sps,
                    std::int32_t accel_sps2, std::optional<double> start_s = std::nullopt);
  std::uint8_t sine(int device_axis, std::int32_t freq_mhz, std::int32_t amplitude_steps,
                    std::int32_t cycles, std::int32_t ramp_ms,
                    std::optional<double> start_s = std::nullopt);
  /// Whether the controller starts a MOVE or SINE at a device time it is given (table_controller
  /// 1.2.0 and later, protocols/README.md section 6).
  bool can_schedule() const;
  std::uint8_t home(int device_axis, std::int32_t rate_sps);
  /// Brings every axis with a home switch to its start position (0): HOME first when the
  /// controller's STATUS says it is not homed (power-up, a reset, a CONFIG that changed its
  /// switches), then a MOVE to 0 at half its rate and acceleration limits. A run then starts
  /// from a known position whatever happened before. Returns one line per axis for the run
  /// record ("" when no axis has a home switch). Throws LinkError when HOME fails (no switch
  /// found within 1.25 travels) or the controller does not report the axis homed after it.
  std::string bring_to_start();
  /// The homed bit of the axis in the controller's last STATUS.
  bool homed(int device_axis) const;
  /// PLAY and the PDATA stream (several chunks in flight, bounded by the free slots the device
  /// reports); returns the PLAY's seq. Feeds the rest of the data while the playback runs.
  std::uint8_t play(int device_axis, std::int32_t dt_us,
                    const std::vector<std::int16_t>& positions);
  void stop(int device_axis);
  /// Waits (heartbeats, CLOCK queries) for MOTION_DONE or ABORTED of each command, at most
  /// nominal_s + event_margin_s. Throws LinkError on a timeout, an ALARM or an abort.
  std::vector<MotionReport> wait_done(const std::vector<std::uint8_t>& cmds, double nominal_s);
  /// Waits `duration_s` with CLOCK queries (a rest).
  /// Rests for duration_s of the controller's own clock from from_device_s (the controller's
  /// seconds when the table came to rest: the end of the last motion; unset: now), see the
  /// definition; returns the controller's seconds at the rest's start and end.
  struct DeviceSpan {
    double start_s = 0.0, end_s = 0.0;
  };
  DeviceSpan idle(double duration_s, std::optional<double> from_device_s = std::nullopt);
  /// Real-time ESTOP, written at once: every axis stops, drivers off. True when the OS took it.
  bool estop();
  /// Maps every report's device stamps with the final clock fit.
  void finalize_times(std::vector<MotionReport>& reports,
                      const protocols::DeviceTimeBase& time) const;

  std::int32_t position_steps(int device_axis) const {
    return positions_.at(static_cast<std::size_t>(device_axis));
  }
  const std::vector<AxisMechanics>& axes() const { return axes_; }
  DeviceLink& link() { return link_; }
  /// Other links whose clocks are queried on the same schedule (the IMU streamer's).
  void add_clock_peer(DeviceLink* peer) { clock_peers_.push_back(peer); }
  std::optional<std::uint16_t> config_crc() const { return config_crc_; }
  /// Motions whose MOTION_DONE frame was lost and which a STATUS showed finished.
  int events_recovered() const { return events_recovered_; }
  /// The last alarm the controller reported, if any.
  std::optional<protocols::EventPayload> alarm() const { return alarm_; }

 private:
  const AxisMechanics& axis(int device_axis) const;
  std::uint8_t start_motion(const std::string& verb, int device_axis,
                            std::vector<std::int32_t> args);
  void on_frame(const protocols::Frame& f, double t);
  /// STATUS and its frame (positions, homed bits), within 0.5 s.
  void request_status();
  void heartbeat_tick();
  void feed_playback();

  DeviceLink& link_;
  std::vector<AxisMechanics> axes_;
  TableDriverSettings s_;
  boost::asio::steady_timer heartbeat_;
  bool heartbeat_armed_ = false;
  std::array<std::int32_t, 2> positions_{};
  std::map<std::uint8_t, MotionReport> motions_;
  std::optional<protocols::EventPayload> alarm_;
  std::optional<std::uint8_t> alarm_before_run_;
  std::optional<std::uint16_t> config_crc_;
  double last_clock_s_ = 0.0;
  // playback feed
  std::vector<std::int16_t> play_data_;
  std::size_t play_sent_ = 0;
  std::optional<std::uint16_t> play_free_;
  std::map<std::uint8_t, std::pair<std::size_t, std::size_t>>
      pdata_in_flight_;  ///< seq -> first sample, count
  double pdata_retry_s_ = 0.0;
  bool* status_seen_ = nullptr;
  std::vector<DeviceLink*> clock_peers_;
  void query_clocks();
  std::int32_t play_dt_us_ = 0;
  int events_recovered_ = 0;
  std::optional<protocols::StatusPayload> last_status_;
  std::uint64_t status_requests_ = 0;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
};

}  // namespace rig::serial
