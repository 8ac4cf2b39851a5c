#include "hikz/zero_velocity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hikz/estimator.h"
#include "hikz/thesis_pipeline.h"

using namespace hikz;

TEST(Zvob, ZetaIsTheMeanMagnitudePlusThePerAxisStandardDeviation) {
  // GIVEN a known rest sample (hand-computable)
  const std::vector<Vec3> a = {
      {0.01, 0.0, 0.0}, {-0.01, 0.0, 0.0}, {0.0, 0.02, 0.0}, {0.0, -0.02, 0.0}};
  const ZvobThreshold z = zvob_threshold(a);
  // THEN mu_epsilon = mean |a| = (0.01 + 0.01 + 0.02 + 0.02) / 4 = 0.015 (eq. 3.1)
  EXPECT_NEAR(z.mu_epsilon, 0.015, 1e-15);
  // s_x = sqrt((0.01^2 + 0.01^2) / 3), s_y = sqrt((0.02^2 + 0.02^2) / 3), s_z = 0 (eq. 3.2)
  EXPECT_NEAR(z.s_a.x(), std::sqrt(2e-4 / 3.0), 1e-15);
  EXPECT_NEAR(z.s_a.y(), std::sqrt(8e-4 / 3.0), 1e-15);
  EXPECT_EQ(z.s_a.z(), 0.0);
  EXPECT_NEAR(z.zeta.y(), 0.015 + std::sqrt(8e-4 / 3.0), 1e-15);  // eq. 3.3
}

TEST(Zvob, AnEmptyRestSampleIsAnError) {
  EXPECT_THROW(zvob_threshold(std::vector<Vec3>{}), EstimatorError);
  EXPECT_THROW(zvob_threshold(std::vector<Vec3>{Vec3::Zero()}), EstimatorError);
}

TEST(Zvob, FlagsRestAndMotionOnSyntheticSegments) {
  // GIVEN a rest sample of white noise (sigma 0.02 m/s^2 per axis) and its zeta
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 0.02);
  std::vector<Vec3> rest;
  for (int i = 0; i < 1000; ++i) rest.emplace_back(n(rng), n(rng), n(rng));
  const ZvobThreshold z = zvob_threshold(rest);
  // WHEN a new rest segment and a 0.5 m/s^2 motion segment are classified
  int rest_hits = 0, motion_hits = 0;
  for (int i = 0; i < 1000; ++i) {
    rest_hits += zvob_at_rest(z, Vec3(n(rng), n(rng), n(rng)));
    motion_hits += zvob_at_rest(z, Vec3(0.5 + n(rng), n(rng), n(rng)));
  }
  // THEN zeta = mu_eps + s (mu_eps ~ 1.6 sigma) is ~2.6 sigma per axis: each axis passes with
  // p ~ 0.99, all three with p ~ 0.97; the motion axis at 25 sigma never passes.
  EXPECT_GT(rest_hits, 940);
  EXPECT_EQ(motion_hits, 0);
}

TEST(Zupt, BandPassDetectorSeesMotionAndTheThresholdFollowsTheSignal) {
  // GIVEN the thesis's ZUPT on a magnitude that is quiet, then moving
  BandPassRestDetector d;
  const double dt = 0.002;
  int rest = 0, motion = 0;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 0.01);
  for (int i = 0; i < 2000; ++i) rest += d.step(std::abs(n(rng)), dt);
  for (int i = 0; i < 500; ++i) motion += d.step(0.5 + 0.3 * std::sin(i * 0.05), dt);
  // THEN a steady large magnitude is never taken as rest (its low-pass increments are far
  // smaller than the magnitude itself), while quiet samples sometimes are: the weakness of the
  // rule that ZVOB was introduced to fix (thesis 3.1).
  EXPECT_EQ(motion, 0);
  EXPECT_GT(rest, 0);
  EXPECT_LT(rest, 2000);
}

namespace {
std::vector<ImuSample> level_rest(int n, double dt, double t0 = 0.0) {
  std::vector<ImuSample> v(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    v[static_cast<std::size_t>(i)].t_s = t0 + i * dt;
    v[static_cast<std::size_t>(i)].specific_force_b = Vec3(0, 0, -9.80665);
  }
  return v;
}
}  // namespace

TEST(Zarut, HoldsTheAttitudeWhenStill) {
  // GIVEN IKZ (ZARUT on) after a rest window, fed a tiny constant rate well below motion
  ThesisPipelineSettings s = ThesisPipelineSettings::ikz();
  s.kalman = false;
  ThesisPipeline p(s);
  const auto rest = level_rest(500, 0.002);
  p.initialise(NavigationContext{}, {rest, {}});
  // WHEN the rate is constant, the band-pass threshold sits at the magnitude's own level, so
  // |omega| <= omega* once the filters settle and the attitude is held.
  int still = 0;
  Estimate e;
  for (int i = 1; i <= 2000; ++i) {
    ImuSample x{1.0 + i * 0.002, Vec3(0, 0, -9.80665), Vec3::Zero()};
    e = p.add_imu(x);
    still += (e.flags & kFlagStill) ? 1 : 0;
  }
  // THEN with zero rate every sample after the first is still and yaw is exactly held
  EXPECT_GE(still, 1999);
  EXPECT_EQ(e.rpy.z(), 0.0);
}

TEST(BadInput, NanAndBackwardsTimeAreFlaggedNotFatal) {
  auto p = ThesisPipeline(ThesisPipelineSettings::hikz());
  const auto rest = level_rest(500, 0.002);
  p.initialise(NavigationContext{}, {rest, {}});
  const Estimate good = p.add_imu({1.0, Vec3(0, 0, -9.80665), Vec3::Zero()});
  EXPECT_FALSE(good.flags & kFlagInvalidInput);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Estimate bad = p.add_imu({1.002, Vec3(nan, 0, -9.8), Vec3::Zero()});
  EXPECT_TRUE(bad.flags & kFlagInvalidInput);
  EXPECT_TRUE(bad.p_n.allFinite());
  const Estimate back = p.add_imu({0.5, Vec3(0, 0, -9.80665), Vec3::Zero()});
  EXPECT_TRUE(back.flags & kFlagInvalidInput);
  const Estimate inf =
      p.add_imu({1.004, Vec3(0, 0, -9.8), Vec3(std::numeric_limits<double>::infinity(), 0, 0)});
  EXPECT_TRUE(inf.flags & kFlagInvalidInput);
  EXPECT_EQ(p.rejected_imu_samples(), 3u);
  // A jump in time is a gap
  const Estimate gap = p.add_imu({2.0, Vec3(0, 0, -9.80665), Vec3::Zero()});
  EXPECT_TRUE(gap.flags & kFlagTimeGap);
  EXPECT_FALSE(gap.flags & kFlagInvalidInput);
  // A magnetometer that never reported is flagged on a pipeline that wants one
  EXPECT_TRUE(gap.flags & kFlagNoMagnetometer);
  p.add_mag({2.001, Vec3(nan, 0, 0)});
  EXPECT_TRUE(p.add_imu({2.002, Vec3(0, 0, -9.80665), Vec3::Zero()}).flags & kFlagMagRejected);
}

TEST(BadInput, AnEmptyRestWindowIsAClearError) {
  ThesisPipeline p(ThesisPipelineSettings::hikz());
  try {
    p.initialise(NavigationContext{}, {});
    FAIL();
  } catch (const EstimatorError& e) {
    EXPECT_NE(std::string(e.what()).find("rest window"), std::string::npos);
  }
  EXPECT_THROW(p.add_imu({0.0, Vec3::Zero(), Vec3::Zero()}), EstimatorError);
}
