#include "rig/emulator/table_physics.h"

#include <cmath>
#include <numbers>

#include "hikz/rotation.h"
#include "rig/emulator/avr_device.h"

namespace rig::emulator {
using hikz::Quat;
using hikz::Vec3;

AxisRole axis_role(const scenario::Scenario& s, int axis) {
  using scenario::MountOn;
  switch (s.mount.on) {
    case MountOn::kShaker:
      return axis == 0 ? AxisRole::kShaker : AxisRole::kNone;
    case MountOn::kLinear:
      if (axis == 0) return AxisRole::kLinearX;
      return s.tables.linear.has_y ? AxisRole::kLinearY : AxisRole::kNone;
    case MountOn::kRotary:
      return axis == 0 ? AxisRole::kRotaryYaw : AxisRole::kNone;
    case MountOn::kRotaryOnLinear:
      return axis == 0 ? AxisRole::kLinearX : AxisRole::kRotaryYaw;
    case MountOn::kTilt:
      break;
  }
  throw EmulatorError("firmware-sim: the tilt stage has no stepper axis on the table controller");
}

void CarriageFollower::tick(double x_cmd, double dt) {
  a = omega_radps * omega_radps * (x_cmd - x) - 2.0 * omega_radps * v;
  v += a * dt;  // semi-implicit Euler: stable for w dt << 1 (0.003 at 20 Hz and 25 us)
  x += v * dt;
}

TablePhysics::TablePhysics(const scenario::Scenario& s, const TableGeometry& g) {
  roles_ = {axis_role(s, 0), axis_role(s, 1)};
  m_per_step_ = 1.0 / g.linear_steps_per_m;
  rad_per_step_ = 2.0 * std::numbers::pi / g.rotary_steps_per_rev;
  const double w = 2.0 * std::numbers::pi * g.carriage_bandwidth_hz;
  lin_x_.omega_radps = lin_y_.omega_radps = yaw_.omega_radps = w;
  heading_rad_ = s.mount.table_heading_rad;
  q_heading_ = Quat(Eigen::AngleAxisd(heading_rad_, Vec3::UnitZ()));
  q_pb_ = hikz::quat_from_euler(s.mount.rpy_rad);
  if (roles_[0] == AxisRole::kShaker) {
    const auto& sh = s.tables.shaker;
    motor_ = std::make_unique<tables::StepperMotor>(sh.stepper, sh.platform_mass_kg, sh.friction_N,
                                                    kTickS);
    structure_ = std::make_unique<tables::TwoDofStructure>(sh.structure, kTickS);
  }
  update_imu(0.0);
}

double TablePhysics::position(int axis) const {
  const auto k = static_cast<std::size_t>(axis);
  if (roles_[k] == AxisRole::kRotaryYaw) return static_cast<double>(steps_[k]) * rad_per_step_;
  if (roles_[k] == AxisRole::kShaker && motor_) return platform_m();
  return static_cast<double>(steps_[k]) * m_per_step_;
}

double TablePhysics::step_size(int axis) const {
  const auto k = static_cast<std::size_t>(axis);
  if (roles_[k] == AxisRole::kRotaryYaw) return rad_per_step_;
  if (roles_[k] == AxisRole::kShaker && motor_) return motor_->metres_per_microstep();
  return m_per_step_;
}

void TablePhysics::step(int axis, int direction, double t_s) {
  if (axis < 0 || axis > 1 || roles_[static_cast<std::size_t>(axis)] == AxisRole::kNone) return;
  std::array<int, 2> d{};
  d[static_cast<std::size_t>(axis)] = direction;
  queue_.emplace_back(t_s, d);
}

void TablePhysics::advance_to(double t_s) {
  while (static_cast<double>(tick_ + 1) * kTickS <= t_s + 1e-12) tick_once();
}

void TablePhysics::tick_once() {
  const double t_end = static_cast<double>(tick_ + 1) * kTickS;
  std::array<std::int64_t, 2> n{};
  while (!queue_.empty() && queue_.front().first < t_end) {
    for (std::size_t a = 0; a < 2; ++a) n[a] += queue_.front().second[a];
    queue_.pop_front();
  }
  for (std::size_t a = 0; a < 2; ++a) steps_[a] += n[a];
  if (motor_) {
    // As tables::ShakingTable::simulate: the motor with the structure's reaction, then the
    // structure with the platform's acceleration over the tick.
    motor_->tick(n[0], -structure_->base_force_N());
    structure_->advance(motor_->acceleration_mps2());
  }
  for (std::size_t a = 0; a < 2; ++a) {
    const double cmd = static_cast<double>(steps_[a]);
    switch (roles_[a]) {
      case AxisRole::kLinearX:
        lin_x_.tick(cmd * m_per_step_, kTickS);
        break;
      case AxisRole::kLinearY:
        lin_y_.tick(cmd * m_per_step_, kTickS);
        break;
      case AxisRole::kRotaryYaw:
        yaw_.tick(cmd * rad_per_step_, kTickS);
        break;
      default:
        break;
    }
  }
  ++tick_;
  update_imu(t_end);
}

void TablePhysics::update_imu(double t) {
  hikz::MotionState m;
  m.t_s = t;
  Vec3 p_p = Vec3::Zero(), v_p = Vec3::Zero(), a_p = Vec3::Zero();
  if (motor_) {
    p_p.x() = motor_->position_m() + structure_->relative_position_m(1);
    v_p.x() = motor_->velocity_mps() + structure_->relative_velocity_mps(1);
    a_p.x() = structure_->absolute_acceleration_mps2(1);
  }
  p_p += Vec3(lin_x_.x, lin_y_.x, 0.0);
  v_p += Vec3(lin_x_.v, lin_y_.v, 0.0);
  a_p += Vec3(lin_x_.a, lin_y_.a, 0.0);
  m.p_n = q_heading_ * p_p;
  m.v_n = q_heading_ * v_p;
  m.a_n = q_heading_ * a_p;
  // The plate turns about the vertical under the IMU (at its centre): C_np = Rz(heading + yaw).
  const Quat q_np(Eigen::AngleAxisd(heading_rad_ + yaw_.x, Vec3::UnitZ()));
  m.q_nb = (q_np * q_pb_).normalized();
  m.omega_nb_b = q_pb_.conjugate() * Vec3(0.0, 0.0, yaw_.v);
  imu_ = m;
  history_.push_back(m);
  while (history_.size() > 10000) history_.pop_front();  // 0.25 s of ticks
}

hikz::MotionState TablePhysics::imu_at(double t_s) const {
  // Ticks are evenly spaced: index from the newest.
  if (history_.empty()) return imu_;
  const double newest = history_.back().t_s;
  if (t_s >= newest) return history_.back();
  const auto back = static_cast<std::size_t>(std::ceil((newest - t_s) / kTickS - 1e-9));
  if (back >= history_.size()) return history_.front();
  return history_[history_.size() - 1 - back];
}

hikz::MotionState TablePhysics::imu_mean(double t_s, double window_s) const {
  hikz::MotionState m = imu_at(t_s);
  if (window_s <= 0.0 || history_.empty()) return m;
  const double newest = history_.back().t_s;
  const double end = std::min(t_s, newest);
  const auto skip =
      static_cast<std::size_t>(std::max(0.0, std::ceil((newest - end) / kTickS - 1e-9)));
  const auto n = static_cast<std::size_t>(std::max(1.0, std::round(window_s / kTickS)));
  if (skip >= history_.size()) return m;
  Vec3 a = Vec3::Zero(), w = Vec3::Zero();
  std::size_t used = 0;
  for (std::size_t k = 0; k < n && skip + k < history_.size(); ++k, ++used) {
    const auto& h = history_[history_.size() - 1 - skip - k];
    a += h.a_n;
    w += h.omega_nb_b;
  }
  m.a_n = a / static_cast<double>(used);
  m.omega_nb_b = w / static_cast<double>(used);
  return m;
}

double TablePhysics::platform_m() const { return motor_ ? motor_->position_m() : 0.0; }

const tables::StepperReport* TablePhysics::shaker_report() const {
  return motor_ ? &motor_->report() : nullptr;
}

}  // namespace rig::emulator
