#include "rig/kinematics/motion_profile.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace rig::kinematics {

MotionProfile::MotionProfile(double distance, double v_max, double a_max, ProfileShape shape)
    : d_(std::abs(distance)), sign_(distance < 0 ? -1.0 : 1.0), a_max_(a_max), shape_(shape) {
  if (!(v_max > 0) || !(a_max > 0))
    throw std::invalid_argument("motion profile needs v_max > 0 and a_max > 0");
  // The S-curve's raised-cosine pulse has mean a_max/2: it takes twice as long to reach a speed.
  const double a_mean = shape == ProfileShape::kTrapezoidal ? a_max : a_max / 2.0;
  v_peak_ = v_max;
  t_acc_ = v_max / a_mean;
  double d_acc = 0.5 * v_max * t_acc_;  // distance of one ramp (mean speed v/2 for both shapes)
  if (2.0 * d_acc > d_) {               // short move: a triangle (never reaches v_max)
    v_peak_ = std::sqrt(d_ * a_mean);
    t_acc_ = v_peak_ / a_mean;
    d_acc = d_ / 2.0;
  }
  t_flat_ = d_ > 0 ? (d_ - 2.0 * d_acc) / v_peak_ : 0.0;
  if (d_ == 0.0) t_acc_ = 0.0;
  t_total_ = 2.0 * t_acc_ + t_flat_;
}

ProfileSample MotionProfile::at(double t) const {
  ProfileSample p;
  if (t_total_ <= 0.0 || t <= 0.0) return p;
  if (t >= t_total_) {
    p.s = sign_ * d_;
    return p;
  }
  const double ta = t_acc_;
  // Ramp-up quantities at local time u in [0, ta].
  auto ramp = [&](double u, double& s, double& v, double& a) {
    if (shape_ == ProfileShape::kTrapezoidal) {
      const double am = v_peak_ / ta;
      a = am;
      v = am * u;
      s = 0.5 * am * u * u;
    } else {
      // a(u) = A (1 - cos(2 pi u / ta)) / 2 integrates to v_peak at u = ta with A = 2 v_peak / ta.
      const double A = 2.0 * v_peak_ / ta, w = 2.0 * std::numbers::pi / ta;
      a = A * (1.0 - std::cos(w * u)) / 2.0;
      v = A / 2.0 * (u - std::sin(w * u) / w);
      s = A / 2.0 * (u * u / 2.0 - (1.0 - std::cos(w * u)) / (w * w));
    }
  };
  double s, v, a;
  if (t < ta) {
    ramp(t, s, v, a);
  } else if (t < ta + t_flat_) {
    double s1, v1, a1;
    ramp(ta, s1, v1, a1);
    s = s1 + v_peak_ * (t - ta);
    v = v_peak_;
    a = 0.0;
  } else {
    // Deceleration mirrors the acceleration: s(t) = d - s_ramp(t_total - t).
    ramp(t_total_ - t, s, v, a);
    s = d_ - s;
    a = -a;
  }
  p.s = sign_ * s;
  p.v = sign_ * v;
  p.a = sign_ * a;
  return p;
}

}  // namespace rig::kinematics
