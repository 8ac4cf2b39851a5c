// The register-level MPU-9250 + AK8963 model, read back through the decoder every rig uses.
#include "rig/sim/mpu9250_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>
#include <vector>

#include "hikz/allan_variance.h"
#include "hikz/imu_noise.h"
#include "hikz/units.h"
#include "rig/devices/mpu9250_decoder.h"
#include "rig/env/site.h"
#include "rig/sim/imu_error_model.h"
#include "rig/sim/simulated_imu.h"

namespace {
namespace mpu = protocols::mpu9250;
using hikz::Mat3;
using hikz::Vec3;
using rig::devices::ChipMount;
using rig::devices::Mpu9250Decoder;
using rig::sim::Mpu9250Model;

constexpr double kG = 9.80665;
using hikz::kRadPerDeg;

rig::sim::InertialSensorErrors white_only(double density) {
  return {density, 0, 0, 100, 0, 0, 0, 0};
}

/// A chip with no sensor errors at all: what is left is the DLPF, the divider and quantisation.
rig::scenario::ImuSettings error_free() {
  rig::scenario::ImuSettings s;
  s.errors.gyro = white_only(0.0);
  s.errors.accel = white_only(0.0);
  s.errors.mag_noise_sigma_T = 0.0;
  s.errors.mag_residual_hard_iron_sigma_T = 0.0;
  s.errors.mag_residual_soft_iron_sigma = 0.0;
  return s;
}

/// Feeds the chip a reading that is a function of time at its internal rate and decodes every
/// host read (at settings.rate_hz).
template <class Ideal>
std::vector<hikz::ImuSample> run(Mpu9250Model& chip, double duration_s, Ideal ideal_at) {
  const Mpu9250Decoder decoder(chip.config());
  const auto ticks = static_cast<std::size_t>(std::llround(duration_s * chip.internal_rate_hz()));
  std::vector<hikz::ImuSample> out;
  for (std::size_t k = 0; k < ticks; ++k) {
    const double t = static_cast<double>(k) / chip.internal_rate_hz();
    hikz::ImuSample s = ideal_at(t);
    s.t_s = t;
    chip.feed(s);
    if (k % chip.ticks_per_output() == 0)
      out.push_back(decoder.decode_imu(chip.accel_gyro_registers(), t));
  }
  return out;
}

hikz::ImuSample at_rest_level() {
  hikz::ImuSample s;
  s.specific_force_b = {0.0, 0.0, -kG};
  return s;
}

std::vector<double> axis(const std::vector<hikz::ImuSample>& v, bool gyro, int i,
                         std::size_t from = 0) {
  std::vector<double> y;
  for (std::size_t k = from; k < v.size(); ++k)
    y.push_back(gyro ? v[k].omega_b(i) : v[k].specific_force_b(i));
  return y;
}

double mean(const std::vector<double>& y) {
  double s = 0.0;
  for (double v : y) s += v;
  return s / static_cast<double>(y.size());
}

/// Amplitude of the component at f_hz of samples taken at rate_hz (least squares on a whole
/// number of cycles).
double amplitude_at(const std::vector<double>& y, double f_hz, double rate_hz) {
  double c = 0.0, s = 0.0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double ph = 2.0 * std::numbers::pi * f_hz * static_cast<double>(k) / rate_hz;
    c += y[k] * std::cos(ph);
    s += y[k] * std::sin(ph);
  }
  return 2.0 * std::hypot(c, s) / static_cast<double>(y.size());
}

}  // namespace

