/// Step generation: segment planner (main loop) and pulse interrupts (Timer1 COMPA/COMPB).
#include "motion.h"

#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/pgmspace.h>
#include <math.h>
#include <string.h>

#include "playback.h"
#include "recip_table.h"
#include "rig_link.h"
#include "rig_protocol.h"
#include "sine_table.h"

AxisConfig g_axis_config[RIG_AXES];

namespace {

/// Ticks between "now" and the first segment of a new motion (4 ms), so the queue is full
/// before the first pulse is due.
constexpr uint32_t kLeadTicks = 8000;
/// The planner stays at most this far ahead of the clock (slow motions have few pulses per
/// segment, so a full queue can span a long time).
constexpr int32_t kHorizonTicks = 48L * RIG_SEGMENT_TICKS;  // 12 ms, inside the 16-bit TCNT1 reach
/// Segments planned per axis and call of motion_poll(), so the main loop stays responsive.
constexpr uint8_t kSegmentsPerPoll = 4;
/// Segment length in seconds.
constexpr float kSegmentS = RIG_SEGMENT_TICKS / 2.0e6f;
/// Q32 steps per segment for 1 step/s.
constexpr float kRateToQ32 = 4294967296.0f * kSegmentS;
/// Q32 steps per segment^2 for 1 step/s^2.
constexpr float kAccelToQ32 = 4294967296.0f * kSegmentS * kSegmentS;
/// 64-bit phase step per segment for 1 mHz: 2^64 * 1e-3 Hz * T = 2^64 / (2e9 / ticks).
constexpr uint64_t kPhasePerMilliHz = 0xFFFFFFFFFFFFFFFFULL / (2000000000ULL / RIG_SEGMENT_TICKS);

/// One segment as the pulse interrupt consumes it.
struct Segment {
  uint32_t t_q8;         ///< time of its first pulse, Timer1 ticks in Q8 (wraps every 8.4 s)
  uint32_t interval_q8;  ///< ticks between its pulses, Q8
  uint8_t n;             ///< pulses (>= 1)
  int8_t dir;            ///< +1 / -1
};

/// State shared between the planner and the pulse interrupt of one axis.
struct AxisRt {
  Segment q[RIG_SEGMENT_QUEUE];
  volatile uint8_t head;  // written by the planner
  volatile uint8_t tail;  // written by the interrupt
  // segment being executed (interrupt only while armed)
  uint32_t t_q8;
  uint32_t interval_q8;
  uint8_t n;
  int8_t dir;
  int8_t pin_dir;
  volatile bool armed;
  volatile bool planner_done;
  volatile bool abort;
  volatile bool started;
  volatile uint8_t events;
  volatile int32_t position;
  volatile uint32_t steps;
  volatile uint32_t
      start_us;  ///< set by the main loop (from the stamps below) or by stop/finish there
  volatile uint32_t end_us;
  volatile uint16_t
      start_tcnt;  ///< TCNT1 at the first pulse (the interrupt calls no function: fewer pushes)
  volatile uint16_t end_tcnt;   ///< TCNT1 at the last pulse
  volatile bool start_stamped;  ///< start_tcnt is waiting for conversion
  volatile bool end_stamped;
};

/// A 64-bit unsigned accumulator as two 32-bit halves.
struct Acc64 {
  uint32_t lo, hi;
};
inline void acc_add(Acc64& a, const Acc64& d) {
  const uint32_t lo = a.lo + d.lo;
  a.hi += d.hi + (lo < a.lo ? 1u : 0u);
  a.lo = lo;
}
/// a -= d, saturating at 0.
inline void acc_sub_sat(Acc64& a, const Acc64& d) {
  if (a.hi < d.hi || (a.hi == d.hi && a.lo < d.lo)) {
    a.hi = a.lo = 0;
    return;
  }
  a.hi -= d.hi + (a.lo < d.lo ? 1u : 0u);
  a.lo -= d.lo;
}
inline Acc64 acc_of(uint64_t v) {
  return Acc64{static_cast<uint32_t>(v), static_cast<uint32_t>(v >> 32)};
}

/// Planner state of one axis (main loop only).
struct Plan {
  MotionKind kind;
  uint32_t seg_t;  ///< ticks at the start of the next segment
  int32_t p_q8;    ///< commanded position at seg_t, absolute, Q8
  int32_t dp_q8;   ///< change over the last segment (rate), Q8 per segment
  uint32_t j;      ///< segments planned
  uint32_t n_total;
  int32_t origin;
  // One motion's state at a time (RAM is short): a SINE that is decelerated becomes DECEL, which
  // sets the kinematic fields from p_q8 and dp_q8 and never reads the SINE's again.
  union {
    struct {  // kinematic motions (MOVE, HOME, DECEL, PLAY): Q32 steps, per segment, per segment^2
      int64_t p_q32;
      int64_t v_q32;
      int64_t a_q32;
      int64_t half_a_q32;
      uint32_t n1, n2;
      int32_t target;
      int8_t sign;
    };
    struct {  // SINE: 64-bit phase accumulators kept as 32-bit halves (avr-gcc's 64-bit code is
              // slow)
      Acc64 phase, dphase, ramp_in, dramp, ramp_out;
      uint32_t j_out;
      uint32_t w_prev_q24;   ///< ramp weight at the end of the previous segment
      uint32_t w_ahead_q24;  ///< ramp weight at the end of the next segment
      bool ramps;
      bool ramp_in_done;
      uint16_t amp;
    };
  };
};

/// Planner state of the playback (one at a time, on the axis whose Plan is MOTION_PLAY); its
/// position and rate are the Plan's p_q32 and v_q32.
struct PlayPlan {
  uint32_t dt_ticks;  ///< interval between samples
  uint32_t left;      ///< ticks left in the current interval (0: take the next sample)
  float q32_per_q8;   ///< Q32 steps per segment for an interval's change of 1/256 step: 2^33 /
                      ///< dt_ticks
  int32_t target_q8;  ///< the current interval's end: x0 + s_i, absolute, Q8
  bool last;          ///< the current interval is the playback's last
};

AxisRt g_rt[RIG_AXES];
Plan g_plan[RIG_AXES];
PlayPlan g_pp;
volatile uint16_t g_max_late_ticks = 0;

// ---- pulse interrupts -------------------------------------------------------------------------
// STEP and DIR of both axes, from the pin table (protocols/rig_protocol.h), all on PORTD.
static_assert(RIG_UNO_PORT(RIG_PIN_STEP0) == 'D' && RIG_UNO_PORT(RIG_PIN_STEP1) == 'D' &&
                  RIG_UNO_PORT(RIG_PIN_DIR0) == 'D' && RIG_UNO_PORT(RIG_PIN_DIR1) == 'D',
              "the pulse interrupts drive STEP and DIR through PORTD");
constexpr uint8_t kStepBit0 = RIG_UNO_BIT(RIG_PIN_STEP0), kStepBit1 = RIG_UNO_BIT(RIG_PIN_STEP1);
constexpr uint8_t kDirBit0 = RIG_UNO_BIT(RIG_PIN_DIR0), kDirBit1 = RIG_UNO_BIT(RIG_PIN_DIR1);

template <uint8_t A>
inline void step_pin(bool high) {
  constexpr uint8_t bit = A == 0 ? kStepBit0 : kStepBit1;
  if (high)
    PORTD |= _BV(bit);
  else
    PORTD &= static_cast<uint8_t>(~_BV(bit));
}

template <uint8_t A>
inline void dir_pin(int8_t dir) {
  constexpr uint8_t bit = A == 0 ? kDirBit0 : kDirBit1;
  const bool invert = (g_axis_config[A].flags & 1) != 0;
  if ((dir > 0) != invert)
    PORTD |= _BV(bit);
  else
    PORTD &= static_cast<uint8_t>(~_BV(bit));
}

template <uint8_t A>
inline void set_compare(uint16_t value) {
  if (A == 0)
    OCR1A = value;
  else
    OCR1B = value;
}

template <uint8_t A>
inline void compare_interrupt(bool on) {
  constexpr uint8_t bit = A == 0 ? OCIE1A : OCIE1B;
  if (on) {
    // A stale compare flag only causes an early wake-up, which step_interrupt() tolerates.
    TIMSK1 |= _BV(bit);
  } else {
    TIMSK1 &= static_cast<uint8_t>(~_BV(bit));
  }
}

/// Programs the compare unit for the pulse at r.t_q8. Pulses are never more than the planner's
/// horizon (< 2^15 ticks) ahead, so 16-bit arithmetic on TCNT1 suffices; a pulse already due is
/// issued 4 us from now. Interrupts are off.
template <uint8_t A>
inline void schedule() {
  const AxisRt& r = g_rt[A];
  uint16_t when = static_cast<uint16_t>(r.t_q8 >> 8);
  const uint16_t count = TCNT1;
  if (static_cast<int16_t>(when - count) < 8) when = static_cast<uint16_t>(count + 8u);
  set_compare<A>(when);
}

template <uint8_t A>
inline __attribute__((always_inline)) void load_next() {
  AxisRt& r = g_rt[A];
  const Segment& s = r.q[r.tail];
  r.t_q8 = s.t_q8;
  r.interval_q8 = s.interval_q8;
  r.n = s.n;
  r.dir = s.dir;
  r.tail = static_cast<uint8_t>((r.tail + 1u) % RIG_SEGMENT_QUEUE);
}

template <uint8_t A>
inline void step_interrupt() {
  AxisRt& r = g_rt[A];
  // A compare flag left from before arming fires at once: not due yet, the compare set by
  // schedule() comes back at the right time.
  if (static_cast<int16_t>(static_cast<uint16_t>(r.t_q8 >> 8) - TCNT1) > 8) return;
  if (r.dir != r.pin_dir) {
    dir_pin<A>(r.dir);
    r.pin_dir = r.dir;
    __builtin_avr_delay_cycles(12);  // DIR setup time before STEP (DRV8825: 650 ns)
  }
  step_pin<A>(true);
  const int16_t late = static_cast<int16_t>(TCNT1 - static_cast<uint16_t>(r.t_q8 >> 8));
  if (late > static_cast<int16_t>(g_max_late_ticks)) g_max_late_ticks = static_cast<uint16_t>(late);
  r.position = r.position + r.dir;
  r.steps = r.steps + 1u;
  if (!r.started) {
    r.started = true;
    r.start_tcnt = TCNT1;
    r.start_stamped = true;
    r.events = static_cast<uint8_t>(r.events | AXIS_EVENT_STARTED);
  }
  if (--r.n == 0) {
    if (r.tail != r.head) {
      load_next<A>();
    } else {
      // the last pulse so far: MOTION_DONE's time, also when the planner ends later with
      // segments that hold no pulse (a playback's last samples at rest)
      r.end_tcnt = TCNT1;
      r.end_stamped = true;
      if (r.planner_done) r.events = static_cast<uint8_t>(r.events | AXIS_EVENT_FINISHED);
      r.armed = false;
      compare_interrupt<A>(false);
      step_pin<A>(false);
      return;
    }
  } else {
    r.t_q8 += r.interval_q8;
  }
  step_pin<A>(false);  // pulse width >= 2 us (the work above)
  schedule<A>();
}

template <uint8_t A>
void arm_if_idle() {
  AxisRt& r = g_rt[A];
  if (r.armed || r.tail == r.head) return;
  load_next<A>();
  r.armed = true;
  schedule<A>();
  compare_interrupt<A>(true);
}

void arm(uint8_t axis) {
  if (axis == 0)
    arm_if_idle<0>();
  else
    arm_if_idle<1>();
}

// ---- fixed-point helpers (avr-gcc shifts 64-bit values bit by bit: take bytes instead) -------
/// Bits 24..55 of a Q32 value, rounded: the Q8 part.
inline int32_t q32_to_q8(int64_t v) {
  v += 1LL << 23;
  int32_t out;
  memcpy(&out, reinterpret_cast<const uint8_t*>(&v) + 3, 4);
  return out;
}
/// Bits 32..63 of a 64-bit phase accumulator.
inline uint32_t high32(uint64_t v) {
  uint32_t out;
  memcpy(&out, reinterpret_cast<const uint8_t*>(&v) + 4, 4);
  return out;
}
/// Q8 int32 -> Q32 int64.
inline int64_t q8_to_q32(int32_t v) {
  int64_t out = v < 0 ? -1 : 0;
  uint8_t* b = reinterpret_cast<uint8_t*>(&out);
  b[0] = b[1] = b[2] = 0;
  memcpy(b + 3, &v, 4);
  return out;
}

// ---- sine -------------------------------------------------------------------------------------
/// sin(2 pi phase / 2^32) * 2^24, from the quarter-wave table with linear interpolation.
/// Written with byte-aligned shifts only (avr-gcc turns other shifts into bit loops).
int32_t sine_q24(uint32_t phase) {
  const uint8_t quadrant = static_cast<uint8_t>(static_cast<uint8_t>(phase >> 24) >> 6);
  uint32_t u = phase & 0x3FFFFFFFUL;
  if (quadrant & 1u) u = 0x40000000UL - u;
  uint32_t value;
  if (u >= 0x40000000UL) {
    value = 1UL << 24;
  } else {
    const uint32_t u2 = u << 2;                            // quarter turn = 2^32
    const uint8_t index = static_cast<uint8_t>(u2 >> 24);  // 0..255
    const uint16_t frac = static_cast<uint16_t>(u2 >> 8);  // 16 bits below the index
    const uint32_t y0 = pgm_read_dword(&kQuarterSine[index]);
    const uint32_t y1 = index == 255 ? (1UL << 24) : pgm_read_dword(&kQuarterSine[index + 1]);
    const uint32_t dy = y1 - y0;  // <= 102943: times a 12-bit fraction fits 32 bits
    value = y0 + ((dy * static_cast<uint16_t>(frac >> 4)) >> 12);
  }
  return quadrant >= 2 ? -static_cast<int32_t>(value) : static_cast<int32_t>(value);
}

/// a * b >> 24 for a, b <= 2^24 (byte-aligned partial products).
uint32_t mul_q24(uint32_t a, uint32_t b) {
  if (a >= (1UL << 24)) return b;
  if (b >= (1UL << 24)) return a;
  const uint16_t a1 = static_cast<uint16_t>(a >> 8), b1 = static_cast<uint16_t>(b >> 8);
  const uint8_t a0 = static_cast<uint8_t>(a), b0 = static_cast<uint8_t>(b);
  const uint32_t high = static_cast<uint32_t>(a1) * b1;  // weight 2^16
  const uint32_t mid =
      static_cast<uint32_t>(a1) * b0 + static_cast<uint32_t>(b1) * a0;  // weight 2^8
  return (high >> 8) + ((mid + (high & 0xFFu) * 256u + 32768u) >> 16);
}

/// amp * value >> 16 (Q24 -> Q8) for amp < 2^15, value <= 2^24, rounded.
uint32_t scale_q8(uint16_t amp, uint32_t value) {
  if (value >= (1UL << 24)) return static_cast<uint32_t>(amp) << 8;
  const uint16_t h = static_cast<uint16_t>(value >> 8);
  const uint8_t l = static_cast<uint8_t>(value);
  const uint32_t high = static_cast<uint32_t>(amp) * h;  // weight 2^8
  const uint32_t low = static_cast<uint32_t>(amp) * l;   // weight 1
  return (high + ((low + 128u) >> 8) + 128u) >> 8;
}

/// Raised-cosine weight (1 - cos(theta)) / 2 in Q24 for theta = 2 pi turn / 2^32.
uint32_t ramp_weight_q24(uint32_t turn) {
  const int32_t c = sine_q24(turn + 0x40000000UL);
  return static_cast<uint32_t>((16777216L - c) >> 1);
}

// ---- planner ----------------------------------------------------------------------------------
/// Turns the segment [seg_t, seg_t + dur] from p0 to p1 (Q8) into pulses and queues them; dur
/// is T (RIG_SEGMENT_TICKS) but for a playback interval's last piece (1..T ticks).
/// Returns false when the axis was stopped meanwhile.
bool emit_segment(uint8_t axis, uint32_t seg_t, int32_t p0, int32_t p1, uint16_t dur) {
  const int32_t dp = p1 - p0;
  if (dp == 0) return true;
  int32_t n;
  uint32_t offset;  // Q8 distance from p0 to the first crossed level (k + 1/2)
  int8_t dir;
  uint32_t adp;
  if (dp > 0) {
    const int32_t first = ((p0 - 128) >> 8) + 1;  // smallest k with k*256+128 > p0
    const int32_t last = (p1 - 128) >> 8;         // largest k with k*256+128 <= p1
    n = last - first + 1;
    offset = static_cast<uint32_t>(first * 256L + 128 - p0);
    dir = 1;
    adp = static_cast<uint32_t>(dp);
  } else {
    const int32_t high = (p0 - 128) >> 8;       // largest k with k*256+128 <= p0
    const int32_t low = ((p1 - 128) >> 8) + 1;  // smallest k with k*256+128 > p1
    n = high - low + 1;
    offset = static_cast<uint32_t>(p0 - (high * 256L + 128));
    dir = -1;
    adp = static_cast<uint32_t>(-dp);
  }
  if (n <= 0) return true;
  Segment s;
  s.n = static_cast<uint8_t>(n > 255 ? 255 : n);
  s.dir = dir;
  const uint32_t t_q8 = seg_t << 8;
  // interval = dur * 2^16 / adp Q8 ticks per pulse; offset <= adp, so offset * interval <= dur *
  // 2^16
  constexpr uint8_t kScale = RIG_SEGMENT_TICKS / 256u;  // the table holds 256 ticks * 2^16 / adp
  uint32_t interval;
  if (dur != RIG_SEGMENT_TICKS)
    interval = (static_cast<uint32_t>(dur) << 16) / adp;  // once per playback interval
  else
    interval = adp < RIG_RECIP_TABLE_SIZE ? pgm_read_dword(&kRecip24[adp]) * kScale
                                          : (static_cast<uint32_t>(RIG_SEGMENT_TICKS) << 16) / adp;
  s.interval_q8 = interval;
  s.t_q8 = t_q8 + ((offset * interval) >> 8);
  AxisRt& r = g_rt[axis];
  bool ok = false;
  for (;;) {
    cli();
    const uint8_t next = static_cast<uint8_t>((r.head + 1u) % RIG_SEGMENT_QUEUE);
    if (r.abort) {
      sei();
      break;
    }
    if (next != r.tail) {
      r.q[r.head] = s;
      r.head = next;
      arm(axis);
      sei();
      ok = true;
      break;
    }
    sei();  // full (only when a segment holds more pulses than the queue drains): wait
  }
  return ok;
}

/// Position at the end of the next segment of a kinematic motion (MOVE, HOME, DECEL).
/// Returns false after the last one.
// The next_* planners are kept out of line: inlined into motion_poll() their locals would share
// one stack frame on top of the line being executed (RAM is short; the call costs ~10 cycles).
__attribute__((noinline)) bool next_kinematic(Plan& p, int32_t& p1) {
  bool more = true;
  switch (p.kind) {
    case MOTION_MOVE:
      if (p.j < p.n1) {
        p.p_q32 += p.v_q32 + p.half_a_q32;
        p.v_q32 += p.a_q32;
      } else if (p.j < p.n1 + p.n2) {
        p.p_q32 += p.v_q32;
      } else if (p.j + 1 < p.n_total) {
        p.p_q32 += p.v_q32 - p.half_a_q32;
        p.v_q32 -= p.a_q32;
      } else {
        more = false;
      }
      if (more) {
        const int32_t rel = q32_to_q8(p.p_q32);
        p1 = p.origin * 256L + (p.sign > 0 ? rel : -rel);
      } else {
        p1 = p.target * 256L;  // the last segment ends exactly at the target
      }
      break;
    case MOTION_HOME_SEEK:
    case MOTION_HOME_BACKOFF:
      p.p_q32 += p.v_q32;
      p1 = q32_to_q8(p.p_q32);
      if (p.j + 1 >= p.n_total) more = false;
      break;
    default: {  // MOTION_DECEL: v and a have opposite signs
      const int64_t v = p.v_q32;
      const int64_t a = p.a_q32;
      const int64_t av = v < 0 ? -v : v;
      const int64_t aa = a < 0 ? -a : a;
      if (av <= aa) {
        const int64_t rest = (p.p_q32 + v / 2 + (1LL << 31)) >> 32;
        p1 = static_cast<int32_t>(rest) * 256L;
        more = false;
      } else {
        p.p_q32 += v + p.half_a_q32;
        p.v_q32 += a;
        p1 = q32_to_q8(p.p_q32);
      }
      break;
    }
  }
  return more;
}

/// Commanded offset A w sin(phase) in Q8.
int32_t sine_offset_q8(uint16_t amp, uint32_t phase, uint32_t w) {
  const int32_t s = sine_q24(phase);
  const uint32_t mag = static_cast<uint32_t>(s < 0 ? -s : s);
  const int32_t offset =
      static_cast<int32_t>(scale_q8(amp, w >= (1UL << 24) ? mag : mul_q24(mag, w)));
  return s < 0 ? -offset : offset;
}

/// Position at the end of the next segment of a SINE. Returns false after the last one.
__attribute__((noinline)) bool next_sine(Plan& p, int32_t& p1) {
  if (p.j + 1 >= p.n_total) {
    p1 = p.origin * 256L;
    return false;
  }
  acc_add(p.phase, p.dphase);
  // accumulators at the end of this segment
  if (!p.ramp_in_done) {
    acc_add(p.ramp_in, p.dramp);
    if (p.ramp_in.hi >= 0x80000000UL) p.ramp_in_done = true;
  }
  if (p.j > p.j_out) acc_sub_sat(p.ramp_out, p.dramp);
  // Ramp weight, evaluated every second segment (at the end of the next one) and interpolated
  // for this one: the raised cosine's curvature bounds the error by A (pi/R)^2 T^2 / 16, i.e.
  // 0.008 steps for A = 480 and R = 0.1 s, 0.0009 steps for R = 0.3 s. It halves the ramps'
  // share of the CPU, which the fastest shaking frequencies need.
  uint32_t w = 1UL << 24;
  const bool ramping = p.ramps && (!p.ramp_in_done || p.j + 2 >= p.j_out);
  if (!ramping) {
    p.w_prev_q24 = p.w_ahead_q24 = w;
  } else if ((p.j & 1u) == 0) {
    uint32_t w2 = 1UL << 24;
    if (!p.ramp_in_done) {
      Acc64 in2 = p.ramp_in;
      acc_add(in2, p.dramp);
      if (in2.hi < 0x80000000UL) w2 = ramp_weight_q24(in2.hi);
    }
    if (p.j + 1 >= p.j_out) {
      Acc64 out2 = p.ramp_out;
      if (p.j + 1 > p.j_out) acc_sub_sat(out2, p.dramp);
      const uint32_t o = ramp_weight_q24(out2.hi);
      if (o < w2) w2 = o;
    }
    w = (p.w_prev_q24 + w2) >> 1;
    p.w_ahead_q24 = w2;
  } else {
    w = p.w_ahead_q24;
    p.w_prev_q24 = w;
  }
  p1 = p.origin * 256L + sine_offset_q8(p.amp, p.phase.hi, w);
  return true;
}

enum PlayStep : uint8_t { PLAY_STEP_MORE, PLAY_STEP_END, PLAY_STEP_UNDERRUN };

/// The next piece of a playback: the interval from the last sample to the next is one line at
/// a constant rate, cut into segments of T and a last piece of dt mod T (or T) that ends on the
/// sample exactly, so every pulse lies on the interpolated line and the kink at each sample is
/// exact. Takes a sample from the ring at each interval's start.
__attribute__((noinline)) PlayStep next_play(Plan& p, int32_t& p1, uint16_t& dur) {
  if (g_pp.left == 0) {
    int16_t s;
    const PlaySample got = playback_take(s);
    if (got == PLAY_SAMPLE_EMPTY) return PLAY_STEP_UNDERRUN;
    g_pp.last = got == PLAY_SAMPLE_LAST;
    g_pp.target_q8 = (p.origin + s) * 256L;
    g_pp.left = g_pp.dt_ticks;
    p.p_q32 = q8_to_q32(p.p_q8);  // the previous piece ended on the previous sample exactly
    // |change| <= 65535 * 256 < 2^24: exact as a float; the rate's relative error (2^-24) moves
    // no pulse by more than 0.004 steps' worth before the piece that ends on the sample
    p.v_q32 = static_cast<int64_t>(static_cast<float>(g_pp.target_q8 - p.p_q8) * g_pp.q32_per_q8);
  }
  if (g_pp.left <= RIG_SEGMENT_TICKS) {
    dur = static_cast<uint16_t>(g_pp.left);
    g_pp.left = 0;
    p1 = g_pp.target_q8;
    return g_pp.last ? PLAY_STEP_END : PLAY_STEP_MORE;
  }
  dur = RIG_SEGMENT_TICKS;
  g_pp.left -= RIG_SEGMENT_TICKS;
  p.p_q32 += p.v_q32;
  p1 = q32_to_q8(p.p_q32);
  return PLAY_STEP_MORE;
}

void finish_planning(uint8_t axis) {
  AxisRt& r = g_rt[axis];
  g_plan[axis].kind = MOTION_NONE;
  g_plan[axis].dp_q8 = 0;
  cli();
  r.planner_done = true;
  if (!r.armed && r.tail == r.head && !r.abort) {
    if (!r.started) {  // no pulse at all
      r.start_us = rig_micros();
      r.end_us = r.start_us;
      r.events = static_cast<uint8_t>(r.events | AXIS_EVENT_STARTED);
    }  // otherwise the pulse interrupt stamped the last pulse when the queue ran dry
    r.events = static_cast<uint8_t>(r.events | AXIS_EVENT_FINISHED);
  }
  sei();
}

void begin_motion(uint8_t axis, MotionKind kind) {
  AxisRt& r = g_rt[axis];
  Plan& p = g_plan[axis];
  cli();
  r.abort = false;
  r.planner_done = false;
  r.started = false;
  r.events = 0;
  r.steps = 0;
  r.start_stamped = r.end_stamped = false;
  r.head = r.tail = 0;
  sei();
  p.kind = kind;
  p.j = 0;
  p.seg_t = rig_ticks() + kLeadTicks;
  p.p_q8 = motion_position(axis) * 256L;
  p.dp_q8 = 0;
}

}  // namespace

