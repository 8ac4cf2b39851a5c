// The per-sample path of every estimator allocates nothing on the heap (docs/performance.md):
// a global operator new that counts while a flag is set, around 20 000 samples of motion with
// stance phases and magnetometer samples. The eskf smoother keeps O(run) history by design, so
// it is checked with smoothing off (its forward filter is the hot path; the history's growth is
// amortised vector growth, measured in tests/bench). That the counter is live is checked in
// iir_filter_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "hikz/eskf.h"
#include "hikz/pipelines.h"
#include "support/allocation_counter.h"

namespace {

constexpr double kRate = 500.0;
constexpr double kG = 9.80665;

/// A table that rests 2 s, then moves back and forth along x with a slow yaw wobble and short
/// stances at each end of the stroke: the stance detector, ZUPT, ZARU and the compass all fire.
hikz::ImuSample sample_at(int i) {
  const double t = i / kRate;
  hikz::ImuSample s;
  s.t_s = t;
  double ax = 0.0, wz = 0.0;
  if (t > 2.0) {
    const double phase = std::fmod(t - 2.0, 2.0);  // 1.5 s of motion, 0.5 s of stance
    if (phase < 1.5) {
      ax = 0.8 * std::sin(2.0 * std::numbers::pi * phase / 1.5);
      wz = 0.2 * std::sin(2.0 * std::numbers::pi * phase / 1.5);
    }
  }
  const double wobble = 1e-3 * std::sin(37.0 * t);  // sensor noise stand-in, deterministic
  s.specific_force_b = hikz::Vec3(ax + wobble, -wobble, kG + 0.5 * wobble);
  s.omega_b = hikz::Vec3(wobble * 0.01, -wobble * 0.01, wz + wobble * 0.01);
  return s;
}

hikz::MagSample mag_at(double t) {
  hikz::MagSample m;
  m.t_s = t;
  m.m_b = hikz::Vec3(22e-6, 1e-6, 41e-6);
  return m;
}

long allocations_over_run(hikz::Estimator& est) {
  std::vector<hikz::ImuSample> rest;
  std::vector<hikz::MagSample> rest_mag;
  for (int i = 0; i < static_cast<int>(kRate); ++i) rest.push_back(sample_at(i));
  for (int i = 0; i < 100; ++i) rest_mag.push_back(mag_at(i / 100.0));
  hikz::NavigationContext ctx;
  ctx.latitude_rad = 0.7;
  ctx.gravity_mps2 = kG;
  ctx.field_strength_T = std::hypot(22e-6, 41e-6);
  est.initialise(ctx, hikz::RestWindow{rest, rest_mag});
  constexpr int kWarmup = 2000, kMeasured = 20000;
  auto feed = [&](int i) {
    (void)est.add_imu(sample_at(i));
    if (i % 5 == 0) est.add_mag(mag_at(i / kRate));
  };
  for (int i = 0; i < kWarmup; ++i) feed(i);
  const long before = test_support::allocations();
  for (int i = kWarmup; i < kWarmup + kMeasured; ++i) feed(i);
  return test_support::allocations() - before;
}

TEST(AllocationFree, ThesisPipelinesPerSamplePath) {
  for (const char* name : {"strapdown", "ikz", "ikz_cf", "hikz"}) {
    auto est = hikz::make_estimator(name);
    EXPECT_EQ(allocations_over_run(*est), 0) << name;
  }
}

TEST(AllocationFree, EskfForwardFilter) {
  hikz::EskfSettings settings;
  settings.smoothing = false;
  hikz::EskfEstimator est(settings);
  EXPECT_EQ(allocations_over_run(est), 0);
}

}  // namespace
