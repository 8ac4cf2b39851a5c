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

TEST(EmulatorStepEdges, TimerDrivenPulsesAreStampedExactlyOnePeriodApart) {
  // GIVEN the fixture that pulses STEP0 from a timer compare every 2000 cycles, DIR0 toggling
  // every 100 pulses
  FirmwareSimOptions o;
  o.table_elf = EMULATOR_FIXTURE_DIR "/step_pulses.elf";
  o.pace = false;
  o.record_steps = true;
  FirmwareSim sim(linear_scenario(), o);
  // WHEN 50 ms of physical time pass (400 timer periods)
  ASSERT_TRUE(sim.run_until(0.05));
  std::vector<StepEdge> axis0;
  for (const auto& e : sim.step_edges())
    if (e.axis == 0) axis0.push_back(e);
  // THEN every pulse is 2000 cycles after the previous one (the timer's period: OCR1A + 1),
  // not merely within a quantum
  ASSERT_GE(axis0.size(), 399u);
  for (std::size_t i = 1; i < axis0.size(); ++i)
    EXPECT_EQ(axis0[i].cycle - axis0[i - 1].cycle, 2000u) << "pulse " << i;
  // AND the first one falls in the first period after the timer started
  EXPECT_GT(axis0.front().cycle, 2000u);
  EXPECT_LT(axis0.front().cycle, 2000u + 200u);
  // AND the direction follows DIR0: +1 for the first 100 pulses, -1 for the next 100
  for (std::size_t i = 0; i < 200; ++i) EXPECT_EQ(axis0[i].direction, i < 100 ? 1 : -1) << i;
  // AND STEP1 pulses every 4th period
  std::size_t axis1 = 0;
  for (const auto& e : sim.step_edges()) axis1 += e.axis == 1 ? 1u : 0u;
  EXPECT_NEAR(static_cast<double>(axis1), static_cast<double>(axis0.size()) / 4.0, 1.0);
}

TEST(EmulatorStepEdges, PulsesMoveTheLinearCarriageByOneMicrostepEach) {
  // GIVEN the same fixture on a linear table of 80 microsteps/mm
  FirmwareSimOptions o;
  o.table_elf = EMULATOR_FIXTURE_DIR "/step_pulses.elf";
  o.pace = false;
  FirmwareSim sim(linear_scenario(), o);
  // WHEN 1.5 s pass: 100 pulses forward, 100 back, ... and the carriage settles on STEP1's
  // steady +1 per 4 periods along y
  ASSERT_TRUE(sim.run_until(0.3));
  const auto& p = sim.physics();
  // THEN the counted steps are the pulses' sum: 2400 periods -> 12 runs of 100 alternating
  EXPECT_EQ(p.steps(0), 0);
  EXPECT_EQ(p.steps(1), 600);
  // AND the carriage's y follows 600 microsteps = 7.5 mm, lagging by the follower's delay
  // (2 / w = 16 ms at 20 Hz) times the speed (2000 steps/s = 25 mm/s): 0.4 mm
  EXPECT_NEAR(p.imu().p_n.y(), 7.5e-3 - 0.4e-3, 0.05e-3);
  EXPECT_NEAR(p.imu().v_n.y(), 25e-3, 0.5e-3);
}

}  // namespace
}  // namespace rig::emulator
