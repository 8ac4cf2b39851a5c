#include "hikz/rotation.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "hikz/units.h"

using namespace hikz;
using hikz::kRadPerDeg;

TEST(Rotation, EulerDcmQuaternionRoundTripsOverAGridIncludingPitchNear90) {
  for (double roll = -175; roll <= 180; roll += 35)
    for (double pitch : {-89.999, -89.9, -60.0, -30.0, 0.0, 30.0, 60.0, 89.9, 89.999})
      for (double yaw = -170; yaw <= 180; yaw += 40) {
        const Vec3 rpy(roll * kRadPerDeg, pitch * kRadPerDeg, yaw * kRadPerDeg);
        const Mat3 C = dcm_from_euler(rpy);
        const Quat q = quat_from_dcm(C);
        // GIVEN a DCM from Euler angles WHEN converted to a quaternion and back THEN equal
        EXPECT_LT((q.toRotationMatrix() - C).norm(), 1e-12);
        EXPECT_LT((quat_from_euler(rpy).toRotationMatrix() - C).norm(), 1e-12);
        // Euler angles are recovered; near 90 deg pitch roll and yaw couple, so compare DCMs.
        const Vec3 back = euler_from_dcm(C);
        EXPECT_LT((dcm_from_euler(back) - C).norm(), 1e-9) << roll << " " << pitch << " " << yaw;
        if (std::abs(pitch) < 89.0) {
          EXPECT_NEAR(wrap_pi(back.x() - rpy.x()), 0.0, 1e-12);
          EXPECT_NEAR(back.y(), rpy.y(), 1e-12);
          EXPECT_NEAR(wrap_pi(back.z() - rpy.z()), 0.0, 1e-12);
        }
      }
}

TEST(Rotation, DcmMatchesQuaternionRotationOfRandomVectors) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 1000; ++i) {
    const Quat q = Quat(u(rng), u(rng), u(rng), u(rng)).normalized();
    const Vec3 v(u(rng), u(rng), u(rng));
    const Mat3 C = dcm_from_euler(euler_from_quat(q));
    const Vec3 via_quat = q * v;  // q v q*
    EXPECT_LT((C * v - via_quat).norm(), 1e-12);
    EXPECT_LT(
        (quat_from_dcm(q.toRotationMatrix()).toRotationMatrix() - q.toRotationMatrix()).norm(),
        1e-12);
  }
}

TEST(Rotation, RotationVectorRoundTripsAndHandlesTinyAngles) {
  for (const Vec3& theta : {Vec3(1e-12, 0, 0), Vec3(0.1, -0.2, 0.3), Vec3(0, 0, 3.1)}) {
    const Quat q = quat_from_rotation_vector(theta);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_LT((rotation_vector_from_quat(q) - theta).norm(), 1e-12);
  }
}

TEST(Rotation, EulerRateMatrixMatchesNumericalDerivativeOfTheDcm) {
  // GIVEN an attitude and a body rate WHEN rpy advances by J * omega * h THEN C advances by C
  // skew(omega) h
  const Vec3 rpy(0.3, -0.4, 1.1), omega_b(0.2, -0.5, 0.7);
  const double h = 1e-6;
  const Mat3 C0 = dcm_from_euler(rpy);
  const Mat3 C1 = dcm_from_euler(rpy + euler_rate_matrix(rpy.x(), rpy.y()) * omega_b * h);
  const Mat3 expected = C0 * skew(omega_b);
  EXPECT_LT(((C1 - C0) / h - expected).norm(), 1e-5);
}

TEST(Rotation, WrapPiMapsIntoTheHalfOpenInterval) {
  EXPECT_NEAR(wrap_pi(3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_pi(-std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_pi(0.5), 0.5, 1e-15);
  EXPECT_NEAR(wrap_pi(-7.0), -7.0 + 2 * std::numbers::pi, 1e-12);
}
