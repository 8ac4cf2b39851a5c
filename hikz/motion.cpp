#include "hikz/motion.h"

#include <cmath>

namespace hikz {

Vec3 SiteEarth::omega_ie_n() const {
  if (!include_earth_rate) return Vec3::Zero();
  return earth_rate_radps * Vec3(std::cos(latitude_rad), 0.0, -std::sin(latitude_rad));
}

ImuSample ideal_imu(const MotionState& m, const SiteEarth& earth) {
  const Mat3 C_bn = m.q_nb.toRotationMatrix().transpose();
  const Vec3 w_ie_n = earth.omega_ie_n();
  const Vec3 g_n(0.0, 0.0, earth.gravity_mps2);
  ImuSample s;
  s.t_s = m.t_s;
  s.specific_force_b = C_bn * (m.a_n + 2.0 * w_ie_n.cross(m.v_n) - g_n);
  s.omega_b = m.omega_nb_b + C_bn * w_ie_n;
  return s;
}

}  // namespace hikz
