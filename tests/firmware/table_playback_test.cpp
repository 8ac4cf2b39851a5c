// Playback (PLAY / PDATA) of the table controller firmware in simavr: the pulses recorded on
// STEP/DIR with the emulated cycle counter against the linearly interpolated command computed
// here from the samples (protocols/README.md section 6), the sample ring's free-slot accounting,
// the refusals at acceptance, underrun, e-stop, hold and dead-man during playback, and the
// stack's high-water mark beside the ring.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "firmware/table_device.h"
#include "protocols/command_line.h"
#include "support/reliability_log.h"

namespace rig_test {
namespace {

constexpr std::size_t kRing =
    64;  // RIG_PLAY_RING_SAMPLES of the firmware (rig/firmware/table_controller/playback.h)
constexpr std::size_t kStartAt =
    kRing * 3 / 4;  // the playback starts with this many samples buffered
static_assert(kStartAt % 16 == 0, "the tests fill the ring in chunks of 16");

double us(std::uint64_t cycle) { return static_cast<double>(cycle) / kCyclesPerUs; }

std::string pdata(std::size_t index, std::span<const std::int16_t> s) {
  return "PDATA " + std::to_string(index) + " " + protocols::encode_pdata_hex(s);
}

/// A test record: two tones (3.1 and 7.3 Hz) under a raised-cosine taper of 0.25 s at each end,
/// so it starts and ends at rest; peak about 18 000 steps/s and 0.65 M steps/s^2.
std::vector<std::int16_t> two_tone_record(std::size_t n, double dt_s, double amplitude) {
  std::vector<std::int16_t> s(n);
  const double duration = static_cast<double>(n) * dt_s, taper = 0.25;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i + 1) * dt_s;  // sample i is the position at (i + 1) dt
    double w = 1;
    if (t < taper) w = 0.5 * (1 - std::cos(std::numbers::pi * t / taper));
    if (t > duration - taper)
      w = std::min(w, 0.5 * (1 - std::cos(std::numbers::pi * (duration - t) / taper)));
    const double x = amplitude * w *
                     (0.6 * std::sin(2 * std::numbers::pi * 3.1 * t) +
                      0.4 * std::sin(2 * std::numbers::pi * 7.3 * t + 1));
    s[i] = static_cast<std::int16_t>(std::lround(x));
  }
  return s;
}

/// Ideal crossings of the interpolated command through k + 1/2, in seconds from the start of the
/// first interval: interval i runs from s_{i-1} (s_{-1} = 0) to s_i, linear over dt.
struct Crossing {
  double t;
  int dir;
};
std::vector<Crossing> ideal_crossings(const std::vector<std::int16_t>& s, double dt_s) {
  std::vector<Crossing> out;
  int a = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const int b = s[i];
    const double t0 = static_cast<double>(i) * dt_s;
    if (b > a)
      for (int k = a; k < b; ++k) out.push_back({t0 + dt_s * (k + 0.5 - a) / (b - a), 1});
    else
      for (int k = a; k > b; --k) out.push_back({t0 + dt_s * (a - (k - 0.5)) / (a - b), -1});
    a = b;
  }
  return out;
}

/// Feeds a playback's samples the way the host does (table_driver.cpp): chunks of 16 while the
/// last ACK showed room, otherwise waits for the playback to consume some.
class Feeder {
 public:
  Feeder(TableDevice& dev, std::vector<std::int16_t> samples, double dt_us)
      : dev_(dev), s_(std::move(samples)), dt_us_(dt_us) {}

  /// Sends the next chunk (at most `max` samples); returns its ACK.
  Ack send_chunk(std::size_t max = protocols::kPdataMaxSamples) {
    const std::size_t n = std::min({max, protocols::kPdataMaxSamples, s_.size() - sent_});
    const Ack a = dev_.command(pdata(sent_, std::span(s_).subspan(sent_, n)));
    if (a.code == RIG_CODE_OK) {
      sent_ += n;
      free_ = a.info;
    }
    acks.push_back(a);
    return a;
  }
  /// Keeps the ring topped up until `limit` samples are sent (all by default), then returns.
  void feed(std::size_t limit = SIZE_MAX) {
    limit = std::min(limit, s_.size());
    while (sent_ < limit) {
      const std::size_t n = std::min(protocols::kPdataMaxSamples, limit - sent_);
      if (free_ < n) dev_.sim.run_for_us((static_cast<double>(n - free_) + 0.5) * dt_us_);
      const Ack a = send_chunk(n);
      if (a.code == RIG_CODE_BUFFER_FULL)
        free_ = a.info;
      else if (a.code != RIG_CODE_OK) {
        ADD_FAILURE() << "PDATA at " << sent_ << " refused with code " << int(a.code);
        return;
      }
    }
  }
  std::size_t sent() const { return sent_; }
  std::vector<Ack> acks;