TEST(Mpu9250Model, AStaticChipReproducesTheConfiguredNoiseDensities) {
  // GIVEN white noise only, at the datasheet densities, and DLPF_CFG 1 (184 Hz): far above
  // 1 Hz, so it leaves the Allan deviation at 1 s alone (it only sees the density near DC)
  rig::scenario::ImuSettings s;
  s.dlpf_config = 1;
  s.errors.gyro = white_only(hikz::mpu9250::kGyroNoiseDensity);
  s.errors.accel = white_only(hikz::mpu9250::kAccelNoiseDensity);
  s.errors.seed = 42;
  Mpu9250Model chip(s);
  // WHEN it sits level for 600 s (300000 reads at 500 Hz)
  const auto out = run(chip, 600.0, [](double) { return at_rest_level(); });
  // THEN the Allan deviation at tau = 1 s is N / sqrt(2) (hikz/imu_noise.h, the one-sided
  // density convention): gyro 0.01 / sqrt(2) = 0.00707 deg/s = 1.234e-4 rad/s, accel
  // 300 / sqrt(2) = 212 ug = 2.080e-3 m/s^2. Quantisation (one LSB: 0.0153 deg/s, 122 ug)
  // adds a white density of LSB / sqrt(6 f_s), 1.5 % of the gyro's, 0.3 % in quadrature.
  // 600 s gives ~900 degrees of freedom at 1 s (2.4 % scatter): 10 % is four of those.
  const std::size_t m_1s[] = {500};
  const double expected_gyro = hikz::mpu9250::kGyroNoiseDensity / std::sqrt(2.0);
  const double expected_accel = hikz::mpu9250::kAccelNoiseDensity / std::sqrt(2.0);
  for (int i = 0; i < 3; ++i) {
    const auto g = hikz::allan_deviation(axis(out, true, i), 500.0, m_1s);
    const auto a = hikz::allan_deviation(axis(out, false, i), 500.0, m_1s);
    std::cout << "axis " << i << ": gyro ADEV(1 s) " << g[0].deviation / kRadPerDeg
              << " deg/s (expected " << expected_gyro / kRadPerDeg << "), accel ADEV(1 s) "
              << a[0].deviation / kG * 1e6 << " ug (expected " << expected_accel / kG * 1e6
              << ")\n";
    EXPECT_NEAR(g[0].deviation, expected_gyro, 0.10 * expected_gyro) << "gyro axis " << i;
    EXPECT_NEAR(a[0].deviation, expected_accel, 0.10 * expected_accel) << "accel axis " << i;
  }
  // AND the IEEE 952 fit of the curve returns the one-sided density itself, once the taus
  // the DLPF shapes (below ~10 time constants, 1 / (2 pi 184 Hz) = 0.9 ms each) are left out
  hikz::AllanFitSettings fs;
  fs.min_tau_s = 0.05;
  const auto fit = hikz::fit_allan_noise(hikz::allan_deviation(axis(out, true, 0), 500.0), fs);
  ASSERT_TRUE(fit.white_density);
  std::cout << "gyro x fitted density " << *fit.white_density / kRadPerDeg << " deg/s/sqrt(Hz)\n";
  EXPECT_NEAR(*fit.white_density, hikz::mpu9250::kGyroNoiseDensity,
              0.10 * hikz::mpu9250::kGyroNoiseDensity);
}

TEST(Mpu9250Model, AStaticChipShowsItsTurnOnBiasInTheBodyFrame) {
  // GIVEN a unit with the default turn-on biases (1 deg/s, 3 mg 1-sigma) and white noise
  rig::scenario::ImuSettings s;
  s.errors.gyro = {hikz::mpu9250::kGyroNoiseDensity, 1.0 * kRadPerDeg, 0, 100, 0, 0, 0, 0};
  s.errors.accel = {hikz::mpu9250::kAccelNoiseDensity, 3e-3 * kG, 0, 100, 0, 0, 0, 0};
  s.errors.seed = 9;
  Mpu9250Model chip(s);
  const Vec3 f_b(0.0, 0.0, -kG), w_b(1e-3, -2e-3, 3e-3);
  // WHEN it sits for 60 s
  const auto out = run(chip, 60.0, [&](double) {
    hikz::ImuSample x;
    x.specific_force_b = f_b;
    x.omega_b = w_b;
    return x;
  });
  // THEN the mean reading is the ideal one plus the bias the unit drew, rotated from the chip's
  // axes into the body's. The mean of 60 s of white noise scatters by N / sqrt(2 T):
  // 1.6e-5 rad/s and 2.7e-4 m/s^2; 5 sigma of that.
  const Mat3 C_bc = chip.config().mount.C_bc;
  const Vec3 bg = C_bc * chip.errors().gyro().bias(), ba = C_bc * chip.errors().accel().bias();
  ASSERT_GT(bg.norm(), 1e-3);  // the unit has a bias worth finding
  const double tol_g = 5.0 * hikz::mpu9250::kGyroNoiseDensity / std::sqrt(120.0);
  const double tol_a = 5.0 * hikz::mpu9250::kAccelNoiseDensity / std::sqrt(120.0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(mean(axis(out, true, i)), w_b(i) + bg(i), tol_g) << "gyro " << i;
    EXPECT_NEAR(mean(axis(out, false, i)), f_b(i) + ba(i), tol_a) << "accel " << i;
  }
}

