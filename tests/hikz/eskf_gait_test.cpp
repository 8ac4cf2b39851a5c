// eskf on a simulated foot-mounted walk (tests/support/synthetic_gait.h): short stances that are
// not still (a heel strike's ringing, roll and sway), fast swings, a pivot, a closed loop. The
// real OpenShoe walks broke the table-made detector this way (docs/real-data.md); this is the
// simulator's version of that recording.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "hikz/eskf.h"
#include "support/synthetic_gait.h"
#include "support/synthetic_motion.h"

using namespace hikz;
using namespace hikz::synthetic;

namespace {

constexpr double kRestS = 2.0;

struct WalkResult {
  double closure_m = 0.0, path_m = 0.0, stance_recall = 0.0, swing_false_stance = 0.0;
};

WalkResult walk(const EskfSettings& es, std::uint64_t seed, double impact_g = 10.0,
                double rate_hz = mpu9250::kImuRateHz) {
  GaitSettings g;
  g.impact_peak_g = impact_g;
  const Gait gait(g);
  SimulationSettings st;
  st.imu_rate_hz = rate_hz;
  st.imu = ImuErrors::mpu9250_noise(rate_hz);
  st.imu.accel_bias_b = Vec3(0.25, -0.15, 0.35);
  st.imu.gyro_bias_b = Vec3(0.8, -0.5, 1.2) * kDeg;
  st.earth.latitude_rad = 32.62 * kDeg;
  st.mag_sigma_T = 0.3e-6;
  st.seed = seed;
  const SyntheticRun run = simulate(gait, st);
  EskfEstimator eskf(es);
  const std::vector<Estimate> track = replay(eskf, run, st.context(), kRestS);
  WalkResult r;
  r.closure_m = (track.back().p_n - run.truth.back().p_n).norm();
  r.path_m = gait.path_length_m();
  // Stance recall over the walk's stances; false stance where the foot moves faster than
  // 0.1 m/s (a swing's first and last milliseconds are slower than that: still ground, in effect)
  std::size_t stance = 0, stance_hit = 0, moving = 0, moving_hit = 0;
  for (std::size_t k = 0; k < track.size(); ++k) {
    const double t = run.imu[k].t_s;
    const bool flagged = (track[k].flags & kFlagStance) != 0;
    if (gait.in_stance(t)) {
      ++stance;
      stance_hit += flagged ? 1 : 0;
    }
    if (run.truth[k].v_n.norm() > 0.1) {
      ++moving;
      moving_hit += flagged ? 1 : 0;
    }
  }
  r.stance_recall = static_cast<double>(stance_hit) / static_cast<double>(stance);
  r.swing_false_stance = static_cast<double>(moving_hit) / static_cast<double>(moving);
  return r;
}

}  // namespace

TEST(EskfGait, AFootMountedLoopWithImpactsAndShortStancesClosesWithinOnePercent) {
  // GIVEN a 24 m loop of 20 strides (0.25 s stances after heel strikes, swings at up to
  // ~420 deg/s) and a pivot, on an MPU-9250 with the datasheet's noise and turn-on biases: three
  // seeds at 500 Hz with 10 g strikes, one with 16 g, one sampled at 250 Hz (OpenShoe's rate)
  struct Case {
    std::uint64_t seed;
    double impact_g, rate_hz;
  };
  for (const Case c :
       {Case{1, 10, 500}, Case{2, 10, 500}, Case{3, 10, 500}, Case{4, 16, 500}, Case{5, 10, 250}}) {
    // WHEN eskf runs with its defaults, and with the detector's threshold taken from the rest
    // window alone (the table-made detector the real walks broke)
    const WalkResult a = walk(EskfSettings{}, c.seed, c.impact_g, c.rate_hz);
    EskfSettings fixed;
    fixed.detector.adaptive_threshold = false;
    const WalkResult b = walk(fixed, c.seed, c.impact_g, c.rate_hz);
    std::printf(
        "[measured] seed %d, %.0f g, %.0f Hz: closure %.3f m (%.2f %% of %.1f m), stance recall "
        "%.2f, stance while moving %.4f; rest-window threshold: closure %.2f m, recall %.2f\n",
        static_cast<int>(c.seed), c.impact_g, c.rate_hz, a.closure_m, 100 * a.closure_m / a.path_m,
        a.path_m, a.stance_recall, a.swing_false_stance, b.closure_m, b.stance_recall);
    // THEN the loop closes within 1 % of the path, as the real walks' bound, the moving foot is
    // never called stance, and a good part of each stance is (its first tenth of a second
    // rings)
    EXPECT_LT(a.closure_m, 0.01 * a.path_m) << c.seed;
    EXPECT_LT(a.swing_false_stance, 0.001) << c.seed;
    EXPECT_GT(a.stance_recall, 0.2) << c.seed;
    // while the rest-window threshold refuses the stances and the loop does not close
    EXPECT_LT(b.stance_recall, 0.05) << c.seed;
    EXPECT_GT(b.closure_m, 5.0 * a.closure_m) << c.seed;
  }
}

TEST(SyntheticGait, ItsKinematicsAreConsistentAndTheLoopCloses) {
  const Gait gait;
  // The loop closes and starts and ends at rest
  const MotionState a = gait.at(0.0), b = gait.at(gait.duration_s());
  EXPECT_LT(a.p_n.norm(), 1e-12);
  EXPECT_LT(b.p_n.norm(), 1e-9);
  EXPECT_LT(b.v_n.norm(), 1e-6);
  // Velocity is the derivative of position and the rate turns the attitude, everywhere
  const double h = 2e-4;
  double worst_v = 0.0, worst_w = 0.0, peak_a = 0.0, peak_w = 0.0;
  for (double t = 0.0005; t < gait.duration_s() - h; t += 0.0037) {
    const MotionState m0 = gait.at(t), m1 = gait.at(t + h);
    worst_v = std::max(worst_v, ((m1.p_n - m0.p_n) / h - 0.5 * (m0.v_n + m1.v_n)).norm());
    const Quat pred =
        m0.q_nb * quat_from_rotation_vector(0.5 * (m0.omega_nb_b + m1.omega_nb_b) * h);
    worst_w = std::max(worst_w, 2.0 * (pred.conjugate() * m1.q_nb).vec().norm());
    peak_a = std::max(peak_a, m0.a_n.norm());
    peak_w = std::max(peak_w, m0.omega_nb_b.norm());
  }
  std::printf(
      "[measured] gait: worst velocity mismatch %.2e m/s, rotation %.2e rad per 0.2 ms; peak "
      "acceleration %.1f g, peak rate %.0f deg/s\n",
      worst_v, worst_w, peak_a / 9.80665, peak_w / kDeg);
  EXPECT_LT(worst_v, 5e-4);  // the trapezoid's h^2 / 12 times the strike's jerk
  EXPECT_LT(worst_w, 1e-5);
}
