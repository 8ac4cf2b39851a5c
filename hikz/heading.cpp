#include "hikz/heading.h"

#include <cmath>

#include "hikz/rotation.h"

namespace hikz {

Vec3 level_magnetic_field(const Vec3& m_b, double roll_rad, double pitch_rad) {
  // With C_nb = Rz(yaw) Ry(pitch) Rx(roll), the yaw-free level frame sees
  // m_h = Rz(yaw)^T C_nb m_b = Ry(pitch) Rx(roll) m_b, written out so that it does not depend
  // on dcm_from_euler (which the tests use as the oracle).
  const double cr = std::cos(roll_rad), sr = std::sin(roll_rad);
  const double cp = std::cos(pitch_rad), sp = std::sin(pitch_rad);
  const double yz = sr * m_b.y() + cr * m_b.z();  // z of Rx(roll) m_b
  return {cp * m_b.x() + sp * yz, cr * m_b.y() - sr * m_b.z(), -sp * m_b.x() + cp * yz};
}

double heading_from_magnetometer(const Vec3& m_b, double roll_rad, double pitch_rad,
                                 double declination_rad) {
  return heading_from_level_field(level_magnetic_field(m_b, roll_rad, pitch_rad), declination_rad);
}

double heading_from_level_field(const Vec3& m_h, double declination_rad) {
  // m_h = Rz(yaw)^T (H cos D, H sin D, Z): its y is -H sin(yaw - D), its x H cos(yaw - D), so
  // atan2(-m_y, m_x) is the magnetic heading and the declination is added to the angle
  // (corrected thesis eq. 2.58, which adds it to m_y). A zero horizontal field gives 0 + D.
  return wrap_pi(std::atan2(-m_h.y(), m_h.x()) + declination_rad);
}

}  // namespace hikz
