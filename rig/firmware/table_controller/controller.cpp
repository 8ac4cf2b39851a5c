/// Command interpreter, safety and reporting of the table controller.
#include "controller.h"

#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/pgmspace.h>
#include <avr/sleep.h>
#include <string.h>

#include "motion.h"
#include "playback.h"
#include "rig_link.h"
#include "rig_protocol.h"

namespace {

// ENABLE and the four switches, from the pin table (protocols/rig_protocol.h), on PORTB: the
// switches on consecutive bits in the order of switches() (min 0, max 0, min 1, max 1), under
// pin-change interrupt 0.
static_assert(RIG_UNO_PORT(RIG_PIN_ENABLE) == 'B', "ENABLE is driven through PORTB");
static_assert(RIG_UNO_PORT(RIG_PIN_LIMIT_MIN0) == 'B' && RIG_UNO_PORT(RIG_PIN_LIMIT_MAX1) == 'B' &&
                  RIG_PIN_LIMIT_MAX0 == RIG_PIN_LIMIT_MIN0 + 1 &&
                  RIG_PIN_LIMIT_MIN1 == RIG_PIN_LIMIT_MIN0 + 2 &&
                  RIG_PIN_LIMIT_MAX1 == RIG_PIN_LIMIT_MIN0 + 3,
              "the switches are read as four consecutive bits of PINB");
constexpr uint8_t kEnableBit = RIG_UNO_BIT(RIG_PIN_ENABLE);
constexpr uint8_t kLimitShift = RIG_UNO_BIT(RIG_PIN_LIMIT_MIN0);
constexpr uint8_t kLimitMask = 0x0F << kLimitShift;  // D9..D12 = PB1..PB4
constexpr int32_t kMaxRateSps = 100000;
constexpr int32_t kMaxAccelSps2 = 50000000;

/// Why a motion is being decelerated (what its end reports).
enum EndReason : uint8_t { END_NORMAL, END_STOP, END_HOLD, END_ALARM };

/// What the host asked of an axis (for its EVENTs and RESUME).
struct AxisCommand {
  uint8_t seq;
  uint8_t verb;  // MOTION_* of the command
  EndReason reason;
  bool homed;
  bool held_move;  // a MOVE stopped by HOLD, resumable
  int32_t target, rate, accel;
};

AxisCommand g_cmd[RIG_AXES];

/// A MOVE or SINE the host scheduled at a device time (their optional last argument): checked
/// and acknowledged at once, started by the loop when the clock reaches it, so that a motion
/// starts where the host's timeline puts it, whatever the host's latency (protocols/README.md
/// section 6). Cancelled (EVENT ABORTED) by STOP, HOLD or any alarm before it starts.
struct ScheduledStart {
  bool pending;
  uint32_t at_us;
  uint32_t f_mhz, cycles, ramp_ms;  // SINE's arguments
  int32_t amplitude;
};
ScheduledStart g_start[RIG_AXES];
constexpr int32_t kMaxScheduleAheadUs = 10000000;  // 10 s
volatile uint8_t g_alarm = 0;
volatile uint8_t g_alarm_to_report = 0;
volatile bool g_status_requested = false;
volatile bool g_hold_requested = false;
volatile bool g_resume_requested = false;
volatile bool g_home_switch_hit[RIG_AXES] = {false, false};
bool g_hold = false;
uint16_t g_deadman_ms = 1000;
bool g_drivers_enabled = false;

void drivers(bool on) {
  g_drivers_enabled = on;
  if (on)
    PORTB &= static_cast<uint8_t>(~_BV(kEnableBit));
  else
    PORTB |= _BV(kEnableBit);
}

/// Closed switches: bit 2a min of axis a, bit 2a+1 its max.
uint8_t switches() { return static_cast<uint8_t>((~PINB & kLimitMask) >> kLimitShift); }

void latch_alarm(uint8_t code) {
  if (g_alarm == 0) {
    g_alarm = code;
    g_alarm_to_report = code;
  }
}

bool any_busy() {
  for (uint8_t a = 0; a < RIG_AXES; ++a)
    if (motion_axis_busy(a)) return true;
  return false;
}

bool any_scheduled() {
  for (uint8_t a = 0; a < RIG_AXES; ++a)
    if (g_start[a].pending) return true;
  return false;
}

uint16_t config_crc() {
  uint16_t crc = 0xFFFF;
  for (uint8_t a = 0; a < RIG_AXES; ++a) {
    const AxisConfig& c = g_axis_config[a];
    const int32_t fields[5] = {c.configured ? c.min_steps : 0, c.configured ? c.max_steps : 0,
                               c.configured ? c.max_rate_sps : 0,
                               c.configured ? c.max_accel_sps2 : 0, c.configured ? c.flags : 0};
    uint8_t bytes[20];
    for (uint8_t i = 0; i < 5; ++i) rig_put_u32(bytes + 4 * i, static_cast<uint32_t>(fields[i]));
    crc = rig_crc16(crc, bytes, sizeof bytes);
  }
  return crc;
}

void send_event(uint32_t t_us, uint8_t event, uint8_t axis, uint8_t cmd_seq, uint8_t code,
                int32_t position, uint32_t steps) {
  uint8_t p[16];
  rig_put_u32(p, t_us);
  p[4] = event;
  p[5] = axis;
  p[6] = cmd_seq;
  p[7] = code;
  rig_put_u32(p + 8, static_cast<uint32_t>(position));
  rig_put_u32(p + 12, steps);
  rig_send_frame(RIG_FRAME_EVENT, p, sizeof p);
}

uint8_t state() {
  if (g_alarm != 0) return RIG_STATE_ALARM;
  if (g_hold) return RIG_STATE_HOLD;
  return any_busy() ? RIG_STATE_MOVING : RIG_STATE_IDLE;
}

void send_status() {
  uint8_t p[24];
  rig_put_u32(p, rig_micros());
  p[4] = state();
  p[5] = g_alarm;
  p[6] = switches();
  p[7] = static_cast<uint8_t>((g_cmd[0].homed ? 1 : 0) | (g_cmd[1].homed ? 2 : 0) |
                              (g_drivers_enabled ? 16 : 0));
  for (uint8_t a = 0; a < RIG_AXES; ++a) {
    rig_put_u32(p + 8 + 8 * a, static_cast<uint32_t>(motion_position(a)));
    rig_put_u32(p + 12 + 8 * a, static_cast<uint32_t>(motion_rate_sps(a)));
  }
  rig_send_frame(RIG_FRAME_STATUS, p, sizeof p);
}

void send_hello() {
  rig_send_hello(RIG_DEVICE_TABLE, RIG_TABLE_FW_MAJOR, RIG_TABLE_FW_MINOR, RIG_TABLE_FW_PATCH,
                 config_crc(), "table_controller");
}

/// Decelerates every moving axis at its maximum acceleration.
void decelerate_all(EndReason reason) {
  for (uint8_t a = 0; a < RIG_AXES; ++a) {
    if (!motion_axis_busy(a)) continue;
    if (g_cmd[a].reason == END_NORMAL || reason == END_ALARM) g_cmd[a].reason = reason;
    motion_decelerate(a, g_axis_config[a].max_accel_sps2);
  }
}

// ---- commands ---------------------------------------------------------------------------------
/// `v` is a verb in flash (PSTR): string literals would otherwise be copied into RAM.
bool verb_is(const RigLine& l, const char* v) { return strcmp_P(l.verb, v) == 0; }

/// Checks common to motion commands on axis args[0]; returns RIG_CODE_OK or the refusal.
/// `argc` arguments, or one more when `schedulable` (the start time).
uint8_t check_motion_axis(const RigLine& l, uint8_t argc, bool schedulable = false) {
  if (l.argc != argc && !(schedulable && l.argc == argc + 1)) return RIG_CODE_SYNTAX;
  if (l.args[0] < 0 || l.args[0] >= RIG_AXES) return RIG_CODE_RANGE;
  const uint8_t a = static_cast<uint8_t>(l.args[0]);
  if (!g_axis_config[a].configured) return RIG_CODE_NOT_CONFIGURED;
  if (g_alarm != 0) return RIG_CODE_LOCKED;
  if (g_hold || motion_axis_busy(a) || g_start[a].pending) return RIG_CODE_BUSY;
  if (l.argc == argc + 1 && static_cast<int32_t>(static_cast<uint32_t>(l.args[argc]) -
                                                 rig_micros()) > kMaxScheduleAheadUs)
    return RIG_CODE_RANGE;
  return RIG_CODE_OK;
}

/// With a start time still ahead (the command's argument `index`), the motion waits for it;
/// one already past starts now (the host was late; its MOTION_START says when it began).
bool schedule(uint8_t a, const RigLine& l, uint8_t index) {
  if (l.argc <= index) return false;
  const uint32_t at = static_cast<uint32_t>(l.args[index]);
  if (static_cast<int32_t>(at - rig_micros()) <= 0) return false;
  g_start[a].pending = true;
  g_start[a].at_us = at;
  return true;
}

void start_command(uint8_t a, const RigLine& l, MotionKind kind) {
  g_cmd[a].seq = l.seq;
  g_cmd[a].verb = kind;
  g_cmd[a].reason = END_NORMAL;
  g_cmd[a].held_move = false;
}

uint8_t cmd_config(const RigLine& l, uint16_t& info) {
  if (l.argc != 6) return RIG_CODE_SYNTAX;
  const int32_t* v = l.args;
  if (v[0] < 0 || v[0] >= RIG_AXES || v[1] > v[2] || v[3] < 1 || v[3] > kMaxRateSps || v[4] < 1 ||
      v[4] > kMaxAccelSps2 || v[5] < 0 || v[5] > 7)
    return RIG_CODE_RANGE;
  const uint8_t a = static_cast<uint8_t>(v[0]);
  if (motion_axis_busy(a)) return RIG_CODE_BUSY;
  AxisConfig& c = g_axis_config[a];
  if (((c.flags ^ v[5]) & 2) != 0 || !c.configured) g_cmd[a].homed = false;
  c.min_steps = v[1];
  c.max_steps = v[2];
  c.max_rate_sps = v[3];
  c.max_accel_sps2 = v[4];
  c.flags = v[5];
  c.configured = true;
  info = config_crc();
  return RIG_CODE_OK;
}

uint8_t cmd_move(const RigLine& l) {
  const uint8_t code = check_motion_axis(l, 4, true);
  if (code != RIG_CODE_OK) return code;
  const uint8_t a = static_cast<uint8_t>(l.args[0]);
  const AxisConfig& c = g_axis_config[a];
  if ((c.flags & 2) && !g_cmd[a].homed) return RIG_CODE_NOT_HOMED;
  const int32_t target = l.args[1], rate = l.args[2], accel = l.args[3];
  if (rate < 1 || accel < 1) return RIG_CODE_RANGE;
  if (target < c.min_steps || target > c.max_steps) return RIG_CODE_SOFT_LIMIT;
  if (rate > c.max_rate_sps || accel > c.max_accel_sps2) return RIG_CODE_RATE_LIMIT;
  start_command(a, l, MOTION_MOVE);
  g_cmd[a].target = target;
  g_cmd[a].rate = rate;
  g_cmd[a].accel = accel;
  if (!schedule(a, l, 4)) motion_start_move(a, target, rate, accel);
  return RIG_CODE_OK;
}

uint8_t cmd_sine(const RigLine& l) {
  const uint8_t code = check_motion_axis(l, 5, true);
  if (code != RIG_CODE_OK) return code;
  const uint8_t a = static_cast<uint8_t>(l.args[0]);
  const AxisConfig& c = g_axis_config[a];
  if ((c.flags & 2) && !g_cmd[a].homed) return RIG_CODE_NOT_HOMED;
  const int32_t f_mhz = l.args[1], amp = l.args[2], cycles = l.args[3], ramp_ms = l.args[4];
  if (f_mhz < 1 || f_mhz > 50000 || amp < 1 || amp > 32767 || cycles < 1 || cycles > 100000 ||
      ramp_ms < 0 || ramp_ms > 600000)
    return RIG_CODE_RANGE;
  // 2 * ramp must fit the duration cycles / f
  if (2.0f * static_cast<float>(ramp_ms) >
      1.0e6f * static_cast<float>(cycles) / static_cast<float>(f_mhz))
    return RIG_CODE_RANGE;
  const int32_t x0 = motion_position(a);
  if (x0 - amp < c.min_steps || x0 + amp > c.max_steps) return RIG_CODE_SOFT_LIMIT;
  const float peak_rate = 6.2831853f * 1e-3f * static_cast<float>(f_mhz) * static_cast<float>(amp);
  if (peak_rate > static_cast<float>(c.max_rate_sps)) return RIG_CODE_RATE_LIMIT;
  start_command(a, l, MOTION_SINE);
  if (schedule(a, l, 5)) {
    g_start[a].f_mhz = static_cast<uint32_t>(f_mhz);
    g_start[a].amplitude = amp;
    g_start[a].cycles = static_cast<uint32_t>(cycles);
    g_start[a].ramp_ms = static_cast<uint32_t>(ramp_ms);
  } else {
    motion_start_sine(a, static_cast<uint32_t>(f_mhz), amp, static_cast<uint32_t>(cycles),
                      static_cast<uint32_t>(ramp_ms));
  }
  return RIG_CODE_OK;
}

uint8_t cmd_home(const RigLine& l) {
  const uint8_t code = check_motion_axis(l, 2);
  if (code != RIG_CODE_OK) return code;
  const uint8_t a = static_cast<uint8_t>(l.args[0]);
  const AxisConfig& c = g_axis_config[a];
  if (!(c.flags & 2)) return RIG_CODE_RANGE;  // no home switch on this axis
  const int32_t rate = l.args[1];
  if (rate < 4) return RIG_CODE_RANGE;
  if (rate > c.max_rate_sps) return RIG_CODE_RATE_LIMIT;
  start_command(a, l, MOTION_HOME_SEEK);
  g_cmd[a].rate = rate;
  g_cmd[a].homed = false;
  g_home_switch_hit[a] = false;
  if (switches() & (1u << (2 * a))) {  // already on the switch: only back off
    g_cmd[a].verb = MOTION_HOME_BACKOFF;
    motion_start_home_backoff(a, rate, false);
  } else {
    motion_start_home(a, rate);
  }
  return RIG_CODE_OK;
}

uint8_t cmd_play(const RigLine& l) {
  const uint8_t code = check_motion_axis(l, 3);
  if (code != RIG_CODE_OK) return code;
  const uint8_t a = static_cast<uint8_t>(l.args[0]);
  if ((g_axis_config[a].flags & 2) && !g_cmd[a].homed) return RIG_CODE_NOT_HOMED;
  const uint8_t prepared = playback_prepare(a, l.args[1], l.args[2]);
  if (prepared == RIG_CODE_OK) start_command(a, l, MOTION_PLAY);
  return prepared;
}

uint8_t cmd_pdata(const RigLine& l, uint16_t& info) {
  if (l.argc != 1 || l.hex == nullptr) return RIG_CODE_SYNTAX;
  if (g_alarm != 0) return RIG_CODE_LOCKED;
  return playback_data(l.args[0], l.hex, l.hex_length, info);
}

/// Out of line: its commands' locals then never sit on the stack beside the planner's.
__attribute__((noinline)) void execute(const RigLine& l) {
  uint16_t info = 0;
  uint8_t code = RIG_CODE_OK;
  void (*after)() = nullptr;
  if (verb_is(l, PSTR(RIG_VERB_HELLO))) {
    if (!rig_link_hello(l)) return;
    after = send_hello;
  } else if (verb_is(l, PSTR(RIG_VERB_CLOCK))) {
    code = l.argc == 0 ? RIG_CODE_OK : RIG_CODE_SYNTAX;
    if (code == RIG_CODE_OK) after = rig_send_clock;
  } else if (verb_is(l, PSTR(RIG_VERB_STATUS))) {
    code = l.argc == 0 ? RIG_CODE_OK : RIG_CODE_SYNTAX;
    if (code == RIG_CODE_OK) after = send_status;
  } else if (verb_is(l, PSTR(RIG_VERB_CONFIG))) {
    code = cmd_config(l, info);
  } else if (verb_is(l, PSTR(RIG_VERB_ENABLE))) {
    if (l.argc != 1)
      code = RIG_CODE_SYNTAX;
    else if (l.args[0] != 0 && l.args[0] != 1)
      code = RIG_CODE_RANGE;
    else
      drivers(l.args[0] == 1);
  } else if (verb_is(l, PSTR(RIG_VERB_DEADMAN))) {
    if (l.argc != 1)
      code = RIG_CODE_SYNTAX;
    else if (l.args[0] < 0 || l.args[0] > 60000)
      code = RIG_CODE_RANGE;
    else if (l.args[0] == 0 && any_busy())
      code = RIG_CODE_BUSY;
    else
      g_deadman_ms = static_cast<uint16_t>(l.args[0]);
  } else if (verb_is(l, PSTR(RIG_VERB_HOME))) {
    code = cmd_home(l);
  } else if (verb_is(l, PSTR(RIG_VERB_MOVE))) {
    code = cmd_move(l);
  } else if (verb_is(l, PSTR(RIG_VERB_SINE))) {
    code = cmd_sine(l);
  } else if (verb_is(l, PSTR(RIG_VERB_PDATA))) {
    code = cmd_pdata(l, info);
  } else if (verb_is(l, PSTR(RIG_VERB_PLAY))) {
    code = cmd_play(l);
  } else if (verb_is(l, PSTR(RIG_VERB_STOP))) {
    if (l.argc != 1)
      code = RIG_CODE_SYNTAX;
    else if (l.args[0] < 0 || l.args[0] >= RIG_AXES)
      code = RIG_CODE_RANGE;
    else if (g_start[static_cast<uint8_t>(l.args[0])].pending) {
      const uint8_t a = static_cast<uint8_t>(l.args[0]);
      g_start[a].pending = false;
      send_event(rig_micros(), RIG_EVENT_ABORTED, a, g_cmd[a].seq, 0, motion_position(a), 0);
    } else if (motion_axis_busy(static_cast<uint8_t>(l.args[0]))) {
      const uint8_t a = static_cast<uint8_t>(l.args[0]);
      g_cmd[a].reason = END_STOP;
      motion_decelerate(a, g_axis_config[a].max_accel_sps2);
    }
  } else if (verb_is(l, PSTR(RIG_VERB_UNLOCK))) {
    if (l.argc != 0)
      code = RIG_CODE_SYNTAX;
    else if (g_alarm == RIG_CODE_ALARM_HARD_LIMIT) {
      uint8_t watched = 0;
      for (uint8_t a = 0; a < RIG_AXES; ++a)
        if (g_axis_config[a].configured && (g_axis_config[a].flags & 4))
          watched = static_cast<uint8_t>(watched | (3u << (2 * a)));
      if (switches() & watched) code = RIG_CODE_LOCKED;  // the cause is still there
    }
    if (code == RIG_CODE_OK) g_alarm = 0;
  } else {
    code = RIG_CODE_SYNTAX;  // unknown verb
  }
  rig_link_ack(l, code, info);
  if (after != nullptr) after();
}

// ---- motion events ----------------------------------------------------------------------------
__attribute__((noinline)) void report_axis(uint8_t a) {
  uint32_t start_us, end_us;
  const uint8_t ev = motion_take_events(a, start_us, end_us);
  if (ev == 0) return;
  AxisCommand& c = g_cmd[a];
  if (ev & AXIS_EVENT_UNDERRUN) {  // the planner already decelerates this axis (maybe done already)
    latch_alarm(RIG_CODE_ALARM_UNDERRUN);
    c.reason = END_ALARM;
    decelerate_all(END_ALARM);
  }
  if (ev & AXIS_EVENT_STARTED)
    send_event(start_us, RIG_EVENT_MOTION_START, a, c.seq, 0, motion_position(a), 0);
  if (ev & AXIS_EVENT_STOPPED) {
    if (g_home_switch_hit[a] && g_alarm == 0) {
      g_home_switch_hit[a] = false;
      if (c.verb == MOTION_HOME_SEEK) {
        c.verb = MOTION_HOME_BACKOFF;
        motion_start_home_backoff(a, c.rate, true);
        return;
      }
      // back-off done: the switch opened
      motion_set_position(a, g_axis_config[a].min_steps);
      c.homed = true;
      send_event(end_us, RIG_EVENT_HOMED, a, c.seq, 0, motion_position(a), motion_step_count(a));
      send_event(end_us, RIG_EVENT_MOTION_DONE, a, c.seq, 0, motion_position(a),
                 motion_step_count(a));
      return;
    }
    send_event(end_us, RIG_EVENT_ABORTED, a, c.seq, g_alarm, motion_position(a),
               motion_step_count(a));
    return;
  }
  if (ev & AXIS_EVENT_FINISHED) {
    const bool homing = c.verb == MOTION_HOME_SEEK || c.verb == MOTION_HOME_BACKOFF;
    if (c.reason == END_HOLD) {
      send_event(end_us, RIG_EVENT_HELD, a, c.seq, 0, motion_position(a), motion_step_count(a));
      if (c.verb == MOTION_MOVE) {
        c.held_move = true;  // RESUME continues it
      } else {
        send_event(end_us, RIG_EVENT_ABORTED, a, c.seq, 0, motion_position(a),
                   motion_step_count(a));
      }
    } else if (c.reason != END_NORMAL || homing) {
      // stopped, an alarm, or homing that never found (or left) its switch
      send_event(end_us, RIG_EVENT_ABORTED, a, c.seq, g_alarm, motion_position(a),
                 motion_step_count(a));
    } else {
      send_event(end_us, RIG_EVENT_MOTION_DONE, a, c.seq, 0, motion_position(a),
                 motion_step_count(a));
    }
  }
}

__attribute__((noinline)) void handle_requests() {
  if (g_alarm_to_report != 0) {
    cli();
    const uint8_t code = g_alarm_to_report;
    g_alarm_to_report = 0;
    sei();
    send_event(rig_micros(), RIG_EVENT_ALARM, 0xFF, 0, code, 0, 0);
  }
  if (g_status_requested) {
    g_status_requested = false;
    send_status();
  }
  if (g_hold_requested) {
    g_hold_requested = false;
    if (any_busy() && g_alarm == 0) {
      g_hold = true;
      decelerate_all(END_HOLD);
    }
  }
  if (g_resume_requested) {
    g_resume_requested = false;
    if (g_hold && g_alarm == 0) {
      bool still = false;
      for (uint8_t a = 0; a < RIG_AXES; ++a) still = still || motion_axis_busy(a);
      if (!still) {
        g_hold = false;
        for (uint8_t a = 0; a < RIG_AXES; ++a) {
          AxisCommand& c = g_cmd[a];
          if (!c.held_move) continue;
          c.held_move = false;
          c.reason = END_NORMAL;
          const uint32_t steps = motion_step_count(a);
          motion_start_move(a, c.target, c.rate, c.accel);
          motion_keep_counts(a, steps);
          send_event(rig_micros(), RIG_EVENT_RESUMED, a, c.seq, 0, motion_position(a), steps);
        }
      }
    }
  }
  // dead-man: only while something moves
  if (g_deadman_ms != 0 && any_busy() && g_alarm == 0) {
    const uint32_t silent = rig_link_silent_us();
    if (silent > static_cast<uint32_t>(g_deadman_ms) * 1000u) {
      latch_alarm(RIG_CODE_ALARM_DEADMAN);
      decelerate_all(END_ALARM);
    }
  }
}

}  // namespace

