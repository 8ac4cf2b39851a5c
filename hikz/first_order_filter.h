#pragma once
// First-order filters: the RC low/high-pass of ZUPT (2.90-2.93) and the exponential gravity
// filter (2.72). Vector-valued where the thesis filters 3 axes at once.
#include "hikz/types.h"

namespace hikz {

/// y[n] = y[n-1] + gamma (x[n] - y[n-1]), gamma = dt / (RC + dt) (eq. 2.90-2.91).
class FirstOrderLowPass {
 public:
  explicit FirstOrderLowPass(double rc_s = 0.1) : rc_s_(rc_s) {}
  double step(double x, double dt_s);
  void reset(double y) {
    y_ = y;
    primed_ = true;
  }
  double value() const { return y_; }

 private:
  double rc_s_;
  double y_ = 0.0;
  bool primed_ = false;
};

/// y[n] = gamma (y[n-1] + x[n] - x[n-1]), gamma = RC / (RC + dt) (eq. 2.92-2.93 family).
class FirstOrderHighPass {
 public:
  explicit FirstOrderHighPass(double rc_s = 1.0) : rc_s_(rc_s) {}
  double step(double x, double dt_s);
  void reset() {
    y_ = 0.0;
    primed_ = false;
  }
  double value() const { return y_; }

 private:
  double rc_s_;
  double y_ = 0.0, x_prev_ = 0.0;
  bool primed_ = false;
};

/// Gravity filter, eq. 2.72: g_f[n] = L g_f[n-1] + (1 - L) a[n]; magnitude per the corrected 2.73.
class GravityFilter {
 public:
  explicit GravityFilter(double lambda = 0.99) : lambda_(lambda) {}
  const Vec3& step(const Vec3& specific_force_b);
  void reset(const Vec3& g_b) {
    g_b_ = g_b;
    primed_ = true;
  }
  const Vec3& value() const { return g_b_; }
  /// |g_f| = sqrt(gx^2 + gy^2 + gz^2) (the printed 2.73 squares the sum: erratum).
  double magnitude() const { return g_b_.norm(); }

 private:
  double lambda_;
  Vec3 g_b_ = Vec3::Zero();
  bool primed_ = false;
};

}  // namespace hikz
