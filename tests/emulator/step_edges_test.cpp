// STEP pulses of a fixture firmware, stamped from the emulated cycle counter.
#include <gtest/gtest.h>

#include "rig/emulator/firmware_sim.h"

namespace rig::emulator {
namespace {

scenario::Scenario linear_scenario() {
  scenario::Scenario s;
  s.tables.linear.present = true;
  s.mount.on = scenario::MountOn::kLinear;
  return s;
}

TEST(EmulatorStepEdges, HardwareTimerPulsesAreStampedExactlyOnePeriodApart) {
  // GIVEN the fixture whose STEP1 is toggled by Timer2's compare output (no software between
  // the timer and the pin) and whose STEP0 is pulsed from Timer1's interrupt
  FirmwareSimOptions o;
  o.table_elf = EMULATOR_FIXTURE_DIR "/step_pulses.elf";
  o.pace = false;
  o.record_steps = true;
  FirmwareSim sim(linear_scenario(), o);
  // WHEN 50 ms of physical time pass (400 periods of Timer1, 200 of STEP1)
  ASSERT_TRUE(sim.run_until(0.05));
  std::vector<StepEdge> axis0, axis1;
  for (const auto& e : sim.step_edges()) (e.axis == 0 ? axis0 : axis1).push_back(e);
  // THEN STEP1's rising edges are 2 x 250 x 8 = 4000 cycles apart to within one cycle (simavr
  // lands a timer's pin change on an instruction boundary), exactly 4000 on average: the
  // stamps come from the cycle counter, not from the quantum (1000 cycles) they fall in
  ASSERT_GE(axis1.size(), 195u);
  for (std::size_t i = 1; i < axis1.size(); ++i) {
    const auto d = static_cast<double>(axis1[i].cycle - axis1[i - 1].cycle);
    EXPECT_NEAR(d, 4000.0, 1.0) << "STEP1 pulse " << i;
  }
  EXPECT_NEAR(static_cast<double>(axis1.back().cycle - axis1.front().cycle),
              4000.0 * static_cast<double>(axis1.size() - 1), 1.0);
  // AND STEP0's, from software in an interrupt, are 2000 cycles apart give or take the
  // interrupt latency (the instruction in flight, waking from sleep: under 8 cycles), and
  // exactly 2000 on average since the timer itself does not drift
  ASSERT_GE(axis0.size(), 399u);
  for (std::size_t i = 1; i < axis0.size(); ++i) {
    const auto d = static_cast<double>(axis0[i].cycle - axis0[i - 1].cycle);
    EXPECT_NEAR(d, 2000.0, 8.0) << "STEP0 pulse " << i;
  }
  const double mean = static_cast<double>(axis0.back().cycle - axis0.front().cycle) /
                      static_cast<double>(axis0.size() - 1);
  EXPECT_NEAR(mean, 2000.0, 16.0 / static_cast<double>(axis0.size() - 1));
  // AND the direction follows DIR0: +1 for the first 100 pulses, -1 for the next 100
  for (std::size_t i = 0; i < 200; ++i) EXPECT_EQ(axis0[i].direction, i < 100 ? 1 : -1) << i;
  for (const auto& e : axis1) EXPECT_EQ(e.direction, 1);
}

TEST(EmulatorStepEdges, PulsesMoveTheLinearCarriageByOneMicrostepEach) {
  // GIVEN the same fixture on a linear table of 80 microsteps/mm
  FirmwareSimOptions o;
  o.table_elf = EMULATOR_FIXTURE_DIR "/step_pulses.elf";
  o.pace = false;
  FirmwareSim sim(linear_scenario(), o);
  // WHEN 0.3 s pass: 2400 periods of Timer1 (100 pulses forward, 100 back, ...) and 1200 of
  // STEP1, always forward
  ASSERT_TRUE(sim.run_until(0.3));
  const auto& p = sim.physics();
  // THEN the counted steps are the pulses' sum: 12 runs of 100 alternating cancel out on x
  EXPECT_NEAR(static_cast<double>(p.steps(0)), 0.0, 1.0);
  EXPECT_NEAR(static_cast<double>(p.steps(1)), 1200.0, 1.0);
  // AND the carriage's y follows 1200 microsteps = 15 mm, lagging by the follower's delay
  // (2 / w = 16 ms at 20 Hz) times the speed (4000 steps/s = 50 mm/s): 0.8 mm
  EXPECT_NEAR(p.imu().p_n.y(), 15e-3 - 0.8e-3, 0.05e-3);
  EXPECT_NEAR(p.imu().v_n.y(), 50e-3, 0.5e-3);
}

}  // namespace
}  // namespace rig::emulator
