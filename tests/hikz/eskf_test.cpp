#include "hikz/eskf.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "hikz/rotation.h"
#include "support/synthetic_motion.h"

using namespace hikz;
using namespace hikz::synthetic;

namespace {

constexpr double kG = 9.80665;
constexpr double kRestS = 2.0;  // rest window handed to initialise(): 1000 samples
constexpr double kRestSamples = kRestS * mpu9250::kImuRateHz;

// The MPU-9250 as the datasheet describes it: white noise at the stated densities and
// constant biases inside the +-60/80 mg and +-5 deg/s tolerances; Earth rate at Mexicali.
SimulationSettings mpu9250_run(std::uint64_t seed) {
  SimulationSettings st;
  st.imu = ImuErrors::mpu9250_noise();
  st.imu.accel_bias_b = Vec3(0.25, -0.15, 0.35);
  st.imu.gyro_bias_b = Vec3(0.8, -0.5, 1.2) * kDeg;
  st.earth.latitude_rad = 32.62 * kDeg;
  st.mag_sigma_T = 0.3e-6;
  st.seed = seed;
  return st;
}

// Per-sample sigmas and two-sided PSDs of the same datasheet figures, for the error budgets.
const double kSigmaA = per_sample_sigma(mpu9250::kAccelNoiseDensity, mpu9250::kImuRateHz);
const double kSigmaG = per_sample_sigma(mpu9250::kGyroNoiseDensity, mpu9250::kImuRateHz);
const double kQa = two_sided_psd(mpu9250::kAccelNoiseDensity);
const double kQg = two_sided_psd(mpu9250::kGyroNoiseDensity);

double yaw_of(const Quat& q) { return euler_from_quat(q).z(); }
double tilt_between(const Quat& a, const Quat& b) {
  // Angle between the two body-down axes seen in n: roll/pitch disagreement, yaw ignored.
  return std::acos(std::clamp((a * Vec3::UnitZ()).dot(b * Vec3::UnitZ()), -1.0, 1.0));
}

double rms_position_error(const std::vector<Estimate>& track, const SyntheticRun& run,
                          double from_s, double to_s) {
  double ss = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < track.size(); ++k) {
    if (run.imu[k].t_s < from_s || run.imu[k].t_s > to_s) continue;
    ss += (track[k].p_n - run.truth[k].p_n).squaredNorm();
    ++n;
  }
  return std::sqrt(ss / static_cast<double>(n));
}

std::vector<Estimate> run_eskf(const SyntheticRun& run, const SimulationSettings& st,
                               EskfSettings es = {}) {
  EskfEstimator eskf(es);
  return replay(eskf, run, st.context(), kRestS);
}

}  // namespace

TEST(Eskf, IsNamedEskfAndWantsTheMagnetometer) {
  EskfEstimator eskf;
  EXPECT_EQ(eskf.name(), "eskf");
  const SyntheticRun run = simulate(Trajectory().rest(1.0), SimulationSettings{});
  eskf.initialise(SimulationSettings{}.context(), run.rest_window(1.0));
  EXPECT_TRUE(eskf.heading_aided());
}

TEST(Eskf, AnEmptyRestWindowThrowsEstimatorError) {
  EskfEstimator eskf;
  EXPECT_THROW(eskf.initialise(NavigationContext{}, RestWindow{}), EstimatorError);
  // and a "rest" whose specific force is not gravity (free fall, wrong units) is refused too
  std::vector<ImuSample> zeros(10);
  for (std::size_t i = 0; i < zeros.size(); ++i) zeros[i].t_s = 0.002 * static_cast<double>(i);
  EXPECT_THROW(eskf.initialise(NavigationContext{}, RestWindow{zeros, {}}), EstimatorError);
}

TEST(Eskf, InitialAttitudeComesFromGravityAndTheCompass) {
  // GIVEN a noise-free rest at roll 20, pitch -10, yaw 40 deg with the Mexicali field
  const Vec3 rpy(20.0 * kDeg, -10.0 * kDeg, 40.0 * kDeg);
  SimulationSettings st;
  const SyntheticRun run = simulate(Trajectory(quat_from_euler(rpy)).rest(1.0), st);
  EskfEstimator eskf;
  eskf.initialise(st.context(), run.rest_window(1.0));
  // THEN roll, pitch and the true heading (declination added) come out to round-off; with no
  // noise and no bias there is nothing else to be wrong
  const Vec3 got = euler_from_quat(eskf.state().q_nb);
  EXPECT_NEAR(got.x(), rpy.x(), 1e-9);
  EXPECT_NEAR(got.y(), rpy.y(), 1e-9);
  EXPECT_NEAR(wrap_pi(got.z() - rpy.z()), 0.0, 1e-9);
  // and the covariance is symmetric positive definite
  const auto& P = eskf.covariance();
  EXPECT_LT((P - P.transpose()).norm(), 1e-18);
  EXPECT_EQ(Eigen::LLT<EskfEstimator::Mat15>(P).info(), Eigen::Success);
}

