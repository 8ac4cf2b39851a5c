#pragma once
// The tables of the simulated rig driven by the table controller's step pulses: each STEP edge,
// stamped with the emulated time, moves its axis one microstep in the direction its DIR pin
// gives, and the motion of the IMU follows from the scenario's mechanics and mount.
//
// - Shaking table (mount on: shaker): axis 0's pulses drive the existing physics, per 25 us tick
//   as rig::tables::ShakingTable does (rig/tables/stepper_motor.h, two_dof_structure.h); the
//   IMU rides on the structure's top floor.
// - Linear table: axis 0 moves the carriage along x_p, axis 1 along y_p; rotary plate: axis 0
//   turns the plate (yaw, clockwise from above); rotary on linear: axis 0 linear x, axis 1 the
//   plate. The carriage follows the step position through a critically damped second-order
//   response (the belt's and carriage's compliance, modelled), which gives a continuous
//   velocity and acceleration from a staircase of steps.
// The table's heading and the IMU's mount rotate the result into n and b as the sim rig does
// (rig/kinematics/trajectory.h).
#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>

#include "hikz/motion.h"
#include "rig/scenario/scenario.h"
#include "rig/tables/stepper_motor.h"
#include "rig/tables/two_dof_structure.h"

namespace rig::emulator {

/// What an axis of the table controller moves.
enum class AxisRole { kNone, kLinearX, kLinearY, kRotaryYaw, kShaker };

/// Steps per unit of the tables without their own stepper settings in the scenario. Defaults:
/// 80 microsteps/mm (200 full steps, 16 microsteps, 40 mm per turn: the shaking table's drive),
/// and 3200 microsteps per turn of the plate (direct drive, 16 microsteps).
struct TableGeometry {
  double linear_steps_per_m = 80000.0;
  double rotary_steps_per_rev = 3200.0;
  /// Bandwidth of the carriage's second-order response to the step position, Hz.
  double carriage_bandwidth_hz = 20.0;
};

/// The role of axis `axis` (0 or 1) for a scenario's mount and tables.
AxisRole axis_role(const scenario::Scenario& s, int axis);

/// One axis's carriage following its step position: x'' = w^2 (x_cmd - x) - 2 w x'.
struct CarriageFollower {
  double omega_radps = 0.0;
  double x = 0.0, v = 0.0, a = 0.0;
  void tick(double x_cmd, double dt_s);
};

class TablePhysics {
 public:
  static constexpr double kTickS = 25e-6;  ///< as tables::ShakerSimOptions::tick_s

  /// Throws EmulatorError for a mount no axis can drive (the tilt stage).
  TablePhysics(const scenario::Scenario& s, const TableGeometry& g = {});

  /// A STEP pulse at t_s (not earlier than the time already advanced to), +1 or -1 microstep.
  void step(int axis, int direction, double t_s);
  /// Integrates to t_s; the pulses of each tick act at its start.
  void advance_to(double t_s);
  double time_s() const { return static_cast<double>(tick_) * kTickS; }

  /// The IMU's motion at the end of the last tick.
  const hikz::MotionState& imu() const { return imu_; }
  /// The motion at t_s (the last tick ending at or before it), from the last 0.25 s.
  hikz::MotionState imu_at(double t_s) const;
  /// The IMU's state at t_s with a_n and omega_nb_b averaged over the ticks in (t_s - window_s,
  /// t_s]: exactly the change of velocity (and of the plate's angle) over the window divided by
  /// it, since each tick's velocity is the previous one plus its acceleration times the tick.
  hikz::MotionState imu_mean(double t_s, double window_s) const;
  /// Pulses counted per axis (signed microsteps).
  std::int64_t steps(int axis) const { return steps_[static_cast<std::size_t>(axis)]; }
  AxisRole role(int axis) const { return roles_[static_cast<std::size_t>(axis)]; }
  /// The step position of an axis from power-up, in m (linear, shaker) or rad (rotary).
  double position(int axis) const;
  /// One microstep of an axis, m or rad.
  double step_size(int axis) const;
  /// The shaker's platform position along x_p (0 without a shaker), m.
  double platform_m() const;
  const tables::StepperReport* shaker_report() const;

 private:
  void tick_once();
  void update_imu(double t);

  std::array<AxisRole, 2> roles_{};
  std::array<std::int64_t, 2> steps_{};
  std::array<std::int64_t, 2> pending_{};
  std::deque<std::pair<double, std::array<int, 2>>> queue_;
  std::int64_t tick_ = 0;
  double m_per_step_ = 0.0, rad_per_step_ = 0.0;
  CarriageFollower lin_x_, lin_y_, yaw_;
  std::unique_ptr<tables::StepperMotor> motor_;
  std::unique_ptr<tables::TwoDofStructure> structure_;
  hikz::Quat q_heading_, q_pb_;
  double heading_rad_ = 0.0;
  hikz::MotionState imu_;
  std::deque<hikz::MotionState> history_;
};

}  // namespace rig::emulator
