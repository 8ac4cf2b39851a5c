// The static tilt tests: eskf against the accelerometer's own tilt, the floor every estimator
// shares when the body never moves (docs/tilt-accuracy.md).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "hikz/eskf.h"
#include "hikz/pipelines.h"
#include "hikz/rotation.h"
#include "rig/env/site.h"
#include "rig/scenario/scenario_loader.h"
#include "rig/sim/sim_rig.h"

namespace {

struct TiltErrors {
  double sum_sq_from_floor_rad2 = 0.0;  ///< (estimate - floor)^2 over roll and pitch
  double sum_sq_floor_rad2 = 0.0;       ///< (floor - truth)^2
  int count = 0;
};

// GIVEN a scenario seed on the sim rig, THEN the deviation of eskf's final roll and pitch from the
// tilt of the run's mean specific force (the "floor"), and the floor's own error.
void accumulate(const std::string& scenario, std::uint64_t repetition, TiltErrors& out) {
  const auto loaded = rig::scenario::load_scenario_file(std::string(RIG_SOURCE_DIR) +
                                                        "/scenarios/thesis/" + scenario + ".yaml");
  ASSERT_TRUE(loaded.ok());
  const auto& sc = loaded.value();
  rig::sim::SimRig rig;
  const auto run = rig.execute(sc, sc.seed + repetition);
  const auto& imu = run.data.imu;
  hikz::EskfEstimator eskf;
  const auto track =
      hikz::run_offline(eskf, rig::env::make_environment(sc.site).navigation_context(), imu,
                        run.data.mag, run.data.rest);
  // The floor: roll and pitch of the mean specific force over the last 3 s (the estimate's end).
  hikz::Vec3 f = hikz::Vec3::Zero();
  const std::size_t n = 1500, first = imu.size() - n;
  for (std::size_t i = first; i < imu.size(); ++i) f += imu[i].specific_force_b;
  f /= static_cast<double>(n);
  const hikz::Vec3 truth = hikz::euler_from_quat(run.data.truth.back().q_nb);
  const double floor_roll = std::atan2(-f.y(), -f.z()),
               floor_pitch = std::atan2(f.x(), std::hypot(f.y(), f.z()));
  const double dr = track.back().rpy.x() - floor_roll, dp = track.back().rpy.y() - floor_pitch;
  out.sum_sq_from_floor_rad2 += dr * dr + dp * dp;
  out.sum_sq_floor_rad2 +=
      std::pow(floor_roll - truth.x(), 2) + std::pow(floor_pitch - truth.y(), 2);
  out.count += 2;
}

}  // namespace

TEST(EskfTilt, OnAWedgeAtRestEskfStaysAtTheAccelerometersOwnTilt) {
  // GIVEN the IKZ/CF wedges (20, 40, 60 deg) at rest for 10 s, 4 seeds each.
  TiltErrors e;
  for (const char* s : {"tilt_20deg", "tilt_40deg", "tilt_60deg"})
    for (std::uint64_t k = 0; k < 4; ++k) accumulate(s, k, e);
  const double from_floor = std::sqrt(e.sum_sq_from_floor_rad2 / e.count);
  const double floor = std::sqrt(e.sum_sq_floor_rad2 / e.count);
  // THEN the tilt error is the floor's: the sim's 3 mg bias, 0.3 % scale-factor and 2 mrad
  // cross-axis errors give 3.8-3.9 mrad rms per axis (docs/tilt-accuracy.md), which no estimator
  // can see without a rotation. Nothing at rest tells tilt from horizontal bias, so eskf has no
  // reason to leave the accelerometer's tilt: allow a sixth of the floor (the error then stays
  // within 1.4 % of the floor, sqrt(1 + 1/36)). Before the right-invariant velocity error and the
  // noise gate on the bias rotation, it was 1.84 mrad rms from the floor on these seeds (2.8 in
  // roll at 60 deg over 10); with a fixed k-sigma gate 0.73 (fails this); with the first-passage
  // boundary 0.37.
  EXPECT_GT(floor, 1.0e-3) << "the sensor model's errors are not what the bound assumes";
  EXPECT_LT(from_floor, floor / 6.0) << "floor " << floor * 1e3 << " mrad";
  EXPECT_LT(from_floor, 1.3e-3);
  std::printf("eskf - floor: %.2f mrad rms; floor - truth: %.2f mrad rms\n", from_floor * 1e3,
              floor * 1e3);
}