TEST(Eskf, AtRestNothingMovesWithinTheNoiseBound) {
  // GIVEN 30 s at rest (after the 2 s rest window) with datasheet noise and biases
  const SimulationSettings st = mpu9250_run(1);
  const SyntheticRun run = simulate(Trajectory().rest(32.0), st);
  EskfSettings no_compass;
  no_compass.use_magnetometer = false;
  EskfEstimator eskf(no_compass);
  eskf.initialise(st.context(), run.rest_window(kRestS));
  const EskfEstimator::Mat15 P0 = eskf.covariance();
  std::vector<Estimate> track;
  for (const ImuSample& s : run.imu) track.push_back(eskf.add_imu(s));
  const Estimate& last = track.back();
  // THEN the position stays within 15 mm. With a ZUPT every sample (R = (0.01 m/s)^2) and the
  // steady-state velocity variance P_v ~ sqrt(Q R) (Q = q_a dt), the gain is K = P_v / R ~ 0.009
  // per step: the velocity error is a first-order process of time constant tau = dt / K ~ 0.21 s
  // driven by the accelerometer noise, whose integral wanders as tau sqrt(q_a T) = 2.5 mm per axis
  // in 30 s; the constant residual acceleration (sigma_a / sqrt(n) = 1.5e-3 m/s^2, learned by the
  // ZUPTs within ~1 s) adds ~0.5 mm. 5 sigma of 3 mm is 15 mm.
  const double Q = kQa * 0.002, R = 1e-4;
  const double tau = 0.002 / (std::sqrt(Q * R) / R);
  const double sigma_p = tau * std::sqrt(kQa * 30.0) + 0.5e-3;
  EXPECT_LT(last.p_n.norm(), 5.0 * sigma_p) << "sigma_p " << sigma_p;
  // velocity within 5 mm/s: the same process has sigma_v = sqrt(q_a tau / 2) = 0.7 mm/s
  EXPECT_LT(last.v_n.norm(), 5e-3);
  // yaw (the frame is the start heading) drifts less than 5 mrad: ARW sqrt(q_g T) = 0.7 mrad in
  // 30 s plus the rest-mean gyro bias error sigma_g / sqrt(n) = 8.7e-5 rad/s, learned by the
  // ZARU within seconds; 5 sigma of 1 mrad
  const double yaw_drift = std::abs(wrap_pi(last.rpy.z() - track.front().rpy.z()));
  EXPECT_LT(yaw_drift, 5e-3);
  // and nothing is learnt that rest cannot tell: the yaw variance only grows, and the tilt
  // variance, which holds the tilt/horizontal-bias ambiguity (60 mg / g = 60 mrad), keeps at
  // least 90 % of its prior sigma: anything learnt about it at rest is spurious; the 10 % is room
  // for the samples the detectors call moving, where F is linearised at the noisy measurement
  // (before F was linearised at rest, it fell to 89 % in 30 s)
  const auto& P = eskf.covariance();
  EXPECT_GE(P(EskfEstimator::kTheta + 2, EskfEstimator::kTheta + 2),
            P0(EskfEstimator::kTheta + 2, EskfEstimator::kTheta + 2));
  for (int i = 0; i < 2; ++i) {
    const int t = EskfEstimator::kTheta + i;
    EXPECT_GE(std::sqrt(P(t, t)), 0.9 * std::sqrt(P0(t, t)));
  }
  // and the tilt error (the bias hides in it) stays inside the filter's own 3 sigma
  const double tilt_sigma = std::sqrt(P(EskfEstimator::kTheta, EskfEstimator::kTheta) +
                                      P(EskfEstimator::kTheta + 1, EskfEstimator::kTheta + 1));
  EXPECT_LT(tilt_between(last.q_nb, run.truth.back().q_nb), 3.0 * tilt_sigma);
  // and the ZUPT/ZARU flags say why
  EXPECT_NE(last.flags & kFlagStance, 0u);
  EXPECT_NE(last.flags & kFlagStill, 0u);
  std::printf(
      "[measured] 30 s at rest: |p| %.2f mm (bound %.1f), |v| %.3f mm/s, yaw drift "
      "%.3f mrad, tilt sigma %.1f -> %.1f mrad\n",
      1e3 * last.p_n.norm(), 5e3 * sigma_p, 1e3 * last.v_n.norm(), 1e3 * yaw_drift,
      1e3 * std::sqrt(P0(6, 6)), 1e3 * std::sqrt(P(6, 6)));
}

TEST(Eskf, AtRestTheCompassHoldsTheYawToItsTiltSensitivity) {
  // GIVEN the same rest with the compass
  const SimulationSettings st = mpu9250_run(1);
  const SyntheticRun run = simulate(Trajectory().rest(32.0), st);
  EskfEstimator eskf;
  const auto track = replay(eskf, run, st.context(), kRestS);
  // THEN the absolute yaw is right to what tilt compensation allows: the estimated tilt is off
  // by the horizontal bias it cannot see (|b_h| / g = 29 mrad) plus whatever it wandered, and a
  // tilt error e moves a levelled heading by up to tan(inclination) e (1.6 e at 58 deg); plus
  // the 5 mrad gyro bound above
  const double tilt_err = tilt_between(track.back().q_nb, run.truth.back().q_nb);
  const double bound = std::tan(st.field.inclination_rad) * tilt_err + 5e-3;
  const double err = wrap_pi(track.back().rpy.z() - yaw_of(run.truth.back().q_nb));
  EXPECT_LT(std::abs(err), bound);
  std::printf(
      "[measured] 30 s at rest with compass: yaw error %.2f mrad (bound %.1f, tilt "
      "error %.1f mrad)\n",
      1e3 * err, 1e3 * bound, 1e3 * tilt_err);
}

// Error budget of a 0.2 m move (per axis, 1 sigma), after a rest window of n samples, a rest of
// T_r before the move, a move of T_m:
//   s1 = sqrt(q_a) T_m^1.5 / sqrt(3)         accelerometer white noise integrated twice
//   s2 = sigma_a / sqrt(n) T_m^2 / 2          the rest-window mean's noise, taken for gravity
//   s3 = g sigma_g / sqrt(n) (T_r T_m^2 / 2 + T_m^3 / 6)
//                                             rest-mean gyro bias error tilting the frame
//   s4 = g sqrt(q_g) T_m^2.5 / sqrt(20)       gyro white noise tilting the frame
// Each is an upper estimate: the ZUPTs before and after the move observe part of them. Against
// gravity the horizontal accelerometer bias cancels (tilt and bias move together), but the tilt
// it hides in (|b_h| / g) also turns the move itself: a displacement D gains an error of
// D |b_h| / g across it, and the compass, levelling with that tilt, adds up to
// D tan(inclination) |b_h| / g of heading error (see geometry_error()). No filter or smoother
// can see either without a rotation.
double move_error_sigma(double T_r, double T_m) {
  const double n = kRestSamples;
  const double s1 = std::sqrt(kQa) * std::pow(T_m, 1.5) / std::sqrt(3.0);
  const double s2 = kSigmaA / std::sqrt(n) * T_m * T_m / 2.0;
  const double s3 = kG * kSigmaG / std::sqrt(n) * (T_r * T_m * T_m / 2.0 + std::pow(T_m, 3) / 6.0);
  const double s4 = kG * std::sqrt(kQg) * std::pow(T_m, 2.5) / std::sqrt(20.0);
  return std::sqrt(s1 * s1 + s2 * s2 + s3 * s3 + s4 * s4);
}

double geometry_error(double displacement_m, const SimulationSettings& st, bool compass) {
  const double tilt = st.imu.accel_bias_b.head<2>().norm() / kG;
  return displacement_m * tilt * (1.0 + (compass ? std::tan(st.field.inclination_rad) : 0.0));
}

class EskfLinearMove : public ::testing::TestWithParam<Vec3> {};

