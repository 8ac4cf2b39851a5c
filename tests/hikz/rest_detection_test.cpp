#include "hikz/rest_detection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

using namespace hikz;

namespace {

constexpr double kRate = 100.0;
constexpr double kG = 9.80665;
// MPU-9250-class white noise at 100 Hz: accel 300 ug/rtHz -> 0.03 m/s^2 rms, gyro 0.01
// deg/s/rtHz -> 1.7e-3 rad/s rms (about the sensors of the data sets in docs/replay.md).
constexpr double kAccelNoise = 0.03;
constexpr double kGyroNoise = 1.7e-3;

/// A level sensor: rest, or a 1 Hz sway of 1 m/s^2 and 0.5 rad/s (hand-held motion).
struct Segment {
  double duration_s;
  bool moving;
};

std::vector<ImuSample> make_log(const std::vector<Segment>& segments, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> na(0.0, kAccelNoise), ng(0.0, kGyroNoise);
  std::vector<ImuSample> out;
  double t = 0.0;
  const Vec3 gyro_bias(0.01, -0.02, 0.005);  // a constant bias must not matter
  for (const Segment& s : segments) {
    const double t0 = t;
    for (; t < t0 + s.duration_s - 1e-9; t += 1.0 / kRate) {
      ImuSample x;
      x.t_s = t;
      x.specific_force_b = Vec3(na(rng), na(rng), -kG + na(rng));
      x.omega_b = gyro_bias + Vec3(ng(rng), ng(rng), ng(rng));
      if (s.moving) {
        const double ph = 2.0 * std::numbers::pi * (t - t0);
        x.specific_force_b.x() += std::sin(ph);
        x.omega_b.z() += 0.5 * std::sin(ph);
      }
      out.push_back(x);
    }
  }
  return out;
}

}  // namespace

TEST(RestDetection, TheEarliestLongEnoughQuietRunIsChosenOverALongerLaterOne) {
  // GIVEN 5 s of rest, 10 s of motion, then 20 s of rest
  const auto log = make_log({{5, false}, {10, true}, {20, false}});
  // WHEN the rest window is detected
  const auto rest = detect_rest_window(log);
  // THEN it is the first rest (initial attitude and biases are wanted at the start), and it
  // ends within half a window (0.5 s) of the motion's start (a window holding a few samples of
  // slow motion at the sine's zero crossing can still pass)
  ASSERT_TRUE(rest.has_value());
  EXPECT_NEAR(rest->interval.begin_s, 0.0, 1e-9);
  EXPECT_NEAR(rest->interval.end_s, 5.0, 0.5);
}

TEST(RestDetection, WithoutALongEnoughRestAtTheStartTheLongestQuietRunIsChosen) {
  // GIVEN only 1.5 s of rest at the start (shorter than the preferred 2 s) and 12 s at the end
  const auto log = make_log({{1.5, false}, {10, true}, {12, false}});
  const auto rest = detect_rest_window(log);
  ASSERT_TRUE(rest.has_value());
  // THEN the final rest is taken, its start within half a window of the motion's end
  EXPECT_NEAR(rest->interval.begin_s, 11.5, 0.5);
  EXPECT_NEAR(rest->interval.end_s, log.back().t_s, 1e-9);
}

TEST(RestDetection, AMovingRecordingHasNoRestWindow) {
  // GIVEN motion from start to end
  const auto log = make_log({{20, true}});
  // THEN nothing is quiet: the noise floor is the motion's, above the absolute ceilings
  EXPECT_FALSE(detect_rest_window(log).has_value());
}

TEST(RestDetection, ThresholdsFollowTheSensorsOwnNoiseFloor) {
  // GIVEN a recording that is at rest throughout
  const auto log = make_log({{30, false}});
  const auto rest = detect_rest_window(log);
  ASSERT_TRUE(rest.has_value());
  // THEN all of it is rest, and the thresholds are a few times the white noise (the norm of a
  // level reading varies like its z axis: |f| ~ g + n_z; |omega| is dominated by the bias here)
  EXPECT_NEAR(rest->interval.end_s - rest->interval.begin_s, 30.0, 0.011);
  EXPECT_GT(rest->accel_std_threshold_mps2, 1.5 * kAccelNoise);
  EXPECT_LT(rest->accel_std_threshold_mps2, 4.0 * kAccelNoise);
  EXPECT_EQ(rest->samples, log.size());
}
