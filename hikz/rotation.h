#pragma once
// Rotations: DCM, quaternion and ZYX Euler angles (thesis 2.36-2.50, appended chapter eqs. 9-24).
//
// Euler angles are roll phi (about x), pitch theta (about y), yaw psi (about z), applied as
// C_nb = Rz(psi) * Ry(theta) * Rx(phi). Printed eq. 2.49 has typos; this is the standard form,
// tested against quaternion rotation.
#include "hikz/types.h"

namespace hikz {

/// C_nb from roll, pitch, yaw (rad).
Mat3 dcm_from_euler(const Vec3& rpy);
/// Roll, pitch, yaw (rad) from C_nb. At |pitch| = 90 deg roll is set to 0 and yaw absorbs it.
Vec3 euler_from_dcm(const Mat3& C_nb);
/// Unit quaternion from a DCM with the largest-component method (appended chapter, eqs. 9-24).
Quat quat_from_dcm(const Mat3& C_nb);
Quat quat_from_euler(const Vec3& rpy);
Vec3 euler_from_quat(const Quat& q_nb);
/// Skew-symmetric matrix: skew(a) * b = a x b.
Mat3 skew(const Vec3& a);
/// Euler-rate matrix J of eq. 2.57: rpy_dot = J(roll, pitch) * omega_b. Singular at pitch 90 deg.
Mat3 euler_rate_matrix(double roll, double pitch);
/// Rotation vector (axis * angle, rad) to quaternion, exact for any angle.
Quat quat_from_rotation_vector(const Vec3& theta);
/// Quaternion to rotation vector (axis * angle), angle in [0, pi].
Vec3 rotation_vector_from_quat(const Quat& q);
/// Wraps an angle to (-pi, pi].
double wrap_pi(double angle);

}  // namespace hikz
