#include "hikz/yaw_correction.h"

#include <algorithm>
#include <cmath>

#include "hikz/rotation.h"

namespace hikz {

double YawCorrection::step(double t, double yaw_gyro, double heading) {
  const double discrepancy = std::abs(wrap_pi(yaw_gyro - heading));
  if (!active_) {
    if (discrepancy >= mu_) {  // drift reached the threshold: n_t1
      active_ = true;
      t1_ = t;
      ++windows_;
    }
  } else if (discrepancy < mu_ && t - t1_ >= std::max(window_s_, s_.min_window_s)) {
    // The gyro agrees with the compass again (n_tf) and the window has lasted at least |n_t2|.
    active_ = false;
    window_s_ = t - t1_;  // |n_t2| = |n_t1 - n_tf| (eq. 3.5) bounds the next window
  }
  return active_ ? heading : yaw_gyro;  // eq. 3.6
}

}  // namespace hikz