TEST_P(EskfLinearMove, ATwentyCentimetreMoveEndsWithinTheDerivedBound) {
  // GIVEN 2 s rest, a 0.2 m minimum-jerk move in 2 s, 2 s rest; datasheet noise and biases
  const SimulationSettings st = mpu9250_run(42);
  const SyntheticRun run = simulate(scenarios::linear_move(GetParam()), st);
  // WHEN the ESKF runs (forward only, and with the smoother)
  EskfSettings forward_only;
  forward_only.smoothing = false;
  const auto fwd = run_eskf(run, st, forward_only);
  const auto smo = run_eskf(run, st);
  // THEN the end position is within 5 sigma of the budget above (6.5 mm -> 33 mm) plus the
  // geometry the bias imposes (0.2 m * 29 mrad * (1 + 1.6) = 15 mm)
  const double bound = 5.0 * move_error_sigma(2.0, 2.0) + geometry_error(0.2, st, true);
  const Vec3 e_fwd = fwd.back().p_n - run.truth.back().p_n;
  const Vec3 e_smo = smo.back().p_n - run.truth.back().p_n;
  EXPECT_LT(e_fwd.norm(), bound);
  EXPECT_LT(e_smo.norm(), bound);
  // and no ZUPT fired while the table moved faster than the ZUPT's own noise (0.01 m/s)
  for (std::size_t k = 0; k < fwd.size(); ++k) {
    if (run.truth[k].v_n.norm() > 0.01) {
      ASSERT_EQ(fwd[k].flags & kFlagStance, 0u) << "t " << run.imu[k].t_s;
    }
  }
  // and the ZARU kept working through the move (no rotation)
  EXPECT_NE(fwd[run.index_at(3.0)].flags & kFlagStill, 0u);
  std::printf(
      "[measured] move (%.1f, %.1f, %.1f) m: end error forward %.2f mm, smoothed %.2f "
      "mm, bound %.1f mm\n",
      GetParam().x(), GetParam().y(), GetParam().z(), 1e3 * e_fwd.norm(), 1e3 * e_smo.norm(),
      1e3 * bound);
}

// The thesis's four linear-table experiments: X+, X-, Y+, Y-.
INSTANTIATE_TEST_SUITE_P(ThesisAxes, EskfLinearMove,
                         ::testing::Values(Vec3(0.2, 0, 0), Vec3(-0.2, 0, 0), Vec3(0, 0.2, 0),
                                           Vec3(0, -0.2, 0)));

TEST(Eskf, TrapezoidalStepperMoveWithACruiseIsNotZeroVelocityUpdated) {
  // GIVEN a trapezoidal move: 1 s of its 2 s at constant velocity (0.133 m/s), which no
  // specific-force test can tell from rest
  const SimulationSettings st = mpu9250_run(43);
  const SyntheticRun run = simulate(
      scenarios::linear_move(Vec3(0.2, 0, 0), 2.0, 2.0, 2.0, ProfileShape::kTrapezoidal), st);
  const auto track = run_eskf(run, st);
  // THEN the velocity gate keeps the ZUPT off and the move ends within the same bound
  for (std::size_t k = 0; k < track.size(); ++k) {
    if (run.truth[k].v_n.norm() > 0.01) {
      ASSERT_EQ(track[k].flags & kFlagStance, 0u) << "t " << run.imu[k].t_s;
    }
  }
  EXPECT_LT((track.back().p_n - run.truth.back().p_n).norm(),
            5.0 * move_error_sigma(2.0, 2.0) + geometry_error(0.2, st, true));
}

TEST(Eskf, AMoveWithALongCruiseIsNotZeroVelocityUpdated) {
  // GIVEN a trapezoidal move: 0.2 m in 3 s, 1.5 s of it at a constant 0.089 m/s (ramps at
  // 0.18 m/s^2). A forced ZUPT after 1 s of stance decisions once zeroed such a cruise.
  const SimulationSettings st = mpu9250_run(44);
  const SyntheticRun run = simulate(
      scenarios::linear_move(Vec3(0.2, 0, 0), 3.0, 2.0, 2.0, ProfileShape::kTrapezoidal), st);
  const auto track = run_eskf(run, st);
  // THEN no stance is applied while the table moves, and the move ends within the bound
  for (std::size_t k = 0; k < track.size(); ++k) {
    if (run.truth[k].v_n.norm() > 0.01) {
      ASSERT_EQ(track[k].flags & kFlagStance, 0u) << "t " << run.imu[k].t_s;
    }
  }
  EXPECT_LT((track.back().p_n - run.truth.back().p_n).norm(),
            5.0 * move_error_sigma(2.0, 3.0) + geometry_error(0.2, st, true));
}

class EskfTurn : public ::testing::TestWithParam<double> {};

TEST_P(EskfTurn, ANinetyDegreeTurnGivesTheRightYaw) {
  // GIVEN a +-90 deg rotary-plate turn in 2 s between 2 s rests, starting at yaw 30 deg, with
  // a residual accelerometer bias of a calibrated part (3-5 mg) and datasheet gyro bias
  SimulationSettings st = mpu9250_run(7);
  st.imu.accel_bias_b = Vec3(0.03, -0.02, 0.05);
  const double yaw0 = 30.0 * kDeg;
  const SyntheticRun run = simulate(
      scenarios::yaw_turn(GetParam(), 2.0, 2.0, 2.0, quat_from_euler(Vec3(0, 0, yaw0))), st);
  // Gyro budget over the 6 s run: ARW sqrt(q_g 6 s) = 0.30 mrad, rest-mean bias error
  // sigma_g / sqrt(n) * 4 s = 0.35 mrad, Earth rate's horizontal part re-projected by the turn
  // (not modelled) 6.1e-5 rad/s * 2 s = 0.12 mrad: 1 mrad covers them; 5 sigma -> 5 mrad.
  const double gyro_bound = 5e-3;
  {
    // WHEN no magnetometer is used THEN the yaw change is the turn
    EskfSettings es;
    es.use_magnetometer = false;
    const auto track = run_eskf(run, st, es);
    const double turned = wrap_pi(track.back().rpy.z() - track.front().rpy.z());
    EXPECT_NEAR(wrap_pi(turned - GetParam()), 0.0, gyro_bound);
    std::printf("[measured] turn %+.0f deg without compass: yaw error %.3f mrad\n",
                GetParam() / kDeg, 1e3 * wrap_pi(turned - GetParam()));
  }
  {
    // WHEN the compass is used THEN the absolute yaw is right. The rest window cannot split
    // the horizontal accelerometer bias from tilt, so the tilt is off by up to |b_h| / g =
    // 3.7 mrad, which tilt-compensation turns into up to tan(I) |b_h| / g = 5.9 mrad of heading
    // at I = 58 deg; plus the gyro budget above.
    const double b_h = st.imu.accel_bias_b.head<2>().norm();
    const double bound = std::tan(st.field.inclination_rad) * b_h / kG + gyro_bound;
    const auto track = run_eskf(run, st);
    const double err = wrap_pi(track.back().rpy.z() - (yaw0 + GetParam()));
    EXPECT_NEAR(err, 0.0, bound);
    std::size_t yaw_corrections = 0;
    for (const Estimate& e : track) yaw_corrections += (e.flags & kFlagYawCorrection) ? 1u : 0u;
    EXPECT_GT(yaw_corrections, 500u);  // ~100 Hz of compass updates over 6 s
    std::printf("[measured] turn %+.0f deg with compass: yaw error %.3f mrad (bound %.1f)\n",
                GetParam() / kDeg, 1e3 * err, 1e3 * bound);
  }
}

