#include "hikz/imu_calibration.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace {

using hikz::Mat3;
using hikz::Vec3;

constexpr double kG = 9.79;

/// Static samples of f = M (g up) + b and omega = w_bias, with white noise of sigma per sample.
std::vector<hikz::ImuSample> rest_samples(double t0, double duration_s, double rate_hz,
                                          const Vec3& up, const Mat3& M, const Vec3& b,
                                          const Vec3& w_bias, double sigma_f, double sigma_w,
                                          std::mt19937_64& rng) {
  std::normal_distribution<double> n01;
  std::vector<hikz::ImuSample> out;
  const auto n = static_cast<std::size_t>(duration_s * rate_hz);
  for (std::size_t i = 0; i < n; ++i) {
    hikz::ImuSample s;
    s.t_s = t0 + static_cast<double>(i) / rate_hz;
    s.specific_force_b = M * (kG * up) + b + sigma_f * Vec3(n01(rng), n01(rng), n01(rng));
    s.omega_b = w_bias + sigma_w * Vec3(n01(rng), n01(rng), n01(rng));
    out.push_back(s);
  }
  return out;
}

/// A rotation between two rests: the up direction swings from `from` to `to` at 0.5 rad/s, with
/// the same sensor noise as the rests (a real sensor is never noise-free).
void append_swing(std::vector<hikz::ImuSample>& x, const Vec3& from, const Vec3& to, double rate_hz,
                  const Mat3& M, const Vec3& b, double sigma_f, double sigma_w,
                  std::mt19937_64& rng) {
  std::normal_distribution<double> n01;
  const double angle = std::acos(std::clamp(from.dot(to), -1.0, 1.0));
  const Vec3 axis =
      from.cross(to).norm() > 1e-9 ? Vec3(from.cross(to).normalized()) : from.unitOrthogonal();
  const double w = 0.5, t0 = x.back().t_s;
  const auto n = static_cast<std::size_t>(angle / w * rate_hz);
  for (std::size_t i = 1; i <= n; ++i) {
    const double a = angle * static_cast<double>(i) / static_cast<double>(n);
    hikz::ImuSample s;
    s.t_s = t0 + static_cast<double>(i) / rate_hz;
    s.specific_force_b = M * (kG * (Eigen::AngleAxisd(a, axis) * from)) + b +
                         sigma_f * Vec3(n01(rng), n01(rng), n01(rng));
    s.omega_b = -w * axis + sigma_w * Vec3(n01(rng), n01(rng), n01(rng));
    x.push_back(s);
  }
}

const Vec3 kAxes[6] = {Vec3::UnitX(),  -Vec3::UnitX(), Vec3::UnitY(),
                       -Vec3::UnitY(), Vec3::UnitZ(),  -Vec3::UnitZ()};

}  // namespace

TEST(StaticBias, TheMeanOfALevelRestIsTheBiasWithinItsStandardError) {
  // GIVEN 60 s at 200 Hz of a level IMU (up = -z in FRD) with known biases and white noise
  std::mt19937_64 rng(7);
  const Vec3 b_a(0.05, -0.03, 0.12), b_w(0.01, -0.02, 0.005);
  const double sf = 0.05, sw = 0.002;
  const auto x =
      rest_samples(0.0, 60.0, 200.0, -Vec3::UnitZ(), Mat3::Identity(), b_a, b_w, sf, sw, rng);
  // WHEN the biases are estimated
  const auto e = hikz::estimate_static_bias(x, -Vec3::UnitZ(), kG);
  // THEN each is within 4 standard errors sigma / sqrt(n) of the truth
  const double n = static_cast<double>(x.size());
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(e.accel_bias_mps2(i), b_a(i), 4.0 * sf / std::sqrt(n));
    EXPECT_NEAR(e.gyro_bias_radps(i), b_w(i), 4.0 * sw / std::sqrt(n));
    // AND the reported standard error is that figure (the spread is estimated within ~2 %)
    EXPECT_NEAR(e.accel_bias_white_error_mps2(i), sf / std::sqrt(n), 0.05 * sf / std::sqrt(n));
  }
}

TEST(StaticBias, AnUpVectorThatIsNotUnitIsACallersMistake) {
  std::vector<hikz::ImuSample> x(10);
  for (std::size_t i = 0; i < x.size(); ++i) x[i].t_s = static_cast<double>(i);
  EXPECT_THROW(hikz::estimate_static_bias(x, Vec3(0, 0, -2), kG), std::invalid_argument);
  EXPECT_THROW(hikz::estimate_static_bias(x, -Vec3::UnitZ(), 0.0), std::invalid_argument);
}

