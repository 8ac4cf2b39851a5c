/// Playback (PLAY / PDATA, protocols/README.md section 6): the ring of samples the host fills
/// ahead of the motion, the checks every sample passes when it is accepted, and the source the
/// step planner (motion.cpp) draws one sample per interval from.
///
/// A playback of n samples s_0..s_{n-1} (int16 steps relative to the axis's position x0 at PLAY)
/// commands x(t) = x0 + s_{i-1} + (s_i - s_{i-1}) (t - i dt) / dt on [i dt, (i + 1) dt] with
/// s_{-1} = 0: it starts at rest on x0 and ends on x0 + s_{n-1}. One playback at a time.
#ifndef RIG_PLAYBACK_H
#define RIG_PLAYBACK_H

#include <stdint.h>

/// Capacity of the sample ring (int16 each; a power of two). PLAY starts the motion when the
/// ring holds 3/4 of it or every sample of the playback.
#define RIG_PLAY_RING_SAMPLES 64u
/// Interval between samples, microseconds (RANGE outside).
#define RIG_PLAY_MIN_DT_US 1000L
#define RIG_PLAY_MAX_DT_US 1000000L

/// What the planner gets when it asks for the next sample.
enum PlaySample : uint8_t {
  PLAY_SAMPLE_NEXT,   ///< a sample; more follow
  PLAY_SAMPLE_LAST,   ///< the playback's last sample
  PLAY_SAMPLE_EMPTY,  ///< none buffered although the playback has more: underrun
};

/// PLAY on an idle, configured axis (the caller checked the axis, alarm and hold): checks the
/// interval and count, records x0 and prepares the ring. Returns RIG_CODE_OK, RANGE, or BUSY
/// when another axis has a playback.
uint8_t playback_prepare(uint8_t axis, int32_t dt_us, int32_t n_samples);

/// PDATA: samples `index`.. of the prepared or running playback, in hex. All or nothing: the
/// first sample that fails a check refuses the whole line. Returns RIG_CODE_OK, RANGE (no
/// playback takes data, an index already taken or beyond n), BUFFER_FULL (more samples than
/// free slots, or an index past the next one expected: the gap left by an earlier refusal),
/// SOFT_LIMIT (x0 + s outside [min, max]) or RATE_LIMIT (a step beyond max_rate dt or a change
/// of step between intervals beyond max_accel dt^2, starting and ending at rest). `free_slots`:
/// the free slots after the line (also on refusal). Starts the motion when the ring is full
/// enough.
uint8_t playback_data(int32_t index, const char* hex, uint8_t hex_length, uint16_t& free_slots);

/// Planner side: the next sample, relative to x0.
PlaySample playback_take(int16_t& value);

#endif  // RIG_PLAYBACK_H