// ---- interrupts -------------------------------------------------------------------------------
void rig_realtime_byte(uint8_t byte) {
  switch (byte) {
    case RIG_RT_ESTOP:
      for (uint8_t a = 0; a < RIG_AXES; ++a) motion_stop_now_from_isr(a);
      PORTB |= _BV(kEnableBit);  // drivers off
      g_drivers_enabled = false;
      latch_alarm(RIG_CODE_ALARM_ESTOP);
      break;
    case RIG_RT_HOLD:
      g_hold_requested = true;
      break;
    case RIG_RT_RESUME:
      g_resume_requested = true;
      break;
    case RIG_RT_STATUS:
      g_status_requested = true;
      break;
    default:  // HEARTBEAT: the receive interrupt already reset the dead-man timer
      break;
  }
}

/// Limit and home switches (D9-D12, pin-change interrupt 0).
ISR(PCINT0_vect) {
  const uint8_t closed = switches();
  for (uint8_t a = 0; a < RIG_AXES; ++a) {
    if (!motion_axis_busy(a)) continue;
    const AxisConfig& c = g_axis_config[a];
    const bool min_closed = closed & (1u << (2 * a));
    const bool max_closed = closed & (2u << (2 * a));
    const uint8_t verb = g_cmd[a].verb;
    if (verb == MOTION_HOME_SEEK && min_closed && !g_home_switch_hit[a]) {
      g_home_switch_hit[a] = true;
      motion_stop_now_from_isr(a);
      continue;
    }
    if (verb == MOTION_HOME_BACKOFF && !min_closed && !g_home_switch_hit[a]) {
      g_home_switch_hit[a] = true;
      motion_stop_now_from_isr(a);
      continue;
    }
    const bool homing = verb == MOTION_HOME_SEEK || verb == MOTION_HOME_BACKOFF;
    if ((c.flags & 4) && (max_closed || (min_closed && !homing))) {
      motion_stop_now_from_isr(a);
      latch_alarm(RIG_CODE_ALARM_HARD_LIMIT);
    }
  }
}