TEST(SixPosition, NoiseFreeRestsGiveTheGainMatrixAndBiasExactly) {
  // GIVEN six noise-free rests of an accelerometer with scale errors, cross-axis coupling and bias
  Mat3 M;
  M << 1.02, 0.003, -0.002, 0.001, 0.985, 0.004, -0.003, 0.002, 1.01;
  const Vec3 b(0.2, -0.15, 0.3);
  std::mt19937_64 rng(1);
  std::vector<hikz::StaticStatistics> rests;
  for (const Vec3& up : kAxes)
    rests.push_back(
        hikz::static_statistics(rest_samples(0, 1, 100, up, M, b, Vec3::Zero(), 0, 0, rng)));
  // WHEN the six-position solution is formed
  const auto r = hikz::six_position_calibration(rests, kG);
  // THEN it is M and b to rounding
  EXPECT_LT((r.accel_gain - M).norm(), 1e-12);
  EXPECT_LT((r.accel_bias_mps2 - b).norm(), 1e-12);
  EXPECT_LT((r.accel_scale - M.diagonal()).norm(), 1e-12);
}

TEST(SixPosition, AMissingDirectionIsNamed) {
  std::mt19937_64 rng(1);
  std::vector<hikz::StaticStatistics> rests;
  for (int k = 0; k < 5; ++k)  // +x, -x, +y, -y, +z: no -z
    rests.push_back(hikz::static_statistics(rest_samples(
        0, 1, 100, kAxes[k], Mat3::Identity(), Vec3::Zero(), Vec3::Zero(), 0.01, 0, rng)));
  try {
    hikz::six_position_calibration(rests, kG);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no rest with -z up"), std::string::npos) << e.what();
  }
}

TEST(FindRests, SixRestsJoinedBySwingsAreFoundAndClassified) {
  // GIVEN one log: 8 s rests on each of the six directions, joined by 0.5 rad/s swings
  std::mt19937_64 rng(3);
  Mat3 M = Mat3::Identity();
  M.diagonal() << 1.01, 0.99, 1.005;
  const Vec3 b(0.1, -0.05, 0.08), bw(0.02, 0.01, -0.01);
  const double rate = 200.0, sf = 0.03, sw = 0.003;
  std::vector<hikz::ImuSample> x;
  for (int k = 0; k < 6; ++k) {
    if (k > 0) append_swing(x, kAxes[k - 1], kAxes[k], rate, M, b, sf, sw, rng);
    const double t0 = x.empty() ? 0.0 : x.back().t_s + 1.0 / rate;
    const auto r = rest_samples(t0, 8.0, rate, kAxes[k], M, b, bw, sf, sw, rng);
    x.insert(x.end(), r.begin(), r.end());
  }
  // WHEN the rests are searched for
  const auto rests = hikz::find_rests(x);
  // THEN there are six, in order, each on its direction
  ASSERT_EQ(rests.size(), 6u);
  for (int k = 0; k < 6; ++k) {
    const auto d = hikz::classify_rest(rests[static_cast<std::size_t>(k)]);
    EXPECT_EQ(d.axis, k / 2) << k;
    EXPECT_EQ(d.sign, k % 2 ? -1 : +1) << k;
    // AND each keeps most of its 8 s (the trimmed 2 x 0.5 s and a block at either end go)
    EXPECT_GT(rests[static_cast<std::size_t>(k)].end_s - rests[static_cast<std::size_t>(k)].start_s,
              5.5);
  }
  // AND the six-position solution from them recovers the scale within the noise: each column
  // is a difference of two means of ~1400 samples, sigma sqrt(2) sf / sqrt(n) / (2 g) ~ 6e-5
  const auto r = hikz::six_position_calibration(rests, kG);
  EXPECT_LT((r.accel_scale - M.diagonal()).cwiseAbs().maxCoeff(), 4 * 6e-5);
  EXPECT_LT((r.accel_bias_mps2 - b).cwiseAbs().maxCoeff(), 4 * sf / std::sqrt(6 * 1400.0));
  EXPECT_LT((r.gyro_bias_radps - bw).cwiseAbs().maxCoeff(), 4 * sw / std::sqrt(6 * 1400.0));
}

TEST(FindRests, TimeThatDoesNotIncreaseIsRejected) {
  std::vector<hikz::ImuSample> x(100);
  for (std::size_t i = 0; i < x.size(); ++i) x[i].t_s = 0.01 * static_cast<double>(i);
  x[50].t_s = x[49].t_s;
  EXPECT_THROW(hikz::find_rests(x), std::invalid_argument);
}
