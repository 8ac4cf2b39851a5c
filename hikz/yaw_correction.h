#pragma once
// HIKZ yaw correction (thesis 3.4-3.6): replace the gyro yaw by the compass heading H_c while
// the two disagree by more than a threshold derived from the run's rest window.
#include <cstdint>

namespace hikz {

struct YawCorrectionSettings {
  /// Shortest correction window, s: the thesis bounds the window with n_t2 = n_t1 - n_tf (3.5),
  /// whose sign is suspect; we use |n_t2| from the previous window, never shorter than this.
  double min_window_s = 0.1;
};

/// State machine of fig. 3.6.
class YawCorrection {
 public:
  explicit YawCorrection(const YawCorrectionSettings& s = {}) : s_(s) {}
  /// mu_{phi,theta} = |mean(roll) + mean(pitch)| over the rest window (eq. 3.4), rad.
  void set_threshold(double mu_phi_theta_rad) { mu_ = mu_phi_theta_rad; }
  double threshold() const { return mu_; }
  /// Given the gyro-propagated yaw and the compass heading at time t_s, returns the yaw to use
  /// (H_c inside a correction window, eq. 3.6; the gyro yaw otherwise) and sets active().
  double step(double t_s, double yaw_gyro_rad, double heading_rad);
  bool active() const { return active_; }
  std::uint32_t windows() const { return windows_; }

 private:
  YawCorrectionSettings s_;
  double mu_ = 0.0;
  bool active_ = false;
  double t1_ = 0.0, window_s_ = 0.0;
  std::uint32_t windows_ = 0;
};

}  // namespace hikz
