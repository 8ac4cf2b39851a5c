#pragma once
// A foot-mounted IMU walking a closed loop: what broke the table-made zero-velocity detector on
// the real OpenShoe walks (docs/real-data.md), made by the simulator so that a test sees it.
//
// Each stride is a stance followed by a swing. The stance is short (0.25 s by default) and not
// still: the heel strike that starts it rings the shoe (a decaying 40 Hz bounce, 10 g peak), and
// through it the foot rolls and sways slightly (tenths of a degree, a tenth of a millimetre: a few
// deg/s and tenths of m/s^2). The swing carries the foot 1.2 m forward and 0.1 m up, pitching it
// toe-down then heel-down by about 30 deg at up to ~500 deg/s. Halfway the walker pivots 180 deg
// on the spot, then walks back to where it started: the loop closes exactly.
//
// Every part is a closed-form function of time whose value and first two derivatives vanish at
// its ends, and velocity, acceleration and angular rate come from central differences of those
// functions, so the kinematics are consistent to ~1e-7. Use with synthetic::simulate().
#include <cmath>
#include <numbers>
#include <vector>

#include "hikz/motion.h"
#include "hikz/rotation.h"
#include "hikz/units.h"

namespace hikz::synthetic {

struct GaitSettings {
  double rest_s = 3.0;            ///< opening and closing rest
  int strides_each_way = 10;      ///< strides out, then the pivot, then as many back
  double stance_s = 0.25;         ///< a short stance (0.1-0.3 s on a walking foot)
  double swing_s = 0.75;          ///< swing duration
  double stride_m = 1.2;          ///< forward displacement per swing
  double lift_m = 0.10;           ///< highest point of the swing above the floor
  double swing_pitch_rad = 0.87;  ///< pitch excursion scale of the swing (peaks near 30 deg)
  /// Heel strike: a bounce of the sole that peaks at this acceleration, in g, rising over a
  /// quarter period of impact_hz and ringing down with impact_tau_s. The OpenShoe walk 30's
  /// strikes (MicroStrain 3DX-GX2, 250 Hz) peak at 3-5.7 g in a spike about 12 ms wide and ring
  /// by +-1 g for about 50 ms; the default keeps that time course at twice the largest peak.
  double impact_peak_g = 10.0;
  double impact_hz = 40.0;
  double impact_tau_s = 0.015;
  double sway_m = 1e-4;                       ///< stance sway amplitude (10 Hz)
  double roll_wobble_rad = 0.2 * kRadPerDeg;  ///< stance roll (6 Hz)
  double pivot_s = 2.0;                       ///< the 180 deg turn on the spot
};

class Gait {
 public:
  explicit Gait(GaitSettings s = {}) : s_(s) {
    stride_s_ = s_.stance_s + s_.swing_s;
    leg_s_ = s_.strides_each_way * stride_s_ + s_.stance_s;  // the last swing ends in a stance
    // Scale the bounce so that its acceleration peaks at impact_peak_g.
    double peak = 0.0;
    const double h = 1e-5;
    for (double u = h; u < 5.0 * s_.impact_tau_s; u += 1e-4) {
      peak = std::max(
          peak,
          std::abs(bounce_shape(u + h) - 2.0 * bounce_shape(u) + bounce_shape(u - h)) / (h * h));
    }
    impact_scale_ = peak > 0.0 ? s_.impact_peak_g * 9.80665 / peak : 0.0;
  }

  double duration_s() const { return 2.0 * s_.rest_s + 2.0 * leg_s_ + s_.pivot_s; }
  double path_length_m() const { return 2.0 * s_.strides_each_way * s_.stride_m; }
  /// True while the foot is on the ground (rests, stances, the pivot).
  bool on_ground(double t) const { return !in_swing(t); }
  /// True in a stance of the walk (not the rests, not the pivot, which turns the foot).
  bool in_stance(double t) const {
    const Phase ph = phase(t);
    return (ph.leg == 0 || ph.leg == 1) && !in_swing(t);
  }

  MotionState at(double t) const {
    constexpr double h = 1e-4;
    MotionState m;
    m.t_s = t;
    const Vec3 p0 = position(t), pm = position(t - h), pp = position(t + h);
    m.p_n = p0;
    m.v_n = (pp - pm) / (2.0 * h);
    m.a_n = (pp - 2.0 * p0 + pm) / (h * h);
    m.q_nb = attitude(t);
    const Quat dq = attitude(t - h).conjugate() * attitude(t + h);
    m.omega_nb_b = rotation_vector_from_quat(dq.normalized()) / (2.0 * h);
    return m;
  }

 private:
  static constexpr double kPi = std::numbers::pi;
  static double sq(double x) { return x * x; }