ISR(TIMER1_COMPA_vect) { step_interrupt<0>(); }
ISR(TIMER1_COMPB_vect) { step_interrupt<1>(); }

void motion_begin() {
  DDRD |= _BV(kStepBit0) | _BV(kStepBit1) | _BV(kDirBit0) | _BV(kDirBit1);
  PORTD &= static_cast<uint8_t>(~(_BV(kStepBit0) | _BV(kStepBit1) | _BV(kDirBit0) | _BV(kDirBit1)));
  for (uint8_t a = 0; a < RIG_AXES; ++a) {
    g_rt[a].pin_dir = -1;
    g_plan[a].kind = MOTION_NONE;
  }
}

bool motion_poll() {
  bool work = false;
  for (uint8_t a = 0; a < RIG_AXES; ++a) {
    Plan& p = g_plan[a];
    if (p.kind == MOTION_NONE) continue;
    if (g_rt[a].abort) {
      p.kind = MOTION_NONE;
      p.dp_q8 = 0;
      continue;
    }
    if (p.kind == MOTION_PLAY_WAIT) continue;
    for (uint8_t k = 0; k < kSegmentsPerPoll && p.kind != MOTION_NONE; ++k) {
      const uint8_t queued = static_cast<uint8_t>(
          (g_rt[a].head + RIG_SEGMENT_QUEUE - g_rt[a].tail) % RIG_SEGMENT_QUEUE);
      if (queued + 1u >= RIG_SEGMENT_QUEUE) break;
      if (static_cast<int32_t>(p.seg_t - rig_ticks()) > kHorizonTicks) break;
      work = true;
      int32_t p1;
      uint16_t dur = RIG_SEGMENT_TICKS;
      bool more;
      if (p.kind == MOTION_SINE) {
        more = next_sine(p, p1);
      } else if (p.kind == MOTION_PLAY) {
        const PlayStep step = next_play(p, p1, dur);
        if (step == PLAY_STEP_UNDERRUN) {
          // never jump: continue from the last interval's rate and decelerate to rest
          cli();
          g_rt[a].events = static_cast<uint8_t>(g_rt[a].events | AXIS_EVENT_UNDERRUN);
          sei();
          motion_decelerate(a, g_axis_config[a].max_accel_sps2);
          continue;
        }
        more = step == PLAY_STEP_MORE;
      } else {
        more = next_kinematic(p, p1);
      }
      const bool emitted = emit_segment(a, p.seg_t, p.p_q8, p1, dur);
      if (!emitted) {
        p.kind = MOTION_NONE;
        break;
      }
      // the rate per segment T (a playback's last piece of an interval is shorter)
      p.dp_q8 = p.kind == MOTION_PLAY ? q32_to_q8(p.v_q32) : p1 - p.p_q8;
      p.p_q8 = p1;
      p.seg_t += dur;
      ++p.j;
      if (!more) finish_planning(a);
    }
  }
  return work;
}