void controller_setup() {
  DDRB = static_cast<uint8_t>((DDRB | _BV(kEnableBit)) & ~kLimitMask);
  PORTB |= _BV(kEnableBit) | kLimitMask;  // drivers off, pull-ups on the switches
  DDRC |= _BV(PC0);
  PCMSK0 = kLimitMask;
  PCICR |= _BV(PCIE0);
  // STEP0/STEP1 are the INT0/INT1 pins (D2/D3). EIMSK keeps both interrupts off, but with the
  // reset default (interrupt on low level) simavr's external-interrupt model polls a low pin on
  // every cycle whatever EIMSK says, so an idle table controller, its STEP pins low, ran the
  // emulator at a fraction of real time (docs/performance.md). Rising-edge sense: the same
  // nothing on the chip, and an idle core in the emulator sleeps to its next timer.
  EICRA = _BV(ISC11) | _BV(ISC10) | _BV(ISC01) | _BV(ISC00);
  EIMSK = 0;
  motion_begin();
  rig_link_begin();
  set_sleep_mode(SLEEP_MODE_IDLE);
  sei();
}

/// Starts the scheduled motions whose time has come; cancels them on an alarm or a HOLD.
void start_scheduled() {
  for (uint8_t a = 0; a < RIG_AXES; ++a) {
    ScheduledStart& s = g_start[a];
    if (!s.pending) continue;
    if (g_alarm != 0 || g_hold) {
      s.pending = false;
      send_event(rig_micros(), RIG_EVENT_ABORTED, a, g_cmd[a].seq, g_alarm, motion_position(a), 0);
    } else if (static_cast<int32_t>(rig_micros() - s.at_us) >= 0) {
      s.pending = false;
      const AxisCommand& c = g_cmd[a];
      if (c.verb == MOTION_MOVE)
        motion_start_move(a, c.target, c.rate, c.accel);
      else
        motion_start_sine(a, s.f_mhz, s.amplitude, s.cycles, s.ramp_ms);
    }
  }
}

