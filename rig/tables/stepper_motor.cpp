#include "rig/tables/stepper_motor.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace rig::tables {
namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
// A slip is committed once the rotor is within one full step of the next equilibrium (a quarter
// of an electrical period), so a rotor that touches the unstable point and falls back is not
// counted twice.
constexpr double kCommitElectricalRad = std::numbers::pi / 2.0;
}  // namespace

double pullout_torque_Nm(const scenario::StepperSettings& s, double full_steps_per_s) {
  const double u = full_steps_per_s / s.corner_full_steps_hz;
  return s.holding_torque_Nm / std::sqrt(1.0 + u * u);
}

StepperMotor::StepperMotor(const scenario::StepperSettings& settings, double load_mass_kg,
                           double friction_N, double tick_s)
    : s_(settings), dt_(tick_s) {
  if (!(tick_s > 0.0) || !(settings.steps_per_rev > 0.0) || settings.microstepping < 1 ||
      !(settings.mm_per_rev > 0.0) || !(load_mass_kg >= 0.0) || !(friction_N >= 0.0))
    throw std::invalid_argument("StepperMotor: tick, steps, microstepping, mm_per_rev must be > 0");
  radius_m_ = settings.mm_per_rev * 1e-3 / kTwoPi;
  full_step_rad_ = kTwoPi / settings.steps_per_rev;
  microstep_rad_ = full_step_rad_ / settings.microstepping;
  rotor_teeth_ = settings.steps_per_rev / 4.0;  // 2 phases: 4 full steps per electrical period
  inertia_ = settings.rotor_inertia_kgm2 + load_mass_kg * radius_m_ * radius_m_;
  friction_torque_Nm_ = friction_N * radius_m_;
}

double StepperMotor::field_angle_rad() const {
  return static_cast<double>(field_) * microstep_rad_;
}

double StepperMotor::available_torque_Nm() const {
  return pullout_torque_Nm(s_, std::abs(omega_) / full_step_rad_);
}

double StepperMotor::load_angle_full_steps() const {
  const double e =
      rotor_teeth_ * (theta_ - field_angle_rad()) - kTwoPi * static_cast<double>(equilibrium_);
  return e / (rotor_teeth_ * full_step_rad_);
}

void StepperMotor::tick(std::int64_t microsteps, double external_force_N) {
  field_ += microsteps;
  if (microsteps != 0) report_.commanded_microsteps += microsteps > 0 ? microsteps : -microsteps;
  const double field_rate = static_cast<double>(microsteps) * microstep_rad_ / dt_;
  const double torque =
      -available_torque_Nm() * std::sin(rotor_teeth_ * (theta_ - field_angle_rad()));
  const double damping = s_.field_damping_Nms + s_.bearing_damping_Nms;
  const double j_eff = inertia_ + dt_ * damping;
  const double omega0 = omega_;
  double omega = (inertia_ * omega_ + dt_ * (torque + s_.field_damping_Nms * field_rate +
                                             radius_m_ * external_force_N)) /
                 j_eff;
  const double stop = dt_ * friction_torque_Nm_ / j_eff;  // speed friction can take in one tick
  omega = std::abs(omega) <= stop ? 0.0 : omega - std::copysign(stop, omega);
  omega_ = omega;
  theta_ += dt_ * omega_;
  accel_radps2_ = (omega_ - omega0) / dt_;
  track_slip();
}

void StepperMotor::track_slip() {
  const double e = rotor_teeth_ * (theta_ - field_angle_rad());
  const auto nearest = static_cast<std::int64_t>(std::llround(e / kTwoPi));
  if (nearest != equilibrium_ &&
      std::abs(e - kTwoPi * static_cast<double>(nearest)) < kCommitElectricalRad) {
    const std::int64_t slipped = 4 * (nearest - equilibrium_);
    report_.slip_events +=
        static_cast<int>(nearest > equilibrium_ ? nearest - equilibrium_ : equilibrium_ - nearest);
    report_.lost_full_steps += slipped > 0 ? slipped : -slipped;
    report_.net_slip_full_steps += slipped;
    equilibrium_ = nearest;
  }
  report_.max_load_angle_full_steps =
      std::max(report_.max_load_angle_full_steps, std::abs(load_angle_full_steps()));
  report_.executed_microsteps = std::max<std::int64_t>(
      0, report_.commanded_microsteps - report_.lost_full_steps * s_.microstepping);
}

StepperReport run_step_train(const scenario::StepperSettings& settings, double load_mass_kg,
                             double friction_N, const std::vector<StepPulse>& pulses,
                             double duration_s, double tick_s,
                             std::vector<StepperTraceSample>* trace) {
  StepperMotor motor(settings, load_mass_kg, friction_N, tick_s);
  const auto ticks = static_cast<std::size_t>(std::ceil(duration_s / tick_s));
  if (trace) trace->reserve(trace->size() + ticks);
  std::size_t next = 0;
  for (std::size_t k = 0; k < ticks; ++k) {
    const double t = static_cast<double>(k) * tick_s;
    std::int64_t issued = 0;
    // A pulse belongs to the tick whose start is nearest to it.
    while (next < pulses.size() && pulses[next].t_s <= t + 0.5 * tick_s)
      issued += pulses[next++].microsteps;
    motor.tick(issued);
    if (trace)
      trace->push_back({t + tick_s, motor.field_angle_rad(), motor.rotor_angle_rad(),
                        motor.rotor_speed_radps()});
  }
  return motor.report();
}

}  // namespace rig::tables
