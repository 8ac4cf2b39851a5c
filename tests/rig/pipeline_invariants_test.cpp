// One typed suite over every pipeline: the invariants any navigation pipeline must keep.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "hikz/pipelines.h"
#include "hikz/rotation.h"
#include "hikz/units.h"
#include "rig/env/site.h"
#include "rig/sim/simulated_imu.h"

namespace {
using hikz::kRadPerDeg;

struct PipelineRun {
  rig::Recording rec;
  std::vector<hikz::Estimate> track;
};

rig::sim::ImuErrorSettings noise_only(std::uint64_t seed) {
  // White noise at the datasheet densities; no bias, scale or misalignment, so that the bound
  // below can be derived from the noise alone.
  rig::sim::ImuErrorSettings e;
  e.gyro = {e.gyro.noise_density, 0, 0, 100, 0, 0, 0};
  e.accel = {e.accel.noise_density, 0, 0, 100, 0, 0, 0};
  e.seed = seed;
  return e;
}

rig::sim::ImuErrorSettings ideal() {
  rig::sim::ImuErrorSettings e;
  e.gyro = {};
  e.accel = {};
  e.mag_noise_sigma_T = 0.0;
  e.mag_residual_hard_iron_sigma_T = 0.0;
  e.mag_residual_soft_iron_sigma = 0.0;
  return e;
}

PipelineRun run(const std::string& pipeline, const rig::kinematics::Trajectory& traj,
                const rig::sim::ImuErrorSettings& errors) {
  const auto env = rig::env::make_environment(rig::env::Site{});
  PipelineRun r;
  r.rec = rig::sim::record_trajectory(traj, env, errors);
  auto est = hikz::make_estimator(pipeline);
  r.track = hikz::run_offline(*est, env.navigation_context(), r.rec.imu, r.rec.mag, r.rec.rest);
  return r;
}
}  // namespace

class EveryPipeline : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryPipeline, AtRestNothingMoves) {
  // GIVEN 12 s at rest (2 s rest window + 10 s) with white sensor noise only
  rig::kinematics::Trajectory traj;
  traj.rest(2.0).rest(10.0);
  const PipelineRun r = run(GetParam(), traj, noise_only(7));
  // THEN the position stays within 5 sigma of what unaided integration of that noise gives.
  // Accel white noise N_a integrates to sigma_p = N_a t^1.5 / sqrt(3); gyro white noise N_g
  // tilts the frame by a random walk, leaking gravity: sigma_p = g N_g t^2.5 / sqrt(20).
  // At t = 12 s with N_a = 2.94e-3 m/s^2/sqrt(Hz), N_g = 1.75e-4 rad/s/sqrt(Hz): 0.068 m and
  // 0.19 m, root-sum-square 0.20 m; 5 sigma: 1.0 m. Aided pipelines must do far better, but
  // this is the bound every pipeline shares.
  const double t = 12.0, Na = 300e-6 * 9.80665, Ng = 0.01 * kRadPerDeg, g = 9.795;
  const double sigma = std::hypot(Na * std::pow(t, 1.5) / std::sqrt(3.0),
                                  g * Ng * std::pow(t, 2.5) / std::sqrt(20.0));
  for (const auto& e : r.track) {
    ASSERT_LT(e.p_n.norm(), 5.0 * sigma) << GetParam() << " at t=" << e.t_s;
    ASSERT_TRUE(e.p_n.allFinite() && e.q_nb.coeffs().allFinite());
  }
}

TEST_P(EveryPipeline, APureRotationMovesNoPosition) {
  // GIVEN ideal sensors and a +90 deg turn of the rotary plate (the IMU at its centre)
  rig::kinematics::Trajectory traj;
  traj.rest(2.0).turn(90 * kRadPerDeg, 45 * kRadPerDeg, 90 * kRadPerDeg).rest(2.0);
  const PipelineRun r = run(GetParam(), traj, ideal());
  // THEN no position appears. A rotation about the vertical leaves roll and pitch at zero, so
  // the only leak is Earth rate (7.3e-5 rad/s, taken as gyro bias at rest and rotated with the
  // turn: a tilt rate below 1e-4 rad/s, < 1e-4 * t rad) times g, integrated twice over
  // 6 s: < 1e-4 * 9.8 * 6^3 / 6 = 0.035 m.
  for (const auto& e : r.track) ASSERT_LT(e.p_n.norm(), 0.035) << GetParam() << " at t=" << e.t_s;
  EXPECT_NEAR(hikz::wrap_pi(r.track.back().rpy.z() - r.track.front().rpy.z()), 90 * kRadPerDeg,
              2.0 * kRadPerDeg);
}

TEST_P(EveryPipeline, APureTranslationChangesNoYaw) {
  // GIVEN ideal sensors and a 0.2 m move along x
  rig::kinematics::Trajectory traj;
  traj.rest(2.0).move(hikz::Vec3::UnitX(), 0.2, 0.1, 0.2).rest(2.0);
  const PipelineRun r = run(GetParam(), traj, ideal());
  // THEN yaw does not change: no body rate but Earth rate (removed as bias at rest), and for the
  // compass the field is exact. 1e-3 rad covers the Earth-rate residual over 6 s (< 5e-4 rad).
  for (const auto& e : r.track)
    ASSERT_NEAR(hikz::wrap_pi(e.rpy.z() - r.track.front().rpy.z()), 0.0, 1e-3)
        << GetParam() << " t=" << e.t_s;
}

INSTANTIATE_TEST_SUITE_P(Pipelines, EveryPipeline, ::testing::ValuesIn(hikz::pipeline_names()),
                         [](const auto& param_info) { return param_info.param; });

TEST(Pipelines, UnknownNameIsAClearError) {
  try {
    hikz::make_estimator("kalman9000");
    FAIL();
  } catch (const hikz::EstimatorError& e) {
    EXPECT_NE(std::string(e.what()).find("known: strapdown"), std::string::npos);
  }
}
