#include "hikz/zero_velocity_glrt.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "hikz/estimator.h"
#include "hikz/rotation.h"
#include "support/synthetic_motion.h"

using namespace hikz;
using namespace hikz::synthetic;

namespace {

SimulationSettings noisy_mpu9250(std::uint64_t seed) {
  SimulationSettings st;
  st.imu = ImuErrors::mpu9250_noise();
  st.imu.accel_bias_b = Vec3(0.25, -0.15, 0.35);     // within the +-60/80 mg tolerance
  st.imu.gyro_bias_b = Vec3(0.8, -0.5, 1.2) * kDeg;  // within the +-5 deg/s ZRO tolerance
  st.earth.latitude_rad = 32.62 * kDeg;
  st.seed = seed;
  return st;
}

struct Confusion {
  std::size_t stance_at_rest = 0, stance_while_moving = 0, rest = 0, moving = 0;
  double precision() const {
    return static_cast<double>(stance_at_rest) /
           static_cast<double>(stance_at_rest + stance_while_moving);
  }
  double recall() const { return static_cast<double>(stance_at_rest) / static_cast<double>(rest); }
};

// Labels from the truth. "Rest": the body does not move at all. "Observably moving": the
// per-sample signal-to-noise ratio (|a|/sigma_a)^2 + (|omega|/sigma_g)^2 is at least 4, i.e.
// the sample alone lifts T by more than the threshold's margin over the rest mean (k std ~ 2.1
// for W = 25). The rest (the ends of each move and the middle of a minimum-jerk move, where the
// acceleration crosses zero at full speed) is what no inertial detector can see (Skog 2010,
// sec. V): it counts neither way.
template <class Decisions>
Confusion score(const SyntheticRun& run, const Decisions& decisions, double sigma_a,
                double sigma_g) {
  Confusion c;
  for (std::size_t k = 0; k < run.imu.size(); ++k) {
    const MotionState& m = run.truth[k];
    const bool rest = m.v_n.norm() == 0.0 && m.omega_nb_b.norm() == 0.0 && m.a_n.norm() == 0.0;
    const double snr2 =
        std::pow(m.a_n.norm() / sigma_a, 2) + std::pow(m.omega_nb_b.norm() / sigma_g, 2);
    const bool moving = snr2 >= 4.0;
    const bool stance = decisions[k].stance;
    if (rest) {
      ++c.rest;
      if (stance) ++c.stance_at_rest;
    } else if (moving) {
      ++c.moving;
      if (stance) ++c.stance_while_moving;
    }
  }
  return c;
}

// Every thesis motion, each between 2 s rests: 0.2 m move, +90 deg turn, move + turn, 6.25 Hz
// shake of 11.3 mm peak-to-peak (table 4.4).
Trajectory all_table_motions() {
  Trajectory t;
  t.rest(2.0)
      .move(Vec3(0.2, 0.0, 0.0), 2.0)
      .rest(2.0)
      .turn(90.0 * kDeg, 2.0)
      .rest(2.0)
      .move_and_turn(Vec3(0.0, 0.2, 0.0), -90.0 * kDeg, 2.0)
      .rest(2.0)
      .shake(Vec3::UnitX(), 0.0113, 6.25, 12)
      .rest(2.0);
  return t;
}

}  // namespace

TEST(ZeroVelocityGlrt, ModelThresholdIsMeanPlusKStdOfTheChiSquareLaw) {
  // W T ~ chi2(6W - 2): mean (6W - 2)/W, std sqrt(2 (6W - 2))/W.
  EXPECT_NEAR(glrt_model_threshold(25, 0.0), 148.0 / 25.0, 1e-12);
  EXPECT_NEAR(glrt_model_threshold(25, 3.0), (148.0 + 3.0 * std::sqrt(296.0)) / 25.0, 1e-12);
  EXPECT_NEAR(are_model_threshold(10, 2.0), (30.0 + 2.0 * std::sqrt(60.0)) / 10.0, 1e-12);
}

