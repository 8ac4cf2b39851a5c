#pragma once
// The kinematic state of a body at one instant, and the ideal IMU that would measure it.
//
// This is the bridge between ground truth and sensors: motion tables (rig/) produce MotionState,
// sensor models add errors to ideal_imu(), and tests build analytic motions from it.
#include "hikz/types.h"

namespace hikz {

struct MotionState {
  double t_s = 0.0;
  Vec3 p_n = Vec3::Zero();         ///< position relative to the start, NED, m
  Vec3 v_n = Vec3::Zero();         ///< velocity, m/s
  Vec3 a_n = Vec3::Zero();         ///< acceleration relative to the local level frame, m/s^2
  Quat q_nb = Quat::Identity();    ///< attitude, body to NED
  Vec3 omega_nb_b = Vec3::Zero();  ///< angular rate of b relative to n, in b, rad/s
};

/// Earth effects seen by a strapdown IMU at a fixed site (transport rate is zero on a bench).
struct SiteEarth {
  double gravity_mps2 = 9.80665;
  double latitude_rad = 0.0;
  double earth_rate_radps = 7.292115e-5;
  bool include_earth_rate = true;
  /// Earth rate in NED: Omega [cos(lat), 0, -sin(lat)].
  Vec3 omega_ie_n() const;
};

/// Error-free accelerometer and gyroscope readings for a motion state:
///   f_b = C_bn (a_n + 2 omega_ie_n x v_n - g_n),  g_n = [0, 0, g]
///   omega_ib_b = omega_nb_b + C_bn omega_ie_n
ImuSample ideal_imu(const MotionState& m, const SiteEarth& earth);

}  // namespace hikz
