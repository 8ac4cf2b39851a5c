#include "rig/tables/shaking_table.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "rig/tables/two_dof_structure.h"

namespace rig::tables {
namespace {
constexpr double kPi = std::numbers::pi;

std::string num(double v, int precision = 4) {
  std::ostringstream os;
  os.precision(precision);
  os << v;
  return os.str();
}

/// Mean peak-to-peak of y over the whole periods of length `period` between t0 and t1.
double mean_cycle_pp(const std::vector<double>& t, const std::vector<double>& y, double t0,
                     double t1, double period, int* cycles) {
  const int n = static_cast<int>(std::floor((t1 - t0) / period + 1e-9));
  *cycles = n;
  if (n < 1) {
    const auto [lo, hi] = std::minmax_element(y.begin(), y.end());
    return y.empty() ? 0.0 : *hi - *lo;
  }
  double sum = 0.0;
  std::size_t i = 0;
  for (int c = 0; c < n; ++c) {
    const double a = t0 + c * period, b = a + period;
    double lo = 1e300, hi = -1e300;
    while (i < t.size() && t[i] < a) ++i;
    for (std::size_t j = i; j < t.size() && t[j] <= b; ++j) {
      lo = std::min(lo, y[j]);
      hi = std::max(hi, y[j]);
    }
    sum += hi - lo;
  }
  return sum / n;
}

double whole_pp(const std::vector<double>& y) {
  if (y.empty()) return 0.0;
  const auto [lo, hi] = std::minmax_element(y.begin(), y.end());
  return *hi - *lo;
}

/// Catmull-Rom interpolation of an evenly sampled command: continuous speed between samples.
struct SampledCommand {
  const io::TableCommand* c;
  double position_m(double t) const {
    const std::vector<double>& x = c->x_m;
    const double u = t / c->dt_s;
    if (u <= 0.0) return x.front();
    const auto last = static_cast<double>(x.size() - 1);
    if (u >= last) return x.back();
    const auto i = static_cast<std::size_t>(u);
    const double s = u - static_cast<double>(i);
    const double p0 = x[i > 0 ? i - 1 : 0], p1 = x[i], p2 = x[i + 1];
    const double p3 = x[std::min(i + 2, x.size() - 1)];
    return p1 + 0.5 * s *
                    (p2 - p0 +
                     s * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3 + s * (3.0 * (p1 - p2) + p3 - p0)));
  }
};
}  // namespace

SineCommand::SineCommand(const scenario::SineStep& step)
    : frequency_hz(step.frequency_hz),
      amplitude_m(0.5 * step.stroke_m),
      duration_s(step.frequency_hz > 0.0 ? step.cycles / step.frequency_hz : 0.0),
      ramp_s(std::min(step.ramp_s, 0.5 * duration_s)) {}

double SineCommand::position_m(double t) const {
  if (t <= 0.0 || t >= duration_s) return 0.0;
  double w = 1.0;
  const double u = std::min(t, duration_s - t);
  if (ramp_s > 0.0 && u < ramp_s) w = 0.5 * (1.0 - std::cos(kPi * u / ramp_s));
  return amplitude_m * w * std::sin(2.0 * kPi * frequency_hz * t);
}

double SineCommand::velocity_mps(double t) const {
  if (t <= 0.0 || t >= duration_s) return 0.0;
  double w = 1.0, wd = 0.0;
  const double u = std::min(t, duration_s - t);
  const double sign = t < duration_s - t ? 1.0 : -1.0;
  if (ramp_s > 0.0 && u < ramp_s) {
    w = 0.5 * (1.0 - std::cos(kPi * u / ramp_s));
    wd = sign * 0.5 * kPi / ramp_s * std::sin(kPi * u / ramp_s);
  }
  const double W = 2.0 * kPi * frequency_hz;
  return amplitude_m * (wd * std::sin(W * t) + w * W * std::cos(W * t));
}

