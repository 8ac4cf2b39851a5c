#include "hikz/zero_velocity.h"

#include <cmath>

#include "hikz/estimator.h"

namespace hikz {

bool BandPassRestDetector::step(double magnitude, double dt_s) {
  const double lp_prev = lp_.value();
  lp_.step(magnitude, dt_s);  // eq. 2.90-2.91 (primed with the first magnitude)
  if (!primed_) {
    x_star_ = 0.0;
    primed_ = true;
    return false;
  }
  const double gamma_hp = s_.rc_high_s / (s_.rc_high_s + dt_s);                         // eq. 2.93
  x_star_ = std::abs(gamma_hp * x_star_ + gamma_hp * std::abs(lp_.value() - lp_prev));  // eq. 2.92
  return magnitude <= x_star_;
}

ZvobThreshold zvob_threshold(std::span<const Vec3> a) {
  if (a.size() < 2)
    throw EstimatorError("ZVOB: the rest sample needs at least 2 readings (eq. 3.2)");
  const double n = static_cast<double>(a.size());
  ZvobThreshold z;
  Vec3 mean = Vec3::Zero();
  for (const Vec3& x : a) {
    z.mu_epsilon += x.norm();  // eq. 3.1
    mean += x;
  }
  z.mu_epsilon /= n;
  mean /= n;
  Vec3 ss = Vec3::Zero();
  for (const Vec3& x : a) ss += (x - mean).cwiseAbs2();
  z.s_a = (ss / (n - 1.0)).cwiseSqrt();           // eq. 3.2 (per-axis deviation)
  z.zeta = Vec3::Constant(z.mu_epsilon) + z.s_a;  // eq. 3.3
  return z;
}

}  // namespace hikz