 private:
  TableDevice& dev_;
  std::vector<std::int16_t> s_;
  double dt_us_;
  std::size_t sent_ = 0;
  std::size_t free_ = protocols::kPdataMaxSamples;  // unknown until the first ACK: one chunk
};

struct Timing {
  double max_error_us = 0, rms_error_us = 0, max_error_at_s = 0;
  std::size_t pulses = 0;
  int worst_boundary_error = 0;  ///< largest |net pulses - s_k| at an interval boundary
};

/// Matches every pulse to the ideal crossing in order (same direction, none missing or extra),
/// with the time origin from the first pulse (what the host gets as MOTION_START).
void check_against_command(const std::vector<std::pair<std::uint64_t, int>>& pulses,
                           const std::vector<std::int16_t>& s, double dt_s, Timing& r) {
  const auto ideal = ideal_crossings(s, dt_s);
  ASSERT_EQ(pulses.size(), ideal.size()) << "one pulse per crossing of the interpolated command";
  ASSERT_FALSE(pulses.empty());
  const double origin = us(pulses.front().first) * 1e-6 - ideal.front().t;
  double sum2 = 0;
  for (std::size_t i = 0; i < ideal.size(); ++i) {
    ASSERT_EQ(pulses[i].second, ideal[i].dir)
        << "direction of crossing " << i << " at " << ideal[i].t << " s";
    const double e = (us(pulses[i].first) * 1e-6 - origin - ideal[i].t) * 1e6;
    sum2 += e * e;
    if (std::abs(e) > r.max_error_us) {
      r.max_error_us = std::abs(e);
      r.max_error_at_s = ideal[i].t;
    }
  }
  r.pulses = pulses.size();
  r.rms_error_us = std::sqrt(sum2 / static_cast<double>(ideal.size()));
  // the step count at each interval boundary k dt against x(k dt) = s_{k-1}
  std::size_t j = 0;
  int net = 0;
  for (std::size_t k = 1; k <= s.size(); ++k) {
    const double boundary_us = (origin + static_cast<double>(k) * dt_s) * 1e6;
    while (j < pulses.size() && us(pulses[j].first) <= boundary_us) net += pulses[j++].second;
    r.worst_boundary_error = std::max(r.worst_boundary_error, std::abs(net - s[k - 1]));
  }
}