void controller_loop() {
  RigLine line;
  const bool got_line = rig_link_poll(line);
  if (got_line && rig_link_accept(line)) execute(line);
  if (any_scheduled()) start_scheduled();
  PORTC |= _BV(PC0);  // A0 high while the planner works (a scope shows the CPU load)
  const bool planning = motion_poll();
  PORTC &= static_cast<uint8_t>(~_BV(PC0));
  // Housekeeping (events, requests, dead-man) every 0.5 ms or when something asks for it: the
  // loop also wakes up after every step pulse, and at 27 000 pulses/s doing it each time would
  // take more CPU than the step generator has.
  static uint16_t last_housekeeping = 0;
  const uint16_t now = TCNT1;
  if (got_line || g_status_requested || g_hold_requested || g_resume_requested ||
      g_alarm_to_report != 0 || static_cast<uint16_t>(now - last_housekeeping) >= 1000u) {
    last_housekeeping = now;
    for (uint8_t a = 0; a < RIG_AXES; ++a) report_axis(a);
    handle_requests();
    if (motion_take_max_late_ticks() > 400 && g_alarm == 0) {  // a pulse 200 us late
      latch_alarm(RIG_CODE_ALARM_STEP_OVERRUN);
      decelerate_all(END_ALARM);
    }
  }
  // Sleep (idle mode) until the next interrupt when there is nothing to do.
  cli();
  // (A scheduled start keeps the core awake: it is polled, to one loop iteration: a few
  // microseconds, or the handling of a command line that arrived at that moment.)
  if (!planning && !rig_link_rx_pending() && !g_status_requested && !g_hold_requested &&
      !g_resume_requested && g_alarm_to_report == 0 && !any_scheduled()) {
    sleep_enable();
    sei();
    sleep_cpu();
    sleep_disable();
  }
  sei();
}