TEST(ZeroVelocityGlrt, StatisticAtRestFollowsTheChiSquareModelAtAnyTilt) {
  // GIVEN 20 s at rest, upside down and pitched, with white noise of exactly the detector's
  // sigmas and a known gyro bias
  const Quat tilted = quat_from_euler(Vec3(170.0 * kDeg, 60.0 * kDeg, 0.0));
  SimulationSettings st = noisy_mpu9250(7);
  st.imu.accel_bias_b.setZero();
  const SyntheticRun run = simulate(Trajectory(tilted).rest(20.0), st);
  ZeroVelocityGlrtSettings ds;
  ds.gyro_bias_radps = ideal_imu(run.truth[0], st.earth).omega_b + st.imu.gyro_bias_b;
  // WHEN T is evaluated over disjoint windows (independent draws)
  const std::size_t w = ds.window_samples;
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i + w <= run.imu.size(); i += w, ++n) {
    sum += glrt_statistics(std::span(run.imu).subspan(i, w), ds).statistic;
  }
  // THEN the mean matches (6W - 2)/W within 4 standard errors (std of T: sqrt(2 (6W-2))/W)
  const double mean = sum / static_cast<double>(n);
  const double expected = (6.0 * 25.0 - 2.0) / 25.0;
  const double se = std::sqrt(2.0 * 148.0) / 25.0 / std::sqrt(static_cast<double>(n));
  EXPECT_NEAR(mean, expected, 4.0 * se) << "windows " << n;
}

TEST(ZeroVelocityGlrt, CalibrationFromRestRecoversNoiseGravityAndBias) {
  // GIVEN a 2 s rest window (1000 samples) of the MPU-9250 model with biases
  const SimulationSettings st = noisy_mpu9250(3);
  const SyntheticRun run = simulate(Trajectory().rest(2.0), st);
  ZeroVelocityGlrt glrt;
  // WHEN the detector is calibrated on it
  const GlrtRestCalibration cal = glrt.calibrate_from_rest(run.imu);
  // THEN the sigmas match the generator within 5 % (the relative standard error of a variance
  // pooled over 3000 values is sqrt(2/3000) = 2.6 %, of a sigma half that)
  EXPECT_NEAR(cal.rest.sigma_a_mps2 / st.imu.accel_sigma_mps2, 1.0, 0.05);
  EXPECT_NEAR(cal.rest.sigma_g_radps / st.imu.gyro_sigma_radps, 1.0, 0.05);
  // g is |true f + bias| and b_g the gyro bias (plus the Earth rate), to 5 standard errors of a
  // 1000-sample mean
  const ImuSample ideal = ideal_imu(run.truth[0], st.earth);
  const double se_a = st.imu.accel_sigma_mps2 / std::sqrt(1000.0);
  const double se_g = st.imu.gyro_sigma_radps / std::sqrt(1000.0);
  EXPECT_NEAR(glrt.settings().gravity_mps2, (ideal.specific_force_b + st.imu.accel_bias_b).norm(),
              5.0 * se_a);
  EXPECT_LT((glrt.settings().gyro_bias_radps - ideal.omega_b - st.imu.gyro_bias_b).norm(),
            5.0 * std::sqrt(3.0) * se_g);
  // and the threshold is never below the chi-square model's
  EXPECT_GE(cal.stance_threshold, glrt_model_threshold(25, 3.0));
  EXPECT_GT(cal.rest_windows, 900u);
}

TEST(ZeroVelocityGlrt, ShortOrNoiseFreeRestFallsBackToTheModelThreshold) {
  // GIVEN a noise-free rest window shorter than W: the sigmas floor at one quantisation step
  const SyntheticRun run = simulate(Trajectory().rest(0.02), SimulationSettings{});
  ZeroVelocityGlrt glrt;
  const GlrtRestCalibration cal = glrt.calibrate_from_rest(run.imu);
  EXPECT_EQ(cal.rest_windows, 0u);
  EXPECT_DOUBLE_EQ(cal.stance_threshold, glrt_model_threshold(25, 3.0));
  EXPECT_DOUBLE_EQ(glrt.settings().sigma_a_mps2, quantisation_sigma(mpu9250::kAccelLsb));
  // and a window of fewer than 2 samples is a caller's mistake
  EXPECT_THROW(glrt.calibrate_from_rest(std::span(run.imu).first(1)), EstimatorError);
}

