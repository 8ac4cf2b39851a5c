// Motion of the table controller firmware in simavr: pulses recorded on the STEP/DIR pins with
// the emulated cycle counter, against independent references (the commanded profile).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "firmware/table_device.h"

namespace rig_test {
namespace {

double us(std::uint64_t cycle) { return static_cast<double>(cycle) / kCyclesPerUs; }

TEST(FirmwareTableMotion, MoveIssuesExactlyTheStepsWithATrapezoidProfile) {
  TableDevice dev;
  dev.hello();
  dev.configure(0, -100000, 100000, 10000, 100000);
  dev.sim.clear_edges();
  std::size_t from = dev.sim.frames().size();
  constexpr int kTarget = 2000, kRate = 8000, kAccel = 80000;
  ASSERT_EQ(dev.command("MOVE 0 2000 8000 80000").code, RIG_CODE_OK);
  const auto done = dev.wait_event(RIG_EVENT_MOTION_DONE, from, 2e6);
  ASSERT_TRUE(done);
  EXPECT_EQ(done->steps, static_cast<std::uint32_t>(kTarget));
  EXPECT_EQ(done->position, kTarget);
  const auto start = dev.wait_event(RIG_EVENT_MOTION_START, from, 1);
  ASSERT_TRUE(start);
  const auto steps = dev.steps(0);
  ASSERT_EQ(steps.size(), static_cast<std::size_t>(kTarget));
  for (const auto& s : steps) ASSERT_EQ(s.second, 1);
  // the EVENT stamps are the first and last pulses (device clock = cycles / 16 since Timer1's
  // start)
  EXPECT_NEAR(static_cast<double>(done->t_us - start->t_us),
              us(steps.back().first - steps.front().first), 10.0);
  // profile: rate from pulse intervals (over 8 steps), against the commanded trapezoid
  const double t0 = us(steps.front().first);
  double peak = 0;
  std::vector<std::pair<double, double>> accel_phase;  // (t, rate)
  constexpr std::size_t kW = 32;                       // rate over 32 pulses (4 ms at cruise)
  for (std::size_t i = kW; i < steps.size(); i += kW) {
    const double dt = (us(steps[i].first) - us(steps[i - kW].first)) * 1e-6;
    const double rate = static_cast<double>(kW) / dt;
    const double t = (us(steps[i].first) + us(steps[i - kW].first)) / 2 * 1e-6 - t0 * 1e-6;
    peak = std::max(peak, rate);
    if (rate > 0.1 * kRate && rate < 0.9 * kRate && i < steps.size() / 2)
      accel_phase.emplace_back(t, rate);
  }
  EXPECT_LE(peak, kRate * 1.01);
  EXPECT_GE(peak, kRate * 0.98);
  // least-squares slope of rate(t) in the acceleration phase
  ASSERT_GE(accel_phase.size(), 5u);
  double st = 0, sr = 0, stt = 0, str = 0;
  for (auto [t, r] : accel_phase) {
    st += t;
    sr += r;
    stt += t * t;
    str += t * r;
  }
  const double n = static_cast<double>(accel_phase.size());
  const double slope = (n * str - st * sr) / (n * stt - st * st);
  EXPECT_NEAR(slope, kAccel, 0.03 * kAccel);
  // duration of the trapezoid: (distance / rate) + (rate / accel) = 0.25 s + 0.1 s
  EXPECT_NEAR(us(steps.back().first - steps.front().first) * 1e-6, 0.35, 0.01);
  // and back: DIR reverses, the same count
  dev.sim.clear_edges();
  from = dev.sim.frames().size();
  ASSERT_EQ(dev.command("MOVE 0 0 8000 80000").code, RIG_CODE_OK);
  const auto back = dev.wait_event(RIG_EVENT_MOTION_DONE, from, 2e6);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->position, 0);
  const auto back_steps = dev.steps(0);
  ASSERT_EQ(back_steps.size(), static_cast<std::size_t>(kTarget));
  for (const auto& s : back_steps) ASSERT_EQ(s.second, -1);
}

/// Ideal crossings of x(t) = A w(t) sin(2 pi f t) through the levels k + 1/2 (the integer step
/// position is x rounded), found on a 0.25 us grid. `grazing` marks a crossing whose level the
/// curve passes by less than `graze` steps before it turns back (an up-and-down pair).
struct Crossing {
  double t;
  int dir;
  bool grazing;
};

std::vector<Crossing> ideal_crossings(double f, double amplitude, double cycles, double ramp_s,
                                      double graze) {
  const double duration = cycles / f;
  auto x = [&](double t) {
    double w = 1;
    if (t < ramp_s) w = 0.5 * (1 - std::cos(std::numbers::pi * t / ramp_s));
    if (t > duration - ramp_s)
      w = std::min(w, 0.5 * (1 - std::cos(std::numbers::pi * (duration - t) / ramp_s)));
    return amplitude * w * std::sin(2 * std::numbers::pi * f * t);
  };
  std::vector<Crossing> out;
  std::vector<double> level;  // level of each crossing
  const double dt = 0.25e-6;
  double prev = x(0);
  for (double t = dt; t <= duration; t += dt) {
    const double cur = x(t);
    const double lo = std::floor(std::min(prev, cur) - 0.5) + 0.5;
    for (double l = lo; l <= std::max(prev, cur); l += 1.0) {
      if ((prev < l && cur >= l) || (prev >= l && cur < l)) {
        const double tc = t - dt + dt * (l - prev) / (cur - prev);
        out.push_back(Crossing{tc, cur > prev ? 1 : -1, false});
        level.push_back(l);
      }
    }
    prev = cur;
  }
  // grazing pairs: consecutive crossings of the same level in opposite directions whose
  // excursion beyond the level stays below `graze`
  for (std::size_t i = 0; i + 1 < out.size(); ++i) {
    if (level[i] != level[i + 1] || out[i].dir == out[i + 1].dir) continue;
    double excursion = 0;
    for (double t = out[i].t; t < out[i + 1].t; t += 1e-6)
      excursion = std::max(excursion, std::abs(x(t) - level[i]));
    if (excursion < graze) out[i].grazing = out[i + 1].grazing = true;
  }
  return out;
}

struct TimingResult {
  double max_error_us = 0;
  double max_error_at_s = 0;  ///< ideal time of the worst pulse
  double rms_error_us = 0;
  double first_pulse_error_us = 0;  ///< against the median offset of all pulses
  std::size_t matched = 0, grazing_skipped = 0, grazing_matched = 0;
};

void check_sine(double f_hz, TimingResult& result) {
  TableDevice dev;
  dev.hello();
  dev.configure(0, -2000, 2000, 40000, 5000000);
  constexpr int kAmplitude = 480;             // 12 mm stroke at 80 steps/mm
  constexpr double kCycles = 3, kRamp = 0.1;  // the thesis uses 0.3-0.5 s ramps
  const int f_mhz = static_cast<int>(std::lround(f_hz * 1000));
  dev.sim.clear_edges();
  const std::size_t from = dev.sim.frames().size();
  ASSERT_EQ(dev.command("SINE 0 " + std::to_string(f_mhz) + " 480 3 100").code, RIG_CODE_OK);
  const double duration = kCycles / (f_mhz / 1000.0);
  const auto done = dev.wait_event(RIG_EVENT_MOTION_DONE, from, (duration + 0.1) * 1e6);
  for (const Event& e : dev.events(from))
    if (e.event != RIG_EVENT_MOTION_START && e.event != RIG_EVENT_MOTION_DONE)
      ADD_FAILURE() << "event " << int(e.event) << " code " << int(e.code) << " at step "
                    << e.steps;
  ASSERT_TRUE(done) << dev.steps(0).size() << " pulses";
  EXPECT_EQ(done->position, 0);
  const auto pulses = dev.steps(0);
  EXPECT_EQ(done->steps, pulses.size());
  const auto ideal = ideal_crossings(f_mhz / 1000.0, kAmplitude, kCycles, kRamp, 1.0 / 16);
  ASSERT_FALSE(ideal.empty());
  ASSERT_FALSE(ideal.front().grazing);
  // time origin as the host gets it: the first pulse (MOTION_START) is the first crossing
  const double origin = us(pulses.front().first) * 1e-6 - ideal.front().t;
  std::size_t j = 0;
  double sum2 = 0;
  for (std::size_t i = 0; i < ideal.size(); ++i) {
    auto err = [&](std::size_t k, std::size_t p) {
      return (us(pulses[p].first) * 1e-6 - origin - ideal[k].t) * 1e6;
    };
    if (ideal[i].grazing) {
      // optional pair: both pulses or neither
      if (j + 1 < pulses.size() && pulses[j].second == ideal[i].dir &&
          pulses[j + 1].second == ideal[i + 1].dir && std::abs(err(i, j)) < 300 &&
          std::abs(err(i + 1, j + 1)) < 300) {
        j += 2;
        ++result.grazing_matched;
      } else {
        ++result.grazing_skipped;
      }
      ++i;
      continue;
    }
    ASSERT_LT(j, pulses.size()) << "missing pulses from ideal crossing " << i << " at "
                                << ideal[i].t << " s";
    ASSERT_EQ(pulses[j].second, ideal[i].dir)
        << "direction of crossing " << i << " at " << ideal[i].t << " s";
    const double e = err(i, j);
    if (std::abs(e) > result.max_error_us) {
      result.max_error_us = std::abs(e);
      result.max_error_at_s = ideal[i].t;
    }
    sum2 += e * e;
    ++result.matched;
    ++j;
  }
  EXPECT_EQ(j, pulses.size()) << "extra pulses";
  // diagnostics: the first pulse against the median of all (its own error shifts every other)
  {
    std::vector<double> offsets;
    std::size_t jj = 0;
    for (std::size_t i = 0; i < ideal.size() && jj < pulses.size(); ++i) {
      if (ideal[i].grazing) continue;
      offsets.push_back(us(pulses[jj].first) * 1e-6 - origin - ideal[i].t);
      ++jj;
    }
    std::nth_element(offsets.begin(),
                     offsets.begin() + static_cast<std::ptrdiff_t>(offsets.size() / 2),
                     offsets.end());
    if (!offsets.empty()) result.first_pulse_error_us = -offsets[offsets.size() / 2] * 1e6;
  }
  result.rms_error_us =
      std::sqrt(sum2 / static_cast<double>(std::max<std::size_t>(result.matched, 1)));
  EXPECT_EQ(dev.sim.stray_bytes(), 0u);
  // no alarm (the step generator kept up: no ALARM_STEP_OVERRUN)
  for (const Event& e : dev.events(from))
    EXPECT_NE(e.event, RIG_EVENT_ALARM) << "alarm code " << int(e.code);
}

class FirmwareSineTiming : public ::testing::TestWithParam<double> {};

TEST_P(FirmwareSineTiming, EveryPulseWithin50usOfTheCommandedCrossing) {
  TimingResult r;
  check_sine(GetParam(), r);
  std::printf(
      "SINE %.2f Hz, 480 steps: %zu pulses matched, max |error| %.1f us (at %.3f s), rms %.1f us, "
      "grazing pairs emitted %zu / skipped %zu, first pulse %.1f us off the median\n",
      GetParam(), r.matched, r.max_error_us, r.max_error_at_s, r.rms_error_us, r.grazing_matched,
      r.grazing_skipped, r.first_pulse_error_us);
  EXPECT_GT(r.matched, 4000u);  // 3 cycles of 4 x 480 steps, less the ramps
  EXPECT_LE(r.max_error_us, 50.0);
}

INSTANTIATE_TEST_SUITE_P(ThesisFrequencies, FirmwareSineTiming,
                         ::testing::Values(4.87, 6.25, 6.94, 7.81, 8.92));

}  // namespace

