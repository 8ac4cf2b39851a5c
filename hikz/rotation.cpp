#include "hikz/rotation.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hikz {

Mat3 dcm_from_euler(const Vec3& rpy) {
  const double cr = std::cos(rpy.x()), sr = std::sin(rpy.x());
  const double cp = std::cos(rpy.y()), sp = std::sin(rpy.y());
  const double cy = std::cos(rpy.z()), sy = std::sin(rpy.z());
  Mat3 C;
  C << cp * cy, sr * sp * cy - cr * sy, cr * sp * cy + sr * sy,  //
      cp * sy, sr * sp * sy + cr * cy, cr * sp * sy - sr * cy,   //
      -sp, sr * cp, cr * cp;
  return C;
}

Vec3 euler_from_dcm(const Mat3& C) {
  const double s = std::clamp(-C(2, 0), -1.0, 1.0);
  const double pitch = std::asin(s);
  // Near gimbal lock the roll and yaw are not separable: put everything into yaw.
  if (std::abs(C(2, 0)) > 1.0 - 1e-12) {
    const double yaw = std::atan2(-C(0, 1), C(1, 1));
    return {0.0, pitch, wrap_pi(yaw)};
  }
  const double roll = std::atan2(C(2, 1), C(2, 2));
  const double yaw = std::atan2(C(1, 0), C(0, 0));
  return {roll, std::atan2(-C(2, 0), std::hypot(C(2, 1), C(2, 2))), wrap_pi(yaw)};
}

Quat quat_from_dcm(const Mat3& C) {
  // Largest-component method: pick the biggest of 4 q_i^2 to divide by, for numerical safety.
  const double t = C.trace();
  const double q0sq = (1.0 + t) / 4.0;
  const double q1sq = (1.0 + 2.0 * C(0, 0) - t) / 4.0;
  const double q2sq = (1.0 + 2.0 * C(1, 1) - t) / 4.0;
  const double q3sq = (1.0 + 2.0 * C(2, 2) - t) / 4.0;
  double w, x, y, z;
  if (q0sq >= q1sq && q0sq >= q2sq && q0sq >= q3sq) {
    w = std::sqrt(q0sq);
    x = (C(2, 1) - C(1, 2)) / (4.0 * w);
    y = (C(0, 2) - C(2, 0)) / (4.0 * w);
    z = (C(1, 0) - C(0, 1)) / (4.0 * w);
  } else if (q1sq >= q2sq && q1sq >= q3sq) {
    x = std::sqrt(q1sq);
    w = (C(2, 1) - C(1, 2)) / (4.0 * x);
    y = (C(0, 1) + C(1, 0)) / (4.0 * x);
    z = (C(0, 2) + C(2, 0)) / (4.0 * x);
  } else if (q2sq >= q3sq) {
    y = std::sqrt(q2sq);
    w = (C(0, 2) - C(2, 0)) / (4.0 * y);
    x = (C(0, 1) + C(1, 0)) / (4.0 * y);
    z = (C(1, 2) + C(2, 1)) / (4.0 * y);
  } else {
    z = std::sqrt(q3sq);
    w = (C(1, 0) - C(0, 1)) / (4.0 * z);
    x = (C(0, 2) + C(2, 0)) / (4.0 * z);
    y = (C(1, 2) + C(2, 1)) / (4.0 * z);
  }
  Quat q(w, x, y, z);
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // canonical sign: w >= 0
  return q.normalized();
}

Quat quat_from_euler(const Vec3& rpy) {
  const Eigen::AngleAxisd rz(rpy.z(), Vec3::UnitZ()), ry(rpy.y(), Vec3::UnitY()),
      rx(rpy.x(), Vec3::UnitX());
  Quat q = rz * ry * rx;
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return q;
}

Vec3 euler_from_quat(const Quat& q) { return euler_from_dcm(q.normalized().toRotationMatrix()); }

Mat3 skew(const Vec3& a) {
  Mat3 S;
  S << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return S;
}

Mat3 euler_rate_matrix(double roll, double pitch) {
  const double sr = std::sin(roll), cr = std::cos(roll);
  const double tp = std::tan(pitch), secp = 1.0 / std::cos(pitch);
  Mat3 J;
  J << 1.0, sr * tp, cr * tp, 0.0, cr, -sr, 0.0, sr * secp, cr * secp;
  return J;
}

Quat quat_from_rotation_vector(const Vec3& theta) {
  const double angle = theta.norm();
  if (angle < 1e-8) {
    // Second-order series keeps unit norm to ~1e-16 for tiny angles.
    Quat q(1.0 - angle * angle / 8.0, 0.5 * theta.x(), 0.5 * theta.y(), 0.5 * theta.z());
    return q.normalized();
  }
  const double s = std::sin(angle / 2.0) / angle;
  return Quat(std::cos(angle / 2.0), s * theta.x(), s * theta.y(), s * theta.z());
}

Vec3 rotation_vector_from_quat(const Quat& q_in) {
  Quat q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double vn = q.vec().norm();
  if (vn < 1e-12) return 2.0 * q.vec();
  const double angle = 2.0 * std::atan2(vn, q.w());
  return q.vec() * (angle / vn);
}

double wrap_pi(double a) {
  constexpr double kPi = std::numbers::pi;
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0) a += 2.0 * kPi;
  return a - kPi;
}

}  // namespace hikz