TEST(FirmwarePlayback, PulsesFollowTheInterpolatedCommandRelativeToTheStart) {
  TableDevice dev;
  dev.hello();
  dev.configure(0, -5000, 5000, 40000, 5000000);
  std::size_t from = dev.sim.frames().size();
  ASSERT_EQ(dev.command("MOVE 0 1000 8000 80000").code, RIG_CODE_OK);
  ASSERT_TRUE(dev.wait_event(RIG_EVENT_MOTION_DONE, from, 1e6));
  const std::size_t moved =
      dev.steps(0).size();  // the MOVE's pulses (DIR stays known: no clear_edges)
  ASSERT_EQ(moved, 1000u);
  constexpr int kDtUs = 5000;
  constexpr std::size_t kN = 240;  // 1.2 s, almost four ring capacities
  const auto s = two_tone_record(kN, kDtUs * 1e-6, 600);
  from = dev.sim.frames().size();
  const Ack play = dev.command("PLAY 0 " + std::to_string(kDtUs) + " " + std::to_string(kN));
  ASSERT_EQ(play.code, RIG_CODE_OK);
  Feeder feed(dev, s, kDtUs);
  // the ring fills: free slots count down; no pulse until it holds 3/4 of its capacity
  for (std::size_t k = 0; k < kStartAt / 16; ++k) {
    const Ack a = feed.send_chunk();
    ASSERT_EQ(a.code, RIG_CODE_OK);
    EXPECT_EQ(a.info, kRing - 16 * (k + 1)) << "free slots after chunk " << k;
    if (k + 1 < kStartAt / 16) {
      dev.sim.run_for_us(3000);
      EXPECT_EQ(dev.steps(0).size(), moved)
          << "no pulse with " << 16 * (k + 1) << " samples buffered";
    }
  }
  feed.feed();
  const auto done = dev.wait_event(RIG_EVENT_MOTION_DONE, from, (kN * kDtUs) + 200000.0);
  ASSERT_TRUE(done);
  const auto start = dev.wait_event(RIG_EVENT_MOTION_START, from, 1);
  ASSERT_TRUE(start);
  for (const Event& e : dev.events(from))
    EXPECT_NE(e.event, RIG_EVENT_ALARM) << "alarm " << int(e.code);
  auto pulses = dev.steps(0);
  pulses.erase(pulses.begin(), pulses.begin() + static_cast<std::ptrdiff_t>(moved));
  EXPECT_EQ(done->steps, pulses.size());
  EXPECT_EQ(done->position, 1000 + s.back()) << "the samples are relative to the position at PLAY";
  EXPECT_EQ(done->cmd_seq, play.seq);
  EXPECT_NEAR(static_cast<double>(done->t_us - start->t_us),
              us(pulses.back().first - pulses.front().first), 10.0);
  Timing r;
  check_against_command(pulses, s, kDtUs * 1e-6, r);
  std::printf(
      "PLAY %zu samples at %d us: %zu pulses, max |error| %.1f us (at %.3f s), rms %.1f us, worst "
      "boundary count %d\n",
      kN, kDtUs, r.pulses, r.max_error_us, r.max_error_at_s, r.rms_error_us,
      r.worst_boundary_error);
  // the specification's step timing bound (section 6) and the brief's +-1 step at each boundary
  EXPECT_LE(r.max_error_us, 50.0);
  EXPECT_LE(r.worst_boundary_error, 1);
  EXPECT_EQ(dev.sim.stray_bytes(), 0u);
}