TEST(Mpu9250Model, TheBiasFollowsTheDieTemperature) {
  // GIVEN a unit with temperature coefficients (defaults: 0.08 deg/s/degC, 0.5 mg/degC 1-sigma)
  // warming by 0.1 degC/s from 25 degC
  rig::scenario::ImuSettings s;
  s.errors.gyro = {hikz::mpu9250::kGyroNoiseDensity, 0, 0, 100, 0, 0, 0, 0.08 * kRadPerDeg};
  s.errors.accel = {hikz::mpu9250::kAccelNoiseDensity, 0, 0, 100, 0, 0, 0, 0.5e-3 * kG};
  s.temperature_C = 25.0;
  s.temperature_drift_C_per_s = 0.1;
  Mpu9250Model chip(s);
  const Mpu9250Decoder decoder(chip.config());
  const auto out = run(chip, 100.0, [](double) { return at_rest_level(); });
  // THEN between the first and the last 10 s (centres 90 s = 9 degC apart) the bias moves by
  // 9 degC times the unit's coefficients; each 10 s mean scatters by N / sqrt(20)
  const Mat3 C_bc = chip.config().mount.C_bc;
  const Vec3 kg = C_bc * chip.errors().gyro().bias_temperature_coeff();
  const Vec3 ka = C_bc * chip.errors().accel().bias_temperature_coeff();
  const std::size_t w = 5000;
  for (int i = 0; i < 3; ++i) {
    auto first = axis(out, true, i), last = axis(out, true, i, out.size() - w);
    first.resize(w);
    EXPECT_NEAR(mean(last) - mean(first), 9.0 * kg(i),
                5.0 * std::sqrt(2.0 / 20.0) * hikz::mpu9250::kGyroNoiseDensity);
    auto fa = axis(out, false, i), la = axis(out, false, i, out.size() - w);
    fa.resize(w);
    EXPECT_NEAR(mean(la) - mean(fa), 9.0 * ka(i),
                5.0 * std::sqrt(2.0 / 20.0) * hikz::mpu9250::kAccelNoiseDensity);
  }
  // AND the temperature register reads the die temperature to one count (1 / 333.87 degC)
  EXPECT_NEAR(decoder.decode_temperature_C(chip.accel_gyro_registers()),
              chip.temperature_C(out.back().t_s), 1.0 / 333.87);
}

TEST(Mpu9250Model, OutputsAreQuantisedAndClipAtFullScale) {
  // GIVEN an error-free chip on +-4 g and +-500 deg/s
  Mpu9250Model chip(error_free());
  // WHEN the body sees +5 g forward and -600 deg/s about its right axis (chip -Y: +600 chip)
  hikz::ImuSample x;
  x.specific_force_b = {5.0 * kG, 0.0, -kG};
  x.omega_b = {0.0, -600.0 * kRadPerDeg, 0.0};
  run(chip, 0.1, [&](double) { return x; });
  const mpu::AccelGyroCounts c = mpu::unpack_accel_gyro(chip.accel_gyro_registers());
  // THEN the registers saturate at 32767 counts = 3.99988 g and 500.26 deg/s; 1 g on Z is
  // 8192 counts (the chip's Z points up: +1 g at rest)
  EXPECT_EQ(c.accel[0], 32767);
  EXPECT_EQ(c.accel[2], 8192);
  EXPECT_EQ(c.gyro[1], 32767);
  const hikz::ImuSample d =
      Mpu9250Decoder(chip.config()).decode_imu(chip.accel_gyro_registers(), 0.0);
  EXPECT_NEAR(d.specific_force_b.x() / kG, 3.99988, 1e-5);
  EXPECT_NEAR(d.omega_b.y() / kRadPerDeg, -32767.0 / 65.5, 1e-9);
  // AND a reading between two counts is rounded to the nearer: 1000.3 and -1000.7 LSB
  Mpu9250Model chip2(error_free());
  hikz::ImuSample q;
  q.specific_force_b = {1000.3 * kG / 8192.0, 1000.7 * kG / 8192.0, 0.0};  // chip Y = -body y
  run(chip2, 0.1, [&](double) { return q; });
  const auto c2 = mpu::unpack_accel_gyro(chip2.accel_gyro_registers());
  EXPECT_EQ(c2.accel[0], 1000);
  EXPECT_EQ(c2.accel[1], -1001);
}