void motion_start_move(uint8_t axis, int32_t target_steps, int32_t rate_sps, int32_t accel_sps2) {
  begin_motion(axis, MOTION_MOVE);
  Plan& p = g_plan[axis];
  const int32_t from = motion_position(axis);
  const int32_t distance = target_steps - from;
  p.sign = distance >= 0 ? 1 : -1;
  const uint32_t dist = static_cast<uint32_t>(distance >= 0 ? distance : -distance);
  if (dist == 0) {
    finish_planning(axis);
    return;
  }
  const float vmax = static_cast<float>(rate_sps) * kSegmentS;                  // steps/segment
  const float amax = static_cast<float>(accel_sps2) * (kSegmentS * kSegmentS);  // steps/segment^2
  uint32_t n1 = static_cast<uint32_t>(ceil(vmax / amax));
  uint32_t n2 = 0;
  if (n1 == 0) n1 = 1;
  if (static_cast<float>(dist) < vmax * static_cast<float>(n1)) {
    n1 = static_cast<uint32_t>(ceil(sqrt(static_cast<float>(dist) / amax)));
    if (n1 == 0) n1 = 1;
  } else {
    const float cruise = static_cast<float>(dist) / vmax - static_cast<float>(n1);
    n2 = cruise > 0 ? static_cast<uint32_t>(ceil(cruise)) : 0;
  }
  p.n1 = n1;
  p.n2 = n2;
  p.n_total = 2 * n1 + n2;
  p.v_q32 = 0;
  const int64_t v_cruise = static_cast<int64_t>((static_cast<uint64_t>(dist) << 32) / (n1 + n2));
  p.a_q32 = v_cruise / n1;
  p.half_a_q32 = p.a_q32 / 2;
  p.p_q32 = 0;  // Q32 steps travelled from `origin` towards the target
  p.origin = from;
  p.target = target_steps;
}

