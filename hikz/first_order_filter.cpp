#include "hikz/first_order_filter.h"

namespace hikz {

double FirstOrderLowPass::step(double x, double dt_s) {
  if (!primed_) {
    y_ = x;
    primed_ = true;
    return y_;
  }
  const double gamma = dt_s / (rc_s_ + dt_s);  // eq. 2.91
  y_ += gamma * (x - y_);                      // eq. 2.90
  return y_;
}

double FirstOrderHighPass::step(double x, double dt_s) {
  if (!primed_) {
    x_prev_ = x;
    y_ = 0.0;
    primed_ = true;
    return y_;
  }
  const double gamma = rc_s_ / (rc_s_ + dt_s);  // eq. 2.93
  y_ = gamma * (y_ + x - x_prev_);
  x_prev_ = x;
  return y_;
}

const Vec3& GravityFilter::step(const Vec3& f_b) {
  if (!primed_) {
    g_b_ = f_b;
    primed_ = true;
    return g_b_;
  }
  g_b_ = lambda_ * g_b_ + (1.0 - lambda_) * f_b;  // eq. 2.72
  return g_b_;
}

}  // namespace hikz