INSTANTIATE_TEST_SUITE_P(ThesisTurns, EskfTurn, ::testing::Values(90.0 * kDeg, -90.0 * kDeg));

TEST(Eskf, SmoothingReducesThePositionErrorOfAMove) {
  // GIVEN the X+ move for 5 seeds fixed in advance, with the residual bias of a calibrated part
  // (3-5 mg) and no compass: then the error is the noise-driven, observable part that a
  // smoother can act on. (With 25 mg of horizontal bias and the compass the error is dominated
  // by the geometry above, which no smoother can see: measured mean RMS 6.9 mm either way.)
  double sum_fwd = 0.0, sum_smo = 0.0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SimulationSettings st = mpu9250_run(seed);
    st.imu.accel_bias_b = Vec3(0.03, -0.02, 0.05);
    const SyntheticRun run = simulate(scenarios::linear_move(Vec3(0.2, 0, 0)), st);
    EskfSettings forward_only;
    forward_only.smoothing = false;
    forward_only.use_magnetometer = false;
    EskfSettings smoothing = forward_only;
    smoothing.smoothing = true;
    const auto fwd = run_eskf(run, st, forward_only);
    EskfEstimator eskf(smoothing);
    const auto smo = replay(eskf, run, st.context(), kRestS);
    EXPECT_GE(eskf.smoothed_segment_count(), 2u);
    // WHEN the RMS position error over the move and the rest after it is compared
    const double e_fwd = rms_position_error(fwd, run, 2.0, 6.0);
    const double e_smo = rms_position_error(smo, run, 2.0, 6.0);
    sum_fwd += e_fwd;
    sum_smo += e_smo;
    std::printf(
        "[measured] move X+ seed %llu: RMS position error forward %.2f mm, smoothed "
        "%.2f mm\n",
        static_cast<unsigned long long>(seed), 1e3 * e_fwd, 1e3 * e_smo);
  }
  // THEN the smoother (which uses the ZUPTs after the move for the whole move) is better on
  // average: RTS minimises the expected error given the segment's data, not every draw's
  EXPECT_LT(sum_smo, sum_fwd);
}

TEST(Eskf, SmoothingRepairsTheMoveAndTurnWhereTheBiasShowsUp) {
  // GIVEN experiment 7 (0.2 m along x while turning +90 deg) with datasheet biases: the turn
  // separates the 29 mg horizontal accelerometer bias from the tilt it hid in, so the forward
  // filter learns it only at the rest after the move
  const SimulationSettings st = mpu9250_run(3);
  const SyntheticRun run = simulate(scenarios::move_and_turn(Vec3(0.2, 0, 0), 90.0 * kDeg), st);
  EskfSettings forward_only;
  forward_only.smoothing = false;
  const auto fwd = run_eskf(run, st, forward_only);
  const auto smo = run_eskf(run, st);
  const double e_fwd = rms_position_error(fwd, run, 2.0, 6.0);
  const double e_smo = rms_position_error(smo, run, 2.0, 6.0);
  // THEN smoothing lowers the error, and the yaw is right to the compass's tilt sensitivity
  // (tan(I) |b_h| / g = 47 mrad at most: the turn separates bias from tilt only partly) plus
  // the 5 mrad gyro bound of the turn test
  EXPECT_LT(e_smo, e_fwd);
  const double b_h = st.imu.accel_bias_b.head<2>().norm();
  EXPECT_NEAR(wrap_pi(smo.back().rpy.z() - yaw_of(run.truth.back().q_nb)), 0.0,
              std::tan(st.field.inclination_rad) * b_h / kG + 5e-3);
  std::printf(
      "[measured] move+turn: RMS position error forward %.2f mm, smoothed %.2f mm; end "
      "error forward %.2f mm, smoothed %.2f mm\n",
      1e3 * e_fwd, 1e3 * e_smo, 1e3 * (fwd.back().p_n - run.truth.back().p_n).norm(),
      1e3 * (smo.back().p_n - run.truth.back().p_n).norm());
}

TEST(Eskf, SmoothedEstimatesAreFlaggedAndSmoothingCanBeTurnedOff) {
  const SimulationSettings st = mpu9250_run(9);
  const SyntheticRun run = simulate(scenarios::linear_move(Vec3(0, 0.2, 0)), st);
  const auto smo = run_eskf(run, st);
  // Every sample of the motion is smoothed; once the next rest has settled (smoothing_settle_s
  // after its ZUPTs began, plus the detector's window), the rest keeps its forward estimates.
  const double settle = EskfSettings{}.smoothing_settle_s + 0.2;
  double motion_end = 0.0;
  for (std::size_t k = 0; k < smo.size(); ++k)
    if (run.truth[k].v_n.norm() > 0.0) motion_end = run.imu[k].t_s;
  for (std::size_t k = 0; k < smo.size(); ++k) {
    if (run.truth[k].v_n.norm() > 0.0) {
      ASSERT_NE(smo[k].flags & kFlagSmoothed, 0u) << run.imu[k].t_s;
    }
    if (run.imu[k].t_s > motion_end + settle) {
      ASSERT_EQ(smo[k].flags & kFlagSmoothed, 0u) << run.imu[k].t_s;
    }
  }
  EskfSettings off;
  off.smoothing = false;
  const auto fwd = run_eskf(run, st, off);
  for (const Estimate& e : fwd) ASSERT_EQ(e.flags & kFlagSmoothed, 0u);
  // The last sample ends a segment, where the smoother starts from the filter: equal.
  EXPECT_LT((smo.back().p_n - fwd.back().p_n).norm(), 1e-12);
}