ShakingTable::ShakingTable(scenario::ShakingTable settings, ShakerSimOptions options)
    : s_(std::move(settings)), o_(options) {
  if (!(o_.tick_s > 0.0) || !(o_.output_rate_hz > 0.0) || o_.output_rate_hz * o_.tick_s > 1.0)
    throw std::invalid_argument(
        "ShakingTable: tick must be > 0 and no longer than an output sample");
}

double ShakingTable::metres_per_microstep() const {
  return s_.stepper.mm_per_rev * 1e-3 / (s_.stepper.steps_per_rev * s_.stepper.microstepping);
}

io::TableLimits ShakingTable::limits() const {
  io::TableLimits l;
  l.stroke_m = s_.stroke_limit_m;
  l.max_speed_mps = std::min(s_.stepper.max_step_rate_hz, 1.0 / o_.tick_s) * metres_per_microstep();
  const double r = s_.stepper.mm_per_rev * 1e-3 / (2.0 * kPi);
  const double mass = s_.platform_mass_kg + s_.structure.m1_kg + s_.structure.m2_kg;
  const double inertia = s_.stepper.rotor_inertia_kgm2 + mass * r * r;
  l.max_accel_mps2 = std::max(0.0, s_.stepper.holding_torque_Nm - s_.friction_N * r) * r / inertia;
  return l;
}

std::optional<std::string> ShakingTable::check_rate(double peak_speed_mps,
                                                    const std::string& what) const {
  const double rate = peak_speed_mps / metres_per_microstep();
  const double limit = std::min(s_.stepper.max_step_rate_hz, 1.0 / o_.tick_s);
  if (rate > limit)
    return what + " needs " + num(rate, 5) + " microsteps/s at its peak speed of " +
           num(peak_speed_mps) + " m/s; the step generator allows " + num(limit, 5);
  return std::nullopt;
}

std::optional<std::string> ShakingTable::validate(const scenario::SineStep& step) const {
  const std::string what =
      "sine " + num(step.frequency_hz) + " Hz, " + num(step.stroke_m * 1e3) + " mm";
  if (!(step.frequency_hz > 0.0)) return what + ": frequency must be > 0";
  if (!(step.stroke_m > 0.0)) return what + ": stroke must be > 0";
  if (!(step.cycles > 0.0)) return what + ": cycles must be > 0";
  if (!(step.ramp_s >= 0.0)) return what + ": ramp must be >= 0";
  if (step.stroke_m > s_.stroke_limit_m)
    return what + ": stroke exceeds the table's travel of " + num(s_.stroke_limit_m * 1e3) + " mm";
  // Peak speed of the ramped sine on a grid of 256 points per period (the ramp's own speed adds
  // at most pi A / (2 ramp) to A w, so the grid error is far below the limit's margin).
  const SineCommand c(step);
  const int n = std::max(256, static_cast<int>(std::ceil(256.0 * step.cycles)));
  double vmax = 0.0;
  for (int i = 0; i <= n; ++i)
    vmax = std::max(vmax, std::abs(c.velocity_mps(c.duration_s * i / n)));
  return check_rate(vmax, what);
}

std::optional<std::string> ShakingTable::validate(const io::TableCommand& command) const {
  const std::string what =
      "playback of " + (command.source.empty() ? std::string("a command") : command.source);
  if (command.x_m.size() < 2 || !(command.dt_s > 0.0)) return what + ": empty command";
  if (command.peak_abs_m > 0.5 * s_.stroke_limit_m)
    return what + ": peak displacement " + num(command.peak_abs_m * 1e3) +
           " mm exceeds the table's half travel of " + num(0.5 * s_.stroke_limit_m * 1e3) + " mm";
  double vmax = 0.0;
  for (std::size_t i = 1; i < command.x_m.size(); ++i)
    vmax = std::max(vmax, std::abs(command.x_m[i] - command.x_m[i - 1]) / command.dt_s);
  return check_rate(vmax, what);
}

