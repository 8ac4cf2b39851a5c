// STEP pulses from a fixture firmware driving the shaking-table physics, and the truth file.
#include "rig/emulator/table_physics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "rig/emulator/firmware_sim.h"

namespace rig::emulator {
namespace {

TEST(EmulatorTablePhysics, StepPulsesDriveTheShakingTableAndTheImuRidesTheStructure) {
  // GIVEN the shaking table of the scenario defaults, the IMU on its top floor, and the fixture
  // that steps axis 0 forward at 1000 pulses/s (12.5 mm/s) from standstill
  scenario::Scenario s;
  s.tables.shaker.present = true;
  s.mount.on = scenario::MountOn::kShaker;
  FirmwareSimOptions o;
  o.table_elf = EMULATOR_FIXTURE_DIR "/slow_steps.elf";
  o.pace = false;
  o.record_steps = true;
  FirmwareSim sim(s, o);
  // WHEN 0.4 s pass
  ASSERT_TRUE(sim.run_until(0.4));
  const auto& p = sim.physics();
  std::size_t edges0 = 0;
  for (const auto& e : sim.step_edges()) edges0 += e.axis == 0 ? 1u : 0u;
  // THEN every STEP0 edge reached the stepper model: 400 of them
  ASSERT_NE(p.shaker_report(), nullptr);
  EXPECT_EQ(static_cast<std::size_t>(p.shaker_report()->commanded_microsteps), edges0);
  EXPECT_NEAR(static_cast<double>(edges0), 400.0, 1.0);
  EXPECT_EQ(p.steps(0), static_cast<std::int64_t>(edges0));
  // AND the platform follows them without slipping, within the rotor's load angle (under 2
  // full steps = 32 microsteps while in step)
  const double m_per_step = 40e-3 / 3200.0;
  EXPECT_EQ(p.shaker_report()->slip_events, 0);
  EXPECT_NEAR(p.platform_m() / m_per_step, static_cast<double>(p.steps(0)), 32.0);
  // AND the IMU rides the structure's top floor, which the sudden start of the feed set
  // swinging (first mode 3.4 Hz, amplitude up to v / w1 = 12.5 mm/s / 21 rad/s = 0.6 mm)
  double max_rel = 0.0;
  for (double t = 0.2; t < 0.4; t += 0.001) {
    const auto m = p.imu_at(t);
    max_rel = std::max(max_rel, std::abs(m.p_n.x() - static_cast<double>(m.t_s) * 12.5e-3));
  }
  EXPECT_GT(max_rel, 0.1e-3);
  EXPECT_LT(max_rel, 2e-3);
}

TEST(EmulatorTablePhysics, TheImuSeesTheCarriagesMeanAccelerationNotItsStepStaircase) {
  // GIVEN a linear carriage cruising at 0.1 m/s (80000 steps/m: a step every 125 us, 8 kHz, five
  // physics ticks) after a start from rest: each step kicks the carriage's acceleration by
  // w^2 x one step (0.2 m/s^2 at 20 Hz), a staircase commensurate with the chip's 1 kHz ADC
  scenario::Scenario s;
  s.tables.linear.present = true;
  s.mount.on = scenario::MountOn::kLinear;
  TablePhysics p(s, TableGeometry{});
  const double step_s = 125e-6;
  double t = 0.0;
  for (int k = 0; k < 8000; ++k) {  // 1 s of steps
    t += step_s;
    p.step(0, +1, t);
  }
  // WHEN the chip samples 0.1 s of the cruise (0.6-0.7 s, the start's transient gone: 20 Hz,
  // critically damped) at 1 kHz, once as an instant and once as the mean over its 1 ms sample
  double point = 0.0, mean = 0.0, v0 = 0.0, v1 = 0.0;
  int n = 0;
  for (double ts = 0.601; ts < 0.7005; ts += 0.001, ++n) {
    p.advance_to(ts);
    if (n == 0) v0 = p.imu_at(ts - 0.001).v_n.x();
    point += p.imu_at(ts).a_n.x();
    mean += p.imu_mean(ts, 0.001).a_n.x();
    v1 = p.imu_at(ts).v_n.x();
  }
  point /= n;
  mean /= n;
  // THEN the averaged samples integrate to the carriage's change of velocity (to 1e-9 m/s: the
  // mean of the ticks' accelerations is that change over the window exactly), and read the
  // cruise as unaccelerated; the instants read a bias the carriage does not have
  EXPECT_NEAR(mean * 0.001 * n, v1 - v0, 1e-9);
  EXPECT_NEAR(mean, 0.0, 1e-3);
  EXPECT_GT(std::abs(point - mean), 0.02)
      << "the point samples were expected to alias the staircase";
}

TEST(EmulatorTablePhysics,
     EndOfTravelSwitchesCloseBeyondTheTableLimitsAndKeepTheirLevelThroughAReset) {
  // GIVEN a linear table whose travel ends 5 mm (400 microsteps) ahead of the start, and the
  // fixture stepping axis 0 forward at 1000 pulses/s
  scenario::Scenario s;
  s.tables.linear.present = true;
  s.tables.linear.x.min_m = -0.005;
  s.tables.linear.x.max_m = 0.005;
  s.mount.on = scenario::MountOn::kLinear;
  FirmwareSimOptions o;
  o.table_elf = EMULATOR_FIXTURE_DIR "/slow_steps.elf";
  o.pace = false;
  FirmwareSim sim(s, o);
  EXPECT_DOUBLE_EQ(sim.end_of_travel(0, true), 0.005);
  EXPECT_DOUBLE_EQ(sim.end_of_travel(0, false), -0.005);
  // D9 (min0) and D10 (max0) are PB1 and PB2, pulled up: high = open
  auto pin = [&](int bit) { return (sim.table()->pin_register('B') >> bit) & 1; };
  ASSERT_TRUE(sim.run_until(0.35));  // 350 steps: inside
  EXPECT_FALSE(sim.switch_closed(0, true));
  EXPECT_EQ(pin(2), 1);
  // WHEN the axis runs past its end (0.45 s: 450 steps)
  ASSERT_TRUE(sim.run_until(0.45));
  // THEN the max switch reads closed on its pin, the min one open
  EXPECT_GT(sim.physics().steps(0), 400);
  EXPECT_TRUE(sim.switch_closed(0, true));
  EXPECT_FALSE(sim.switch_closed(0, false));
  EXPECT_EQ(pin(2), 0);
  EXPECT_EQ(pin(1), 1);
  // AND a reset of the controller leaves both pins as the switches are (simavr would have
  // left the open one reading low)
  sim.reset_device(*sim.table());
  ASSERT_TRUE(sim.run_until(0.46));
  EXPECT_EQ(pin(2), 0);
  EXPECT_EQ(pin(1), 1);
}

TEST(EmulatorTablePhysics, TruthFileHasARowPerMillisecondOfTheTableClock) {
  // GIVEN the step fixture on a linear table, with a truth file
  scenario::Scenario s;
  s.tables.linear.present = true;
  s.mount.on = scenario::MountOn::kLinear;
  const std::string path = ::testing::TempDir() + "emulator_truth.csv";
  FirmwareSimOptions o;
  o.table_elf = EMULATOR_FIXTURE_DIR "/step_pulses.elf";
  o.pace = false;
  o.truth_out = path;
  o.table_clock_ppm = 100.0;
  std::int64_t y_steps = 0;
  {
    FirmwareSim sim(s, o);
    ASSERT_TRUE(sim.run_until(0.1));
    y_steps = sim.physics().steps(1);
  }
  // THEN it has 20 columns and one row per 1000 us of the table device's clock, which at
  // +100 ppm runs 10 us ahead of physical time over 0.1 s: rows 0 .. 100000 us (101 rows) fit
  std::ifstream in(path);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), 19);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) r.push_back(std::stod(cell));
    rows.push_back(r);
  }
  ASSERT_EQ(rows.size(), 101u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 20u);
    EXPECT_DOUBLE_EQ(rows[i][0], 1000.0 * static_cast<double>(i));
  }
  // AND the last row's step count for axis 1 is the pulses so far (4000/s)
  EXPECT_NEAR(rows.back()[18], static_cast<double>(y_steps), 1.0);
  // AND the carriage's y moves forward with them
  EXPECT_GT(rows.back()[2], 0.0);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace rig::emulator
