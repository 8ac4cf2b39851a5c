/// Playback sample ring and acceptance checks (main-loop context only: PDATA lines and the
/// planner both run there, so the ring needs no locking).
#include "playback.h"

#include "motion.h"
#include "rig_protocol.h"

static_assert((RIG_PLAY_RING_SAMPLES & (RIG_PLAY_RING_SAMPLES - 1u)) == 0,
              "the ring indexes are masked");

namespace {

struct Playback {
  bool prepared;      ///< a PLAY was accepted (on `axis`) since power-up
  uint8_t axis;       ///< the axis that plays
  bool started;       ///< the motion was started (the ring was full enough once)
  uint32_t n;         ///< samples in the playback
  uint32_t received;  ///< samples accepted so far (the next PDATA index expected)
  uint32_t taken;     ///< samples the planner has taken out of the ring
  int32_t origin;     ///< x0: the axis position at PLAY
  int16_t last;       ///< s_{received-1} (0 before the first)
  int16_t before;     ///< s_{received-2} (0 before the second)
  int32_t max_step;   ///< |s_i - s_{i-1}| <= floor(max_rate dt)
  int32_t max_turn;   ///< |s_i - 2 s_{i-1} + s_{i-2}| <= floor(max_accel dt^2)
  int16_t ring[RIG_PLAY_RING_SAMPLES];
};

Playback g_play;

int8_t hex_digit(char c) {
  if (c >= '0' && c <= '9') return static_cast<int8_t>(c - '0');
  if (c >= 'A' && c <= 'F') return static_cast<int8_t>(c - 'A' + 10);
  return -1;
}

/// Sample k of a PDATA block: 4 hex digits, low byte first (the parser checked the digits).
__attribute__((noinline)) int16_t hex_sample(const char* hex, uint8_t k) {
  const char* h = hex + 4u * k;
  const uint8_t lo = static_cast<uint8_t>(hex_digit(h[0]) << 4 | hex_digit(h[1]));
  const uint8_t hi = static_cast<uint8_t>(hex_digit(h[2]) << 4 | hex_digit(h[3]));
  return static_cast<int16_t>(static_cast<uint16_t>(hi) << 8 | lo);
}

uint16_t free_slots() {
  return static_cast<uint16_t>(RIG_PLAY_RING_SAMPLES - (g_play.received - g_play.taken));
}

/// True while the prepared playback is waiting for data or running (not stopped or ended).
bool live() {
  if (!g_play.prepared) return false;
  const MotionKind k = motion_kind(g_play.axis);
  return k == MOTION_PLAY_WAIT || k == MOTION_PLAY;
}

int32_t abs32(int32_t v) { return v < 0 ? -v : v; }

/// floor(x) for a limit of one interval, capped beyond any difference of int16 samples: an
/// integer step d passes |d| <= floor(x) exactly when it passes |d| <= x. x comes from float
/// products (relative error < 2^-22), so it is raised by 2^-20 first: a limit that is an exact
/// integer (20000 steps/s x 5 ms = 100) stays that integer; the check is at most one part in a
/// million lenient.
int32_t limit_of(float x) {
  x *= 1.0f + 1.0f / 1048576.0f;
  return x >= 131072.0f ? 131072L : static_cast<int32_t>(x);
}

}  // namespace

uint8_t playback_prepare(uint8_t axis, int32_t dt_us, int32_t n_samples) {
  if (dt_us < RIG_PLAY_MIN_DT_US || dt_us > RIG_PLAY_MAX_DT_US || n_samples < 1)
    return RIG_CODE_RANGE;
  if (live() && g_play.axis != axis) return RIG_CODE_BUSY;
  const AxisConfig& c = g_axis_config[axis];
  g_play.prepared = true;
  g_play.axis = axis;
  g_play.started = false;
  g_play.n = static_cast<uint32_t>(n_samples);
  g_play.received = g_play.taken = 0;
  g_play.origin = motion_position(axis);
  g_play.last = g_play.before = 0;
  const float dt_s = static_cast<float>(dt_us) * 1e-6f;
  g_play.max_step = limit_of(static_cast<float>(c.max_rate_sps) * dt_s);           // rate dt
  g_play.max_turn = limit_of(static_cast<float>(c.max_accel_sps2) * dt_s * dt_s);  // accel dt^2
  motion_prepare_play(axis, static_cast<uint32_t>(dt_us));
  return RIG_CODE_OK;
}

uint8_t playback_data(int32_t index, const char* hex, uint8_t hex_length, uint16_t& slots) {
  slots = live() ? free_slots() : 0;
  if (!live() || index < 0) return RIG_CODE_RANGE;
  const uint8_t count = static_cast<uint8_t>(hex_length / 4u);
  const uint32_t first = static_cast<uint32_t>(index);
  if (first < g_play.received || first + count > g_play.n) return RIG_CODE_RANGE;
  if (first > g_play.received || count > slots) return RIG_CODE_BUFFER_FULL;
  // check every sample before taking any
  const AxisConfig& c = g_axis_config[g_play.axis];
  int32_t last = g_play.last, before = g_play.before;
  for (uint8_t k = 0; k < count; ++k) {
    const int32_t s = hex_sample(hex, k);
    const int32_t x = g_play.origin + s;
    if (x < c.min_steps || x > c.max_steps) return RIG_CODE_SOFT_LIMIT;
    const int32_t step = s - last;
    if (abs32(step) > g_play.max_step || abs32(step - (last - before)) > g_play.max_turn)
      return RIG_CODE_RATE_LIMIT;
    // the last interval ends at rest: its step is the last change of step
    if (first + k + 1u == g_play.n && abs32(step) > g_play.max_turn) return RIG_CODE_RATE_LIMIT;
    before = last;
    last = s;
  }
  for (uint8_t k = 0; k < count; ++k) {
    g_play.ring[g_play.received & (RIG_PLAY_RING_SAMPLES - 1u)] = hex_sample(hex, k);
    ++g_play.received;
  }
  g_play.last = static_cast<int16_t>(last);
  g_play.before = static_cast<int16_t>(before);
  slots = free_slots();
  if (!g_play.started && (4u * (g_play.received - g_play.taken) >= 3u * RIG_PLAY_RING_SAMPLES ||
                          g_play.received == g_play.n)) {
    g_play.started = true;
    motion_start_play(g_play.axis);
  }
  return RIG_CODE_OK;
}

PlaySample playback_take(int16_t& value) {
  if (g_play.taken == g_play.received) return PLAY_SAMPLE_EMPTY;
  value = g_play.ring[g_play.taken & (RIG_PLAY_RING_SAMPLES - 1u)];
  ++g_play.taken;
  return g_play.taken == g_play.n ? PLAY_SAMPLE_LAST : PLAY_SAMPLE_NEXT;
}