TEST(FirmwarePlayback, FreeSlotsAndBufferFullFollowTheRing) {
  TableDevice dev;
  dev.hello();
  dev.configure(0, -5000, 5000, 40000, 5000000);
  constexpr int kDtUs = 100000;  // one sample taken every 0.1 s: the accounting is exact
  std::vector<std::int16_t> s(1000);
  for (std::size_t i = 0; i < s.size(); ++i) s[i] = static_cast<std::int16_t>(i + 1);
  int trials = 0, as_specified = 0;
  auto expect = [&](const std::string& body, std::uint8_t code, std::optional<std::uint16_t> info) {
    const Ack a = dev.command(body);
    ++trials;
    const bool ok = a.code == code && (!info || a.info == *info);
    as_specified += ok;
    EXPECT_EQ(a.code, code) << body;
    if (info) {
      EXPECT_EQ(a.info, *info) << body;
    }
  };
  expect(pdata(0, std::span(s).subspan(0, 16)), RIG_CODE_RANGE, 0);  // no playback prepared
  ASSERT_EQ(dev.command("PLAY 0 100000 1000").code, RIG_CODE_OK);
  EXPECT_EQ(dev.command("PLAY 0 100000 1000").code, RIG_CODE_BUSY);
  dev.configure(1, -5000, 5000, 40000, 5000000);
  EXPECT_EQ(dev.command("PLAY 1 100000 10").code, RIG_CODE_BUSY) << "one playback at a time";
  expect(pdata(16, std::span(s).subspan(16, 16)), RIG_CODE_BUFFER_FULL, kRing);  // a gap: not taken
  const std::size_t from = dev.sim.frames().size();
  for (std::size_t k = 0; k < kStartAt / 16; ++k)
    expect(pdata(16 * k, std::span(s).subspan(16 * k, 16)), RIG_CODE_OK, kRing - 16 * (k + 1));
  // 3/4 of the ring: the playback starts and takes sample 0 at once, which frees its slot
  std::size_t next = kStartAt;
  while (next + 16 <= kRing) {
    expect(pdata(next, std::span(s).subspan(next, 16)), RIG_CODE_OK, kRing - (next + 16) + 1);
    next += 16;
  }
  ASSERT_EQ(next, kRing);
  expect(pdata(next, std::span(s).subspan(next, 16)), RIG_CODE_BUFFER_FULL,
         1);  // 16 > 1 free: none taken
  expect(pdata(next, std::span(s).subspan(next, 1)), RIG_CODE_OK, 0);
  ++next;
  expect(pdata(next, std::span(s).subspan(next, 1)), RIG_CODE_BUFFER_FULL, 0);
  expect(pdata(0, std::span(s).subspan(0, 16)), RIG_CODE_RANGE, std::nullopt);    // already taken
  expect(pdata(992, std::span(s).subspan(0, 16)), RIG_CODE_RANGE, std::nullopt);  // beyond n
  expect("PDATA " + std::to_string(next) + " 0100020", RIG_CODE_SYNTAX,
         std::nullopt);  // not 4 digits per sample
  expect("PDATA " + std::to_string(next) + " 0a00", RIG_CODE_SYNTAX, std::nullopt);  // lower case
  expect("PDATA " + std::to_string(next), RIG_CODE_SYNTAX, std::nullopt);
  expect("PDATA " + std::to_string(next) + " " + std::string(68, '0'), RIG_CODE_SYNTAX,
         std::nullopt);  // 17 samples
  // one interval later the planner has taken sample 1: one slot
  dev.sim.run_for_us(kDtUs);
  expect(pdata(next, std::span(s).subspan(next, 1)), RIG_CODE_OK, 0);
  ++next;
  // the samples taken so far moved the axis one step each, at the middle of each interval
  dev.sim.run_for_us(kDtUs / 2);
  const auto steps = dev.steps(0);
  EXPECT_EQ(steps.size(), 2u)
      << "0.15-0.2 s after the start: the pulses of intervals 0 and 1 (at 0.05 and 0.15 s)";
  ASSERT_TRUE(dev.wait_event(RIG_EVENT_MOTION_START, from, 1));
  ASSERT_EQ(dev.command("STOP 0").code, RIG_CODE_OK);
  const auto aborted = dev.wait_event(RIG_EVENT_ABORTED, from, 500000);
  ASSERT_TRUE(aborted);
  EXPECT_EQ(aborted->steps, dev.steps(0).size());
  expect(pdata(next, std::span(s).subspan(next, 1)), RIG_CODE_RANGE,
         std::nullopt);  // the playback ended
  record_outcome("bad input",
                 "PDATA out of order, beyond the free slots or n, malformed hex, without a PLAY",
                 trials,
                 std::to_string(as_specified) + "/" + std::to_string(trials) +
                     " refused or taken as specified, nothing taken from a refused line",
                 !::testing::Test::HasFailure());
}

TEST(FirmwarePlayback, SamplesOutsideTheLimitsAreRefusedAtAcceptance) {
  TableDevice dev;
  dev.hello();
  // 20 000 steps/s and 400 000 steps/s^2 at 5 ms: 100 steps per interval, 10 of change
  dev.configure(0, -5000, 5000, 20000, 400000);
  ASSERT_EQ(dev.command("PLAY 0 5000 40").code, RIG_CODE_OK);
  int trials = 0, refused = 0;
  auto refuse = [&](std::vector<std::int16_t> v, std::uint8_t code, const char* what) {
    const Ack a = dev.command(pdata(0, v));
    ++trials;
    refused += a.code == code;
    EXPECT_EQ(a.code, code) << what;
    EXPECT_EQ(a.info, kRing) << what << ": nothing taken";
  };
  /// positions from steps per interval
  auto positions = [](std::initializer_list<int> steps, int x = 0) {
    std::vector<std::int16_t> out;
    for (int d : steps) out.push_back(static_cast<std::int16_t>(x += d));
    return out;
  };
  refuse({0, 0, 0, 5001}, RIG_CODE_SOFT_LIMIT, "x0 + s beyond max");
  refuse({0, 0, 0, -5001}, RIG_CODE_SOFT_LIMIT, "x0 + s beyond min");
  refuse({11}, RIG_CODE_RATE_LIMIT, "the first interval starts at rest: a change of 11 > 10");
  refuse(positions({10, 20, 30, 40, 51}), RIG_CODE_RATE_LIMIT, "a change of step of 11 > 10");
  refuse(positions({10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 100, 101}), RIG_CODE_RATE_LIMIT,
         "a step of 101 > 100");
  // exactly at the limits (changes of 10, steps of 100): taken
  const auto ok =
      positions({10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 100, 100, 100, 100, 100, 100});
  const Ack a = dev.command(pdata(0, ok));
  EXPECT_EQ(a.code, RIG_CODE_OK);
  EXPECT_EQ(a.info, kRing - 16);
  // the last interval ends at rest: its step is a change of step too
  const auto rest = positions({90, 80, 70, 60, 50, 40, 30, 20, 20, 20, 20, 20,
                               20, 20, 20, 20, 20, 20, 20, 20, 20, 20, 20, 20},
                              ok.back());
  const Ack a2 = dev.command(pdata(16, std::span(rest).subspan(0, 16)));
  EXPECT_EQ(a2.code, RIG_CODE_OK);
  ++trials;
  const Ack last = dev.command(pdata(32, std::span(rest).subspan(16, 8)));
  refused += last.code == RIG_CODE_RATE_LIMIT;
  EXPECT_EQ(last.code, RIG_CODE_RATE_LIMIT)
      << "the last sample leaves the axis at 20 steps per interval";
  dev.sim.run_for_us(20000);
  EXPECT_TRUE(dev.steps(0).empty())
      << "32 of 40 samples (< 3/4 of the ring, not all): waiting, no pulse";
  record_outcome("bad input", "PDATA samples beyond the soft limits, the rate or the acceleration",
                 trials,
                 std::to_string(refused) + "/" + std::to_string(trials) +
                     " refused with SOFT_LIMIT / RATE_LIMIT, no sample taken, no pulse",
                 !::testing::Test::HasFailure());
}