TEST(Mpu9250Model, TheMagnetometerSeesTheWmmFieldAtTheSite) {
  // GIVEN the site's WMM field, a level body heading North, the AK8963's default noise and a
  // unit whose ASA bytes are not neutral
  const auto env = rig::env::make_environment(rig::env::Site{});
  rig::scenario::ImuSettings s;
  s.errors.seed = 3;
  s.errors.mag_residual_hard_iron_sigma_T = 0.0;  // the field itself, not a unit's iron
  s.errors.mag_residual_soft_iron_sigma = 0.0;
  Mpu9250Model chip(s);
  const Mpu9250Decoder decoder(chip.config());
  ASSERT_NE(chip.config().asa, (mpu::Ak8963Asa{128, 128, 128}));
  // WHEN it measures 10 s at 100 Hz
  Vec3 sum = Vec3::Zero();
  const int n = 1000;
  for (int k = 0; k < n; ++k) {
    const auto m = decoder.decode_mag(chip.measure_mag({k * 0.01, env.field.B_n_T}), k * 0.01);
    ASSERT_EQ(m.status, mpu::MagStatus::kOk);
    sum += m.sample.m_b;
  }
  const Vec3 m_b = sum / n;
  // THEN magnitude, inclination and declination match WMM within the noise of the mean:
  // 0.3 uT / sqrt(1000) = 9.5 nT per axis, 5 sigma = 47 nT, i.e. 1.0e-3 rad of 46 uT. The
  // quantum (0.15 uT times the ASA factor) is dithered by the 2-LSB noise and averages out.
  const double tol_T = 5.0 * s.errors.mag_noise_sigma_T / std::sqrt(n);
  const double tol_rad = tol_T / env.field.total_T;
  std::cout << "field " << m_b.norm() * 1e6 << " uT (WMM " << env.field.total_T * 1e6
            << "), inclination " << std::atan2(m_b.z(), m_b.head<2>().norm()) / kRadPerDeg
            << " deg (WMM " << env.field.inclination_rad / kRadPerDeg << ")\n";
  EXPECT_NEAR(m_b.norm(), env.field.total_T, tol_T);
  EXPECT_NEAR(std::atan2(m_b.z(), m_b.head<2>().norm()), env.field.inclination_rad, tol_rad);
  EXPECT_NEAR(std::atan2(m_b.y(), m_b.x()), env.field.declination_rad, tol_rad);
}