void motion_start_sine(uint8_t axis, uint32_t freq_mhz, int32_t amplitude_steps, uint32_t cycles,
                       uint32_t ramp_ms) {
  begin_motion(axis, MOTION_SINE);
  Plan& p = g_plan[axis];
  p.origin = motion_position(axis);
  p.amp = static_cast<uint16_t>(amplitude_steps);
  p.phase = acc_of(0);
  p.dphase = acc_of(static_cast<uint64_t>(freq_mhz) * kPhasePerMilliHz);
  const uint64_t duration_ticks =
      (static_cast<uint64_t>(cycles) * 2000000000ULL + freq_mhz / 2) / freq_mhz;
  p.n_total = static_cast<uint32_t>((duration_ticks + RIG_SEGMENT_TICKS - 1) / RIG_SEGMENT_TICKS);
  const uint64_t ramp_ticks = static_cast<uint64_t>(ramp_ms) * 2000u;
  p.ramp_in = acc_of(0);
  p.ramp_in_done = ramp_ticks == 0;
  p.ramps = ramp_ticks != 0;
  p.w_prev_q24 = p.ramps ? 0 : (1UL << 24);
  p.w_ahead_q24 = p.w_prev_q24;

  if (ramp_ticks == 0) {
    p.dramp = acc_of(0);
    p.j_out = 0xFFFFFFFFUL;
    p.ramp_out = acc_of(0);
  } else {
    const uint64_t per_tick = (1ULL << 63) / ramp_ticks;  // pi / ramp in 2^64-per-turn units
    p.dramp = acc_of(per_tick * RIG_SEGMENT_TICKS);
    const uint64_t out_begin = duration_ticks - ramp_ticks;
    p.j_out = static_cast<uint32_t>(out_begin / RIG_SEGMENT_TICKS);
    const int64_t remaining =
        static_cast<int64_t>(duration_ticks) -
        static_cast<int64_t>((static_cast<uint64_t>(p.j_out) + 1u) * RIG_SEGMENT_TICKS);
    p.ramp_out = acc_of(remaining > 0 ? static_cast<uint64_t>(remaining) * per_tick : 0);
  }
}