TEST(FirmwarePlayback, UnderrunLatchesAnAlarmAndDeceleratesWithoutAJump) {
  TableDevice dev;
  dev.hello();
  constexpr int kAccel = 400000, kDtUs = 5000;
  dev.configure(0, -100000, 100000, 40000, kAccel);
  // a ramp up to 40 steps per interval (8000 steps/s), 1 step per interval more each time
  std::vector<std::int16_t> s(400);
  int x = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    s[i] = static_cast<std::int16_t>(x += std::min<int>(static_cast<int>(i) + 1, 40));
  std::size_t from = dev.sim.frames().size();
  ASSERT_EQ(dev.command("PLAY 0 5000 400").code, RIG_CODE_OK);
  Feeder feed(dev, s, kDtUs);
  feed.feed(112);  // then the host falls silent (heartbeats go on)
  std::optional<Event> alarm;
  for (int i = 0; i < 20 && !alarm; ++i) {
    alarm = dev.wait_event(RIG_EVENT_ALARM, from, 50000);
    dev.sim.send_byte(RIG_RT_HEARTBEAT);
  }
  ASSERT_TRUE(alarm);
  EXPECT_EQ(alarm->code, RIG_CODE_ALARM_UNDERRUN);
  const auto aborted = dev.wait_event(RIG_EVENT_ABORTED, from, 200000);
  ASSERT_TRUE(aborted);
  EXPECT_EQ(aborted->code, RIG_CODE_ALARM_UNDERRUN);
  const auto pulses = dev.steps(0);
  EXPECT_EQ(aborted->steps, pulses.size());
  for (const auto& p : pulses) ASSERT_EQ(p.second, 1) << "no reversal";
  // every sample that came was executed, then a stop from 8000 steps/s at 400 000 steps/s^2:
  // v^2 / 2a = 80 steps beyond the last sample (+- the rounding of the last step)
  const int last = s[111];
  const int beyond = aborted->position - last;
  EXPECT_GE(beyond, 78);
  EXPECT_LE(beyond, 82);
  // never a jump: no pulse interval much shorter than the last interval's 125 us (the pulses'
  // own jitter is up to ~20 us, docs/firmware.md), and after the last sample the rate only falls:
  // the mean interval of each run of 8 pulses is at least the previous run's
  const std::size_t k_last =
      static_cast<std::size_t>(last);  // index of the first pulse past the last sample
  double min_gap = 1e9;
  for (std::size_t i = 1; i < pulses.size(); ++i)
    min_gap = std::min(min_gap, us(pulses[i].first - pulses[i - 1].first));
  EXPECT_GE(min_gap, 125.0 - 40.0);
  double previous_mean = 0;
  for (std::size_t i = k_last; i + 8 < pulses.size(); i += 8) {
    const double mean = us(pulses[i + 8].first - pulses[i].first) / 8;
    EXPECT_GE(mean, previous_mean - 3.0) << "pulses " << i << "-" << i + 8;
    previous_mean = mean;
  }
  EXPECT_EQ(dev.command("PLAY 0 5000 400").code, RIG_CODE_LOCKED);
  EXPECT_EQ(dev.command(pdata(112, std::span(s).subspan(112, 16))).code, RIG_CODE_LOCKED);
  EXPECT_EQ(dev.command("UNLOCK").code, RIG_CODE_OK);
  record_outcome("fault", "playback ring runs dry (host stops sending PDATA)", 1,
                 "ALARM_UNDERRUN, decelerated " + std::to_string(beyond) +
                     " steps past the last sample (v^2/2a = 80), no reversal",
                 !::testing::Test::HasFailure());
}

