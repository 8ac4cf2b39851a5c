#include "rig/serial/serial_rig.h"

#include <fmt/core.h>
#include <unistd.h>

#include <algorithm>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <cmath>
#include <csignal>
#include <type_traits>
#include <variant>

#include "hikz/rotation.h"
#include "protocols/command_line.h"
#include "rig/io/ground_motion.h"
#include "rig/kinematics/trajectory.h"
#include "rig/run/playback_command.h"
#include "rig/run/stop_request.h"
#include "rig/serial/port_list.h"
#include "rig/serial/raw_capture.h"
#include "rig/serial/table_driver.h"

namespace rig::serial {

namespace {
using hikz::Vec3;
using kinematics::MotionProfile;
using kinematics::ProfileShape;

std::string where(const scenario::Step& st, std::size_t i) {
  std::string w = st.where.file.empty()
                      ? ""
                      : fmt::format("{}:{}:{}: ", st.where.file, st.where.line, st.where.column);
  return w + fmt::format("step {}{}", i + 1, st.label.empty() ? "" : " '" + st.label + "'");
}

const AxisMechanics& need(const std::optional<AxisMechanics>& a, const std::string& what,
                          const std::string& w) {
  if (!a)
    throw RigError(
        fmt::format("{}: needs the {} axis, which the rig config does not have", w, what));
  return *a;
}

const std::optional<AxisMechanics>& linear_axis(const RigConfig& c, scenario::LinearAxis a) {
  if (a == scenario::LinearAxis::kY) return c.linear_y;
  if (a == scenario::LinearAxis::kZ) {
    static const std::optional<AxisMechanics> none;
    return none;
  }
  return c.linear_x;
}

template <typename T>
std::string step_kind(const T&) {
  if constexpr (std::is_same_v<T, scenario::RestStep>)
    return "rest";
  else if constexpr (std::is_same_v<T, scenario::MoveStep>)
    return "move";
  else if constexpr (std::is_same_v<T, scenario::TurnStep>)
    return "turn";
  else if constexpr (std::is_same_v<T, scenario::MoveTurnStep>)
    return "move_turn";
  else if constexpr (std::is_same_v<T, scenario::SineStep>)
    return "sine";
  else if constexpr (std::is_same_v<T, scenario::PlaybackStep>)
    return "playback";
  else
    return "tilt";
}

/// What one step did on the table, for the truth.
struct Executed {
  std::size_t step = 0;
  std::vector<MotionReport> reports;        ///< in axis order of the step (move, then turn)
  double rest_start_s = 0, rest_end_s = 0;  ///< the table controller's seconds
  std::vector<std::int16_t> playback;       ///< positions relative to the start, steps
  std::int32_t playback_dt_us = 0;
};

/// The commanded profile's shape stretched to the reported START..DONE: time scale k keeps the
/// distance with v/k and a/k^2.
double time_scale(double distance, double v, double a, double measured_s) {
  const MotionProfile p(distance, v, a, ProfileShape::kTrapezoidal);
  if (p.duration() <= 0 || measured_s <= 0) return 1.0;
  return measured_s / p.duration();
}

std::vector<hikz::MotionState> sampled_playback(const std::vector<std::int16_t>& pos, double dt_s,
                                                double steps_per_m, const Vec3& dir) {
  std::vector<hikz::MotionState> out;
  const std::size_t n = pos.size();
  out.reserve(n + 1);
  auto x = [&](std::ptrdiff_t i) {
    if (i < 0) return 0.0;
    if (i >= static_cast<std::ptrdiff_t>(n)) return pos.empty() ? 0.0 : pos.back() / steps_per_m;
    return pos[static_cast<std::size_t>(i)] / steps_per_m;
  };
  // sample 0 is the starting rest at 0; sample i + 1 is position i (linear interpolation)
  for (std::ptrdiff_t i = -1; i < static_cast<std::ptrdiff_t>(n); ++i) {
    hikz::MotionState m;
    m.t_s = static_cast<double>(i + 1) * dt_s;
    m.p_n = dir * x(i);
    const bool edge = i < 0 || i + 1 >= static_cast<std::ptrdiff_t>(n);
    m.v_n = edge ? Vec3::Zero() : Vec3(dir * ((x(i + 1) - x(i - 1)) / (2 * dt_s)));
    m.a_n = edge ? Vec3::Zero() : Vec3(dir * ((x(i + 1) - 2 * x(i) + x(i - 1)) / (dt_s * dt_s)));
    out.push_back(m);
  }
  return out;
}
/// What the recording keeps after the last step, s of the controller's clock.
constexpr double kTailS = 0.05;
/// How long before a rest's end the next motion is sent, with its start time, to a controller
/// that schedules (table_controller 1.2.0): longer than the host takes to send a line, even on a
/// loaded machine (a controller given a time already past starts at once, and says when).
constexpr double kScheduleLeadS = 0.3;

/// The part of a table-clock truth series inside [start_s, end_s] of the recording, mapped to
/// the run's time base, resampled evenly at its own mean interval and made relative to its
/// first sample.
std::vector<hikz::MotionState> window_of(const std::vector<hikz::MotionState>& all, double start_s,
                                         double end_s, const protocols::DeviceTimeBase& time,
                                         double t0) {
  std::vector<hikz::MotionState> in;
  for (const auto& m : all) {
    hikz::MotionState h = m;
    h.t_s = time.of_table_s(m.t_s) - t0;
    if (h.t_s >= start_s && h.t_s <= end_s) in.push_back(h);
  }
  if (in.size() < 2) return {};
  const double dt = (in.back().t_s - in.front().t_s) / static_cast<double>(in.size() - 1);
  std::vector<hikz::MotionState> out;
  std::size_t j = 0;
  for (std::size_t k = 0; k < in.size(); ++k) {
    const double t = in.front().t_s + dt * static_cast<double>(k);
    while (j + 2 < in.size() && in[j + 1].t_s < t) ++j;
    const double u =
        std::clamp((t - in[j].t_s) / std::max(1e-12, in[j + 1].t_s - in[j].t_s), 0.0, 1.0);
    hikz::MotionState m = in[j];
    m.p_n = in[j].p_n + u * (in[j + 1].p_n - in[j].p_n) - in.front().p_n;
    m.v_n = in[j].v_n + u * (in[j + 1].v_n - in[j].v_n);
    m.a_n = in[j].a_n + u * (in[j + 1].a_n - in[j].a_n);
    m.t_s = dt * static_cast<double>(k);
    out.push_back(m);
  }
  return out;
}
}  // namespace

/// The run's time base in rig.info (docs/serial.md, "Time base"): the reference, the IMU -> table
/// map and each device's fit against the host over the whole run, and what mapping through the
/// host would have cost.
void describe_time_base(const protocols::DeviceTimeBase& t,
                        std::map<std::string, std::string>& info) {
  auto line = [](const protocols::ClockLine& l) {
    return fmt::format("rate_ppm {:.2f} residual_us {:.1f} bound_us {:.0f} points {} span_s {:.1f}",
                       l.rate_ppm(), l.residual_s * 1e6, l.bound_s * 1e6, l.points, l.span_s);
  };
  info["time_base.reference"] = protocols::time_reference_name(t.reference);
  info["time_base.samples"] = "imu streamer stamps";
  info["time_base.imu_to_table"] =
      line(t.imu_to_table) + fmt::format(" matched_pairs {}", t.matched_pairs);
  info["time_base.imu_to_host"] = line(t.imu_to_host);
  info["time_base.table_to_host"] = line(t.table_to_host);
  info["time_base.composed_rms_us"] = fmt::format("{:.1f}", t.composed_rms_s * 1e6);
}

void describe_link(const DeviceLink& link, const std::string& p,
                   std::map<std::string, std::string>& info) {
  const auto& h = link.hello();
  info[p + ".port"] = link.port();
  info[p + ".firmware"] = fmt::format("{} {}.{}.{}", h.name, h.fw_major, h.fw_minor, h.fw_patch);
  info[p + ".protocol"] = protocols::protocol_version_string(h.protocol_version);
  info[p + ".config_crc"] = fmt::format("0x{:04X}", h.config_crc);
  const LinkStats s = link.stats();
  info[p + ".link"] = fmt::format(
      "frames {} bytes_in {} bytes_out {} crc_errors {} bad_length {} lost {} duplicates {} lines "
      "{} retransmissions {} naks {} "
      "ack_timeouts {}",
      s.frames, s.bytes_in, s.bytes_out, s.crc_errors, s.bad_length, s.lost, s.duplicates, s.lines,
      s.retransmissions, s.naks, s.timeouts);
  if (const RawCapture* c = link.capture()) {
    const RawCaptureStats cs = c->stats();
    info[p + ".capture"] = fmt::format(
        "records {} bytes {} writes {} max_backlog_ms {:.1f} max_backlog_bytes {} max_write_ms "
        "{:.1f}",
        cs.records, cs.bytes, cs.writes, cs.max_backlog_s * 1e3, cs.max_backlog_bytes,
        cs.max_write_s * 1e3);
  }
  if (const auto f = link.clock().fit())
    info[p + ".clock"] = fmt::format(
        "offset_s {:.6f} drift_ppm {:.2f} residual_us {:.1f} min_rtt_us {:.0f} pairs {}",
        f->offset_s, f->drift * 1e6, f->residual_s * 1e6, f->min_rtt_s * 1e6, f->pairs);
}

void SerialRig::check_scenario(const scenario::Scenario& sc, const RigConfig& c) {
  for (std::size_t i = 0; i < sc.steps.size(); ++i) {
    const auto& st = sc.steps[i];
    const std::string w = where(st, i);
    std::visit(
        [&](const auto& a) {
          using T = std::decay_t<decltype(a)>;
          if constexpr (std::is_same_v<T, scenario::TiltStep>) {
            throw RigError(
                w +
                ": tilt is not supported on the serial rig: the table controller drives no tilt "
                "stage "
                "(tilt the IMU by hand with a wedge and use the mount's rpy_deg instead)");
          } else if constexpr (std::is_same_v<T, scenario::MoveStep>) {
            need(linear_axis(c, a.axis), "linear", w);
          } else if constexpr (std::is_same_v<T, scenario::TurnStep>) {
            need(c.rotary, "rotary", w);
          } else if constexpr (std::is_same_v<T, scenario::MoveTurnStep>) {
            need(linear_axis(c, a.move.axis), "linear", w);
            need(c.rotary, "rotary", w);
          } else if constexpr (std::is_same_v<T, scenario::SineStep>) {
            if (!c.shaker && !c.linear_x)
              throw RigError(w + ": a sine needs the shaker or the linear x axis");
            if (std::abs(a.cycles - std::round(a.cycles)) > 1e-9)
              throw RigError(
                  fmt::format("{}: SINE runs whole cycles; {} is not an integer", w, a.cycles));
          } else if constexpr (std::is_same_v<T, scenario::PlaybackStep>) {
            need(c.shaker, "shaker", w);
          }
        },
        st.action);
  }
}

RunRecording SerialRig::execute(const scenario::Scenario& sc,
                                std::uint64_t /*seed: the hardware has its own noise*/) {
  RigConfig cfg = o_.rig_config.empty() ? RigConfig{} : load_rig_config(o_.rig_config);
  complete_from_scenario(cfg, sc);
  if (!o_.table_port.empty()) cfg.table_port = o_.table_port;
  if (!o_.imu_port.empty()) cfg.imu_port = o_.imu_port;
  if (cfg.table_port.empty() || cfg.imu_port.empty())
    throw RigError(
        "the serial rig needs --table-port and --imu-port (paths or USB serial numbers) or a "
        "--rig-config naming them");
  check_scenario(sc, cfg);
  const std::string table_port = resolve_port(cfg.table_port),
                    imu_port = resolve_port(cfg.imu_port);

  std::vector<AxisMechanics> axes;
  for (const auto* a : {&cfg.shaker, &cfg.linear_x, &cfg.linear_y, &cfg.rotary}) {
    if (!*a) continue;
    bool dup = false;
    for (const auto& b : axes) dup |= b.device_axis == (*a)->device_axis;
    if (!dup) axes.push_back(**a);
  }

  boost::asio::io_context io;
  const auto epoch = SteadyClock::now();
  DeviceLink table_link(io, table_port, "table", epoch, o_.link);
  DeviceLink imu_link(io, imu_port, "imu", epoch, o_.link);
  // The operator's stop (run::StopRequest: the process's one SIGINT/SIGTERM handler, installed
  // by the command): its wake descriptor ends any wait of either link at once, the step ends
  // with ESTOP below. A stop already set before the run means it never starts.
  run::StopRequest& stop = run::StopRequest::process();
  bool interrupted = stop.requested();
  std::optional<boost::asio::posix::stream_descriptor> stop_wake;
  if (const int fd = stop.wake_fd() >= 0 ? ::dup(stop.wake_fd()) : -1; fd >= 0) {
    stop_wake.emplace(io, fd);
    stop_wake->async_wait(boost::asio::posix::stream_descriptor::wait_read,
                          [&](const boost::system::error_code& ec) {
                            if (!ec) interrupted = true;
                          });
  }
  table_link.set_interrupt_flag(&interrupted);
  imu_link.set_interrupt_flag(&interrupted);
  // A fault on either device ends the wait on the other at once (a dead IMU during a move).
  table_link.add_peer(&imu_link);
  imu_link.add_peer(&table_link);
  std::optional<RawCapture> table_capture, imu_capture;
  if (!o_.run_folder.empty()) {
    const double epoch_unix_s =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() -
        std::chrono::duration<double>(SteadyClock::now() - epoch).count();
    auto start = [&](const char* role, const std::string& port) {
      return fmt::format(R"({{"role":"{}","port":"{}","epoch_unix_s":{:.6f}}})", role, port,
                         epoch_unix_s);
    };
    RawCaptureSettings cs;
    if (!o_.disk_faults.empty()) {
      cs.write_delay_s = [faults = o_.disk_faults](double since_open_s) {
        double d = 0.0;
        for (const auto& f : faults)
          if (since_open_s >= f.at_s && since_open_s < f.at_s + f.duration_s)
            d = std::max(d, f.delay_ms * 1e-3);
        return d;
      };
    }
    table_capture.emplace(o_.run_folder / kTableCaptureName, start("table", table_port), cs);
    imu_capture.emplace(o_.run_folder / kImuCaptureName, start("imu", imu_port), cs);
    table_link.set_capture(&*table_capture);
    imu_link.set_capture(&*imu_capture);
  }

  ImuStreamSettings iss;
  if (auto fs = protocols::mpu9250::accel_full_scale_from_range_g(sc.imu.accel_range_g))
    iss.accel_fs = *fs;
  if (auto fs = protocols::mpu9250::gyro_full_scale_from_range_dps(sc.imu.gyro_range_dps))
    iss.gyro_fs = *fs;
  iss.dlpf_cfg = static_cast<std::uint8_t>(sc.imu.dlpf_config);
  iss.smplrt_div = static_cast<std::uint8_t>(std::lround(1000.0 / sc.imu.rate_hz) - 1);
  iss.mag_mode = sc.imu.mag_rate_hz > 50 ? 6 : 2;

  std::vector<Executed> done;
  RunRecording out;
  out.rig_kind = kind();
  double t0 = 0.0;
  std::optional<TableDriver> table;
  std::optional<ImuSource> imu;
  bool opened_table = false;
  run::StopRequest::EmergencyPort emergency;
  RunProgress progress;
  progress.phase = "connecting";
  progress.steps_total = sc.steps.size();
  std::optional<std::size_t> current_step;
  std::string homing;
  // What the start of the run found and did (an alarm cleared, axes homed): in the record
  // whether the run completes or not.
  auto start_facts = [&](std::map<std::string, std::string>& info) {
    if (!homing.empty()) info["table.homing"] = homing;
    if (table && table->alarm_before_run())
      info["table.alarm_before_run"] = protocols::code_name(*table->alarm_before_run());
  };
  try {
    table_link.open();
    opened_table = true;
    // a second Ctrl-C writes ESTOP to the table from the signal handler and exits at once
    emergency = stop.register_emergency_port(table_link.native_fd(), RIG_RT_ESTOP);
    imu_link.open();
    table_link.handshake();
    imu_link.handshake();
    progress.phase = "configuring";
    TableDriverSettings tds;
    tds.clear_latched_alarm = o_.clear_latched_alarm;
    table.emplace(table_link, axes, tds);
    table->add_clock_peer(&imu_link);
    imu.emplace(imu_link, iss);
    table->configure();
    // Axes with a home switch start from a known position, whatever the last run or a reset
    // left (the controller reports itself not homed after either).
    progress.phase = "homing";
    homing = table->bring_to_start();
    progress.phase = "configuring";
    imu->configure();
    imu->start();
    // The run's start, on the table controller's clock (its clock fit now).
    t0 = table_link.clock().to_device_s(table_link.now_s());
    // The controller's time when the table last came to rest (the run's start, then each
    // motion's MOTION_DONE): a rest is timed from there.
    double at_rest_since = t0;
    // The next motion's start on the controller's clock, set by the rest before it: the motion
    // then starts exactly at the rest's end, not when the host's command arrives (a few ms later,
    // more on a loaded host), so that two runs of one seed execute the same timeline.
    std::optional<double> scheduled_start;
    progress.phase = "running";
    for (std::size_t i = 0; i < sc.steps.size(); ++i) {
      const auto& st = sc.steps[i];
      current_step = i;
      Executed ex;
      ex.step = i;
      StepRecord rec;
      rec.label = st.label;
      std::visit(
          [&](const auto& a) {
            using T = std::decay_t<decltype(a)>;
            auto move_cmd = [&](const AxisMechanics& ax, double distance, double v, double acc) {
              const std::int32_t target =
                  table->position_steps(ax.device_axis) + ax.to_steps(distance);
              return table->move(ax.device_axis, target, std::max(1, ax.to_steps(v)),
                                 std::max(1, ax.to_steps(acc)), scheduled_start);
            };
            // a wait for a scheduled motion also covers the time until its start
            [[maybe_unused]] const double lead = scheduled_start ? kScheduleLeadS : 0.0;
            if constexpr (std::is_same_v<T, scenario::RestStep>) {
              rec.kind = "rest";
              const bool next_schedulable =
                  i + 1 < sc.steps.size() &&
                  std::visit(
                      [](const auto& n) {
                        using N = std::decay_t<decltype(n)>;
                        return std::is_same_v<N, scenario::MoveStep> ||
                               std::is_same_v<N, scenario::TurnStep> ||
                               std::is_same_v<N, scenario::MoveTurnStep> ||
                               std::is_same_v<N, scenario::SineStep>;
                      },
                      sc.steps[i + 1].action);
              if (table->can_schedule() && next_schedulable && a.duration_s > kScheduleLeadS) {
                const auto span = table->idle(a.duration_s - kScheduleLeadS, at_rest_since);
                ex.rest_start_s = span.start_s;
                ex.rest_end_s = span.start_s + a.duration_s;
                scheduled_start = ex.rest_end_s;
              } else {
                // the table rests at least to the rest's end and until the next command arrives:
                // the step is the rest the scenario asked for, its end not the host's latency
                const auto span = table->idle(a.duration_s, at_rest_since);
                ex.rest_start_s = span.start_s;
                ex.rest_end_s = span.start_s + a.duration_s;
              }
              at_rest_since = ex.rest_end_s;
            } else if constexpr (std::is_same_v<T, scenario::MoveStep>) {
              rec.kind = "move";
              rec.commanded["distance_m"] = a.distance_m;
              const auto& ax = *linear_axis(cfg, a.axis);
              const auto c = move_cmd(ax, a.distance_m, a.speed_mps, a.accel_mps2);
              const MotionProfile p(a.distance_m, a.speed_mps, a.accel_mps2,
                                    ProfileShape::kTrapezoidal);
              ex.reports = table->wait_done({c}, lead + p.duration());
            } else if constexpr (std::is_same_v<T, scenario::TurnStep>) {
              rec.kind = "turn";
              rec.commanded["angle_rad"] = a.angle_rad;
              const auto c = move_cmd(*cfg.rotary, a.angle_rad, a.rate_radps, a.accel_radps2);
              const MotionProfile p(a.angle_rad, a.rate_radps, a.accel_radps2,
                                    ProfileShape::kTrapezoidal);
              ex.reports = table->wait_done({c}, lead + p.duration());
            } else if constexpr (std::is_same_v<T, scenario::MoveTurnStep>) {
              rec.kind = "move_turn";
              rec.commanded["distance_m"] = a.move.distance_m;
              rec.commanded["angle_rad"] = a.turn.angle_rad;
              const auto c1 = move_cmd(*linear_axis(cfg, a.move.axis), a.move.distance_m,
                                       a.move.speed_mps, a.move.accel_mps2);
              const auto c2 =
                  move_cmd(*cfg.rotary, a.turn.angle_rad, a.turn.rate_radps, a.turn.accel_radps2);
              const double d =
                  std::max(MotionProfile(a.move.distance_m, a.move.speed_mps, a.move.accel_mps2,
                                         ProfileShape::kTrapezoidal)
                               .duration(),
                           MotionProfile(a.turn.angle_rad, a.turn.rate_radps, a.turn.accel_radps2,
                                         ProfileShape::kTrapezoidal)
                               .duration());
              ex.reports = table->wait_done({c1, c2}, lead + d);
            } else if constexpr (std::is_same_v<T, scenario::SineStep>) {
              rec.kind = "sine";
              rec.commanded["frequency_hz"] = a.frequency_hz;
              rec.commanded["stroke_m"] = a.stroke_m;
              const auto& ax = cfg.shaker ? *cfg.shaker : *cfg.linear_x;
              const auto c = table->sine(
                  ax.device_axis, static_cast<std::int32_t>(std::lround(a.frequency_hz * 1000.0)),
                  ax.to_steps(a.stroke_m / 2.0), static_cast<std::int32_t>(std::lround(a.cycles)),
                  static_cast<std::int32_t>(std::lround(a.ramp_s * 1000.0)), scheduled_start);
              ex.reports = table->wait_done({c}, lead + a.cycles / a.frequency_hz);
            } else if constexpr (std::is_same_v<T, scenario::PlaybackStep>) {
              rec.kind = "playback";
              const io::TableCommand cmd = rig::run::playback_command(a);
              rec.commanded["stroke_m"] = cmd.peak_to_peak_m;
              const auto& ax = *cfg.shaker;
              std::vector<std::int16_t> pos;
              for (double x : cmd.x_m) {
                const double s = std::round((x - cmd.x_m.front()) * ax.steps_per_unit);
                if (std::abs(s) > 32767)
                  throw RigError(where(st, i) +
                                 ": playback position beyond the int16 step range of PDATA");
                pos.push_back(static_cast<std::int16_t>(s));
              }
              ex.playback = pos;
              ex.playback_dt_us = static_cast<std::int32_t>(std::lround(cmd.dt_s * 1e6));
              const auto c = table->play(ax.device_axis, ex.playback_dt_us, pos);
              ex.reports = table->wait_done({c}, cmd.duration_s());
            }
          },
          st.action);
      for (const auto& r : ex.reports)
        at_rest_since = std::max(at_rest_since, static_cast<double>(r.done_ticks) / 1e6);
      if (!std::holds_alternative<scenario::RestStep>(st.action)) scheduled_start.reset();
      out.steps.push_back(rec);
      done.push_back(std::move(ex));
      progress.steps_done = i + 1;
      current_step.reset();
    }
    progress.phase = "finishing";
    // The recording ends kTailS of the controller's time after the last step, whatever the
    // host's pace: twice that is waited for (on the controller's clock, with CLOCK queries to
    // both devices), so that the IMU's frames up to the end have arrived, and the rest is cut.
    table->idle(2.0 * kTailS, at_rest_since);
    imu->stop();
    const std::vector<std::int32_t> off{0};
    table_link.command("ENABLE", off);
  } catch (const std::exception& e) {
    // Bring the tables to a safe stop first, then report. The ESTOP byte goes out even when
    // the line protocol is lost: it needs no ACK.
    if (opened_table) {
      try {
        progress.safe_stop_sent = table ? table->estop() : table_link.realtime_flush(RIG_RT_ESTOP);
      } catch (...) {
      }
    }
    if (imu) imu->stop(true);
    std::string why = e.what();
    if (interrupted) {  // the operator's stop, not a fault: said so, and the record says ABORTED
      progress.stopped_by_operator = true;
      why = fmt::format("stopped by the operator ({})", stop.cause());
    }
    // A device that restarted has lost its configuration and its position: never resume on it
    // blind. Ask it who it is now (HELLO) for the record; the table must be re-homed.
    for (DeviceLink* l : {&table_link, &imu_link}) {
      if (!l->restart_detected()) continue;
      const std::uint16_t before = l->hello().config_crc;
      if (const auto h = l->probe_hello(1.5)) {
        why += fmt::format(
            "; HELLO after the restart: {} {}.{}.{}, config CRC 0x{:04X} (0x{:04X} before)",
            h->name, h->fw_major, h->fw_minor, h->fw_patch, h->config_crc, before);
        if (l == &table_link)
          table_link.realtime_flush(RIG_RT_ESTOP);  // the restarted firmware latches it too
      } else {
        why += "; no HELLO reply after the restart";
      }
      if (l == &table_link) why += "; its position is unknown: home the table before the next run";
    }
    if (current_step) {
      const auto& st = sc.steps[*current_step];
      progress.failed_step = where(st, *current_step) + " (" +
                             std::visit([](const auto& a) { return step_kind(a); }, st.action) +
                             ")";
    }
    progress.elapsed_s = t0 > 0.0 && table_link.clock().fit()
                             ? table_link.clock().to_device_s(table_link.now_s()) - t0
                             : 0.0;
    if (imu) progress.imu_samples = imu->imu_samples(), progress.mag_samples = imu->mag_samples();
    std::map<std::string, std::string> info;
    describe_link(table_link, "table", info);
    describe_link(imu_link, "imu", info);
    for (const auto& [k, v] : o_.extra_info) info[k] = v;
    start_facts(info);
    if (imu) info["imu.index_gaps"] = std::to_string(imu->index_gaps());
    throw RigAbort(
        fmt::format("{} (ESTOP {}; the run is abandoned in phase '{}' after {} of {} steps{})", why,
                    progress.safe_stop_sent ? "sent to the table" : "could not reach the table",
                    progress.phase, progress.steps_done, progress.steps_total,
                    progress.failed_step.empty() ? "" : ", during " + progress.failed_step),
        progress, info);
  }
  emergency = {};  // before the port's descriptor is closed (and could be reused)
  table_link.close();
  imu_link.close();

  // ---- the recording on the run's time base (protocols/device_time_base.h): the IMU
  // streamer's stamps, the table's events mapped onto them through near-simultaneous CLOCK
  // pairs, in seconds of the rig's reference clock; 0 = the run's start
  const protocols::DeviceTimeBase time = protocols::fit_device_time_base(
      imu_link.clock().history(), table_link.clock().history(), o_.time_reference);
  const double t0_table_s = t0;
  t0 = time.of_table_s(t0_table_s);
  out.data = imu->recording(time, t0);
  for (auto& ex : done) {
    table->finalize_times(ex.reports, time);
  }
  std::vector<hikz::MotionState> device_truth;
  if (o_.shaker_truth) device_truth = o_.shaker_truth();
  const double heading = sc.mount.table_heading_rad;
  const hikz::Quat q_heading(Eigen::AngleAxisd(heading, Vec3::UnitZ()));
  kinematics::Trajectory traj(hikz::quat_from_euler(sc.mount.rpy_rad), heading);
  auto rest_until = [&](double t) {
    if (t - traj.duration() > 1e-6) traj.rest(t - traj.duration(), "rest");
  };
  for (std::size_t k = 0; k < done.size(); ++k) {
    auto& ex = done[k];
    auto& rec = out.steps[k];
    const auto& st = sc.steps[ex.step];
    if (ex.reports.empty()) {
      rec.start_s = time.of_table_s(ex.rest_start_s) - t0;
      rec.end_s = time.of_table_s(ex.rest_end_s) - t0;
      continue;
    }
    double start = 1e300, end = -1e300;
    for (const auto& r : ex.reports)
      start = std::min(start, r.start_s - t0), end = std::max(end, r.done_s - t0);
    rec.start_s = start;
    rec.end_s = end;
    rest_until(start);
    auto executed_units = [&](const MotionReport& r, const AxisMechanics& ax) {
      return ax.to_units(static_cast<std::int64_t>(r.done->position_steps) -
                         r.start_position_steps);
    };
    auto measured = [&](const MotionReport& r) { return r.done_s - r.start_s; };
    std::visit(
        [&](const auto& a) {
          using T = std::decay_t<decltype(a)>;
          if constexpr (std::is_same_v<T, scenario::MoveStep>) {
            const auto& r = ex.reports[0];
            const double d = executed_units(r, *linear_axis(cfg, a.axis));
            rec.executed["distance_m"] = d;
            rec.executed["step_count"] = r.done->step_count;
            const double kk = time_scale(d, a.speed_mps, a.accel_mps2, measured(r));
            const Vec3 dir = a.axis == scenario::LinearAxis::kY ? Vec3::UnitY() : Vec3::UnitX();
            traj.move(q_heading * dir, d, a.speed_mps / kk, a.accel_mps2 / (kk * kk),
                      ProfileShape::kTrapezoidal, st.label);
          } else if constexpr (std::is_same_v<T, scenario::TurnStep>) {
            const auto& r = ex.reports[0];
            const double ang = executed_units(r, *cfg.rotary);
            rec.executed["angle_rad"] = ang;
            rec.executed["step_count"] = r.done->step_count;
            const double kk = time_scale(ang, a.rate_radps, a.accel_radps2, measured(r));
            traj.turn(ang, a.rate_radps / kk, a.accel_radps2 / (kk * kk),
                      ProfileShape::kTrapezoidal, st.label);
          } else if constexpr (std::is_same_v<T, scenario::MoveTurnStep>) {
            const double d = executed_units(ex.reports[0], *linear_axis(cfg, a.move.axis));
            const double ang = executed_units(ex.reports[1], *cfg.rotary);
            rec.executed["distance_m"] = d;
            rec.executed["angle_rad"] = ang;
            const double k1 =
                time_scale(d, a.move.speed_mps, a.move.accel_mps2, measured(ex.reports[0]));
            const double k2 =
                time_scale(ang, a.turn.rate_radps, a.turn.accel_radps2, measured(ex.reports[1]));
            const Vec3 dir =
                a.move.axis == scenario::LinearAxis::kY ? Vec3::UnitY() : Vec3::UnitX();
            traj.move_turn(q_heading * dir, d, a.move.speed_mps / k1, a.move.accel_mps2 / (k1 * k1),
                           ang, a.turn.rate_radps / k2, a.turn.accel_radps2 / (k2 * k2),
                           ProfileShape::kTrapezoidal, st.label);
          } else if constexpr (std::is_same_v<T, scenario::SineStep>) {
            const auto& r = ex.reports[0];
            const auto& ax = cfg.shaker ? *cfg.shaker : *cfg.linear_x;
            rec.executed["step_count"] = r.done->step_count;
            rec.executed["final_offset_m"] = executed_units(r, ax);
            std::vector<hikz::MotionState> s;
            if (!device_truth.empty()) s = window_of(device_truth, start, end, time, t0);
            if (s.size() >= 2) {
              double lo = 1e300, hi = -1e300;
              for (const auto& m : s) lo = std::min(lo, m.p_n.x()), hi = std::max(hi, m.p_n.x());
              rec.executed["stroke_m"] = hi - lo;
              traj.sampled(std::move(s), st.label);
            } else {
              rec.executed["stroke_m"] = 2.0 * ax.to_units(ax.to_steps(a.stroke_m / 2.0));
              traj.sine(q_heading * Vec3::UnitX(), a.frequency_hz,
                        ax.to_units(ax.to_steps(a.stroke_m / 2.0)), std::round(a.cycles), a.ramp_s,
                        st.label);
            }
          } else if constexpr (std::is_same_v<T, scenario::PlaybackStep>) {
            const auto& r = ex.reports[0];
            rec.executed["step_count"] = r.done->step_count;
            std::vector<hikz::MotionState> s;
            if (!device_truth.empty()) s = window_of(device_truth, start, end, time, t0);
            if (s.size() < 2)
              s = sampled_playback(ex.playback, ex.playback_dt_us * 1e-6,
                                   cfg.shaker->steps_per_unit, q_heading * Vec3::UnitX());
            double lo = 1e300, hi = -1e300;
            for (const auto& m : s) lo = std::min(lo, m.p_n.x()), hi = std::max(hi, m.p_n.x());
            rec.executed["stroke_m"] = hi - lo;
            traj.sampled(std::move(s), st.label);
          }
        },
        st.action);
  }
  // cut the recording kTailS after the last step (the finishing wait above)
  if (!out.steps.empty()) {
    const double t_end = out.steps.back().end_s + kTailS;
    std::erase_if(out.data.imu, [&](const hikz::ImuSample& s) { return s.t_s > t_end; });
    std::erase_if(out.data.mag, [&](const hikz::MagSample& s) { return s.t_s > t_end; });
  }
  const double t_last = out.data.imu.empty() ? 0.0 : out.data.imu.back().t_s;
  rest_until(t_last + 1e-3);
  out.data.truth.reserve(out.data.imu.size());
  for (const auto& s : out.data.imu) {
    hikz::MotionState m = traj.at(std::min(s.t_s, traj.duration()));
    m.t_s = s.t_s;
    out.data.truth.push_back(m);
  }
  for (const auto& r : out.steps)
    if (r.kind == "rest") {
      out.data.rest = {r.start_s, r.end_s};
      break;
    }
  describe_link(table_link, "table", out.rig_info);
  describe_link(imu_link, "imu", out.rig_info);
  describe_time_base(time, out.rig_info);
  out.rig_info["imu.samples"] = std::to_string(imu->imu_samples());
  out.rig_info["imu.mag_samples"] = std::to_string(imu->mag_samples());
  out.rig_info["imu.index_gaps"] = std::to_string(imu->index_gaps());
  out.rig_info["table.events_recovered"] = std::to_string(table->events_recovered());
  // The controller plans trapezoids only (docs/firmware.md): a move or turn the scenario asked
  // as an S-curve ran as the trapezoid with the same rate and acceleration limits, and the
  // truth is that trapezoid. Said in the record, so that a comparison with the sim rig (which
  // runs the S-curve) knows the two executed different motions.
  std::size_t s_curves = 0;
  for (const auto& st : sc.steps)
    std::visit(
        [&](const auto& a) {
          using T = std::decay_t<decltype(a)>;
          if constexpr (std::is_same_v<T, scenario::MoveStep> ||
                        std::is_same_v<T, scenario::TurnStep>)
            s_curves += static_cast<std::size_t>(a.profile == kinematics::ProfileShape::kSCurve);
          else if constexpr (std::is_same_v<T, scenario::MoveTurnStep>)
            s_curves +=
                static_cast<std::size_t>(a.move.profile == kinematics::ProfileShape::kSCurve) +
                static_cast<std::size_t>(a.turn.profile == kinematics::ProfileShape::kSCurve);
        },
        st.action);
  out.rig_info["table.executed_profile"] =
      s_curves == 0 ? "trapezoid (as the scenario asks)"
                    : fmt::format(
                          "trapezoid: {} move(s)/turn(s) the scenario asks as s_curve ran as "
                          "trapezoids with the same "
                          "rate and acceleration limits (the controller plans trapezoids only)",
                          s_curves);
  if (table->config_crc())
    out.rig_info["table.config_ack_crc"] = fmt::format("0x{:04X}", *table->config_crc());
  start_facts(out.rig_info);
  if (!cfg.file.empty()) out.rig_info["rig_config"] = cfg.file;
  for (const auto& [k, v] : o_.extra_info) out.rig_info[k] = v;
  return out;
}

}  // namespace rig::serial