TEST(ZeroVelocityGlrt, StreamingDetectorSeparatesRestFromEveryTableMotion) {
  // GIVEN every thesis motion between rests, with MPU-9250 noise and biases, 3 seeds
  for (std::uint64_t seed : {11u, 12u, 13u}) {
    const SimulationSettings st = noisy_mpu9250(seed);
    const SyntheticRun run = simulate(all_table_motions(), st);
    ZeroVelocityGlrt glrt;
    glrt.calibrate_from_rest(run.rest_window(1.5).imu);
    // WHEN the causal detector runs over the recording
    std::vector<ZeroVelocityDecision> d;
    for (const ImuSample& s : run.imu) d.push_back(glrt.update(s));
    const Confusion c = score(run, d, st.imu.accel_sigma_mps2, st.imu.gyro_sigma_radps);
    // THEN precision (stance decisions that are true rest) >= 0.99: a false stance on an
    // observable sample needs the noise to cancel an SNR excess of >= 4 against a T spread of
    // 0.69, which happens only on the few samples at the edge of observability
    EXPECT_GE(c.precision(), 0.99)
        << "seed " << seed << ": " << c.stance_while_moving << " of " << c.moving;
    // and recall >= 0.95: rest windows missed are (a) the W - 1 = 24 samples after each of the
    // 4 motions, before the window has emptied of motion (96 of 5000 rest samples, 1.9 %), and
    // (b) the k = 3 false alarm rate, ~0.5 %; 0.95 leaves room for their clustering
    EXPECT_GE(c.recall(), 0.95) << "seed " << seed;
    EXPECT_GT(c.moving, 3000u);
    std::printf(
        "[measured] GLRT streaming seed %llu: precision %.4f recall %.4f (%zu rest, %zu "
        "observably moving samples)\n",
        static_cast<unsigned long long>(seed), c.precision(), c.recall(), c.rest, c.moving);
  }
}

TEST(ZeroVelocityGlrt, WithoutTheRestReferenceSkogsTestCannotSeeASmoothLinearMove) {
  // GIVEN a 0.2 m minimum-jerk move in 2 s: its acceleration changes by at most
  // jerk * W dt = (60 D / T^3 at the ends) * 0.05 s = 0.075 m/s^2 within one window, against
  // sigma_a = 0.047 m/s^2 per sample, and Skog's T takes a window-constant acceleration for tilt
  const SimulationSettings st = noisy_mpu9250(31);
  const SyntheticRun run = simulate(scenarios::linear_move(Vec3(0.2, 0, 0)), st);
  ZeroVelocityGlrtSettings plain;
  plain.use_rest_reference = false;
  ZeroVelocityGlrt skog(plain), aided;
  skog.calibrate_from_rest(run.rest_window(1.5).imu);
  aided.calibrate_from_rest(run.rest_window(1.5).imu);
  std::size_t moving = 0, skog_stance = 0, aided_stance = 0;
  for (std::size_t k = 0; k < run.imu.size(); ++k) {
    const bool s1 = skog.update(run.imu[k]).stance, s2 = aided.update(run.imu[k]).stance;
    if (run.truth[k].a_n.norm() >= 2.0 * st.imu.accel_sigma_mps2) {
      ++moving;
      skog_stance += s1 ? 1u : 0u;
      aided_stance += s2 ? 1u : 0u;
    }
  }
  const double skog_rate = static_cast<double>(skog_stance) / static_cast<double>(moving);
  const double aided_rate = static_cast<double>(aided_stance) / static_cast<double>(moving);
  std::printf(
      "[measured] linear move, stance on observably accelerating samples: Skog %.3f, "
      "with rest reference %.4f\n",
      skog_rate, aided_rate);
  // THEN plain SHOE calls most of the move stance, and the rest reference sees it
  EXPECT_GT(skog_rate, 0.5);
  EXPECT_LE(aided_rate, 0.01);
}

