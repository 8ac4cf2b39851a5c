// The frame-free scores of a replay (rig/replay/replay_metrics.h) on synthetic tracks whose frame
// rotations and errors are known.
#include "rig/replay/replay_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "hikz/units.h"
#include "rig/replay/log_format.h"

namespace {

using hikz::kRadPerDeg;
using hikz::Quat;
using hikz::Vec3;

Quat about(const Vec3& axis, double angle_deg) {
  return Quat(Eigen::AngleAxisd(angle_deg * kRadPerDeg, axis.normalized()));
}

/// A wand waved about every axis: a smooth attitude history of large angles (several full turns).
std::vector<Quat> waved(std::size_t n, double dt) {
  std::vector<Quat> q(n);
  Quat a = about(Vec3(0.3, -0.2, 1.0), 37.0);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    const Vec3 w(1.3 * std::sin(0.7 * t), 0.9 * std::cos(0.45 * t + 1.0),
                 1.1 * std::sin(0.3 * t + 0.5) + 0.4);
    q[k] = a;
    const double ang = w.norm() * dt;
    a = (a * Quat(Eigen::AngleAxisd(ang, w.normalized()))).normalized();
  }
  return q;
}

double angle_deg(const Quat& a, const Quat& b) {
  return rig::replay::rotation_angle(a.conjugate() * b) / kRadPerDeg;
}

TEST(TwoRotationFit, RecoversKnownFrameRotationsAndScoresOnlyTheError) {
  const auto est = waved(6000, 0.01);
  const Quat L = about(Vec3(1, 2, -0.5), 143.0), R = about(Vec3(-0.4, 1, 0.7), 101.0);
  std::mt19937 gen(7);
  std::normal_distribution<double> noise(0.0,
                                         1.0 * kRadPerDeg / std::sqrt(3.0));  // 1 deg RMS angle
  std::vector<Quat> ref(est.size());
  double sum2 = 0.0;
  for (std::size_t k = 0; k < est.size(); ++k) {
    const Vec3 e(noise(gen), noise(gen), noise(gen));
    sum2 += e.squaredNorm();
    ref[k] = L * est[k] * R * Quat(Eigen::AngleAxisd(e.norm(), e.normalized()));
  }
  const double true_rms = std::sqrt(sum2 / static_cast<double>(est.size())) / kRadPerDeg;
  const auto fit = rig::replay::fit_two_rotations(est, ref);
  ASSERT_TRUE(fit.has_value());
  EXPECT_EQ(fit->samples, est.size());
  EXPECT_LT(angle_deg(fit->left, L), 0.1);
  EXPECT_LT(angle_deg(fit->right, R), 0.1);
  // the fit cannot do worse than the true rotations, and a fitted 6 parameters take little
  EXPECT_LE(fit->rms_deg, true_rms + 1e-9);
  EXPECT_GT(fit->rms_deg, 0.99 * true_rms);
}

TEST(TwoRotationFit, IsExactWithoutNoiseWhateverTheFrames) {
  const auto est = waved(3000, 0.01);
  for (const auto& [L, R] :
       {std::pair{Quat::Identity(), Quat::Identity()},
        std::pair{about(Vec3(0, 0, 1), 180.0), about(Vec3(1, 0, 0), 180.0)},
        std::pair{about(Vec3(1, 1, 1), 250.0), about(Vec3(0, 1, 0), 90.0)},
        std::pair{about(Vec3(-1, 3, 2), 17.0), about(Vec3(2, -1, 0.3), 163.0)}}) {
    std::vector<Quat> ref(est.size());
    for (std::size_t k = 0; k < est.size(); ++k) ref[k] = L * est[k] * R;
    const auto fit = rig::replay::fit_two_rotations(est, ref);
    ASSERT_TRUE(fit.has_value());
    EXPECT_LT(fit->rms_deg, 1e-6);
    EXPECT_LT(angle_deg(fit->left, L), 1e-6);
    EXPECT_LT(angle_deg(fit->right, R), 1e-6);
  }
}

