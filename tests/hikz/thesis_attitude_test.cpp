// The thesis pipelines' attitude through pitch +-90 deg, where the Euler rates of eq. 2.57 are
// singular: a hand-held sensor passes there (RepoIMU T-stick 11/2, docs/real-data.md), a table
// never does.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hikz/estimator.h"
#include "hikz/rotation.h"
#include "hikz/thesis_pipeline.h"
#include "hikz/units.h"

using namespace hikz;

namespace {

constexpr double kDt = 0.01;  // 100 Hz, the RepoIMU rate
constexpr double kG = 9.80665;
constexpr int kMotionSamples = 300;

struct Passage {
  std::vector<ImuSample> rest, motion;
  std::vector<Quat> truth;  ///< q_nb after each motion sample
};

/// Level rest; 1.3 s of pitching up to 88 deg; 0.4 s of turning about the body's x axis, which
/// is then within 2 deg of vertical, so that roll and yaw swing by 46 deg while pitch stays;
/// 1.3 s of pitching back down; rest. Rates are constant over each sample, so the truth is their
/// exact product.
Passage near_vertical_passage() {
  Passage p;
  for (int i = 0; i < 200; ++i) p.rest.push_back({i * kDt, Vec3(0, 0, -kG), Vec3::Zero()});
  Quat q = Quat::Identity();
  const int up = 130, turn = 40, still = 100;
  for (int i = 0; i < kMotionSamples + still; ++i) {
    const double t = i * kDt;
    Vec3 w = Vec3::Zero();
    if (i < up) {
      w = Vec3(0, 1.18, 0);
    } else if (i < up + turn) {
      w = Vec3(2.0, 0, 0);
    } else if (i < kMotionSamples) {
      w = Vec3(0, -1.18, 0);
    }
    q = (q * quat_from_rotation_vector(w * kDt)).normalized();
    ImuSample s;
    s.t_s = 2.0 + t;
    s.omega_b = w;
    s.specific_force_b = q.conjugate() * Vec3(0, 0, -kG);  // at rest in n: gravity only
    p.motion.push_back(s);
    p.truth.push_back(q);
  }
  return p;
}

double angle_between(const Quat& a, const Quat& b) {
  return 2.0 * std::asin(std::min(1.0, (a.conjugate() * b).vec().norm()));
}

struct Result {
  double max_error_rad = 0.0, final_error_rad = 0.0, max_pitch_rad = 0.0;
  int still_in_motion = 0;
};

Result run(ThesisPipelineSettings s, const Passage& p) {
  ThesisPipeline est(std::move(s));
  est.initialise(NavigationContext{}, {p.rest, {}});
  Result r;
  for (std::size_t i = 0; i < p.motion.size(); ++i) {
    const Estimate e = est.add_imu(p.motion[i]);
    const double err = angle_between(e.q_nb, p.truth[i]);
    r.max_error_rad = std::max(r.max_error_rad, err);
    r.final_error_rad = err;
    r.max_pitch_rad = std::max(r.max_pitch_rad, euler_from_quat(p.truth[i]).y());
    if (static_cast<int>(i) < kMotionSamples && (e.flags & kFlagStill)) ++r.still_in_motion;
  }
  return r;
}

}  // namespace

TEST(ThesisAttitude, TheIntegratorTurnsTheRotationAndPassesPitchNinetyDegrees) {
  // GIVEN the passage (pitch within 2 deg of vertical) and the bare integrator (strapdown)
  const Passage p = near_vertical_passage();
  ThesisPipelineSettings s = ThesisPipelineSettings::strapdown();
  // WHEN it integrates on the rotation (the default) and, for comparison, 2.57 as printed
  const Result rot = run(s, p);
  s.attitude_integration = AttitudeIntegration::kEulerRates;
  const Result euler = run(s, p);
  std::printf(
      "[measured] max pitch %.2f deg; attitude error max / final: rotation %.2e / %.2e "
      "rad, Euler rates %.3f / %.3f rad\n",
      rot.max_pitch_rad / kRadPerDeg, rot.max_error_rad, rot.final_error_rad, euler.max_error_rad,
      euler.final_error_rad);
  ASSERT_GT(rot.max_pitch_rad, 87.0 * kRadPerDeg);
  // THEN the rotation integrator is the truth to rounding (same rates, same product), while the
  // rectangle rule on the Euler rates, whose 1/cos(pitch) grows 30-fold here, is not
  EXPECT_LT(rot.max_error_rad, 1e-9);
  EXPECT_GT(euler.max_error_rad, 100 * 1e-9);
}

TEST(ThesisAttitude, IkzKeepsItsAttitudeThroughANearVerticalPassage) {
  // GIVEN the passage and IKZ (ZARUT and the Kalman filter on)
  const Passage p = near_vertical_passage();
  // WHEN it runs
  const Result r = run(ThesisPipelineSettings::ikz(), p);
  std::printf(
      "[measured] ikz: attitude error max %.3f deg, final %.3f deg; still during motion "
      "%d samples\n",
      r.max_error_rad / kRadPerDeg, r.final_error_rad / kRadPerDeg, r.still_in_motion);
  // THEN ZARUT, which sees the rate's magnitude and not the Euler rates' norm (that runs up with
  // 1/cos(pitch) and then falls, which its band-pass took for rest), never calls the passage
  // still, and the filter's lag costs less than a degree
  EXPECT_EQ(r.still_in_motion, 0);
  EXPECT_LT(r.final_error_rad, 1.0 * kRadPerDeg);
}