TEST(ZeroVelocityGlrt, BatchCentredDetectorAgreesWithTheSameBounds) {
  const SimulationSettings st = noisy_mpu9250(21);
  const SyntheticRun run = simulate(all_table_motions(), st);
  ZeroVelocityGlrt glrt;
  glrt.calibrate_from_rest(run.rest_window(1.5).imu);
  // GIVEN the calibrated settings WHEN Skog's centred window runs over the span
  const auto d = detect_zero_velocity(run.imu, glrt);
  ASSERT_EQ(d.size(), run.imu.size());
  const Confusion c = score(run, d, st.imu.accel_sigma_mps2, st.imu.gyro_sigma_radps);
  // THEN the bounds of the causal test hold (a centred window misses ~12 rest samples on each
  // side of a motion instead of 24 after it: the same total)
  EXPECT_GE(c.precision(), 0.99);
  EXPECT_GE(c.recall(), 0.95);
}

TEST(ZeroVelocityGlrt, StillDetectorSeesALinearMoveAsNotRotating) {
  // GIVEN a pure linear move (no rotation) WHEN the angular-rate energy test runs
  const SimulationSettings st = noisy_mpu9250(5);
  const SyntheticRun run = simulate(scenarios::linear_move(Vec3(0.2, 0, 0)), st);
  ZeroVelocityGlrt glrt;
  glrt.calibrate_from_rest(run.rest_window(1.5).imu);
  std::size_t moving = 0, still_while_moving = 0, stance_mid_move = 0;
  for (std::size_t k = 0; k < run.imu.size(); ++k) {
    const ZeroVelocityDecision d = glrt.update(run.imu[k]);
    if (run.truth[k].a_n.norm() > 2.0 * st.imu.accel_sigma_mps2) {
      ++moving;
      if (d.still) ++still_while_moving;
      if (d.stance) ++stance_mid_move;
    }
  }
  // THEN it says "still" like at rest (recall >= 0.95 as above, no latency here) while the
  // GLRT says "moving" on the observably accelerating samples
  EXPECT_GE(static_cast<double>(still_while_moving) / static_cast<double>(moving), 0.95);
  EXPECT_LE(static_cast<double>(stance_mid_move) / static_cast<double>(moving), 0.01);
}

TEST(ZeroVelocityGlrt, AWrongReferenceAtRestIsReportedAndRenewedOnRequest) {
  // GIVEN a detector calibrated on a rest, then a rest whose specific force is 0.03 rad away from
  // the reference with no rotation seen (a reference taken from a window that was not the body's
  // final pose: on a foot, the last of the roll onto the floor)
  const SimulationSettings st = noisy_mpu9250(7);
  Trajectory still;
  still.rest(6.0);
  const SyntheticRun run = simulate(still, st);
  ZeroVelocityGlrt glrt;
  glrt.calibrate_from_rest(run.rest_window(1.5).imu);
  const Eigen::AngleAxisd tilt(0.03, Vec3::UnitX());
  std::size_t n = 0, refused = 0, stance_before = 0, stance_after = 0, after = 0;
  const double t_renew = run.imu.front().t_s + 4.0;
  bool renewed = false;
  for (ImuSample s : run.imu) {
    if (s.t_s < run.imu.front().t_s + 2.0) {
      glrt.update(s);
      continue;
    }
    s.specific_force_b = tilt * s.specific_force_b;
    if (!renewed && s.t_s >= t_renew) {
      // WHEN the filter, which knows the body is at rest, asks for a new reference
      glrt.renew_reference();
      renewed = true;
    }
    const ZeroVelocityDecision d = glrt.update(s);
    if (!renewed && s.t_s >= run.imu.front().t_s + 2.1) {
      ++n;
      refused += d.refused_by_reference ? 1u : 0u;
      stance_before += d.stance ? 1u : 0u;
    } else if (renewed) {
      ++after;
      stance_after += d.stance ? 1u : 0u;
    }
  }
  std::printf(
      "[measured] wrong reference at rest: refused by the reference %zu of %zu, stance %zu; "
      "after renewal stance %zu of %zu\n",
      refused, n, stance_before, stance_after, after);
  // THEN the reference alone refuses that rest, and says so
  EXPECT_EQ(stance_before, 0u);
  EXPECT_GE(static_cast<double>(refused) / static_cast<double>(n), 0.95);
  // and after the renewal the rest is stance again
  EXPECT_GE(static_cast<double>(stance_after) / static_cast<double>(after), 0.95);
}
