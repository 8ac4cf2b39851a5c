#include "rig/kinematics/trajectory.h"

#include <gtest/gtest.h>

#include <numbers>

#include "hikz/rotation.h"
#include "hikz/units.h"

using namespace rig::kinematics;
using hikz::kRadPerDeg;
using hikz::Vec3;

namespace {
// Checks every derivative of the trajectory against a central difference of the next-lower
// quantity (an independent oracle): v = dp/dt, a = dv/dt, and q(t+h) = q(t) Exp(omega_b h).
void expect_consistent(const Trajectory& traj, double tol_v, double tol_a, double tol_w) {
  const double h = 1e-5;
  for (double t = 0.01; t < traj.duration() - 0.01; t += 0.0137) {
    const auto m = traj.at(t), mp = traj.at(t + h), mm = traj.at(t - h);
    EXPECT_LT(((mp.p_n - mm.p_n) / (2 * h) - m.v_n).norm(), tol_v) << "t " << t;
    EXPECT_LT(((mp.v_n - mm.v_n) / (2 * h) - m.a_n).norm(), tol_a) << "t " << t;
    const Vec3 w = hikz::rotation_vector_from_quat(mm.q_nb.conjugate() * mp.q_nb) / (2 * h);
    EXPECT_LT((w - m.omega_nb_b).norm(), tol_w) << "t " << t;
  }
}
}  // namespace

TEST(Trajectory, DerivativesAreConsistentForMovesTurnsTiltsAndSines) {
  // Tolerances: central differences err by h^2/6 |x'''|; with h = 1e-5 and the jerks of these
  // profiles (< 1e3 in SI) that is < 1e-7, but rounding of differences of O(1) values over 2h
  // is ~1e-16/1e-5 = 1e-11 for v and ~1e-9 for the second difference; kinks of the trapezoid's
  // acceleration are avoided by the S-curve. 1e-6 leaves margin.
  Trajectory t(hikz::quat_from_euler(Vec3(0.1, -0.2, 0.3)), 0.5);
  t.rest(0.5)
      .move(Vec3(1, 1, 0), 0.2, 0.1, 0.3)
      .turn(90 * kRadPerDeg, 60 * kRadPerDeg, 120 * kRadPerDeg)
      .move_turn(Vec3::UnitY(), -0.1, 0.1, 0.3, -45 * kRadPerDeg, 60 * kRadPerDeg, 120 * kRadPerDeg)
      .tilt(10 * kRadPerDeg, 20 * kRadPerDeg, 30 * kRadPerDeg, 60 * kRadPerDeg)
      .turn(30 * kRadPerDeg, 60 * kRadPerDeg, 120 * kRadPerDeg)
      .sine(Vec3::UnitX(), 4.87, 0.006, 10, 0.4)
      .rest(0.5);
  expect_consistent(t, 1e-6, 1e-4, 1e-6);
}

TEST(Trajectory, EndsWhereTheStepsSay) {
  Trajectory t;
  t.rest(1)
      .move(Vec3::UnitX(), 0.2, 0.1, 0.2)
      .turn(90 * kRadPerDeg, 45 * kRadPerDeg, 90 * kRadPerDeg)
      .tilt(0, 20 * kRadPerDeg, 10 * kRadPerDeg, 20 * kRadPerDeg)
      .rest(1);
  const auto end = t.at(t.duration() + 1.0);
  EXPECT_NEAR(end.p_n.x(), 0.2, 1e-12);
  const Vec3 rpy = hikz::euler_from_quat(end.q_nb);
  EXPECT_NEAR(rpy.y(), 20 * kRadPerDeg, 1e-12);
  EXPECT_NEAR(rpy.z(), 90 * kRadPerDeg, 1e-12);
  EXPECT_EQ(end.v_n.norm(), 0.0);
  EXPECT_EQ(end.omega_nb_b.norm(), 0.0);
}