TEST(FirmwarePlayback, EstopHoldAndDeadmanActDuringPlayback) {
  const auto s = two_tone_record(400, 0.005, 600);
  // e-stop: no pulse after it, drivers off, PDATA locked
  {
    TableDevice dev;
    dev.hello();
    dev.configure(0, -5000, 5000, 40000, 5000000);
    ASSERT_EQ(dev.command("ENABLE 1").code, RIG_CODE_OK);
    const std::size_t from = dev.sim.frames().size();
    ASSERT_EQ(dev.command("PLAY 0 5000 400").code, RIG_CODE_OK);
    Feeder feed(dev, s, 5000);
    feed.feed(160);
    dev.sim.run_for_us(100000);
    const std::size_t before = dev.steps(0).size();
    dev.sim.send_byte(RIG_RT_ESTOP);
    const auto aborted = dev.wait_event(RIG_EVENT_ABORTED, from, 20000);
    ASSERT_TRUE(aborted);
    const std::uint64_t at = dev.sim.cycle();
    dev.sim.run_for_us(100000);
    const auto pulses = dev.steps(0);
    EXPECT_GT(before, 200u) << "it was moving";
    EXPECT_EQ(aborted->steps, pulses.size());
    std::size_t after = 0;
    for (const auto& p : pulses) after += p.first > at;
    EXPECT_EQ(after, 0u);
    int net = 0;
    for (const auto& p : pulses) net += p.second;
    EXPECT_EQ(aborted->position, net);
    bool enable_high = false;
    for (const PinEdge& e : dev.sim.edges())
      if (e.pin == uno_pin(RIG_PIN_ENABLE)) enable_high = e.high;
    EXPECT_TRUE(enable_high) << "drivers disabled";
    EXPECT_EQ(dev.command(pdata(160, std::span(s).subspan(160, 16))).code, RIG_CODE_LOCKED);
    record_outcome("fault", "e-stop during playback", 1,
                   "no pulse after it, drivers off, ABORTED count = pulses, PDATA LOCKED",
                   !::testing::Test::HasFailure());
  }
  // hold: decelerates to rest, HELD then ABORTED (a playback cannot resume its clock)
  {
    TableDevice dev;
    dev.hello();
    dev.configure(0, -5000, 5000, 40000, 5000000);
    const std::size_t from = dev.sim.frames().size();
    ASSERT_EQ(dev.command("PLAY 0 5000 400").code, RIG_CODE_OK);
    Feeder feed(dev, s, 5000);
    feed.feed(160);
    dev.sim.run_for_us(150000);
    dev.sim.send_byte(RIG_RT_HOLD);
    const auto held = dev.wait_event(RIG_EVENT_HELD, from, 100000);
    ASSERT_TRUE(held);
    const auto aborted = dev.wait_event(RIG_EVENT_ABORTED, from, 10000);
    ASSERT_TRUE(aborted);
    EXPECT_EQ(aborted->steps, dev.steps(0).size());
    const std::size_t at_rest = dev.steps(0).size();
    dev.sim.run_for_us(50000);
    EXPECT_EQ(dev.steps(0).size(), at_rest);
  }
  // dead-man: the host falls silent, the playback decelerates and ALARM_DEADMAN latches
  {
    TableDevice dev;
    dev.hello();
    dev.configure(0, -5000, 5000, 40000, 5000000);
    ASSERT_EQ(dev.command("DEADMAN 100").code, RIG_CODE_OK);
    const std::size_t from = dev.sim.frames().size();
    ASSERT_EQ(dev.command("PLAY 0 5000 400").code, RIG_CODE_OK);
    Feeder feed(dev, s, 5000);
    feed.feed(kRing);  // the last line from the host: the ring holds 0.32 s
    const auto alarm = dev.wait_event(RIG_EVENT_ALARM, from, 300000);
    ASSERT_TRUE(alarm);
    EXPECT_EQ(alarm->code, RIG_CODE_ALARM_DEADMAN) << "before the ring runs dry";
    const auto aborted = dev.wait_event(RIG_EVENT_ABORTED, from, 300000);
    ASSERT_TRUE(aborted);
    EXPECT_EQ(aborted->code, RIG_CODE_ALARM_DEADMAN);
    EXPECT_EQ(aborted->steps, dev.steps(0).size());
    record_outcome("fault", "host silent during playback (dead-man 100 ms)", 1,
                   "ALARM_DEADMAN, decelerated, ABORTED count = pulses",
                   !::testing::Test::HasFailure());
  }
}

