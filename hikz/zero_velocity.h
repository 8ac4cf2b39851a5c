#pragma once
// The thesis's zero-velocity and zero-angular-rate detectors.
//
//  - BandPassRestDetector: ZUPT (2.89-2.93) on |a_n| and ZARUT (2.94) on |omega_n|: the magnitude
//    passes a first-order low-pass then a high-pass-like accumulator; "at rest" when the magnitude
//    is not above the filtered value a* (the thesis's own rule, including its weakness).
//  - ZvobDetector: the thesis's contribution (3.1-3.3): a per-axis threshold zeta derived from a
//    rest sample of the run itself; "at rest" when every axis of the gravity-free n-frame
//    acceleration is within zeta.
#include <span>

#include "hikz/first_order_filter.h"
#include "hikz/types.h"

namespace hikz {

struct BandPassRestSettings {
  /// RC of the low-pass, s (eq. 2.91). The thesis gives no value; equal RCs make a* track the
  /// mean absolute deviation of the magnitude about its low-passed value.
  double rc_low_s = 0.1;
  /// RC of the high-pass, s (eq. 2.93).
  double rc_high_s = 0.1;
};

/// ZUPT (eq. 2.89-2.93) or ZARUT (eq. 2.94): feed the magnitude of a_n or omega_n.
class BandPassRestDetector {
 public:
  explicit BandPassRestDetector(const BandPassRestSettings& s = {}) : s_(s) {}
  /// Returns true when the body is at rest (|x| <= x*).
  bool step(double magnitude, double dt_s);
  double threshold() const { return x_star_; }

 private:
  BandPassRestSettings s_;
  FirstOrderLowPass lp_{s_.rc_low_s};  ///< eq. 2.90-2.91
  double x_star_ = 0.0;
  bool primed_ = false;
};

/// ZVOB threshold (eq. 3.1-3.3) from the gravity-free n-frame acceleration of a rest sample.
struct ZvobThreshold {
  double mu_epsilon = 0.0;   ///< mean of epsilon = |a_n| over the rest sample (3.1), m/s^2
  Vec3 s_a = Vec3::Zero();   ///< per-axis sample standard deviation of a_n (3.2), m/s^2
  Vec3 zeta = Vec3::Zero();  ///< zeta = mu_epsilon + s_a (3.3), m/s^2
};

/// Thesis eq. 3.1-3.3. Eq. 3.2 as printed subtracts the magnitude mean from each axis; we use the
/// per-axis deviation about the axis mean (docs/deviations.md). Throws EstimatorError when fewer
/// than 2 samples are given (the standard deviation is undefined).
ZvobThreshold zvob_threshold(std::span<const Vec3> a_n_rest);

/// ZVOB decision: at rest when |a_n,i| <= zeta_i on every axis.
inline bool zvob_at_rest(const ZvobThreshold& z, const Vec3& a_n) {
  return (a_n.cwiseAbs().array() <= z.zeta.array()).all();
}

}  // namespace hikz
