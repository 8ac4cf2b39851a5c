#pragma once
// A 2-phase hybrid stepper (NEMA 17 class) driving a linear carriage through a belt pulley,
// simulated at a fixed tick from the step pulses a controller issues.
//
// Model (Acarnley, "Stepping Motors", ch. 4, the static torque-angle curve with a speed-dependent
// amplitude):
//   field angle    theta_cmd = n_microsteps * 2 pi / (steps_per_rev * microstepping)
//   motor torque   T_m = -T_max(f) sin(N_r (theta - theta_cmd)),  N_r = steps_per_rev / 4 = 50
//   pull-out       T_max(f) = T_hold / sqrt(1 + (f / f_c)^2),  f = |omega| steps_per_rev / (2 pi)
//   rotor          J dω/dt = T_m - b_f (ω - ω_cmd) - b_b ω - r (F_c sgn ω - F_ext)
// with J = J_rotor + m_load r^2 and r = mm_per_rev / (2 pi) the pulley radius. The stable
// equilibria of T_m are one electrical period (4 full steps) apart; once the load angle passes
// +-2 full steps the rotor slips to the next one and the carriage is 4 full steps off for good.
//
// Integration: semi-implicit (symplectic) Euler, the damping terms implicit, Coulomb friction as
// a velocity impulse that may stop the rotor but never reverse it (exact sticking).
#include <cstdint>
#include <vector>

#include "rig/scenario/scenario.h"

namespace rig::tables {

/// What the motor has done so far.
struct StepperReport {
  std::int64_t commanded_microsteps = 0;  ///< step pulses issued (either direction)
  std::int64_t executed_microsteps = 0;   ///< pulses the rotor followed (commanded - lost)
  std::int64_t lost_full_steps = 0;       ///< full steps slipped, summed over slips (4 per slip)
  std::int64_t net_slip_full_steps = 0;   ///< signed: rotor ahead of the field is positive
  int slip_events = 0;
  double max_load_angle_full_steps = 0.0;  ///< largest |lag| about the current equilibrium
};

/// One pulse of a step train: at t_s, `microsteps` (usually +-1) issued at once.
struct StepPulse {
  double t_s = 0.0;
  int microsteps = 1;
};

/// The stepper and what it carries.
class StepperMotor {
 public:
  /// load_mass_kg moves rigidly with the belt; friction_N is the carriage's Coulomb friction.
  StepperMotor(const scenario::StepperSettings& settings, double load_mass_kg, double friction_N,
               double tick_s);

  /// Advances one tick. `microsteps` pulses are issued at the start of the tick (signed);
  /// external_force_N pushes the carriage along +x (e.g. the structure's reaction).
  void tick(std::int64_t microsteps, double external_force_N = 0.0);

  double tick_s() const { return dt_; }
  double rotor_angle_rad() const { return theta_; }
  double rotor_speed_radps() const { return omega_; }
  double field_angle_rad() const;
  std::int64_t field_microsteps() const { return field_; }
  /// Carriage position along x from where it started, m, and its velocity and acceleration
  /// (the acceleration is the mean over the last tick).
  double position_m() const { return theta_ * radius_m_; }
  double velocity_mps() const { return omega_ * radius_m_; }
  double acceleration_mps2() const { return accel_radps2_ * radius_m_; }
  /// Torque the field could give at the current speed, N m.
  double available_torque_Nm() const;
  /// Load angle about the current stable equilibrium, in full steps (|.| < 2 while in step).
  double load_angle_full_steps() const;
  double metres_per_microstep() const { return microstep_rad_ * radius_m_; }
  double pulley_radius_m() const { return radius_m_; }
  /// Rotor, pulley and load inertia seen at the shaft, kg m^2.
  double shaft_inertia_kgm2() const { return inertia_; }
  const StepperReport& report() const { return report_; }

 private:
  void track_slip();

  scenario::StepperSettings s_;
  double dt_;
  double radius_m_, microstep_rad_, rotor_teeth_, full_step_rad_;
  double inertia_, friction_torque_Nm_;
  double theta_ = 0.0, omega_ = 0.0, accel_radps2_ = 0.0;
  std::int64_t field_ = 0;
  std::int64_t equilibrium_ = 0;  ///< index of the stable equilibrium the rotor sits in
  StepperReport report_;
};

/// Pull-out torque of the settings at a full-step rate, N m (the StepperSettings curve).
double pullout_torque_Nm(const scenario::StepperSettings& s, double full_steps_per_s);

/// One sample of a step-train run.
struct StepperTraceSample {
  double t_s = 0.0;
  double field_angle_rad = 0.0;
  double rotor_angle_rad = 0.0;
  double rotor_speed_radps = 0.0;
};

/// Runs the motor through a pulse train (sorted by time) for duration_s at tick_s; each pulse is
/// issued at the start of the tick nearest its time. trace, if given, gets one sample per tick.
StepperReport run_step_train(const scenario::StepperSettings& settings, double load_mass_kg,
                             double friction_N, const std::vector<StepPulse>& pulses,
                             double duration_s, double tick_s,
                             std::vector<StepperTraceSample>* trace = nullptr);

}  // namespace rig::tables
