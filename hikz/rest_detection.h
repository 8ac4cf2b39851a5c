#pragma once
// Finding a rest window in a recording that does not say where the body was still: the rest
// that the thesis's thresholds (ZVOB's zeta, the yaw threshold, the initial attitude, the gyro
// bias) are derived from. Pure: samples in, an interval out.
#include <optional>
#include <span>

#include "hikz/pipelines.h"
#include "hikz/types.h"

namespace hikz {

/// Settings of the rest-window detector. Device-independent: "quiet" is judged against the
/// quietest window of the recording itself, so no noise density has to be known.
struct RestDetectorSettings {
  double window_s = 1.0;                ///< sliding window length
  std::size_t min_window_samples = 10;  ///< windows with fewer samples (gaps) are not judged
  /// A window is quiet when the standard deviations of |f_b| and |omega_b| in it are at most
  /// quiet_factor times the smallest ones over the recording (the noise floor)...
  double quiet_factor = 3.0;
  /// ...but never stricter than these (a quantised sensor can have a floor near zero)...
  double accel_std_floor_mps2 = 0.005;
  double gyro_std_floor_radps = 0.0005;
  /// ...and never looser than these (a recording without any rest must not find one).
  double accel_std_max_mps2 = 0.2;
  double gyro_std_max_radps = 0.02;
  /// The earliest quiet interval at least this long is taken; when none is, the longest.
  double preferred_min_duration_s = 2.0;
};

/// What the detector found: the interval, and the thresholds it judged with.
struct DetectedRest {
  TimeInterval interval;  ///< [first, last] sample time of the quiet run, s
  double accel_std_threshold_mps2 = 0.0;
  double gyro_std_threshold_radps = 0.0;
  std::size_t samples = 0;  ///< IMU samples inside the interval
};

/// The rest window of a recording (samples in time order): the union of the sliding windows in
/// which both the accelerometer norm and the gyroscope norm vary no more than the noise floor
/// allows, split into maximal runs; the earliest run of at least preferred_min_duration_s is
/// returned (initial attitude and biases are wanted at the start), else the longest run.
/// std::nullopt when no window is quiet. The norms make the test independent of orientation
/// and of a constant gyro bias; a turn at a perfectly constant rate would also look quiet.
std::optional<DetectedRest> detect_rest_window(std::span<const ImuSample> imu,
                                               const RestDetectorSettings& settings = {});

}  // namespace hikz