  /// Which phase t is in: leg 0 (out) or 1 (back), the stride index and the time into it.
  struct Phase {
    int leg = -1;  ///< -1 before, 2 after, 0/1 walking, 3 pivoting
    int stride = 0;
    double u = 0.0;      ///< time into the stride (stance first), s
    double pivot_u = 0;  ///< 0..1 through the pivot
  };
  Phase phase(double t) const {
    Phase ph;
    double x = t - s_.rest_s;
    if (x < 0.0) return ph;
    if (x < leg_s_) {
      ph.leg = 0;
    } else if (x < leg_s_ + s_.pivot_s) {
      ph.leg = 3;
      ph.pivot_u = (x - leg_s_) / s_.pivot_s;
      return ph;
    } else if (x < 2.0 * leg_s_ + s_.pivot_s) {
      ph.leg = 1;
      x -= leg_s_ + s_.pivot_s;
    } else {
      ph.leg = 2;
      return ph;
    }
    ph.stride = static_cast<int>(std::floor(x / stride_s_));
    ph.u = x - ph.stride * stride_s_;
    if (ph.stride >= s_.strides_each_way) {  // the closing stance of the leg
      ph.stride = s_.strides_each_way;
    }
    return ph;
  }
  bool in_swing(double t) const {
    const Phase ph = phase(t);
    return (ph.leg == 0 || ph.leg == 1) && ph.stride < s_.strides_each_way && ph.u >= s_.stance_s;
  }

  double heading(double t) const {
    const Phase ph = phase(t);
    if (ph.leg == 3) return kPi * (ph.pivot_u - std::sin(2.0 * kPi * ph.pivot_u) / (2.0 * kPi));
    return (ph.leg == 1 || ph.leg == 2) ? kPi : 0.0;
  }

  Vec3 position(double t) const {
    const Phase ph = phase(t);
    const double d = s_.stride_m, n = s_.strides_each_way;
    if (ph.leg == -1) return Vec3::Zero();
    if (ph.leg == 3) return Vec3(n * d, 0, 0);
    if (ph.leg == 2) return Vec3::Zero();
    const double dir = ph.leg == 0 ? 1.0 : -1.0;
    const double start = ph.leg == 0 ? 0.0 : n * d;
    double along = ph.stride * d, up = 0.0;
    Vec3 extra = Vec3::Zero();
    if (ph.u < s_.stance_s || ph.stride >= s_.strides_each_way) {
      // Stance: the heel strike's bounce (not on the first stance of a leg, which follows a rest
      // or the pivot), then sway.
      const double w = std::min(ph.u, s_.stance_s) / s_.stance_s;
      if (ph.stride > 0) {
        const double b = impact_scale_ * bounce_shape(ph.u);
        extra += Vec3(0.3 * b * dir, 0.0, b);  // the sole compresses and rebounds
      }
      const double env = sq(std::sin(kPi * w));
      extra += Vec3(0.0, s_.sway_m * env * std::sin(2.0 * kPi * 10.0 * ph.u), 0.0);
    } else {
      const double sw = (ph.u - s_.stance_s) / s_.swing_s;
      along += d * (sw - std::sin(2.0 * kPi * sw) / (2.0 * kPi));
      up = s_.lift_m * std::pow(std::sin(kPi * sw), 4);
    }
    return Vec3(start + dir * along, 0.0, -up) + extra;
  }

  Quat attitude(double t) const {
    const Phase ph = phase(t);
    double pitch = 0.0, roll = 0.0;
    if (ph.leg == 0 || ph.leg == 1) {
      if (ph.u < s_.stance_s || ph.stride >= s_.strides_each_way) {
        const double w = std::min(ph.u, s_.stance_s) / s_.stance_s;
        roll = s_.roll_wobble_rad * sq(std::sin(kPi * w)) * std::sin(2.0 * kPi * 6.0 * ph.u);
      } else {
        const double sw = (ph.u - s_.stance_s) / s_.swing_s;
        // toe down after toe-off, heel down before heel strike
        pitch = -s_.swing_pitch_rad * std::sin(2.0 * kPi * sw) * sq(std::sin(kPi * sw));
      }
    }
    return quat_from_euler(Vec3(roll, pitch, heading(t)));
  }

  /// The heel strike's displacement, up to scale: sin^4 starts with zero displacement, velocity
  /// and acceleration (the acceleration rises over a quarter period, as a sole's does, and the
  /// sampled specific force integrates to the true velocity; a step in it would not), then rings
  /// down.
  double bounce_shape(double u) const {
    if (u <= 0.0) return 0.0;
    const double x = std::sin(kPi * s_.impact_hz * u);
    return std::exp(-u / s_.impact_tau_s) * x * x * x * x;
  }

  GaitSettings s_;
  double stride_s_ = 1.0, leg_s_ = 1.0, impact_scale_ = 0.0;
};

}  // namespace hikz::synthetic