TEST(Eskf, BadInputYieldsFlagsNotCrashes) {
  // GIVEN a move with a NaN sample, a sample that goes back in time, a NaN magnetometer
  // sample, a 0.1 s gap and an infinite gyro reading
  const SimulationSettings st = mpu9250_run(5);
  SyntheticRun run = simulate(scenarios::linear_move(Vec3(0.2, 0, 0)), st);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EskfEstimator eskf;
  eskf.initialise(st.context(), run.rest_window(kRestS));
  std::vector<Estimate> track;
  std::uint32_t seen = 0;
  std::size_t j = 0;
  for (std::size_t k = 0; k < run.imu.size(); ++k) {
    while (j < run.mag.size() && run.mag[j].t_s <= run.imu[k].t_s) {
      MagSample m = run.mag[j++];
      if (j == 300) m.m_b.x() = nan;
      eskf.add_mag(m);
    }
    if (k >= 2500 && k < 2550) continue;  // a 0.1 s gap mid-move
    ImuSample s = run.imu[k];
    if (k == 1500) s.specific_force_b.y() = nan;
    if (k == 1800) s.omega_b.z() = std::numeric_limits<double>::infinity();
    if (k == 2000) s.t_s -= 0.01;  // back in time
    track.push_back(eskf.add_imu(s));
    seen |= track.back().flags;
  }
  eskf.finish(track);
  // THEN every problem shows as its flag, nothing is NaN, and the estimator kept going
  EXPECT_NE(seen & kFlagInvalidInput, 0u);
  EXPECT_NE(seen & kFlagMagRejected, 0u);
  EXPECT_NE(seen & kFlagTimeGap, 0u);
  EXPECT_EQ(eskf.rejected_imu_samples(), 3u);
  EXPECT_EQ(eskf.rejected_mag_samples(), 1u);
  for (const Estimate& e : track) {
    ASSERT_TRUE(e.p_n.allFinite() && e.v_n.allFinite() && e.q_nb.coeffs().allFinite());
  }
  EXPECT_TRUE(eskf.covariance().allFinite());
  // and, the gap being mid-move, the end position is still within a few centimetres
  EXPECT_LT((track.back().p_n - run.truth.back().p_n).norm(), 0.05);
}

TEST(Eskf, ADisturbedMagnetometerIsRejectedAndLeavesTheYawAlone) {
  // GIVEN a rest then a 90 deg turn, where from 3 s on a nearby motor doubles the field and
  // skews it by 60 deg
  const SimulationSettings st = mpu9250_run(8);
  SyntheticRun run = simulate(scenarios::yaw_turn(90.0 * kDeg), st);
  const Eigen::AngleAxisd skew_field(60.0 * kDeg, Vec3::UnitZ());
  for (MagSample& m : run.mag) {
    if (m.t_s >= 3.0) m.m_b = 2.0 * (skew_field * m.m_b);
  }
  EskfEstimator eskf;
  const auto track = replay(eskf, run, st.context(), kRestS);
  // THEN those samples are flagged as rejected (field magnitude vs the WMM total intensity)
  // (one flag per rejected sample: each lands on the next IMU estimate, 5 per magnetometer
  // sample at 500/100 Hz)
  std::size_t rejected_flags = 0, disturbed = 0;
  for (const Estimate& e : track) rejected_flags += (e.flags & kFlagMagRejected) ? 1u : 0u;
  for (const MagSample& m : run.mag) disturbed += m.t_s >= 3.0 ? 1u : 0u;
  EXPECT_EQ(rejected_flags, disturbed);
  // and the yaw is the gyro's (bound of the turn test with compass: 5 mrad + tilt coupling,
  // here the datasheet bias: tan(58 deg) * 29 mg = 47 mrad)
  const double b_h = st.imu.accel_bias_b.head<2>().norm();
  EXPECT_NEAR(wrap_pi(track.back().rpy.z() - 90.0 * kDeg), 0.0,
              std::tan(st.field.inclination_rad) * b_h / kG + 5e-3);
}

TEST(Eskf, HotPathStateStaysSymmetricPositiveDefinite) {
  // GIVEN the shaking table at 8.92 Hz (10.4 mm peak-to-peak, table 4.4) for 5 s
  const SimulationSettings st = mpu9250_run(4);
  const SyntheticRun run = simulate(scenarios::shake(8.92, 0.0104), st);
  EskfEstimator eskf;
  eskf.initialise(st.context(), run.rest_window(kRestS));
  for (const ImuSample& s : run.imu) eskf.add_imu(s);
  // THEN P is symmetric and positive definite (Joseph form) and the body ends where it began,
  // within 5 sigma of the move budget over the 5 s of shaking (no ZUPT can help while it shakes;
  // the net displacement is zero, so the bias geometry adds nothing)
  const auto& P = eskf.covariance();
  EXPECT_LT((P - P.transpose()).norm(), 1e-15);
  EXPECT_EQ(Eigen::LLT<EskfEstimator::Mat15>(P).info(), Eigen::Success);
  EXPECT_LT(eskf.state().p_n.norm(), 5.0 * move_error_sigma(2.0, 5.0));
  std::printf("[measured] shake 8.92 Hz: end position error %.2f mm\n",
              1e3 * eskf.state().p_n.norm());
}

namespace {
// Peak-to-peak as the scorer defines it (docs/run-record.md): the median over whole cycles of
// n samples of max - min of x. Written here from that definition, so that the hikz tests share
// no code with the rig.
double median_cycle_peak_to_peak(const std::vector<double>& x, std::size_t n) {
  std::vector<double> pp;
  for (std::size_t i = 0; n > 0 && i + n <= x.size(); i += n) {
    const auto [lo, hi] = std::minmax_element(x.begin() + static_cast<std::ptrdiff_t>(i),
                                              x.begin() + static_cast<std::ptrdiff_t>(i + n));
    pp.push_back(*hi - *lo);
  }
  if (pp.empty()) return 0.0;
  std::sort(pp.begin(), pp.end());
  return pp[pp.size() / 2];  // the upper median for an even count, as the scorer
}
}  // namespace