/// The device's clock now, from a CLOCK reply.
std::uint32_t device_now_us(TableDevice& dev) {
  const std::size_t from = dev.sim.frames().size();
  dev.command("CLOCK");
  const auto c = dev.sim.wait_frame(RIG_FRAME_CLOCK, from, 5000);
  EXPECT_TRUE(c);
  return c ? protocols::decode_clock(dev.sim.frames()[*c]).value().t_us : 0u;
}

TEST(FirmwareTableMotion, AScheduledMoveStartsAtTheDeviceTimeItNames) {
  // GIVEN a MOVE whose last argument is a device time 300 ms ahead (table_controller 1.2.0)
  TableDevice dev;
  dev.hello();
  dev.configure(0, -100000, 100000, 10000, 100000);
  const std::uint32_t start = device_now_us(dev) + 300000u;
  dev.sim.clear_edges();
  const std::size_t from = dev.sim.frames().size();
  ASSERT_EQ(
      dev.command("MOVE 0 2000 8000 80000 " + std::to_string(static_cast<std::int32_t>(start)))
          .code,
      RIG_CODE_OK);
  // THEN nothing moves before it, and a second motion on the axis meanwhile is BUSY
  dev.sim.run_for_us(250000);
  EXPECT_TRUE(dev.steps(0).empty());
  EXPECT_EQ(dev.command("MOVE 0 10 8000 80000").code, RIG_CODE_BUSY);
  // AND the first pulse comes at the named time, within the first step's time from rest
  // (sqrt(2 / a) = 5 ms at 80 000 steps/s^2) and the planner's first segment (measured 7.7 ms in
  // all); the move then as unscheduled
  const auto done = dev.wait_event(RIG_EVENT_MOTION_DONE, from, 2e6);
  ASSERT_TRUE(done);
  EXPECT_EQ(done->steps, 2000u);
  const auto started = dev.wait_event(RIG_EVENT_MOTION_START, from, 1);
  ASSERT_TRUE(started);
  EXPECT_GE(static_cast<std::int32_t>(started->t_us - start), 0);
  EXPECT_LT(static_cast<std::int32_t>(started->t_us - start), 10000);
}