TEST(FirmwarePlayback, StackStaysClearOfTheStaticDataDuringPlaybackAndSine) {
  TableDevice dev;
  const auto bss_end = dev.sim.device().symbol("__bss_end");
  ASSERT_TRUE(bss_end);
  constexpr std::uint16_t kRamEnd = 0x08FF;
  // paint the free RAM between the static data and the stack below the current frame
  std::uint8_t* ram = dev.sim.device().data_space().data();
  const std::uint16_t sp = dev.sim.device().stack_pointer();
  ASSERT_GT(sp, *bss_end + 16);
  for (std::uint32_t a = *bss_end; a < sp - 8u; ++a) ram[a] = 0xC3;
  dev.hello();
  dev.configure(0, -5000, 5000, 40000, 5000000);
  // the deepest planner path first: a SINE at the thesis's fastest frequency (one axis at a time:
  // two axes at once are outside the firmware's verified budget, docs/firmware.md)
  std::size_t from = dev.sim.frames().size();
  ASSERT_EQ(dev.command("SINE 0 8920 480 2 100").code, RIG_CODE_OK);
  ASSERT_TRUE(dev.wait_event(RIG_EVENT_MOTION_DONE, from, 400000));
  // then a playback with every other kind of traffic beside it
  from = dev.sim.frames().size();
  ASSERT_EQ(dev.command("PLAY 0 5000 240").code, RIG_CODE_OK);
  Feeder feed(dev, two_tone_record(240, 0.005, 600), 5000);
  for (std::size_t i = 0; i < 12; ++i) {
    feed.feed(std::min<std::size_t>(240, 16 * (i + 3)));
    dev.sim.send_byte(RIG_RT_STATUS);
    dev.sim.send_byte(RIG_RT_HEARTBEAT);
    (void)dev.command("CLOCK");
    (void)dev.command("STATUS");
  }
  feed.feed();
  ASSERT_TRUE(dev.wait_event(RIG_EVENT_MOTION_DONE, from, 2e6));
  for (const Event& e : dev.events(from))
    EXPECT_NE(e.event, RIG_EVENT_ALARM) << "alarm " << int(e.code);
  ASSERT_EQ(dev.command("PLAY 0 5000 240").code, RIG_CODE_OK);
  Feeder again(dev, two_tone_record(240, 0.005, 600), 5000);
  again.feed(80);
  dev.sim.send_byte(RIG_RT_ESTOP);  // the e-stop path runs in the receive interrupt
  dev.sim.run_for_us(5000);
  std::uint32_t untouched = 0;
  for (std::uint32_t a = *bss_end; a < sp && ram[a] == 0xC3; ++a) ++untouched;
  const std::uint32_t static_bytes = *bss_end - 0x100u;
  const std::uint32_t peak_stack = kRamEnd + 1u - (*bss_end + untouched);
  std::printf(
      "RAM: %u B static (ring %zu samples = %zu B), peak stack %u B, %u B never touched of 2048\n",
      static_bytes, kRing, 2 * kRing, peak_stack, untouched);
  EXPECT_GE(untouched, 64u) << "a margin below the deepest stack seen";
}

}  // namespace
}  // namespace rig_test