TEST(Eskf, AGlideAfterAShakeIsNotZeroVelocityUpdatedAndSmoothingKeepsTheAmplitude) {
  // GIVEN the 6.25 Hz, 6.8 mm shake, and at its end a 3.6 mm stepper move whose 80 ms cruise at
  // 30 mm/s has no acceleration (a top floor swinging through its velocity peak looks the same),
  // then rest
  const SimulationSettings st = mpu9250_run(3);
  const double f = 6.25, pp = 6.8e-3;
  Trajectory traj;
  traj.rest(kRestS + 1.0)
      .shake(Vec3::UnitX(), pp, f, 31)
      .move(Vec3(3.6e-3, 0.0, 0.0), 0.16, ProfileShape::kTrapezoidal)
      .rest(5.0);
  const SyntheticRun run = simulate(traj, st);
  EskfSettings forward_only;
  forward_only.smoothing = false;
  const std::vector<Estimate> fwd = run_eskf(run, st, forward_only);
  const std::vector<Estimate> smo = run_eskf(run, st);
  // the steady cycles of the shake (one cycle left out at each end)
  const double t0 = kRestS + 1.0 + 1.0 / f, t1 = kRestS + 1.0 + 30.0 / f;
  std::vector<double> x_true, x_fwd, x_smo;
  for (std::size_t k = 0; k < run.imu.size(); ++k) {
    if (run.imu[k].t_s < t0 || run.imu[k].t_s >= t1) continue;
    x_true.push_back(run.truth[k].p_n.x());
    x_fwd.push_back(fwd[k].p_n.x());
    x_smo.push_back(smo[k].p_n.x());
  }
  const auto n = static_cast<std::size_t>(std::lround(mpu9250::kImuRateHz / f));
  const double e_fwd = median_cycle_peak_to_peak(x_fwd, n) - median_cycle_peak_to_peak(x_true, n);
  const double e_smo = median_cycle_peak_to_peak(x_smo, n) - median_cycle_peak_to_peak(x_true, n);
  // THEN the glide got no ZUPT: the track says stance only where the truth is still. Before a
  // stance had to last 50 ms, the glide's ZUPTs (30 mm/s against sqrt(P_v + R) ~ 17 mm/s: inside
  // the gate) were applied and dragged the velocity towards zero while the body still moved.
  for (std::size_t k = 0; k < smo.size(); ++k) {
    if ((smo[k].flags & kFlagStance) == 0) continue;
    EXPECT_LT(run.truth[k].v_n.norm(), 5e-3) << "t " << run.imu[k].t_s;
  }
  // and the smoothed peak-to-peak is within 1.1 mm of the truth and no worse than the forward
  // filter's by more than 0.2 mm. Bound: a drift d per cycle biases max - min by up to d/2 (max
  // and min are half a cycle apart); the accelerometer noise alone gives a velocity random walk
  // of sigma sqrt(q_a t) = 4.6 mm/s after 5 s; 3 sigma is 2.2 mm per 0.16 s cycle, 1.1 mm of bias.
  EXPECT_LT(std::abs(e_smo), 1.1e-3) << "forward " << e_fwd << " smoothed " << e_smo;
  EXPECT_LT(std::abs(e_smo), std::abs(e_fwd) + 0.2e-3)
      << "forward " << e_fwd << " smoothed " << e_smo;
}

namespace {

// A damped pendulum of length L swinging about the north axis, the IMU on the rod, held at the
// release angle for kRestS first (the rest window), then released: theta(t) = A e^(-t/tau)
// cos(w0 t), w0 = sqrt(g / L). The body turns with the rod (C_nb = Rx(theta), omega_b =
// theta' x), the sensor at p = Rx(theta) (0, 0, L): everything from those kinematics, so the
// specific force f_b = C_bn (a_n - g_n) is exact. No magnetometer.
struct PendulumRun {
  SyntheticRun run;
  std::vector<double> theta;
};
PendulumRun pendulum(double amplitude_rad, double length_m, double duration_s, double tau,
                     const Vec3& ba, std::uint64_t seed) {
  const double g = kG, w0 = std::sqrt(g / length_m), dt = 1.0 / mpu9250::kImuRateHz;
  const ImuErrors e = ImuErrors::mpu9250_noise();
  const Vec3 bg = Vec3(0.8, -0.5, 1.2) * kDeg;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  auto noise = [&](double s) {
    Vec3 v = Vec3::Zero();
    for (int i = 0; i < 3; ++i) v(i) = s * n01(rng);
    return v;
  };
  PendulumRun out;
  const auto steps = static_cast<std::size_t>((kRestS + duration_s) / dt);
  for (std::size_t k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt, u = std::max(0.0, t - kRestS);
    const double env = amplitude_rad * std::exp(-u / tau), c = std::cos(w0 * u),
                 s = std::sin(w0 * u);
    double th = env * c, thd = env * (-c / tau - w0 * s),
           thdd = env * ((1.0 / (tau * tau) - w0 * w0) * c + 2.0 * w0 / tau * s);
    if (t < kRestS) thd = thdd = 0.0;
    const Mat3 C = Eigen::AngleAxisd(th, Vec3::UnitX()).toRotationMatrix();
    // p = L (0, -sin th, cos th): a = L th'' (0, -cos, -sin) + L th'^2 (0, sin, -cos).
    const Vec3 a_n = length_m * thdd * Vec3(0.0, -std::cos(th), -std::sin(th)) +
                     length_m * thd * thd * Vec3(0.0, std::sin(th), -std::cos(th));
    MotionState m;
    m.q_nb = Quat(C);
    m.a_n = a_n;
    ImuSample imu;
    imu.t_s = t;
    const Vec3 na = noise(e.accel_sigma_mps2), ng = noise(e.gyro_sigma_radps);
    const Vec3 g_n(0.0, 0.0, g), rate(thd, 0.0, 0.0);
    imu.specific_force_b = C.transpose() * (a_n - g_n) + ba + na;
    imu.omega_b = rate + bg + ng;
    out.run.imu.push_back(imu);
    out.run.truth.push_back(m);
    out.theta.push_back(th);
  }
  return out;
}

double rms_tilt_deg(const std::vector<Estimate>& track, const SyntheticRun& run) {
  double ss = 0.0;
  for (std::size_t k = 0; k < track.size(); ++k) {
    const double e = tilt_between(track[k].q_nb, run.truth[k].q_nb);
    ss += e * e;
  }
  return std::sqrt(ss / static_cast<double>(track.size())) / kDeg;
}

}  // namespace

TEST(Eskf, APendulumsTurningPointsAreNotZeroVelocityUpdated) {
  // GIVEN a 0.4 m pendulum released from 20 deg, decaying with tau = 12 s over 20 s (down to
  // 3.8 deg): at each turning point v = 0 and omega = 0 for a moment, and the adapted GLRT
  // calls it stance, but the specific force points along the rod, theta off vertical
  NavigationContext ctx;
  ctx.gravity_mps2 = kG;
  const PendulumRun p = pendulum(20.0 * kDeg, 0.4, 20.0, 12.0, Vec3(0.25, -0.15, 0.35), 7);
  EskfSettings no_gates;
  no_gates.zupt_vertical_gate = false;
  no_gates.accel_scale_factor_sigma = no_gates.gyro_scale_factor_sigma = 0.0;
  no_gates.zupt_gate_only_without_rotation = true;  // the velocity gate off after a turn
  EskfEstimator with(EskfSettings{}), without(no_gates);
  // WHEN eskf runs with its defaults, and without its stance gates
  const std::vector<Estimate> a = replay(with, p.run, ctx, kRestS);
  const std::vector<Estimate> b = replay(without, p.run, ctx, kRestS);
  const double tilt_with = rms_tilt_deg(a, p.run), tilt_without = rms_tilt_deg(b, p.run);
  std::printf("[measured] pendulum: tilt RMS %.3f deg with the stance gates, %.3f deg without\n",
              tilt_with, tilt_without);
  // THEN the tilt stays that of the rest window: the 0.29 m/s^2 horizontal accelerometer bias
  // is indistinguishable from tilt at rest (1.7 deg), the swing about one axis separates only
  // part of it; 3 deg bounds that (measured 1.6). Turning points below ~3 deg still pass the
  // vertical gate (the filter's own tilt uncertainty is that large) and are ZUPTed, which
  // levels the filter onto the rod by at most their angle
  EXPECT_LT(tilt_with, 3.0);
  // while without the gates the turning points level the filter onto the rod (measured 11.9)
  EXPECT_GT(tilt_without, 3.0 * tilt_with);
}

