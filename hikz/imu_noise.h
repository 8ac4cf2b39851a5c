#pragma once
// IMU noise figures and the conversions between datasheet densities, per-sample deviations and
// the continuous-time process noise of a Kalman filter.
//
// A datasheet "noise spectral density" N is one-sided: the RMS noise in a band B is N * sqrt(B)
// (MPU-9250: 0.01 deg/s/sqrt(Hz) and "0.1 deg/s-rms at 92 Hz" agree). Sampled at f_s with the
// noise filling the Nyquist band, each sample has sigma = N * sqrt(f_s / 2), and the two-sided
// power spectral density that drives a random walk (what a Kalman filter's Q integrates) is
// N^2 / 2. With a digital low-pass narrower than f_s / 2 the per-sample sigma is smaller;
// estimating it from a rest window (zero_velocity_glrt.h) captures that.
#include <cmath>
#include <numbers>

namespace hikz {

/// Standard deviation of one sample of white noise of one-sided density N, sampled at rate_hz.
inline double per_sample_sigma(double one_sided_density, double rate_hz) {
  return one_sided_density * std::sqrt(rate_hz / 2.0);
}

/// Two-sided PSD (the q of dx/dt = w, E[w(t) w(s)] = q delta(t - s)) of a one-sided density.
inline double two_sided_psd(double one_sided_density) {
  return one_sided_density * one_sided_density / 2.0;
}

/// InvenSense MPU-9250 datasheet figures (PS-MPU-9250A-01 rev. 1.1, tables 1-2), in SI.
namespace mpu9250 {
inline constexpr double kStandardGravity = 9.80665;
inline constexpr double kDegToRad = std::numbers::pi / 180.0;
/// Accelerometer noise power spectral density: 300 ug/sqrt(Hz).
inline constexpr double kAccelNoiseDensity = 300e-6 * kStandardGravity;  // m/s^2/sqrt(Hz)
/// Gyroscope rate noise spectral density: 0.01 deg/s/sqrt(Hz).
inline constexpr double kGyroNoiseDensity = 0.01 * kDegToRad;  // rad/s/sqrt(Hz)
/// Accelerometer zero-g initial tolerance, X and Y: +-60 mg (Z: +-80 mg).
inline constexpr double kAccelZeroGTolerance = 60e-3 * kStandardGravity;  // m/s^2
/// Gyroscope initial zero-rate-output tolerance: +-5 deg/s.
inline constexpr double kGyroZroTolerance = 5.0 * kDegToRad;  // rad/s
/// One LSB at the most sensitive full scales (+-2 g: 16384 LSB/g; +-250 deg/s: 131 LSB/(deg/s)).
inline constexpr double kAccelLsb = kStandardGravity / 16384.0;  // m/s^2
inline constexpr double kGyroLsb = kDegToRad / 131.0;            // rad/s
/// Sample rates of the thesis set-up (ch. 4): accel/gyro every 2 ms, magnetometer every 10 ms.
inline constexpr double kImuRateHz = 500.0;
inline constexpr double kMagRateHz = 100.0;
}  // namespace mpu9250

/// Quantisation noise of a uniform quantiser of step lsb: lsb / sqrt(12). No real sample stream
/// is quieter, so it floors noise estimates from (possibly synthetic, noise-free) rest windows.
inline double quantisation_sigma(double lsb) { return lsb / std::sqrt(12.0); }

}  // namespace hikz