TEST(Mpu9250Model, EachUnitHasItsOwnResidualIronAndSoItsOwnHeadingErrorPerPose) {
  // GIVEN the default error settings (a calibrated unit's residual iron) and the site's field
  const auto env = rig::env::make_environment(rig::env::Site{});
  const Vec3 B = env.field.B_n_T;
  rig::sim::ImuErrorSettings e;
  // The heading a level compass reads at true heading psi (body = level frame turned by psi).
  auto heading_error = [&](const rig::sim::ImuErrorModel& m, double psi) {
    const Mat3 C_bn = Eigen::AngleAxisd(-psi, Vec3::UnitZ()).toRotationMatrix();
    const Vec3 m_b = m.mag_soft_iron() * (C_bn * B) + m.mag_hard_iron_T();
    const double measured = std::atan2(-m_b.y(), m_b.x()) + std::atan2(B.y(), B.x());
    return std::remainder(measured - psi, 2 * std::numbers::pi);
  };
  // WHEN 200 units are drawn and each turned through 36 headings
  double sum_sq = 0.0, max_turn = 0.0;
  int n = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    e.seed = seed;
    const rig::sim::ImuErrorModel unit(e);
    for (int k = 0; k < 36; ++k) {
      const double err = heading_error(unit, k * 10 * kRadPerDeg);
      sum_sq += err * err;
      ++n;
    }
    max_turn = std::max(
        max_turn, std::abs(heading_error(unit, std::numbers::pi / 2) - heading_error(unit, 0.0)));
  }
  const double rms_deg = std::sqrt(sum_sq / n) / kRadPerDeg;
  std::cout << "residual-iron heading error: " << rms_deg << " deg RMS over units and headings, "
            << max_turn / kRadPerDeg << " deg worst over a 90 deg turn\n";
  // THEN the compass errs by about the 2 deg the defaults are chosen for (0.4 uT and 1.5 % soft
  // iron, whose cross-axis terms also carry the vertical field into the horizontal; measured
  // 1.9 deg), differently from one pose to the next, so that a 90 deg turn read from the compass
  // is off by degrees for some units
  EXPECT_GT(rms_deg, 0.8);
  EXPECT_LT(rms_deg, 2.5);
  EXPECT_GT(max_turn / kRadPerDeg, 2.0);
  // AND a unit is its seed: the same seed draws the same iron, another seed other iron
  e.seed = 7;
  const rig::sim::ImuErrorModel a(e), b(e);
  EXPECT_EQ(a.mag_hard_iron_T(), b.mag_hard_iron_T());
  EXPECT_EQ(a.mag_soft_iron(), b.mag_soft_iron());
  e.seed = 8;
  EXPECT_NE(rig::sim::ImuErrorModel(e).mag_hard_iron_T(), a.mag_hard_iron_T());
  // AND with both sigmas zero the compass is exactly the stated iron, while the accelerometer and
  // gyroscope of the seed read the same as with residual iron (the iron has its own stream)
  rig::sim::ImuErrorSettings ideal = e;
  ideal.mag_residual_hard_iron_sigma_T = 0.0;
  ideal.mag_residual_soft_iron_sigma = 0.0;
  rig::sim::ImuErrorModel with_iron(e), without(ideal);
  EXPECT_EQ(without.mag_soft_iron(), Mat3::Identity());
  EXPECT_EQ(without.mag_hard_iron_T(), Vec3::Zero());
  hikz::ImuSample s;
  s.specific_force_b = Vec3(0, 0, -kG);
  s.omega_b = Vec3(0.1, 0, 0);
  for (int k = 0; k < 10; ++k) {
    const auto x = with_iron.apply(s, 0.002), y = without.apply(s, 0.002);
    EXPECT_EQ(x.specific_force_b, y.specific_force_b);
    EXPECT_EQ(x.omega_b, y.omega_b);
  }
}

TEST(Mpu9250Model, TheAk8963AxisMappingRoundTripsThroughModelAndDecoder) {
  // GIVEN an error-free chip mounted flat, X forward, Z up (body = [x, -y, -z]_chip)
  Mpu9250Model chip(error_free());
  const Mpu9250Decoder decoder(chip.config());
  const double B = 40e-6;
  // WHEN a field points forward (chip +X) THEN the AK8963 reports it on its Y register
  auto counts = mpu::unpack_ak8963(chip.measure_mag({0.0, {B, 0.0, 0.0}}));
  EXPECT_EQ(counts.h[0], 0);
  EXPECT_GT(counts.h[1], 0);
  EXPECT_EQ(counts.h[2], 0);
  // a field to the right (chip -Y) on -HX; a field down (chip -Z, AK8963 +Z) on +HZ
  counts = mpu::unpack_ak8963(chip.measure_mag({0.0, {0.0, B, 0.0}}));
  EXPECT_LT(counts.h[0], 0);
  EXPECT_EQ(counts.h[1], 0);
  counts = mpu::unpack_ak8963(chip.measure_mag({0.0, {0.0, 0.0, B}}));
  EXPECT_GT(counts.h[2], 0);
  // AND decoding returns every body direction within one adjusted LSB
  const double lsb = 0.15e-6 * 1.25;
  for (const Vec3& b : {Vec3(B, 0, 0), Vec3(0, B, 0), Vec3(0, 0, B), Vec3(20e-6, -30e-6, 35e-6)}) {
    const auto m = decoder.decode_mag(chip.measure_mag({0.0, b}), 0.0);
    EXPECT_LT((m.sample.m_b - b).cwiseAbs().maxCoeff(), lsb) << b.transpose();
  }
}