// --- Vibration in place: the zero-mean-velocity update (EskfSettings::vibration_update).

TEST(SyntheticMotion, ARingDownStartsAtRestAndItsDerivativesAgree) {
  Trajectory traj;
  traj.rest(1.0).ring_down(Vec3(1.0, 2.0, 0.0), 5e-3, 3.4, 0.02, 4.0);
  const MotionState m0 = traj.at(1.0);
  EXPECT_LT(m0.p_n.norm(), 1e-12);
  EXPECT_LT(m0.v_n.norm(), 1e-12);
  const double h = 1e-5;
  for (double t = 1.1; t < 5.0; t += 0.37) {
    const MotionState a = traj.at(t - h), b = traj.at(t), c = traj.at(t + h);
    EXPECT_LT((b.v_n - (c.p_n - a.p_n) / (2 * h)).norm(), 1e-7) << t;
    EXPECT_LT((b.a_n - (c.v_n - a.v_n) / (2 * h)).norm(), 1e-5) << t;
  }
  // It oscillates about the point 5 mm back along its direction, and has decayed to e^(-zeta w t)
  const Vec3 centre = -Vec3(1.0, 2.0, 0.0).normalized() * 5e-3;
  EXPECT_NEAR((traj.final_position_n() - centre).norm(),
              5e-3 * std::exp(-0.02 * 2 * kPi * 3.4 * 4.0), 5e-3 * 0.05);
}

namespace {
// Runs eskf over the run sample by sample (as replay() does) and keeps its per-step diagnostics.
struct DiagnosedRun {
  std::vector<Estimate> track;
  std::vector<EskfStepDiagnostics> diag;
  std::size_t vibration_updates = 0;
};
DiagnosedRun run_diagnosed(const SyntheticRun& run, const SimulationSettings& st,
                           const EskfSettings& es = {}) {
  EskfEstimator eskf(es);
  eskf.initialise(st.context(), run.rest_window(kRestS));
  DiagnosedRun out;
  std::size_t j = 0;
  for (const ImuSample& s : run.imu) {
    while (j < run.mag.size() && run.mag[j].t_s <= s.t_s) eskf.add_mag(run.mag[j++]);
    out.track.push_back(eskf.add_imu(s));
    out.diag.push_back(eskf.diagnostics());
  }
  eskf.finish(out.track);
  out.vibration_updates = eskf.vibration_update_count();
  return out;
}
double max_position_error(const std::vector<Estimate>& track, const SyntheticRun& run,
                          double from_s) {
  double e = 0.0;
  for (std::size_t k = 0; k < track.size(); ++k)
    if (run.imu[k].t_s >= from_s) e = std::max(e, (track[k].p_n - run.truth[k].p_n).norm());
  return e;
}
}  // namespace

TEST(Eskf, ARingDownAfterARestStaysBoundedByTheZeroMeanVelocityUpdate) {
  // GIVEN 3 s at rest, then a structure released 5 mm off its centre, ringing down along x at
  // 3.4 Hz (the shaking table's frame, docs/shaking-table.md) with zeta = 0.01 for 12 s: its
  // acceleration falls from 2.3 to 0.18 m/s^2, never low enough for the GLRT to call rest, so
  // without the update the filter navigates the 12 s unaided
  const double A = 5e-3, T = EskfSettings{}.vibration_window_s, t0 = kRestS + 1.0;
  EskfSettings off;
  off.vibration_update = false;
  // Bound with the update: the position is tied to the centre within the amplitude A (the
  // residuals (p(t) - p(t0)) / T of successive windows telescope), plus the random walk of the
  // noise the update leaves in each window's mean velocity, R = q_a T / 3 + g^2 q_g T^3 / 20
  // per axis (eskf.cpp), over the K = 6 windows: T sqrt(K R) per axis, 9 mm; 21 mm in all.
  const double r_noise = kQa * T / 3.0 + kG * kG * kQg * T * T * T / 20.0;
  const double bound = A + std::sqrt(3.0) * T * std::sqrt(6.0 * r_noise);
  for (std::uint64_t seed : {21u, 22u, 23u, 24u}) {
    const SimulationSettings st = mpu9250_run(seed);
    Trajectory traj;
    traj.rest(t0).ring_down(Vec3::UnitX(), A, 3.4, 0.01, 12.0);
    const SyntheticRun run = simulate(traj, st);
    // WHEN eskf runs with its defaults, and without the zero-mean-velocity update
    const DiagnosedRun with = run_diagnosed(run, st);
    const DiagnosedRun without = run_diagnosed(run, st, off);
    std::size_t stance = 0;
    for (std::size_t k = 0; k < with.track.size(); ++k)
      if (run.imu[k].t_s > t0 + 0.1 && (with.track[k].flags & kFlagStance) != 0) ++stance;
    const double e_with = max_position_error(with.track, run, t0);
    const double e_without = max_position_error(without.track, run, t0);
    std::printf(
        "[measured] ring-down seed %llu: %zu updates, max position error %.2f mm with "
        "(bound %.1f), %.2f mm without\n",
        static_cast<unsigned long long>(seed), with.vibration_updates, 1e3 * e_with, 1e3 * bound,
        1e3 * e_without);
    // THEN there is no ZUPT in the ring-down, every one of its six windows is applied,
    EXPECT_EQ(stance, 0u) << seed;
    EXPECT_EQ(with.vibration_updates, 6u) << seed;
    // the position stays within the bound (measured 4.5-9.7 mm over these seeds),
    EXPECT_LT(e_with, bound) << seed;
    // while without the update the filter drifts 54-231 mm (measured), 10-45x as far
    EXPECT_GT(e_without, 3.0 * e_with) << seed;
    EXPECT_GT(e_without, bound) << seed;
  }
}