void motion_prepare_play(uint8_t axis, uint32_t dt_us) {
  begin_motion(axis, MOTION_PLAY_WAIT);
  Plan& p = g_plan[axis];
  p.origin = motion_position(axis);
  g_pp.dt_ticks = 2u * dt_us;
  g_pp.left = 0;
  g_pp.last = false;
  g_pp.q32_per_q8 = 8589934592.0f / static_cast<float>(g_pp.dt_ticks);
}

void motion_start_play(uint8_t axis) {
  Plan& p = g_plan[axis];
  if (p.kind != MOTION_PLAY_WAIT) return;
  p.kind = MOTION_PLAY;
  p.j = 0;
  p.seg_t = rig_ticks() + kLeadTicks;
}

void motion_start_home(uint8_t axis, int32_t rate_sps) {
  begin_motion(axis, MOTION_HOME_SEEK);
  Plan& p = g_plan[axis];
  const AxisConfig& c = g_axis_config[axis];
  p.p_q32 = q8_to_q32(p.p_q8);
  p.v_q32 = -static_cast<int64_t>(static_cast<float>(rate_sps) * kRateToQ32);
  const float travel = static_cast<float>(c.max_steps - c.min_steps) * 1.25f + 1000.0f;
  p.n_total = static_cast<uint32_t>(travel / (static_cast<float>(rate_sps) * kSegmentS)) + 1u;
}

