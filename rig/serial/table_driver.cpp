#include "rig/serial/table_driver.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "protocols/command_line.h"

namespace rig::serial {

using protocols::EventPayload;

std::int32_t AxisMechanics::to_steps(double x) const {
  const double s = std::round(x * steps_per_unit);
  if (!(std::abs(s) < 2147483647.0))
    throw RigError(fmt::format("{} is beyond the int32 step range of axis {}", x, device_axis));
  return static_cast<std::int32_t>(s);
}

TableDriver::TableDriver(DeviceLink& link, std::vector<AxisMechanics> axes, TableDriverSettings s)
    : link_(link), axes_(std::move(axes)), s_(s), heartbeat_(link.io()) {
  link_.on_frame = [this, alive = alive_](const protocols::Frame& f, double t) {
    if (*alive) on_frame(f, t);
  };
}

TableDriver::~TableDriver() {
  *alive_ = false;
  link_.on_frame = nullptr;
  heartbeat_.cancel();
}

const AxisMechanics& TableDriver::axis(int device_axis) const {
  for (const auto& a : axes_)
    if (a.device_axis == device_axis) return a;
  throw RigError(fmt::format("{}: axis {} is not configured", link_.where(), device_axis));
}

void TableDriver::configure() {
  for (const auto& a : axes_) {
    if (a.device_axis < 0 || a.device_axis > 1)
      throw RigError(fmt::format("axis {}: the controller has axes 0 and 1", a.device_axis));
    const std::int32_t flags =
        (a.invert_dir ? 1 : 0) | (a.has_home ? 2 : 0) | (a.has_limits ? 4 : 0);
    const std::vector<std::int32_t> args{a.device_axis,           a.to_steps(a.min),
                                         a.to_steps(a.max),       a.to_steps(a.max_rate),
                                         a.to_steps(a.max_accel), flags};
    const auto ack = link_.command("CONFIG", args);
    if (ack.code != RIG_CODE_OK)
      throw LinkError(fmt::format("{}: CONFIG of axis {} refused with {}", link_.where(),
                                  a.device_axis, protocols::code_name(ack.code)));
    config_crc_ = ack.info;
  }
  request_status();
  if (last_status_->alarm_code != RIG_CODE_OK) {
    const std::string alarm = protocols::code_name(last_status_->alarm_code);
    if (!s_.clear_latched_alarm || !s_.clear_latched_alarm(alarm))
      throw RigError(fmt::format(
          "{}: the controller holds {} latched from before this run (the stop or fault that ended "
          "the "
          "last one): nothing was moved; check the bench, then run again with --clear-alarm",
          link_.where(), alarm));
    alarm_before_run_ = last_status_->alarm_code;
    const auto un = link_.command("UNLOCK");
    if (un.code != RIG_CODE_OK)
      throw LinkError(fmt::format(
          "{}: the controller holds {} from before this run and refuses UNLOCK with {} (a limit "
          "switch "
          "still closed: move the table off it by hand)",
          link_.where(), protocols::code_name(*alarm_before_run_), protocols::code_name(un.code)));
  }
  const std::vector<std::int32_t> on{1};
  const auto ack = link_.command("ENABLE", on);
  if (ack.code != RIG_CODE_OK)
    throw LinkError(
        fmt::format("{}: ENABLE refused with {}", link_.where(), protocols::code_name(ack.code)));
  last_clock_s_ = link_.now_s();
}

void TableDriver::request_status() {
  // The STATUS frame is data, not an ACK: a noisy line can lose it, so ask up to three times.
  constexpr int kTries = 3;
  for (int k = 0; k < kTries; ++k) {
    bool got = false;
    status_seen_ = &got;  // before the line: its frame may come in the same read as its ACK
    const auto st = link_.command("STATUS");
    if (st.code != RIG_CODE_OK) {
      status_seen_ = nullptr;
      throw LinkError(
          fmt::format("{}: STATUS refused with {}", link_.where(), protocols::code_name(st.code)));
    }
    link_.run_until([&] { return got; }, link_.now_s() + 0.5);
    status_seen_ = nullptr;
    if (got) return;
  }
  throw LinkError(
      fmt::format("{}: no STATUS frame after {} STATUS requests", link_.where(), kTries));
}

bool TableDriver::homed(int device_axis) const {
  return last_status_ && (last_status_->flags & (1u << device_axis)) != 0;
}

std::string TableDriver::bring_to_start() {
  std::string out;
  for (const auto& a : axes_) {
    if (!a.has_home) continue;
    const double t_begin = link_.now_s();
    const bool was_homed = homed(a.device_axis) && !alarm_before_run_;
    std::string line = fmt::format("axis {}: ", a.device_axis);
    if (!was_homed) {
      if (alarm_before_run_)
        line += fmt::format("{} before the run, ", protocols::code_name(*alarm_before_run_));
      const std::int32_t rate =
          std::max(4, a.to_steps(a.home_rate > 0.0 ? a.home_rate : a.max_rate / 4.0));
      // The firmware's own bounds: the seek gives up after 1.25 travels + 1000 steps, the
      // back-off after 2000 steps at a quarter of the rate.
      const double seek_s = (1.25 * (a.max - a.min) * a.steps_per_unit + 1000.0) / rate +
                            2000.0 / std::max(1, rate / 4);
      const std::uint8_t c = home(a.device_axis, rate);
      const auto r = wait_done({c}, seek_s);
      request_status();
      if (!homed(a.device_axis))
        throw LinkError(
            fmt::format("{}: HOME of axis {} finished but the controller does not report it homed",
                        link_.where(), a.device_axis));
      const std::int64_t travelled = r.empty() || !r.front().done ? 0 : r.front().done->step_count;
      line += fmt::format(
          "not homed: HOME at {} steps/s, {} steps to the switch and off it, position set to {} "
          "(the minimum); ",
          rate, travelled, positions_[static_cast<std::size_t>(a.device_axis)]);
    } else {
      line +=
          fmt::format("homed, at {} steps; ", positions_[static_cast<std::size_t>(a.device_axis)]);
    }
    const std::int32_t from = positions_[static_cast<std::size_t>(a.device_axis)];
    if (from != 0) {
      const double v = a.max_rate / 2.0, acc = a.max_accel / 2.0, d = std::abs(a.to_units(from));
      const double nominal = d > v * v / acc ? d / v + v / acc : 2.0 * std::sqrt(d / acc);
      const std::uint8_t c =
          move(a.device_axis, 0, std::max(1, a.to_steps(v)), std::max(1, a.to_steps(acc)));
      wait_done({c}, nominal);
      line += fmt::format("moved to 0 from {} steps", from);
    } else {
      line += "at 0";
    }
    out += fmt::format("{}{} ({:.2f} s)", out.empty() ? "" : "; ", line, link_.now_s() - t_begin);
  }
  return out;
}

void TableDriver::on_frame(const protocols::Frame& f, double /*t*/) {
  if (f.type == RIG_FRAME_STATUS) {
    if (const auto st = protocols::decode_status(f)) {
      for (std::size_t i = 0; i < 2; ++i) positions_[i] = st->axes[i].position_steps;
      if (status_seen_) *status_seen_ = true;
      last_status_ = *st;
    }
    return;
  }
  if (f.type != RIG_FRAME_EVENT) return;
  const auto e = protocols::decode_event(f);
  if (!e) return;
  if (e->event == RIG_EVENT_ALARM) {
    alarm_ = *e;
    return;
  }
  const auto it = motions_.find(e->cmd_seq);
  if (it == motions_.end()) return;
  MotionReport& m = it->second;
  auto& clock = link_.clock();
  if (e->event == RIG_EVENT_MOTION_START) {
    m.start = *e;
    m.start_ticks = clock.unwrap_stream(e->t_us);
  } else if (e->event == RIG_EVENT_MOTION_DONE || e->event == RIG_EVENT_ABORTED ||
             e->event == RIG_EVENT_HOMED) {
    if (e->event == RIG_EVENT_HOMED && m.verb != "HOME") return;
    m.done = *e;
    m.done_ticks = clock.unwrap_stream(e->t_us);
    m.aborted = e->event == RIG_EVENT_ABORTED;
    if (e->axis < 2) positions_[e->axis] = e->position_steps;
    if (!m.start) {  // a motion of zero steps may report only its end
      m.start = *e;
      m.start_ticks = m.done_ticks;
    }
  }
}

std::uint8_t TableDriver::start_motion(const std::string& verb, int device_axis,
                                       std::vector<std::int32_t> args) {
  axis(device_axis);
  MotionReport r;
  r.verb = verb;
  r.device_axis = device_axis;
  r.start_position_steps = positions_[static_cast<std::size_t>(device_axis)];
  const std::uint8_t seq = link_.send(verb, args);
  r.cmd_seq = seq;
  motions_[seq] = r;
  if (!heartbeat_armed_) heartbeat_tick();
  const double bound = 2.0 * 6 * 0.1 + 0.5;  // as DeviceLink::command: the window decides first
  const auto ack = link_.wait_ack(seq, bound);
  if (ack.code != RIG_CODE_OK) {
    motions_.erase(seq);
    throw LinkError(fmt::format("{}: {} of axis {} refused with {}", link_.where(), verb,
                                device_axis, protocols::code_name(ack.code)));
  }
  return seq;
}

namespace {
/// The 32-bit wrapping device stamp of a time in s of the unwrapped clock, as a line argument.
std::int32_t start_argument(double start_s) {
  const auto ticks = static_cast<std::uint32_t>(
      static_cast<std::uint64_t>(std::llround(start_s * 1e6)) & 0xFFFFFFFFull);
  return static_cast<std::int32_t>(ticks);
}
}  // namespace

bool TableDriver::can_schedule() const {
  const auto& h = link_.hello();
  return h.name == "table_controller" && (h.fw_major > 1 || (h.fw_major == 1 && h.fw_minor >= 2));
}

std::uint8_t TableDriver::move(int a, std::int32_t target, std::int32_t rate, std::int32_t accel,
                               std::optional<double> start_s) {
  std::vector<std::int32_t> args{a, target, rate, accel};
  const bool scheduled = start_s && can_schedule();
  if (scheduled) args.push_back(start_argument(*start_s));
  const std::uint8_t seq = start_motion("MOVE", a, std::move(args));
  if (scheduled)
    motions_.at(seq).scheduled_start_us = static_cast<std::uint32_t>(start_argument(*start_s));
  return seq;
}
std::uint8_t TableDriver::sine(int a, std::int32_t f_mhz, std::int32_t amp, std::int32_t cycles,
                               std::int32_t ramp_ms, std::optional<double> start_s) {
  std::vector<std::int32_t> args{a, f_mhz, amp, cycles, ramp_ms};
  const bool scheduled = start_s && can_schedule();
  if (scheduled) args.push_back(start_argument(*start_s));
  const std::uint8_t seq = start_motion("SINE", a, std::move(args));
  if (scheduled)
    motions_.at(seq).scheduled_start_us = static_cast<std::uint32_t>(start_argument(*start_s));
  return seq;
}
std::uint8_t TableDriver::home(int a, std::int32_t rate) {
  return start_motion("HOME", a, {a, rate});
}

std::uint8_t TableDriver::play(int a, std::int32_t dt_us,
                               const std::vector<std::int16_t>& positions) {
  play_data_ = positions;
  play_sent_ = 0;
  play_free_.reset();
  pdata_in_flight_.clear();
  play_dt_us_ = dt_us;
  const std::uint8_t seq =
      start_motion("PLAY", a, {a, dt_us, static_cast<std::int32_t>(positions.size())});
  // Prime the buffer: the playback starts when it holds 3/4 of its capacity or every sample.
  const double deadline = link_.now_s() + 2.0;
  while (play_sent_ < play_data_.size() && link_.now_s() < deadline &&
         (!play_free_ || *play_free_ > 0 || !pdata_in_flight_.empty())) {
    feed_playback();
    link_.run_until([&] { return false; }, link_.now_s() + 0.005);
    if (motions_.at(seq).start) break;
  }
  return seq;
}

void TableDriver::feed_playback() {
  for (auto it = pdata_in_flight_.begin(); it != pdata_in_flight_.end();) {
    const auto ack = link_.take_ack(it->first);
    if (!ack) {
      ++it;
      continue;
    }
    if (ack->code == RIG_CODE_OK) {
      play_free_ = ack->info;
    } else if (ack->code == RIG_CODE_BUSY || ack->code == RIG_CODE_BUFFER_FULL) {
      // Not taken: send from this chunk again once the playback has consumed some samples.
      play_sent_ = std::min(play_sent_, it->second.first);
      play_free_ = 0;
      pdata_retry_s_ = link_.now_s() + 8.0 * play_dt_us_ * 1e-6;
    } else {
      throw LinkError(fmt::format("{}: PDATA at sample {} refused with {}", link_.where(),
                                  it->second.first, protocols::code_name(ack->code)));
    }
    it = pdata_in_flight_.erase(it);
  }
  if (play_sent_ >= play_data_.size()) return;
  std::size_t in_flight = 0;
  for (const auto& [seq, chunk] : pdata_in_flight_) in_flight += chunk.second;
  // Unknown free space: one chunk at a time until an ACK tells; free 0: probe after a wait.
  std::size_t budget =
      play_free_ ? *play_free_ : (pdata_in_flight_.empty() ? protocols::kPdataMaxSamples : 0);
  while (play_sent_ < play_data_.size()) {
    const std::size_t n = std::min(protocols::kPdataMaxSamples, play_data_.size() - play_sent_);
    if (in_flight + n > budget) {
      // The last report showed too little room: with nothing in flight no ACK will update it,
      // so probe with one chunk once the playback has had time to consume some samples.
      if (!pdata_in_flight_.empty() || link_.now_s() < pdata_retry_s_) break;
      budget = in_flight + n;
      pdata_retry_s_ = link_.now_s() + 8.0 * play_dt_us_ * 1e-6;
    }
    const std::uint8_t seq = link_.send_pdata(static_cast<std::int32_t>(play_sent_),
                                              std::span(play_data_).subspan(play_sent_, n));
    pdata_in_flight_[seq] = {play_sent_, n};
    play_sent_ += n;
    in_flight += n;
  }
}

void TableDriver::stop(int a) {
  const std::vector<std::int32_t> args{a};
  link_.command("STOP", args);
}

void TableDriver::heartbeat_tick() {
  bool moving = false;
  for (const auto& [seq, m] : motions_) moving |= !m.done.has_value();
  if (!moving) {
    heartbeat_armed_ = false;
    return;
  }
  heartbeat_armed_ = true;
  link_.realtime(RIG_RT_HEARTBEAT);
  heartbeat_.expires_after(std::chrono::duration_cast<SteadyClock::duration>(
      std::chrono::duration<double>(s_.heartbeat_interval_s)));
  heartbeat_.async_wait([this, alive = alive_](const boost::system::error_code& ec) {
    if (!*alive || ec) return;
    heartbeat_tick();
  });
}

TableDriver::DeviceSpan TableDriver::idle(double duration_s, std::optional<double> from_device_s) {
  // A scenario's rest is a rest of the table: duration_s of the controller's clock, the clock
  // its motions and (on firmware-sim) the physics run on. Timed on the host's clock instead, a
  // rest on a slow emulator (a loaded machine) held fewer samples than the scenario says, and a
  // recording's length moved with the host's load. It starts when the table came to rest (the
  // last MOTION_DONE's stamp: the host noticing it late, on a loaded machine 0.3 s late, must
  // not lengthen the rest), or at the controller's time now by the clock fit, and ends at the
  // first CLOCK reply stamped at or past start + duration_s: queried four times a second, then,
  // from the host instant the fit predicts for the end, again as soon as each reply comes back
  // short of it (a reply lost on the line is given 100 ms), so that a device slower than
  // predicted is waited for and one on time ends the rest within a round trip. A host bound of ten
  // times the rest (plus 2 s) remains for a device that stops answering (its link fails first: no
  // ACK).
  auto& clock = link_.clock();
  const double host_start = link_.now_s();
  const double hard_cap = host_start + 10.0 * duration_s + 2.0;
  DeviceSpan span;
  span.start_s = from_device_s ? *from_device_s : clock.fit() ? clock.to_device_s(host_start) : 0.0;
  const double target = span.start_s + duration_s;
  auto reached = [&] {
    const auto d = clock.latest_device_s();
    return clock.fit() && d && *d >= target;
  };
  std::size_t awaited = 0;  // the reply count that answers the last query sent here
  while (!reached() && link_.now_s() < hard_cap) {
    const auto f = clock.fit();
    const double eta = f ? f->offset_s + (1.0 + f->drift) * target : host_start + duration_s;
    const double now = link_.now_s();
    const bool outstanding = clock.history().size() < awaited && now - last_clock_s_ < 0.1;
    if (!outstanding && (now - last_clock_s_ >= s_.clock_query_interval_s || now >= eta)) {
      awaited = clock.history().size() + 1;
      query_clocks();
    }
    const double next =
        now >= eta ? now + 0.02 : std::min(eta, last_clock_s_ + s_.clock_query_interval_s);
    link_.run_until(
        [&] { return alarm_.has_value() || (now >= eta && clock.history().size() >= awaited); },
        std::min(hard_cap, next));
    if (alarm_)
      throw LinkError(
          fmt::format("{}: alarm {} at rest", link_.where(), protocols::code_name(alarm_->code)));
  }
  span.end_s = clock.latest_device_s().value_or(target);
  return span;
}

std::vector<MotionReport> TableDriver::wait_done(const std::vector<std::uint8_t>& cmds,
                                                 double nominal_s) {
  // The motion takes nominal_s of the device's clock, so the wait is judged on that clock: it
  // ends in a timeout once the controller's own time (its newest CLOCK reply, queried every
  // clock_query_interval_s) has passed nominal_s + event_margin_s since the wait began without
  // the MOTION_DONE. A device slower than the host's clock (an emulator on a loaded machine,
  // under a sanitizer) is then waited for as long as it takes, while it answers; one that stops
  // answering fails the link (no ACK to its CLOCK queries). A host-clock bound of ten times
  // the wait remains as the last resort; the firmware's dead-man guards the table meanwhile.
  const double started = link_.now_s();
  const double wait_s = nominal_s + s_.event_margin_s;
  const double hard_cap = started + 10.0 * wait_s;
  // The controller's time when the wait began, from the clock fit (its newest reply can be a
  // second old). A fit that lags a device slowing down puts this later than it was, so the
  // wait only gets longer.
  std::optional<double> device_started;
  if (link_.clock().fit()) device_started = link_.clock().to_device_s(started);
  auto current_deadline = [&] {
    const auto device_now = link_.clock().latest_device_s();
    if (!device_started || !device_now)
      return started + wait_s;  // no CLOCK reply yet: the host's clock
    const double device_left = wait_s - (*device_now - *device_started);
    // the next CLOCK reply is due within one query interval: keep waiting until it says
    return std::min(hard_cap, link_.now_s() + std::max(device_left, 0.0) +
                                  (device_left > 0.0 ? s_.clock_query_interval_s : 0.0));
  };
  double deadline = current_deadline();
  auto all_done = [&] {
    for (auto c : cmds)
      if (!motions_.at(c).done) return false;
    return true;
  };
  // Frames are not retransmitted: a MOTION_DONE lost on the line would leave the motion
  // waiting for ever. Once the table link has lost a frame during this wait, a STATUS request
  // every 200 ms tells whether the controller is idle again; if it is, the motions are complete
  // at the STATUS's time and position (the start stays the MOTION_START's, or the STATUS's).
  // A scheduled motion is pending, and the controller IDLE, until its start: a STATUS stamped
  // before that start says nothing about it (taken as done, a lost frame during the 0.3 s lead
  // made a move of 0 steps and the move then ran unrecorded).
  const std::uint64_t lost_at_start = link_.stats().lost;
  double next_status_s = 0.0;
  auto recover_from_status = [&] {
    if (!last_status_ || last_status_->state != RIG_STATE_IDLE) return;
    auto& clock = link_.clock();
    for (auto c : cmds) {
      MotionReport& m = motions_.at(c);
      if (m.done) continue;
      if (m.scheduled_start_us &&
          static_cast<std::int32_t>(last_status_->t_us - *m.scheduled_start_us) < 0)
        continue;
      const auto& ax = last_status_->axes[static_cast<std::size_t>(m.device_axis)];
      protocols::EventPayload e;
      e.t_us = last_status_->t_us;
      e.event = RIG_EVENT_MOTION_DONE;
      e.axis = static_cast<std::uint8_t>(m.device_axis);
      e.cmd_seq = c;
      e.position_steps = ax.position_steps;
      e.step_count = static_cast<std::uint32_t>(
          std::llabs(static_cast<long long>(ax.position_steps) - m.start_position_steps));
      m.done = e;
      m.done_ticks = clock.unwrap_stream(e.t_us);
      if (!m.start) m.start = e, m.start_ticks = m.done_ticks;
      m.from_status = true;
      ++events_recovered_;
    }
  };
  while (!all_done()) {
    if (link_.stats().lost > lost_at_start && link_.now_s() >= next_status_s &&
        link_.now_s() - started >= 0.05) {
      if (last_status_ && status_requests_ > 0) recover_from_status();
      if (all_done()) break;
      last_status_.reset();
      link_.realtime(RIG_RT_STATUS);
      ++status_requests_;
      next_status_s = link_.now_s() + 0.2;
    }
    if (alarm_)
      throw LinkError(fmt::format("{}: alarm {} during the motion", link_.where(),
                                  protocols::code_name(alarm_->code)));
    deadline = current_deadline();
    if (link_.now_s() >= deadline) {
      std::string which;
      for (auto c : cmds)
        if (!motions_.at(c).done) which += fmt::format(" {} (line {})", motions_.at(c).verb, c);
      const auto device_now = link_.clock().latest_device_s();
      throw LinkError(fmt::format(
          "{}: no MOTION_DONE within {:.1f} s of the controller's clock ({:.1f} s of the host's) "
          "for{}",
          link_.where(),
          device_started && device_now ? *device_now - *device_started : link_.now_s() - started,
          link_.now_s() - started, which));
    }
    if (link_.now_s() - last_clock_s_ >= s_.clock_query_interval_s) {
      query_clocks();
    }
    if (!play_data_.empty()) feed_playback();
    // 20 ms slices: the playback feed and the CLOCK queries need the loop; the io_context
    // sleeps in between.
    link_.run_until([&] { return all_done() || alarm_.has_value(); },
                    std::min(deadline, link_.now_s() + 0.02));
  }
  std::vector<MotionReport> out;
  for (auto c : cmds) {
    out.push_back(motions_.at(c));
    motions_.erase(c);
    if (out.back().aborted) {
      const MotionReport& m = out.back();
      // A HOME that ends without an alarm ended without its switch: the seek ran its 1.25
      // travels (or the back-off its 2000 steps) without the switch changing.
      const bool no_switch = m.verb == "HOME" && m.done->code == RIG_CODE_OK;
      throw LinkError(fmt::format(
          "{}: {} of axis {} aborted (code {}){}", link_.where(), m.verb, m.device_axis,
          protocols::code_name(m.done->code),
          no_switch
              ? ": the home switch was not found within 1.25 travels of the axis (or did not open "
                "within 2000 steps of backing off); check its wiring and the axis's min"
              : ""));
    }
  }
  play_data_.clear();
  return out;
}

void TableDriver::query_clocks() {
  link_.query_clock();
  for (auto* p : clock_peers_) p->query_clock();
  last_clock_s_ = link_.now_s();
}

bool TableDriver::estop() { return link_.realtime_flush(RIG_RT_ESTOP); }

void TableDriver::finalize_times(std::vector<MotionReport>& reports,
                                 const protocols::DeviceTimeBase& time) const {
  for (auto& r : reports) {
    r.start_s = time.of_table_ticks(r.start_ticks);
    r.done_s = time.of_table_ticks(r.done_ticks);
  }
}

}  // namespace rig::serial
