/// Step generation of the table controller: a planner in the main loop cuts every motion into
/// 256 us segments and turns each into the exact times of the step pulses it contains; Timer1's
/// two compare units (A: axis 0, B: axis 1) fire at those times and pulse STEP.
///
/// Position model: the commanded position x(t) in 1/256 step (Q8); the axis's integer position
/// is x rounded, so a pulse is due when x crosses k + 1/2. Within a segment x is linear between
/// its exact end points, so the pulses of a segment are evenly spaced from the first crossing.
#ifndef RIG_MOTION_H
#define RIG_MOTION_H

#include <stdint.h>

#define RIG_AXES 2
/// Segment length in Timer1 ticks (2 MHz): 512 ticks = 256 us (a multiple of 256).
#define RIG_SEGMENT_TICKS 512u
/// Segments planned ahead per axis (a power of two: the pulse interrupt masks its index and
/// calls no function).
#define RIG_SEGMENT_QUEUE 32u

/// Axis configuration (CONFIG).
struct AxisConfig {
  int32_t min_steps;
  int32_t max_steps;
  int32_t max_rate_sps;
  int32_t max_accel_sps2;
  int32_t flags;  ///< bit 0 invert DIR, bit 1 home switch at min, bit 2 limit switches
  bool configured;
};

enum MotionKind : uint8_t {
  MOTION_NONE,
  MOTION_MOVE,
  MOTION_SINE,
  MOTION_HOME_SEEK,
  MOTION_HOME_BACKOFF,
  MOTION_DECEL,
  MOTION_PLAY_WAIT,  ///< PLAY accepted, waiting for the sample ring to fill (no pulses yet)
  MOTION_PLAY,       ///< playback running (playback.h)
};

/// Flags the interrupts raise for the main loop (per axis).
enum AxisEventFlags : uint8_t {
  AXIS_EVENT_STARTED = 1,   ///< first pulse of the motion issued
  AXIS_EVENT_FINISHED = 2,  ///< last pulse issued (or the motion had none)
  AXIS_EVENT_STOPPED = 4,   ///< stopped at once by a switch, an e-stop or an overrun
  AXIS_EVENT_UNDERRUN = 8,  ///< a playback's ring ran dry: the axis is decelerating to rest
};

void motion_begin();
/// Plans ahead; call from the main loop as often as possible. Returns true while it has work.
bool motion_poll();

/// Starts a motion on an idle axis; the argument checks are the caller's.
void motion_start_move(uint8_t axis, int32_t target_steps, int32_t rate_sps, int32_t accel_sps2);
/// freq in mHz, amplitude in steps (<= 32767), ramp in ms; checked by motion_check_sine().
void motion_start_sine(uint8_t axis, uint32_t freq_mhz, int32_t amplitude_steps, uint32_t cycles,
                       uint32_t ramp_ms);
/// PLAY accepted: the axis is busy (MOTION_PLAY_WAIT) until motion_start_play(); dt checked by
/// playback_prepare(). A deceleration request before the start ends it without a pulse.
void motion_prepare_play(uint8_t axis, uint32_t dt_us);
/// The ring is full enough: the playback's first interval starts 4 ms from now. On an
/// underrun the axis decelerates at its maximum acceleration and raises AXIS_EVENT_UNDERRUN.
void motion_start_play(uint8_t axis);
/// Homing: seek the min switch at rate_sps, back off at rate/4 until it opens.
void motion_start_home(uint8_t axis, int32_t rate_sps);
/// Second phase of homing: away from the min switch at a quarter of the rate until it opens.
/// `after_seek`: continues the seek's step count (no second MOTION_START).
void motion_start_home_backoff(uint8_t axis, int32_t rate_sps, bool after_seek);
/// After a start: continue the step count of an earlier part of the same command (RESUME,
/// homing back-off) and do not report MOTION_START again.
void motion_keep_counts(uint8_t axis, uint32_t steps);
/// Decelerates axis `axis` to rest at accel_sps2 (STOP, HOLD, dead-man).
void motion_decelerate(uint8_t axis, int32_t accel_sps2);
/// Stops every axis at once (interrupt context safe): no more pulses, queues flushed.
void motion_stop_now_from_isr(uint8_t axis);

bool motion_axis_busy(uint8_t axis);
MotionKind motion_kind(uint8_t axis);
int32_t motion_position(uint8_t axis);
void motion_set_position(uint8_t axis, int32_t steps);
int32_t motion_rate_sps(uint8_t axis);
uint32_t motion_step_count(uint8_t axis);
/// Takes (and clears) the event flags of the axis, with the pulse stamps in microseconds.
uint8_t motion_take_events(uint8_t axis, uint32_t& start_us, uint32_t& end_us);
/// Largest lateness of a pulse against its computed time since the last call, in ticks (0.5 us).
uint16_t motion_take_max_late_ticks();

extern AxisConfig g_axis_config[RIG_AXES];

#endif  // RIG_MOTION_H
