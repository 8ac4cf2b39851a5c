// The stepper against closed-form results of its own model: the static torque-angle curve, the
// small-signal oscillation about a step, and slipping by whole electrical periods.
#include "rig/tables/stepper_motor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace rig::tables {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTick = 25e-6;

scenario::StepperSettings motor_settings() { return scenario::StepperSettings{}; }

TEST(StepperMotor, PulloutTorqueFollowsTheSettingsCurve) {
  const auto s = motor_settings();
  EXPECT_DOUBLE_EQ(pullout_torque_Nm(s, 0.0), s.holding_torque_Nm);
  // At the corner rate the curve is down by sqrt(2); far above it, it falls as 1/f.
  EXPECT_NEAR(pullout_torque_Nm(s, s.corner_full_steps_hz), s.holding_torque_Nm / std::sqrt(2.0),
              1e-12);
  EXPECT_NEAR(pullout_torque_Nm(s, 100.0 * s.corner_full_steps_hz), s.holding_torque_Nm / 100.0,
              1e-5);
}

TEST(StepperMotor, ASteadyLoadDeflectsTheRotorByTheStaticTorqueAngleCurve) {
  // GIVEN a motor at rest holding a carriage pushed by a constant force below the holding torque
  const auto s = motor_settings();
  StepperMotor m(s, 0.8, 0.0, kTick);
  const double force = 0.5 * s.holding_torque_Nm / m.pulley_radius_m();  // half the holding torque
  // WHEN it settles (the ~85 Hz oscillation decays with the field damping: 2 s is > 10 time
  // constants)
  for (int i = 0; i < 80000; ++i) m.tick(0, force);
  // THEN T_hold sin(N_r delta) = r F: delta = asin(0.5) / 50
  EXPECT_NEAR(m.rotor_angle_rad(), std::asin(0.5) / 50.0, 1e-5);
  EXPECT_EQ(m.report().lost_full_steps, 0);
}

TEST(StepperMotor, OscillatesAboutAStepAtTheTorqueAngleStiffness) {
  // Small-signal: J theta'' = -N_r T_hold theta, so w_n = sqrt(N_r T_hold / J); the field damping
  // shifts the period by a factor 1/sqrt(1 - zeta^2) < 1e-3 here.
  const auto s = motor_settings();
  StepperMotor m(s, 0.8, 0.0, kTick);
  const double wn = std::sqrt(50.0 * s.holding_torque_Nm / m.shaft_inertia_kgm2());
  m.tick(1);  // one microstep: the rotor now oscillates about it
  const double target = m.field_angle_rad();
  double last_cross = -1.0, first_cross = -1.0;
  int crossings = 0;
  double prev = m.rotor_angle_rad() - target;
  for (int i = 1; i < 8000; ++i) {
    m.tick(0);
    const double e = m.rotor_angle_rad() - target;
    if (prev < 0.0 && e >= 0.0) {
      const double t = i * kTick;
      if (first_cross < 0.0) first_cross = t;
      last_cross = t;
      ++crossings;
    }
    prev = e;
  }
  ASSERT_GE(crossings, 5);
  const double period = (last_cross - first_cross) / (crossings - 1);
  // Tolerance: one tick of crossing quantisation over (crossings - 1) periods, plus the damping.
  EXPECT_NEAR(period, 2.0 * kPi / wn, 2.0 * kTick / (crossings - 1) + 2e-3 * 2.0 * kPi / wn);
}

TEST(StepperMotor, ASlowStepTrainIsFollowedWithinAFractionOfAStep) {
  // GIVEN 400 full steps at 200 full steps/s (required torque: friction only, ~0.006 N m << 0.3)
  const auto s = motor_settings();
  std::vector<StepPulse> pulses;
  const double rate = 200.0 * s.microstepping;
  for (int i = 0; i < 400 * s.microstepping; ++i) pulses.push_back({i / rate, 1});
  std::vector<StepperTraceSample> trace;
  const StepperReport r = run_step_train(s, 0.8, 1.0, pulses, 2.5, kTick, &trace);
  // THEN no step is lost and the rotor ends on the commanded angle (400 steps = 2 turns)
  EXPECT_EQ(r.commanded_microsteps, 400 * s.microstepping);
  EXPECT_EQ(r.lost_full_steps, 0);
  EXPECT_EQ(r.executed_microsteps, r.commanded_microsteps);
  // Friction 1 N x 6.4 mm = 6.4 mN m holds the rotor off by at most asin(6.4e-3 / 0.32) / 50.
  EXPECT_NEAR(trace.back().rotor_angle_rad, 4.0 * kPi,
              std::asin(6.4e-3 / s.holding_torque_Nm) / 50.0 + 1e-6);
  // In step with margin: a slip needs 2 full steps. Starting from rest straight at 200 steps/s
  // rings the rotor on its ~100 Hz torque-angle stiffness, lightly damped, so the transient
  // load angle is a few tenths of a step.
  EXPECT_LT(r.max_load_angle_full_steps, 1.0);
  EXPECT_GT(trace.back().t_s, 2.4);
}

TEST(StepperMotor, AnOverloadSlipsByWholeElectricalPeriods) {
  // GIVEN a force worth 1.5 x the holding torque against a motor at rest
  const auto s = motor_settings();
  StepperMotor m(s, 0.8, 0.0, kTick);
  const double force = -1.5 * s.holding_torque_Nm / m.pulley_radius_m();
  for (int i = 0; i < 4000; ++i) m.tick(0, force);  // 0.1 s
  // THEN the rotor is dragged through equilibria 4 full steps apart, backwards
  const StepperReport& r = m.report();
  EXPECT_GT(r.slip_events, 1);
  EXPECT_EQ(r.lost_full_steps, 4 * r.slip_events);
  EXPECT_EQ(r.net_slip_full_steps, -r.lost_full_steps);
  EXPECT_LT(m.rotor_angle_rad(), -4.0 * 2.0 * kPi / s.steps_per_rev);
}

TEST(StepperMotor, AStepRateTooFastToAccelerateToLosesSteps) {
  // GIVEN the field started at once at 3000 full steps/s: reaching 94 rad/s within the 2 full
  // steps of lag the curve allows takes T = J w^2 / (2 x 2 x 1.8 deg) = 3.8e-5 x 94^2 / 0.126
  // ~ 2.7 N m >> 0.32
  const auto s = motor_settings();
  std::vector<StepPulse> pulses;
  const double rate = 3000.0 * s.microstepping;
  for (int i = 0; i < 300 * s.microstepping; ++i) pulses.push_back({i / rate, 1});
  const StepperReport r = run_step_train(s, 0.8, 1.0, pulses, 0.2, kTick);
  EXPECT_GT(r.lost_full_steps, 0);
  EXPECT_GE(r.max_load_angle_full_steps, 2.0);
  EXPECT_LT(r.executed_microsteps, r.commanded_microsteps);
}

}  // namespace
}  // namespace rig::tables