namespace {
// A base trajectory with a vibration A (1 - cos(w (t - t_on))) / 2 along dir added between t_on
// and t_off (whole cycles, so it starts and ends at rest): a table that hums as it cruises.
struct VibratingMotion {
  Trajectory base;
  Vec3 dir = Vec3::UnitX();
  double A = 0.0, f = 0.0, t_on = 0.0, t_off = 0.0;
  double duration_s() const { return base.duration_s(); }
  MotionState at(double t) const {
    MotionState m = base.at(t);
    if (t > t_on && t < t_off) {
      const double w = 2.0 * kPi * f, u = t - t_on;
      m.p_n += dir * (0.5 * A * (1.0 - std::cos(w * u)));
      m.v_n += dir * (0.5 * A * w * std::sin(w * u));
      m.a_n += dir * (0.5 * A * w * w * std::cos(w * u));
    }
    return m;
  }
};
}  // namespace

TEST(Eskf, ACruiseAtConstantSpeedAfterAMoveGetsNoZeroMeanVelocityUpdate) {
  // GIVEN a trapezoidal move of 0.3 m in 3.5 s, with no turn: 0.25 s of acceleration at
  // 0.37 m/s^2, 3 s at a constant 0.092 m/s (the thesis's linear-table speed), 0.25 s of
  // deceleration. The first window of the zero-mean-velocity update closes in the cruise.
  const SimulationSettings st = mpu9250_run(45);
  Trajectory traj;
  traj.rest(kRestS).move(Vec3(0.3, 0, 0), 3.5, ProfileShape::kTrapezoidal, 0.25 / 3.5).rest(2.0);
  const SyntheticRun run = simulate(traj, st);
  EskfSettings no_oscillation_test;
  no_oscillation_test.vibration_min_cycles = 0.0;
  const double chi2 = EskfSettings{}.vibration_gate_chi2;
  for (const EskfSettings& es : {EskfSettings{}, no_oscillation_test}) {
    const DiagnosedRun r = run_diagnosed(run, st, es);
    // THEN the window closes while it cruises and does not get the update: the oscillation
    // test refuses it (a move goes one way once, 2.3 "cycles" measured; a cruise not at all),
    // and without that test the gates do (the velocity, 0.09 m/s, against the filter's few
    // mm/s of uncertainty after 2 s from rest)
    std::size_t closed = 0;
    for (std::size_t k = 0; k < r.diag.size(); ++k) {
      const EskfStepDiagnostics& d = r.diag[k];
      if (!d.vibration_window_closed) continue;
      ++closed;
      std::printf(
          "[measured] cruise (min cycles %.0f): window at %.2f s, var(a) / noise %.1f, "
          "%.2f cycles, trend NIS %.1f, velocity NIS %.1f\n",
          es.vibration_min_cycles, run.imu[k].t_s, d.vibration_accel_ratio, d.vibration_cycles,
          d.vibration_trend_nis, d.vibration_nis);
      EXPECT_FALSE(d.vibration_applied) << "t " << run.imu[k].t_s;
      if (es.vibration_min_cycles > 0.0) {
        EXPECT_LT(d.vibration_cycles, es.vibration_min_cycles);
      } else {
        EXPECT_TRUE(d.vibration_trend_nis > chi2 || d.vibration_nis > chi2);
      }
    }
    EXPECT_EQ(closed, 1u);
    EXPECT_EQ(r.vibration_updates, 0u);
    for (const Estimate& e : r.track) ASSERT_EQ(e.flags & kFlagVibration, 0u);
    // and there is no ZUPT while it moves, and the move ends within the bound of the other moves
    for (std::size_t k = 0; k < r.track.size(); ++k) {
      if (run.truth[k].v_n.norm() > 0.01) {
        ASSERT_EQ(r.track[k].flags & kFlagStance, 0u) << "t " << run.imu[k].t_s;
      }
    }
    EXPECT_LT((r.track.back().p_n - run.truth.back().p_n).norm(),
              5.0 * move_error_sigma(2.0, 3.5) + geometry_error(0.3, st, true));
  }
}

TEST(Eskf, AMoveThatVibratesIsRefusedByTheTrendAndVelocityGates) {
  // GIVEN a trapezoidal move of 0.6 m in 8 s (2 s at 0.05 m/s^2, 4 s at 0.1 m/s, 2 s of
  // slowing down) with a 5 Hz, 4 mm vibration along it from start to end (40 cycles): every
  // window passes the oscillation test, there is no ZUPT, and the filter's velocity uncertainty
  // grows to 27 mm/s by the end
  const SimulationSettings st = mpu9250_run(46);
  VibratingMotion m;
  m.base = scenarios::linear_move(Vec3(0.6, 0, 0), 8.0, 2.0, 2.0, ProfileShape::kTrapezoidal);
  m.A = 4e-3;
  m.f = 5.0;
  m.t_on = 2.0;
  m.t_off = 10.0;
  const SyntheticRun run = simulate(m, st);
  const DiagnosedRun r = run_diagnosed(run, st);
  // THEN no window gets the update: those that speed up or slow down are refused by the trend
  // gate (the last one too, where the velocity gate alone had let the update through at a NIS
  // of 6.8 and driven the velocity to -57 mm/s against a true 0), those that cruise by the
  // velocity gate
  const double chi2 = EskfSettings{}.vibration_gate_chi2;
  std::size_t closed = 0, by_trend = 0, by_velocity = 0;
  for (std::size_t k = 0; k < r.diag.size(); ++k) {
    const EskfStepDiagnostics& d = r.diag[k];
    if (!d.vibration_window_closed) continue;
    ++closed;
    std::printf(
        "[measured] vibrating move: window at %.2f s, %.1f cycles, trend NIS %.1f, "
        "velocity NIS %.1f\n",
        run.imu[k].t_s, d.vibration_cycles, d.vibration_trend_nis, d.vibration_nis);
    EXPECT_GE(d.vibration_cycles, EskfSettings{}.vibration_min_cycles);
    EXPECT_FALSE(d.vibration_applied) << "t " << run.imu[k].t_s;
    if (d.vibration_trend_nis > chi2) {
      ++by_trend;
    } else if (d.vibration_nis > chi2) {
      ++by_velocity;
    }
  }
  EXPECT_EQ(closed, 4u);
  EXPECT_GE(by_trend, 2u);
  EXPECT_GE(by_velocity, 1u);
  EXPECT_EQ(by_trend + by_velocity, closed);
  EXPECT_EQ(r.vibration_updates, 0u);
  EXPECT_LT((r.track.back().p_n - run.truth.back().p_n).norm(),
            5.0 * move_error_sigma(2.0, 8.0) + geometry_error(0.6, st, true));
}
