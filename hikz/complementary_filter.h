#pragma once
// Complementary filter of IKZ/CF (thesis 2.74-2.75, paper eqs. 16-17).
#include "hikz/types.h"

namespace hikz {

/// Roll and pitch of the body from the specific force at rest (gravity only), rad.
/// Eq. 2.74 row 1 divides by sqrt(ax^2 + az^2), which equals the ZYX roll only at zero pitch; we
/// use the exact ZYX form atan2(-f_y, -f_z) (docs/deviations.md). Row 3 of 2.74 is the tilt from
/// vertical, not a yaw: the accelerometer cannot see yaw, so it is not returned.
Vec3 tilt_from_specific_force(const Vec3& f_b);

/// Where the accelerometer attitude of the filter comes from.
enum class CfReference {
  kInitialOnly,  ///< thesis 3.3: computed once from the rest window, then blended every sample
  kEverySample,  ///< the classic filter: accelerometer tilt from every sample
};

struct ComplementarySettings {
  double alpha = 0.8;  ///< weight of the gyro attitude (thesis: 0.8)
  CfReference reference = CfReference::kInitialOnly;
};

/// sigma_f = alpha sigma + (1 - alpha) sigma_g on roll and pitch (eq. 2.75); yaw is left to the
/// gyro.
inline Vec3 complementary_blend(const Vec3& rpy_gyro, const Vec3& rpy_accel, double alpha) {
  Vec3 out = rpy_gyro;
  out.head<2>() = alpha * rpy_gyro.head<2>() + (1.0 - alpha) * rpy_accel.head<2>();
  return out;
}

}  // namespace hikz