TEST(Mpu9250Model, AnyMountRoundTripsAllNineAxes) {
  // GIVEN a chip mounted on its edge: chip X to the body's right, chip Y down, chip Z forward
  Mat3 C_bc;
  C_bc << 0, 0, 1,  //
      1, 0, 0,      //
      0, 1, 0;
  Mpu9250Model chip(error_free(), ChipMount::from_rotation(C_bc));
  const Mpu9250Decoder decoder(chip.config());
  hikz::ImuSample x;
  x.specific_force_b = {1.0, -2.0, -9.0};
  x.omega_b = {0.1, 0.2, -0.3};
  const auto out = run(chip, 0.02, [&](double) { return x; });
  // THEN the decoded body readings are the ideal ones within half an LSB (rotation by axis
  // permutations keeps each axis's quantum)
  EXPECT_LT((out.back().specific_force_b - x.specific_force_b).cwiseAbs().maxCoeff(),
            0.5 * kG / 8192.0 + 1e-12);
  EXPECT_LT((out.back().omega_b - x.omega_b).cwiseAbs().maxCoeff(),
            0.5 * kRadPerDeg / 65.5 + 1e-12);
  const Vec3 b(21e-6, 5e-6, 40e-6);
  EXPECT_LT(
      (decoder.decode_mag(chip.measure_mag({0.0, b}), 0.0).sample.m_b - b).cwiseAbs().maxCoeff(),
      0.15e-6 * 1.25);
  EXPECT_THROW(ChipMount::from_rotation(Mat3(Vec3(1, 1, -1).asDiagonal())), std::invalid_argument);
}

TEST(Mpu9250Model, TheDlpfAttenuatesASineAboveItsBandwidth) {
  // GIVEN DLPF_CFG 4: gyro 20 Hz, accel 21.2 Hz 3 dB bandwidth (RM registers 26 and 29)
  rig::scenario::ImuSettings s = error_free();
  s.dlpf_config = 4;
  for (double f : {20.0, 80.0}) {
    Mpu9250Model chip(s);
    // WHEN the body shakes at f with 100 deg/s and 1 g amplitude along chip X for 3 s, of
    // which the last 2 s (a whole number of cycles) are analysed
    const auto out = run(chip, 3.0, [&](double t) {
      hikz::ImuSample x;
      x.omega_b.x() = 100.0 * kRadPerDeg * std::sin(2.0 * std::numbers::pi * f * t);
      x.specific_force_b = {kG * std::sin(2.0 * std::numbers::pi * f * t), 0.0, -kG};
      return x;
    });
    const double ag = amplitude_at(axis(out, true, 0, 500), f, 500.0) / (100.0 * kRadPerDeg);
    const double aa = amplitude_at(axis(out, false, 0, 500), f, 500.0) / kG;
    // THEN at the bandwidth the amplitude is -3 dB (the datasheet's definition), and at four
    // times the bandwidth it is the first-order roll-off 1 / sqrt(1 + (f / f_3dB)^2), the
    // model's assumption (0.243 gyro, 0.256 accel), within the bilinear transform's warping
    // at 80 Hz of 1 kHz (2 %) and quantisation
    const double fc_a = 21.2;
    std::cout << "DLPF_CFG 4 at " << f << " Hz: gyro gain " << ag << ", accel gain " << aa << "\n";
    if (f == 20.0) {
      EXPECT_NEAR(ag, 1.0 / std::sqrt(2.0), 0.01);
    } else {
      EXPECT_NEAR(ag, 1.0 / std::sqrt(1.0 + 16.0), 0.05 / std::sqrt(17.0));
      EXPECT_NEAR(aa, 1.0 / std::sqrt(1.0 + std::pow(f / fc_a, 2)),
                  0.05 / std::sqrt(1.0 + std::pow(f / fc_a, 2)));
    }
  }
}

