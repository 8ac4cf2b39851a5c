// Safety of the table controller firmware in simavr: e-stop with a full line buffer, dead-man,
// soft limits at acceptance, hard limits during motion, homing.
#include <gtest/gtest.h>

#include <optional>

#include "firmware/table_device.h"

namespace rig_test {
namespace {

std::size_t pulses_after(const std::vector<std::pair<std::uint64_t, int>>& steps,
                         std::uint64_t cycle) {
  std::size_t n = 0;
  for (const auto& s : steps) n += s.first > cycle;
  return n;
}

bool enable_pin_high(const EmulatedUno& sim) {
  bool high = false;
  for (const PinEdge& e : sim.edges())
    if (e.pin == uno_pin(RIG_PIN_ENABLE)) high = e.high;
  return high;
}

TEST(FirmwareTableSafety, EstopActsWhileTheLineBufferIsFull) {
  TableDevice dev;
  dev.hello();
  dev.configure(0, -100000, 100000, 10000, 100000);
  ASSERT_EQ(dev.command("ENABLE 1").code, RIG_CODE_OK);
  EXPECT_FALSE(enable_pin_high(dev.sim)) << "drivers on: ENABLE low";
  std::size_t from = dev.sim.frames().size();
  ASSERT_EQ(dev.command("MOVE 0 20000 8000 40000").code, RIG_CODE_OK);
  dev.sim.run_for_us(100000);
  // 200 bytes of a line that never ends: the line buffer (96) and the receive ring fill up
  dev.sim.send(std::string(200, 'A'));
  dev.sim.send_byte(RIG_RT_ESTOP);
  const auto alarm = dev.wait_event(RIG_EVENT_ALARM, from, 50000);
  ASSERT_TRUE(alarm);
  EXPECT_EQ(alarm->code, RIG_CODE_ALARM_ESTOP);
  // the moving axis's ABORTED (the idle axis 1 reports one too, stopped by the same e-stop; the
  // two come in either order, as the e-stop's interrupt falls in the loop's reporting pass)
  std::optional<Event> aborted;
  dev.sim.run_until(
      [&] {
        for (const auto& e : dev.events(from))
          if (e.event == RIG_EVENT_ABORTED && e.axis == 0) aborted = e;
        return aborted.has_value();
      },
      5000);
  ASSERT_TRUE(aborted);
  const std::uint64_t alarm_cycle = dev.sim.frames().back().cycle;
  dev.sim.run_for_us(100000);
  const auto steps = dev.steps(0);
  EXPECT_EQ(pulses_after(steps, alarm_cycle), 0u) << "no pulse after the e-stop";
  EXPECT_LT(steps.size(), 20000u);
  EXPECT_GT(steps.size(), 150u)
      << "the axis was moving until the e-stop (200 steps after 100 ms at 40000 steps/s^2)";
  EXPECT_EQ(aborted->steps, steps.size());
  EXPECT_EQ(aborted->position, static_cast<std::int32_t>(steps.size()));
  EXPECT_TRUE(enable_pin_high(dev.sim)) << "drivers disabled";
  // the unfinished line ends: OVERFLOW; motion is locked until UNLOCK
  from = dev.sim.frames().size();
  dev.sim.send("\n");
  const auto ov = dev.wait_ack(from);
  ASSERT_TRUE(ov);
  EXPECT_EQ(ov->code, RIG_CODE_OVERFLOW);
  EXPECT_EQ(dev.command("MOVE 0 0 8000 40000").code, RIG_CODE_LOCKED);
  EXPECT_EQ(dev.command("UNLOCK").code, RIG_CODE_OK);
  EXPECT_EQ(dev.command("MOVE 0 0 8000 40000").code, RIG_CODE_OK);
}

TEST(FirmwareTableSafety, DeadmanDeceleratesAndLatchesWhenTheHostFallsSilent) {
  TableDevice dev;
  dev.hello();
  dev.configure(0, -100000, 100000, 10000, 100000);
  ASSERT_EQ(dev.command("DEADMAN 100").code, RIG_CODE_OK);
  std::size_t from = dev.sim.frames().size();
  ASSERT_EQ(dev.command("MOVE 0 30000 8000 100000").code, RIG_CODE_OK);
  // heartbeats keep it alive
  for (int i = 0; i < 6; ++i) {
    dev.sim.run_for_us(50000);
    dev.sim.send_byte(RIG_RT_HEARTBEAT);
  }
  dev.sim.run_for_us(1000);
  for (const Event& e : dev.events(from)) ASSERT_NE(e.event, RIG_EVENT_ALARM);
  const double last_byte_us = dev.sim.now_us();
  const auto alarm = dev.wait_event(RIG_EVENT_ALARM, from, 500000);
  ASSERT_TRUE(alarm);
  EXPECT_EQ(alarm->code, RIG_CODE_ALARM_DEADMAN);
  const double alarm_us = dev.sim.now_us();
  EXPECT_GT(alarm_us - last_byte_us, 95000.0);
  EXPECT_LT(alarm_us - last_byte_us, 110000.0);
  const auto aborted = dev.wait_event(RIG_EVENT_ABORTED, from, 500000);
  ASSERT_TRUE(aborted);
  const auto steps = dev.steps(0);
  EXPECT_EQ(aborted->steps, steps.size());
  EXPECT_LT(steps.size(), 30000u);
  // decelerated, not stopped dead: at 100000 steps/s^2 from 8000 steps/s, 80 ms and 320 steps
  const std::uint64_t alarm_cycle = static_cast<std::uint64_t>(alarm_us * kCyclesPerUs);
  const std::size_t after =
      pulses_after(steps, alarm_cycle - 16000);  // from ~1 ms before the frame
  EXPECT_GT(after, 200u);
  EXPECT_LT(after, 450u);
  EXPECT_EQ(dev.command("MOVE 0 0 8000 40000").code, RIG_CODE_LOCKED);
}

TEST(FirmwareTableSafety, SoftLimitsAndRatesAreCheckedAtAcceptance) {
  TableDevice dev;
  dev.hello();
  EXPECT_EQ(dev.command("MOVE 0 100 1000 1000").code, RIG_CODE_NOT_CONFIGURED);
  dev.configure(0, -1000, 1000, 5000, 50000);
  EXPECT_EQ(dev.command("MOVE 0 1500 1000 1000").code, RIG_CODE_SOFT_LIMIT);
  EXPECT_EQ(dev.command("MOVE 0 -1001 1000 1000").code, RIG_CODE_SOFT_LIMIT);
  EXPECT_EQ(dev.command("MOVE 0 500 6000 1000").code, RIG_CODE_RATE_LIMIT);
  EXPECT_EQ(dev.command("MOVE 0 500 1000 60000").code, RIG_CODE_RATE_LIMIT);
  EXPECT_EQ(dev.command("SINE 0 1000 1200 1 100").code, RIG_CODE_SOFT_LIMIT);
  EXPECT_EQ(dev.command("SINE 0 8920 480 3 100").code,
            RIG_CODE_RATE_LIMIT);  // 2 pi f A = 26900 steps/s
  EXPECT_EQ(dev.command("MOVE 2 0 1000 1000").code, RIG_CODE_RANGE);
  dev.sim.run_for_us(20000);
  EXPECT_TRUE(dev.steps(0).empty()) << "a refused command never moves";
  const std::size_t from = dev.sim.frames().size();
  EXPECT_EQ(dev.command("MOVE 0 1000 5000 50000").code, RIG_CODE_OK);  // exactly at the limit
  EXPECT_EQ(dev.command("MOVE 0 0 5000 50000").code, RIG_CODE_BUSY);
  const auto done = dev.wait_event(RIG_EVENT_MOTION_DONE, from, 1e6);
  ASSERT_TRUE(done);
  EXPECT_EQ(done->position, 1000);
  EXPECT_EQ(done->cmd_seq, dev.sim.frames()[dev.wait_ack(from)->index].payload[0]);
}

TEST(FirmwareTableSafety, HardLimitStopsTheAxisAtOnce) {
  TableDevice dev;
  dev.hello();
  dev.configure(0, -100000, 100000, 10000, 100000, 4);
  const std::size_t from = dev.sim.frames().size();
  ASSERT_EQ(dev.command("MOVE 0 20000 5000 50000").code, RIG_CODE_OK);
  dev.sim.run_for_us(150000);
  const std::uint64_t closed_at = dev.sim.cycle();
  dev.sim.set_pin(uno_pin(RIG_PIN_LIMIT_MAX0), false);
  const auto alarm = dev.wait_event(RIG_EVENT_ALARM, from, 20000);
  ASSERT_TRUE(alarm);
  EXPECT_EQ(alarm->code, RIG_CODE_ALARM_HARD_LIMIT);
  dev.sim.run_for_us(20000);
  EXPECT_EQ(pulses_after(dev.steps(0), closed_at + static_cast<std::uint64_t>(20 * kCyclesPerUs)),
            0u)
      << "no pulse 20 us after the switch closed";
  EXPECT_EQ(dev.command("UNLOCK").code, RIG_CODE_LOCKED) << "the switch is still closed";
  dev.sim.set_pin(uno_pin(RIG_PIN_LIMIT_MAX0), true);
  dev.sim.run_for_us(1000);
  EXPECT_EQ(dev.command("UNLOCK").code, RIG_CODE_OK);
}

TEST(FirmwareTableSafety, HomingFindsTheSwitchBacksOffAndSetsTheMinimum) {
  TableDevice dev;
  dev.hello();
  dev.configure(0, -500, 5000, 10000, 100000, 2);
  EXPECT_EQ(dev.command("MOVE 0 100 1000 1000").code, RIG_CODE_NOT_HOMED);
  const std::size_t from = dev.sim.frames().size();
  ASSERT_EQ(dev.command("HOME 0 4000").code, RIG_CODE_OK);
  const PortPin min_switch = uno_pin(RIG_PIN_LIMIT_MIN0);
  // the switch closes 300 steps towards min and opens again 20 steps back
  ASSERT_TRUE(dev.sim.run_until([&] { return dev.steps(0).size() >= 300; }, 1e6));
  for (const auto& s : dev.steps(0)) ASSERT_EQ(s.second, -1);
  dev.sim.set_pin(min_switch, false);
  ASSERT_TRUE(dev.sim.run_until(
      [&] {
        auto s = dev.steps(0);
        return !s.empty() && s.back().second == 1 && pulses_after(s, 0) >= 320;
      },
      1e6));
  dev.sim.set_pin(min_switch, true);
  const auto homed = dev.wait_event(RIG_EVENT_HOMED, from, 100000);
  ASSERT_TRUE(homed);
  EXPECT_EQ(homed->position, -500);
  const auto done = dev.wait_event(RIG_EVENT_MOTION_DONE, from, 10000);
  ASSERT_TRUE(done);
  EXPECT_EQ(done->steps, dev.steps(0).size());
  EXPECT_EQ(dev.command("MOVE 0 -400 1000 10000").code, RIG_CODE_OK);
}

TEST(FirmwareTableSafety, HoldDeceleratesAndResumeFinishesTheMove) {
  TableDevice dev;
  dev.hello();
  dev.configure(0, -100000, 100000, 10000, 100000);
  const std::size_t from = dev.sim.frames().size();
  ASSERT_EQ(dev.command("MOVE 0 3000 4000 40000").code, RIG_CODE_OK);
  dev.sim.run_for_us(150000);
  dev.sim.send_byte(RIG_RT_HOLD);
  const auto held = dev.wait_event(RIG_EVENT_HELD, from, 300000);
  ASSERT_TRUE(held);
  const std::size_t at_hold = dev.steps(0).size();
  EXPECT_LT(at_hold, 3000u);
  EXPECT_EQ(held->steps, at_hold);
  dev.sim.run_for_us(50000);
  EXPECT_EQ(dev.steps(0).size(), at_hold) << "at rest while held";
  std::size_t mark = dev.sim.frames().size();
  dev.sim.send_byte(RIG_RT_STATUS);
  const auto st = dev.sim.wait_frame(RIG_FRAME_STATUS, mark, 5000);
  ASSERT_TRUE(st);
  EXPECT_EQ(dev.sim.frames()[*st].payload[4], RIG_STATE_HOLD);
  dev.sim.send_byte(RIG_RT_RESUME);
  ASSERT_TRUE(dev.wait_event(RIG_EVENT_RESUMED, from, 10000));
  const auto done = dev.wait_event(RIG_EVENT_MOTION_DONE, from, 2e6);
  ASSERT_TRUE(done);
  EXPECT_EQ(done->position, 3000);
  EXPECT_EQ(done->steps, 3000u) << "the step count runs on across the hold";
  EXPECT_EQ(dev.steps(0).size(), 3000u);
}

}  // namespace
}  // namespace rig_test
