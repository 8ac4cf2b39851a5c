#include "hikz/complementary_filter.h"

#include <cmath>

namespace hikz {

Vec3 tilt_from_specific_force(const Vec3& f_b) {
  // At rest f_b = C_bn [0, 0, -g] = g [sin(theta), -sin(phi)cos(theta), -cos(phi)cos(theta)].
  const double roll = std::atan2(-f_b.y(), -f_b.z());
  const double pitch = std::atan2(f_b.x(), std::hypot(f_b.y(), f_b.z()));
  return {roll, pitch, 0.0};
}

}  // namespace hikz