TEST(Mpu9250Model, TheDlpfDelaysASlowSignalByTheTabulatedDelay) {
  // GIVEN DLPF_CFG 1 and 4 and a ramp of 1000 deg/s^2, 10 g/s (quantisation: < 0.02 ms of lag)
  for (int cfg : {1, 4}) {
    rig::scenario::ImuSettings s = error_free();
    s.dlpf_config = cfg;
    s.gyro_range_dps = 2000.0;
    s.accel_range_g = 16.0;
    Mpu9250Model chip(s);
    const double rg = 1000.0 * kRadPerDeg, ra = 10.0 * kG;
    const auto out = run(chip, 0.5, [&](double t) {
      hikz::ImuSample x;
      x.omega_b.x() = rg * t;
      x.specific_force_b.x() = ra * t;
      return x;
    });
    // THEN once the filter has settled the output lags the input by the RM table's delay:
    // gyro 2.9 / 9.9 ms, accel 1.88 / 8.87 ms, to the 1 ms step of the internal rate
    double lag_g = 0.0, lag_a = 0.0;
    int n = 0;
    for (std::size_t k = 100; k < out.size(); ++k, ++n) {
      lag_g += out[k].t_s - out[k].omega_b.x() / rg;
      lag_a += out[k].t_s - out[k].specific_force_b.x() / ra;
    }
    lag_g /= n;
    lag_a /= n;
    std::cout << "DLPF_CFG " << cfg << ": gyro lag " << lag_g * 1e3 << " ms, accel lag "
              << lag_a * 1e3 << " ms\n";
    EXPECT_NEAR(lag_g, rig::sim::gyro_dlpf_timing(cfg).delay_s, 0.5e-3);
    EXPECT_NEAR(lag_a, rig::sim::accel_dlpf_timing(cfg).delay_s, 0.5e-3);
    EXPECT_NEAR(chip.gyro_dlpf().delay_s(), lag_g, 0.05e-3);
  }
}

TEST(Mpu9250Model, SettingsTheChipCannotTakeAreRejected) {
  rig::scenario::ImuSettings s;
  s.dlpf_config = 8;
  EXPECT_THROW(Mpu9250Model{s}, std::invalid_argument);
  s = {};
  s.accel_range_g = 3.0;
  EXPECT_THROW(Mpu9250Model{s}, std::invalid_argument);
  s = {};
  s.rate_hz = 300.0;  // 1000 / 300 is not 1 + SMPLRT_DIV
  EXPECT_THROW(Mpu9250Model{s}, std::invalid_argument);
  s.rate_hz = 250.0;
  EXPECT_NO_THROW(Mpu9250Model{s});
  s.mag_rate_hz = 50.0;  // the AK8963 runs at 8 or 100 Hz
  EXPECT_THROW(Mpu9250Model{s}, std::invalid_argument);
  s.mag_rate_hz = 100.0;
  s.dlpf_config = 0;  // 8 kHz gyro: 8000 / 250 = 32 ticks per read
  EXPECT_EQ(Mpu9250Model{s}.ticks_per_output(), 32u);
}

TEST(Mpu9250Model, EverySimulatedRecordingIsQuantised) {
  // GIVEN the simulated rig's recording of a turn, with the default errors
  rig::kinematics::Trajectory traj;
  traj.rest(1.0).turn(90 * kRadPerDeg, 45 * kRadPerDeg, 90 * kRadPerDeg).rest(0.5);
  const auto env = rig::env::make_environment(rig::env::Site{});
  const rig::Recording rec = rig::sim::record_trajectory(traj, env, rig::sim::ImuErrorSettings{});
  // THEN every gyro reading, back in the chip's axes, is a whole number of +-500 deg/s counts,
  // every magnetometer reading comes at 100 Hz, and the IMU at 500 Hz
  const Mat3 C_cb = ChipMount::flat_x_forward_z_up().C_bc.transpose();
  const double lsb = kRadPerDeg / 65.5;
  for (const auto& s : rec.imu) {
    const Vec3 counts = C_cb * s.omega_b / lsb;
    ASSERT_LT((counts - counts.array().round().matrix()).cwiseAbs().maxCoeff(), 1e-6);
  }
  EXPECT_EQ(rec.imu.size(), rec.truth.size());
  EXPECT_NEAR(rec.imu[1].t_s - rec.imu[0].t_s, 0.002, 1e-12);
  EXPECT_NEAR(rec.mag[1].t_s - rec.mag[0].t_s, 0.01, 1e-12);
}