TEST(FirmwareTableMotion, AScheduledMoveIsCancelledByStopAndRefusedTooFarAhead) {
  TableDevice dev;
  dev.hello();
  dev.configure(0, -100000, 100000, 10000, 100000);
  // more than 10 s ahead: RANGE
  const std::uint32_t far = device_now_us(dev) + 11000000u;
  EXPECT_EQ(
      dev.command("MOVE 0 100 8000 80000 " + std::to_string(static_cast<std::int32_t>(far))).code,
      RIG_CODE_RANGE);
  // a time already past starts at once
  const std::uint32_t past = device_now_us(dev) - 1000u;
  std::size_t from = dev.sim.frames().size();
  ASSERT_EQ(
      dev.command("MOVE 0 100 8000 80000 " + std::to_string(static_cast<std::int32_t>(past))).code,
      RIG_CODE_OK);
  ASSERT_TRUE(dev.wait_event(RIG_EVENT_MOTION_DONE, from, 1e6));
  // STOP before the start: EVENT ABORTED, no step
  dev.sim.clear_edges();
  const std::uint32_t soon = device_now_us(dev) + 200000u;
  from = dev.sim.frames().size();
  ASSERT_EQ(
      dev.command("MOVE 0 0 8000 80000 " + std::to_string(static_cast<std::int32_t>(soon))).code,
      RIG_CODE_OK);
  EXPECT_EQ(dev.command("STOP 0").code, RIG_CODE_OK);
  EXPECT_TRUE(dev.wait_event(RIG_EVENT_ABORTED, from, 1e5));
  dev.sim.run_for_us(300000);
  EXPECT_TRUE(dev.steps(0).empty());
  // and the axis takes a new command
  EXPECT_EQ(dev.command("MOVE 0 0 8000 80000").code, RIG_CODE_OK);
}

}  // namespace rig_test