// A real-data case (RepoIMU T-stick 02/2): the wand rests for 4 s, then turns; an estimate whose
// error is a slow heading drift. Alternating chordal means for L and R from a hand-eye start
// stopped at a point that put ~14 deg of error on the opening rest (3.95 deg RMS where the
// minimum is 0.87); the fit must find the global minimum, which is the drift's own size.
TEST(TwoRotationFit, FindsTheMinimumWhenTheLogOpensWithALongRest) {
  const double dt = 0.01;
  auto motion = waved(8000, dt);
  std::vector<Quat> truth(9000);
  for (std::size_t k = 0; k < truth.size(); ++k) truth[k] = k < 1000 ? motion[0] : motion[k - 1000];
  const Quat L = about(Vec3(0.1, -0.3, 1.0), 119.0), R = about(Vec3(1, 0.2, -0.1), -64.0);
  std::vector<Quat> est(truth.size()), ref(truth.size());
  double sum2 = 0.0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const double drift =
        2.0 * std::sin(static_cast<double>(k) * dt / 90.0 * std::numbers::pi);  // deg, about n's z
    sum2 += drift * drift;
    est[k] = about(Vec3(0, 0, 1), drift) * truth[k];
    ref[k] = L * truth[k] * R;
  }
  const auto fit = rig::replay::fit_two_rotations(est, ref);
  ASSERT_TRUE(fit.has_value());
  // the fitted L absorbs the mean of the drift: RMS at most the drift's RMS
  EXPECT_LE(fit->rms_deg, std::sqrt(sum2 / static_cast<double>(truth.size())) + 1e-6);
  EXPECT_LT(fit->max_deg, 2.1);
}

TEST(TwoRotationFit, NeedsPairedSamples) {
  const std::vector<Quat> one{Quat::Identity()}, two{Quat::Identity(), Quat::Identity()};
  EXPECT_FALSE(rig::replay::fit_two_rotations(one, one).has_value());
  EXPECT_FALSE(rig::replay::fit_two_rotations(two, one).has_value());
}

TEST(ReplayMetrics, ClosureIsTheFinalDistanceOverThePath) {
  // a square of side 10 m walked once that ends 0.3 m north and 0.4 m up from its start
  std::vector<hikz::Estimate> track;
  const Vec3 corners[] = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}, {0.3, 0, -0.4}};
  for (const auto& c : corners) {
    hikz::Estimate e;
    e.p_n = c;
    track.push_back(e);
  }
  const auto c = rig::replay::closure_of(track);
  EXPECT_NEAR(c.closure_m, 0.5, 1e-12);
  EXPECT_NEAR(c.horizontal_closure_m, 0.3, 1e-12);
  const double last = Vec3(0.3, -10, -0.4).norm();
  EXPECT_NEAR(c.path_m, 30.0 + last, 1e-12);
  EXPECT_NEAR(c.horizontal_path_m, 30.0 + Vec3(0.3, -10, 0).norm(), 1e-12);
  EXPECT_NEAR(c.fraction(), 0.5 / (30.0 + last), 1e-12);
}

TEST(ReplayMetrics, StaticTiltIsAgainstTheMeanSpecificForce) {
  // a sensor tilted 3 deg in roll; the estimate says 3.2 deg, then 2.9 deg
  const Quat tilt = about(Vec3(1, 0, 0), 3.0);
  std::vector<hikz::ImuSample> imu(10);
  for (auto& s : imu) s.specific_force_b = tilt.conjugate() * Vec3(0, 0, -9.81);
  std::vector<hikz::Estimate> track(2);
  track[0].q_nb = about(Vec3(0, 0, 1), 40.0) * about(Vec3(1, 0, 0), 3.2);  // heading does not count
  track[1].q_nb = about(Vec3(1, 0, 0), 2.9);
  const auto t = rig::replay::static_tilt(track, imu);
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(t->max_deg, 0.2, 1e-9);
  EXPECT_NEAR(t->final_deg, 0.1, 1e-9);
  EXPECT_NEAR(t->rms_deg, std::sqrt((0.04 + 0.01) / 2), 1e-9);
}

TEST(LogFormat, ReadsTheReferenceSection) {
  const std::string base =
      "time: {column: 1, unit: s}\ngyroscope: {columns: [2, 3, 4], unit: rad/s}\n"
      "accelerometer: {columns: [5, 6, 7], unit: m/s^2}\n";
  auto f = rig::replay::load_log_format_text(base +
                                                 "reference:\n  orientation: {columns: [8, 9, 10, "
                                                 "11], order: xyzw, rotates: reference_to_body}\n"
                                                 "  closed_loop: true\n",
                                             "f.yaml");
  ASSERT_TRUE(f.ok());
  const auto& r = f.value().reference;
  ASSERT_TRUE(r.orientation_columns.has_value());
  EXPECT_EQ((*r.orientation_columns)[0], "11");  // w first, whatever the file's order
  EXPECT_EQ((*r.orientation_columns)[1], "8");
  EXPECT_TRUE(r.orientation_inverse);
  EXPECT_TRUE(r.closed_loop);
  EXPECT_FALSE(r.stationary);
  const auto bad = rig::replay::load_log_format_text(
      base + "reference:\n  orientation: {columns: [8, 9, 10]}\n  closed_lop: true\n", "f.yaml");
  ASSERT_FALSE(bad.ok());
  std::string all;
  for (const auto& d : bad.errors()) all += d.message + "\n";
  EXPECT_NE(all.find("list of 4 columns"), std::string::npos) << all;
  EXPECT_NE(all.find("closed_loop"), std::string::npos) << all;  // the suggestion
}

}  // namespace
