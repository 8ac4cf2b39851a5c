#pragma once
// The common estimator interface: timestamped samples in, timestamped estimates out.
//
// Every pipeline (strapdown, ikz, ikz_cf, hikz, eskf) derives from Estimator. The base class
// owns input checking (NaN/Inf, time going backwards, gaps, a silent magnetometer) so that every
// pipeline reacts to bad input the same way: a flag in the output, never a crash.
#include <limits>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "hikz/types.h"

namespace hikz {

/// Where the run happens: what the environment models (rig side) tell the estimators.
struct NavigationContext {
  double latitude_rad = 0.0;
  double height_m = 0.0;
  double gravity_mps2 = 9.80665;          ///< local gravity magnitude at the site, m/s^2
  double earth_rate_radps = 7.292115e-5;  ///< WGS-84 Earth rotation rate, rad/s
  double declination_rad = 0.0;           ///< magnetic declination (east positive), from WMM
  double inclination_rad = 0.0;           ///< magnetic inclination (down positive), from WMM
  double field_strength_T = 0.0;          ///< total geomagnetic intensity, T (0 = unknown)
};

/// Samples taken while the body was known to be at rest (the start of every thesis experiment).
/// Thresholds that the thesis derives from a rest sample (ZVOB's zeta, the yaw threshold, the
/// initial attitude, the gyro bias) come from here, never from constants.
struct RestWindow {
  std::span<const ImuSample> imu;
  std::span<const MagSample> mag;
};

/// Thrown for a caller's mistake that makes estimation impossible (e.g. an empty rest window).
class EstimatorError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Settings for the input gate every pipeline shares.
struct InputGateSettings {
  double gap_factor = 5.0;     ///< a step longer than gap_factor * nominal dt is a gap
  double mag_timeout_s = 0.5;  ///< no magnetometer sample for this long: kFlagNoMagnetometer
};

class Estimator {
 public:
  virtual ~Estimator() = default;
  Estimator() = default;
  Estimator(const Estimator&) = delete;
  Estimator& operator=(const Estimator&) = delete;

  /// Pipeline name as selectable on the command line ("ikz", "hikz", ...).
  virtual std::string_view name() const = 0;

  /// Must be called once before any sample. Throws EstimatorError when the rest window is empty.
  void initialise(const NavigationContext& ctx, const RestWindow& rest);

  /// Feeds one accelerometer+gyroscope sample and returns the estimate at its time.
  /// An invalid sample (non-finite, or not after the previous one) is ignored: the previous
  /// estimate is returned with kFlagInvalidInput.
  Estimate add_imu(const ImuSample& s);

  /// Feeds one magnetometer sample (its own, slower rate). Invalid samples are ignored and
  /// counted; the next estimate carries kFlagMagRejected.
  void add_mag(const MagSample& s);

  /// Offline pass over the whole track after the last sample (e.g. RTS smoothing). The default
  /// leaves the forward estimates as they are.
  virtual void finish(std::vector<Estimate>& /*track*/) {}

  /// Nominal IMU sample period, from the rest window.
  double nominal_dt_s() const { return nominal_dt_s_; }
  const NavigationContext& context() const { return ctx_; }
  std::size_t rejected_imu_samples() const { return rejected_imu_; }
  std::size_t rejected_mag_samples() const { return rejected_mag_; }

  InputGateSettings gate;

 protected:
  /// Pipeline-specific initialisation from the rest window (already checked non-empty).
  virtual void on_initialise(const RestWindow& rest) = 0;
  /// One valid sample with its step dt_s (> 0). Returns the estimate at s.t_s; the base adds
  /// the gate's flags.
  virtual Estimate on_imu(const ImuSample& s, double dt_s) = 0;
  /// One valid magnetometer sample. Returns false when the pipeline rejected it.
  virtual bool on_mag(const MagSample& /*s*/) { return true; }
  /// True when the pipeline wants magnetometer aiding (for kFlagNoMagnetometer).
  virtual bool uses_magnetometer() const { return false; }

  double last_mag_time_s() const { return last_mag_t_; }

 private:
  NavigationContext ctx_{};
  bool initialised_ = false;
  double nominal_dt_s_ = 0.002;
  double last_imu_t_ = std::numeric_limits<double>::quiet_NaN();
  double last_mag_t_ = std::numeric_limits<double>::quiet_NaN();
  double first_imu_t_ = std::numeric_limits<double>::quiet_NaN();
  bool mag_rejected_pending_ = false;
  std::size_t rejected_imu_ = 0, rejected_mag_ = 0;
  Estimate last_{};
};

/// True when every component is finite.
inline bool all_finite(const Vec3& v) { return v.allFinite(); }

}  // namespace hikz
