#pragma once
// 1-D motion profiles that a table controller executes between two rests: distance s(t),
// speed, acceleration. Trapezoidal (limited speed and acceleration) and S-curve (also limited
// jerk, with sine-shaped acceleration ramps), both starting and ending at rest.
namespace rig::kinematics {

struct ProfileSample {
  double s = 0.0;  ///< distance travelled (m or rad)
  double v = 0.0;  ///< speed
  double a = 0.0;  ///< acceleration
};

enum class ProfileShape { kTrapezoidal, kSCurve };

/// A rest-to-rest move of `distance` (signed) with |v| <= v_max and |a| <= a_max. The S-curve
/// replaces each constant-acceleration phase by a raised-cosine acceleration pulse with the same
/// peak a_max (jerk bounded by pi a_max / (2 t_a)); speed and distance limits are still met.
class MotionProfile {
 public:
  MotionProfile(double distance, double v_max, double a_max, ProfileShape shape);
  ProfileSample at(double t) const;
  double duration() const { return t_total_; }
  double distance() const { return sign_ * d_; }
  /// Peak speed actually reached (v_max, or lower for a short move).
  double peak_speed() const { return v_peak_; }

 private:
  double d_, sign_, a_max_, v_peak_ = 0.0, t_acc_ = 0.0, t_flat_ = 0.0, t_total_ = 0.0;
  ProfileShape shape_;
};

}  // namespace rig::kinematics
