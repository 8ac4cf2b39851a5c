// The shaking table: command -> step generator -> stepper -> platform -> structure -> IMU.
#include "rig/tables/shaking_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "rig/io/ground_motion.h"

namespace rig::tables {
namespace {

constexpr double kFullStepM = 0.040 / 200.0;  // 0.2 mm of belt per full step (default pulley)

scenario::SineStep sine(double f_hz, double stroke_m, double seconds, double ramp_s = 0.3) {
  scenario::SineStep s;
  s.frequency_hz = f_hz;
  s.stroke_m = stroke_m;
  s.cycles = std::round(seconds * f_hz);
  s.ramp_s = ramp_s;
  return s;
}

TEST(ShakingTable, CommandedAndSimulatedMotionAgreeWherePhysicsAllows) {
  // GIVEN the default table and a slow sine: 1 Hz, 10 mm. Peak torque needed ~ J w^2 theta_A +
  // friction ~ 4e-5 x 39.5 x 0.79 + 6.4e-3 ~ 8 mN m, 3 % of the holding torque: the load angle
  // stays below asin(0.03) / 50 rad, i.e. ~0.04 full steps.
  const ShakingTable table(scenario::ShakingTable{});
  const ShakeResult r = table.run(sine(1.0, 0.010, 3.0, 0.5));
  // THEN the platform is within one full step of the command at every sample (the command is
  // quantised to a microstep and the rotor lags by a fraction of a step)
  double worst = 0.0;
  for (const PlatformSample& p : r.platform) worst = std::max(worst, std::abs(p.x_m - p.command_m));
  EXPECT_LT(worst, kFullStepM);
  EXPECT_EQ(r.stepper.lost_full_steps, 0);
  EXPECT_NEAR(r.commanded_stroke_m, 0.010, 1e-6);
  EXPECT_NEAR(r.platform_stroke_m, r.commanded_stroke_m, kFullStepM);
  EXPECT_NEAR(r.final_offset_m, 0.0, kFullStepM);
  EXPECT_EQ(r.steady_cycles, 2);
}

TEST(ShakingTable, TheDefaultTableKeepsTwelveMillimetresAtTheLowestThesisFrequency) {
  // 4.87 Hz: peak speed pi f S = 0.18 m/s = 917 full steps/s, where the default curve gives
  // 0.32 / sqrt(1 + (917/430)^2) = 0.14 N m; the platform needs (J_r + m r^2) w^2 theta_A = 0.034
  // N m at the ends of the stroke (at rest, 0.32 N m available) and less in between.
  const ShakingTable table(scenario::ShakingTable{});
  const ShakeResult r = table.run(sine(4.87, 0.012, 2.0));
  EXPECT_EQ(r.stepper.lost_full_steps, 0);
  EXPECT_NEAR(r.platform_stroke_m, 0.012, kFullStepM);
}

scenario::ShakingTable with_motor(double holding_Nm, double corner_full_steps_hz) {
  scenario::ShakingTable t;
  t.stepper.holding_torque_Nm = holding_Nm;
  t.stepper.corner_full_steps_hz = corner_full_steps_hz;
  return t;
}

TEST(ShakingTable, TheShakingTableLosesStrokeAsFrequencyRisesWhenItsTorqueLimitSaysSo) {
  // GIVEN a weak drive: 0.2 N m holding, curve corner at 250 full steps/s.
  // At 8.92 Hz, 12 mm: peak speed 0.336 m/s = 1680 full steps/s. At the phase where the speed is
  // half its peak (840 steps/s) the curve gives 0.2 / sqrt(1 + 3.36^2) = 0.057 N m, while the
  // rotor and platform alone need (5.7e-6 + 0.8 x 4.05e-5) x (2 pi 8.92)^2 x 0.94 x sin(60 deg)
  // = 0.097 N m there: more than the structure's few newtons x 6.4 mm can make up. It must slip.
  // At 4.87 Hz the same phase needs 0.029 N m (+ 6 mN m friction) against 0.096 N m available.
  const ShakingTable weak(with_motor(0.2, 250.0));
  const ShakeResult low = weak.run(sine(4.87, 0.012, 2.0));
  const ShakeResult high = weak.run(sine(8.92, 0.012, 2.0));
  EXPECT_EQ(low.stepper.lost_full_steps, 0);
  EXPECT_GT(high.stepper.lost_full_steps, 0);
  // One slip costs 4 full steps = 0.8 mm; ask for more than one step's worth of stroke lost.
  EXPECT_LT(high.platform_stroke_m, low.platform_stroke_m - kFullStepM);

  // AND GIVEN a strong drive (1.2 N m, corner 2000 steps/s: 0.92 N m left at 1680 steps/s, ten
  // times the need) the stroke is the same at both frequencies, within a full step.
  const ShakingTable strong(with_motor(1.2, 2000.0));
  const ShakeResult slow = strong.run(sine(4.87, 0.012, 2.0));
  const ShakeResult fast = strong.run(sine(8.92, 0.012, 2.0));
  EXPECT_EQ(fast.stepper.lost_full_steps, 0);
  EXPECT_NEAR(fast.platform_stroke_m, slow.platform_stroke_m, kFullStepM);
}

TEST(ShakingTable, ValidateRejectsAStepBeforeAnythingMoves) {
  const ShakingTable table(scenario::ShakingTable{});
  EXPECT_FALSE(table.validate(sine(5.0, 0.012, 1.0)).has_value());
  // Stroke: 40 mm > the 30 mm travel.
  const auto too_long = table.validate(sine(1.0, 0.040, 1.0));
  ASSERT_TRUE(too_long.has_value());
  EXPECT_NE(too_long->find("travel"), std::string::npos) << *too_long;
  // Step rate: 20 Hz x 25 mm needs pi f S / 12.5 um = 126,000 microsteps/s > 40,000.
  const auto too_fast = table.validate(sine(20.0, 0.025, 1.0));
  ASSERT_TRUE(too_fast.has_value());
  EXPECT_NE(too_fast->find("microsteps/s"), std::string::npos) << *too_fast;
  EXPECT_THROW(table.run(sine(20.0, 0.025, 1.0)), std::invalid_argument);
  EXPECT_TRUE(table.validate(sine(0.0, 0.01, 1.0)).has_value());
}

TEST(ShakingTable, TheImuRidesTheTopFloorAlongItsXAxis) {
  const ShakingTable table(scenario::ShakingTable{});
  const ShakeResult r = table.run(sine(4.87, 0.012, 1.0));
  ASSERT_EQ(r.imu.size(), r.platform.size());
  const double dt = r.imu[1].t_s - r.imu[0].t_s;
  EXPECT_NEAR(dt, 1e-3, 1e-12);
  double peak_a = 0.0, worst = 0.0;
  for (std::size_t i = 1; i + 1 < r.imu.size(); ++i) {
    EXPECT_EQ(r.imu[i].p_n.y(), 0.0);
    EXPECT_EQ(r.imu[i].a_n.z(), 0.0);
    EXPECT_DOUBLE_EQ(r.imu[i].p_n.x(), r.platform[i].top_floor_m);
    // The reported acceleration is the second derivative of the reported position: the central
    // difference at 1 kHz has error ~ (w dt)^2 / 12 of the 4.87 Hz motion (1e-4) plus the
    // microstep ripple that the springs pass (small next to the peak).
    const double d2 =
        (r.imu[i + 1].p_n.x() - 2.0 * r.imu[i].p_n.x() + r.imu[i - 1].p_n.x()) / (dt * dt);
    worst = std::max(worst, std::abs(d2 - r.imu[i].a_n.x()));
    peak_a = std::max(peak_a, std::abs(r.imu[i].a_n.x()));
  }
  EXPECT_GT(peak_a, 1.0);
  EXPECT_LT(worst, 0.02 * peak_a);
}

TEST(ShakingTable, PlaysBackElCentroWithinAStepOfTheCommand) {
  auto record = io::read_ground_motion_csv(std::string(RIG_SHARED_DATA_DIR) +
                                           "/elcentro_1940/elcentro_1940_NS.csv");
  ASSERT_TRUE(record.ok()) << record.error().to_string();
  io::TableCommandSettings cs;
  cs.stroke_m = 0.020;
  cs.duration_s = 4.0;  // the strong-motion start: short enough for a unit test
  auto command = io::to_table_command(record.value(), cs);
  ASSERT_TRUE(command.ok()) << command.error().to_string();
  const ShakingTable table(scenario::ShakingTable{});
  ASSERT_FALSE(table.validate(command.value()).has_value());
  const ShakeResult r = table.run(command.value());
  double worst = 0.0;
  for (const PlatformSample& p : r.platform) worst = std::max(worst, std::abs(p.x_m - p.command_m));
  EXPECT_LT(worst, kFullStepM);
  EXPECT_EQ(r.stepper.lost_full_steps, 0);
  EXPECT_NEAR(r.platform_stroke_m, command.value().peak_to_peak_m, kFullStepM);
}

}  // namespace
}  // namespace rig::tables