void motion_start_home_backoff(uint8_t axis, int32_t rate_sps, bool after_seek) {
  const uint32_t steps = g_rt[axis].steps;
  begin_motion(axis, MOTION_HOME_BACKOFF);
  if (after_seek) motion_keep_counts(axis, steps);
  Plan& p = g_plan[axis];
  p.p_q32 = q8_to_q32(p.p_q8);
  const int32_t slow = rate_sps / 4 > 0 ? rate_sps / 4 : 1;
  p.v_q32 = static_cast<int64_t>(static_cast<float>(slow) * kRateToQ32);
  p.n_total = static_cast<uint32_t>(2000.0f / (static_cast<float>(slow) * kSegmentS)) +
              1u;  // <= 2000 steps
}

void motion_keep_counts(uint8_t axis, uint32_t steps) {
  cli();
  g_rt[axis].steps = steps;
  g_rt[axis].started = true;
  sei();
}

void motion_decelerate(uint8_t axis, int32_t accel_sps2) {
  Plan& p = g_plan[axis];
  if (p.kind == MOTION_NONE || p.kind == MOTION_DECEL) return;
  if (p.kind == MOTION_PLAY_WAIT) {  // not started: ends without a pulse
    finish_planning(axis);
    return;
  }
  const int64_t v = q8_to_q32(p.dp_q8);
  p.p_q32 = q8_to_q32(p.p_q8);
  p.v_q32 = v;
  const int64_t a = static_cast<int64_t>(static_cast<float>(accel_sps2) * kAccelToQ32) + 1;
  p.a_q32 = v > 0 ? -a : a;
  p.half_a_q32 = p.a_q32 / 2;
  p.kind = MOTION_DECEL;
}