template <class Command>
ShakeResult ShakingTable::simulate(const Command& command, double duration_s) const {
  const double dt = o_.tick_s;
  const double mass = s_.platform_mass_kg;
  StepperMotor motor(s_.stepper, mass, s_.friction_N, dt);
  TwoDofStructure structure(s_.structure, dt);
  const double step_m = motor.metres_per_microstep();
  const auto per_sample = std::max<long>(1, std::lround(1.0 / (o_.output_rate_hz * dt)));
  const auto ticks = static_cast<long>(std::ceil((duration_s + o_.settle_s) / dt));
  const hikz::Vec3 axis_n = o_.q_np * hikz::Vec3::UnitX();
  const hikz::Quat q_nb = (o_.q_np * o_.q_pb).normalized();

  ShakeResult r;
  const auto samples = static_cast<std::size_t>(ticks / per_sample + 1);
  r.imu.reserve(samples);
  r.platform.reserve(samples);
  auto record = [&](double t, double cmd) {
    const double x = motor.position_m(), v = motor.velocity_mps();
    hikz::MotionState m;
    m.t_s = t;
    m.p_n = axis_n * (x + structure.relative_position_m(1));
    m.v_n = axis_n * (v + structure.relative_velocity_mps(1));
    m.a_n = axis_n * structure.absolute_acceleration_mps2(1);
    m.q_nb = q_nb;
    r.imu.push_back(m);
    r.platform.push_back(
        {t, cmd, x, v, motor.acceleration_mps2(), x + structure.relative_position_m(1)});
  };
  record(0.0, 0.0);
  std::int64_t issued = 0;
  double cmd = 0.0;
  for (long k = 0; k < ticks; ++k) {
    const double t = static_cast<double>(k) * dt;
    // The generator issues, at the start of the tick, the pulses the command has reached by then.
    cmd = command.position_m(t);
    const auto target = static_cast<std::int64_t>(std::llround(cmd / step_m));
    motor.tick(target - issued, -structure.base_force_N());
    issued = target;
    structure.advance(motor.acceleration_mps2());
    if ((k + 1) % per_sample == 0)
      record(static_cast<double>(k + 1) * dt, command.position_m(t + dt));
  }
  r.stepper = motor.report();
  r.final_offset_m = motor.position_m() - static_cast<double>(issued) * step_m;
  return r;
}

namespace {
void fill_strokes(ShakeResult& r, double t0, double t1, double period) {
  std::vector<double> t, cmd, x, top;
  t.reserve(r.platform.size());
  for (std::size_t i = 0; i < r.platform.size(); ++i) {
    t.push_back(r.platform[i].t_s);
    cmd.push_back(r.platform[i].command_m);
    x.push_back(r.platform[i].x_m);
    top.push_back(r.platform[i].top_floor_m);
  }
  if (period > 0.0) {
    r.commanded_stroke_m = mean_cycle_pp(t, cmd, t0, t1, period, &r.steady_cycles);
    r.platform_stroke_m = mean_cycle_pp(t, x, t0, t1, period, &r.steady_cycles);
    r.structure_stroke_m = mean_cycle_pp(t, top, t0, t1, period, &r.steady_cycles);
  } else {
    r.commanded_stroke_m = whole_pp(cmd);
    r.platform_stroke_m = whole_pp(x);
    r.structure_stroke_m = whole_pp(top);
  }
}
}  // namespace

ShakeResult ShakingTable::run(const scenario::SineStep& step) const {
  if (auto why = validate(step)) throw std::invalid_argument(*why);
  const SineCommand c(step);
  ShakeResult r = simulate(c, c.duration_s);
  fill_strokes(r, c.ramp_s, c.duration_s - c.ramp_s, 1.0 / c.frequency_hz);
  return r;
}

ShakeResult ShakingTable::run(const io::TableCommand& command) const {
  if (auto why = validate(command)) throw std::invalid_argument(*why);
  const SampledCommand c{&command};
  ShakeResult r = simulate(c, command.duration_s());
  fill_strokes(r, 0.0, 0.0, 0.0);
  return r;
}

}  // namespace rig::tables
