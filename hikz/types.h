#pragma once
// Samples in, estimates out: the data types every estimator shares.
//
// Conventions (docs/conventions.md): navigation frame n is NED (x North, y East, z Down),
// body frame b is FRD (x forward, y right, z down). SI units everywhere: s, m, m/s, m/s^2,
// rad, rad/s, tesla. C_nb maps body vectors to navigation vectors: v_n = C_nb * v_b.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace hikz {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

/// One accelerometer + gyroscope reading, already in the body frame and in SI units.
struct ImuSample {
  double t_s = 0.0;  ///< sample time, s (any epoch; strictly increasing)
  Vec3 specific_force_b =
      Vec3::Zero();             ///< accelerometer: specific force f_b, m/s^2 (+g up at rest)
  Vec3 omega_b = Vec3::Zero();  ///< gyroscope: angular rate of b w.r.t. inertial space, rad/s
};

/// One magnetometer reading in the body frame.
struct MagSample {
  double t_s = 0.0;         ///< sample time, s (same epoch as the IMU)
  Vec3 m_b = Vec3::Zero();  ///< magnetic flux density, T
};

/// Flags attached to every estimate (what the aiding did at that sample).
enum EstimateFlag : std::uint32_t {
  kFlagNone = 0,
  kFlagStance = 1u << 0,          ///< zero-velocity detector: body at rest (ZUPT/ZVOB/GLRT)
  kFlagStill = 1u << 1,           ///< zero-angular-rate detector: body not rotating (ZARUT)
  kFlagYawCorrection = 1u << 2,   ///< yaw taken from / corrected by magnetometer heading
  kFlagMagRejected = 1u << 3,     ///< magnetometer sample rejected (magnitude/dip/timeout)
  kFlagTimeGap = 1u << 4,         ///< a gap in IMU timestamps preceded this sample
  kFlagInvalidInput = 1u << 5,    ///< the input sample was NaN/Inf or went back in time; ignored
  kFlagNoMagnetometer = 1u << 6,  ///< magnetometer aiding wanted but no sample has arrived
  kFlagSmoothed = 1u << 7,        ///< value revised by a backward (RTS) pass
  kFlagVibration =
      1u << 8,  ///< zero-mean-velocity update over a window of vibration in place (eskf)
};

/// Names of the flags, in bit order, for CSV headers and reports.
inline constexpr const char* kFlagNames[] = {"stance",          "still",    "yaw_correction",
                                             "mag_rejected",    "time_gap", "invalid_input",
                                             "no_magnetometer", "smoothed", "vibration"};
inline constexpr int kFlagCount = 9;

/// A navigation solution at one instant.
struct Estimate {
  double t_s = 0.0;
  Vec3 p_n = Vec3::Zero();       ///< position of the IMU in n relative to its start, m
  Vec3 v_n = Vec3::Zero();       ///< velocity in n, m/s
  Quat q_nb = Quat::Identity();  ///< attitude: rotates body vectors into n
  Vec3 rpy = Vec3::Zero();       ///< roll, pitch, yaw (ZYX Euler of C_nb), rad; yaw in (-pi, pi]
  std::uint32_t flags = kFlagNone;
};

}  // namespace hikz
