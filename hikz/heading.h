#pragma once
// Tilt-compensated magnetic heading with declination (corrected thesis eq. 2.58).
#include "hikz/types.h"

namespace hikz {

/// Field rotated to the local level frame using roll and pitch only (yaw-free), NED axes.
Vec3 level_magnetic_field(const Vec3& m_b, double roll_rad, double pitch_rad);

/// True heading from a field already levelled (level_magnetic_field), rad in (-pi, pi].
double heading_from_level_field(const Vec3& m_level, double declination_rad);

/// True heading (yaw of the body x axis from true North, east positive), rad in (-pi, pi]:
///   H_c = atan2(-m_y_h, m_x_h) + declination  (thesis 2.58 adds delta to m_y: erratum).
double heading_from_magnetometer(const Vec3& m_b, double roll_rad, double pitch_rad,
                                 double declination_rad);

}  // namespace hikz