void motion_stop_now_from_isr(uint8_t axis) {
  AxisRt& r = g_rt[axis];
  if (axis == 0)
    compare_interrupt<0>(false);
  else
    compare_interrupt<1>(false);
  step_pin<0>(false);
  step_pin<1>(false);
  const bool moving =
      r.armed || r.tail != r.head || g_plan[axis].kind != MOTION_NONE || !r.planner_done;
  r.armed = false;
  r.tail = r.head;
  r.abort = true;
  if (moving) {
    r.end_us = rig_micros();
    r.end_stamped = false;  // the stop's time, not an earlier pulse's
    r.events = static_cast<uint8_t>(r.events | AXIS_EVENT_STOPPED);
  }
}

bool motion_axis_busy(uint8_t axis) {
  const AxisRt& r = g_rt[axis];
  return g_plan[axis].kind != MOTION_NONE || r.armed || r.tail != r.head;
}

MotionKind motion_kind(uint8_t axis) { return g_plan[axis].kind; }

int32_t motion_position(uint8_t axis) {
  cli();
  const int32_t v = g_rt[axis].position;
  sei();
  return v;
}

void motion_set_position(uint8_t axis, int32_t steps) {
  cli();
  g_rt[axis].position = steps;
  sei();
}

int32_t motion_rate_sps(uint8_t axis) {
  if (!motion_axis_busy(axis)) return 0;
  // dp_q8 / 256 steps per segment -> steps/s
  return static_cast<int32_t>(static_cast<float>(g_plan[axis].dp_q8) / (256.0f * kSegmentS));
}

uint32_t motion_step_count(uint8_t axis) {
  cli();
  const uint32_t v = g_rt[axis].steps;
  sei();
  return v;
}

uint8_t motion_take_events(uint8_t axis, uint32_t& start_us, uint32_t& end_us) {
  AxisRt& r = g_rt[axis];
  cli();
  // pulse stamps: TCNT1 (2 MHz) at the pulse, at most a few ms old -> device microseconds
  const uint16_t count = TCNT1;
  const uint32_t now_us = rig_micros();
  if (r.start_stamped) {
    r.start_us = now_us - (static_cast<uint16_t>(count - r.start_tcnt) >> 1);
    r.start_stamped = false;
  }
  if (r.end_stamped) {
    r.end_us = now_us - (static_cast<uint16_t>(count - r.end_tcnt) >> 1);
    r.end_stamped = false;
  }
  const uint8_t events = r.events;
  r.events = 0;
  start_us = r.start_us;
  end_us = r.end_us;
  sei();
  return events;
}

uint16_t motion_take_max_late_ticks() {
  cli();
  const uint16_t v = g_max_late_ticks;
  g_max_late_ticks = 0;
  sei();
  return v;
}
