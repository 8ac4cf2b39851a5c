#include "hikz/magnetometer_calibration.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <vector>

#include "hikz/heading.h"
#include "hikz/rotation.h"
#include "hikz/units.h"
#include "hikz/wmm.h"

using namespace hikz;

namespace {
using hikz::kRadPerDeg;
constexpr double kMicroTesla = 1e-6;
// AK8963 (MPU-9250) in 16-bit mode: 0.15 uT per LSB. Noise of ~2 LSB rms is typical of the part.
constexpr double kLsb_T = 0.15e-6;
constexpr double kNoise_T = 0.3e-6;

// The reference field: WMM2025 at Mexicali in 2026 (oracle for the field the sweep sees).
const GeomagneticField& site_field() {
  static const GeomagneticField f = [] {
    std::ifstream in(std::string(RIG_SHARED_DATA_DIR) + "/WMM2025.COF", std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return WorldMagneticModel::parse(text.str())
        .evaluate({32.62 * kRadPerDeg, -115.45 * kRadPerDeg, 0.0}, 2026.0);
  }();
  return f;
}

struct Sweep {
  std::vector<Vec3> rpy;    // attitude of each reading
  std::vector<Vec3> m_raw;  // distorted, noisy, quantised readings, T
};

enum class SweepKind { kFullSphere, kYawOnly, kTiltedTurns };

// Readings m = W C_bn B_n + o + noise, rounded to the LSB, over random attitudes: uniform
// rotations (a hand-held "figure eight" at its best) or level yaw turns (a rotary table).
Sweep make_sweep(const Mat3& W, const Vec3& o, SweepKind kind, int count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> yaw(-std::numbers::pi, std::numbers::pi);
  Sweep s;
  for (int i = 0; i < count; ++i) {
    Vec3 rpy;
    if (kind == SweepKind::kFullSphere) {
      const Quat q =
          Quat(gauss(rng), gauss(rng), gauss(rng), gauss(rng)).normalized();  // uniform on SO(3)
      rpy = euler_from_quat(q);
    } else if (kind == SweepKind::kTiltedTurns) {
      std::uniform_real_distribution<double> tilt(-30.0 * kRadPerDeg, 30.0 * kRadPerDeg);
      rpy = Vec3(tilt(rng), tilt(rng), yaw(rng));
    } else {
      rpy = Vec3(0.0, 0.0, yaw(rng));
    }
    const Vec3 b = dcm_from_euler(rpy).transpose() * site_field().B_n_T;
    Vec3 m = W * b + o + kNoise_T * Vec3(gauss(rng), gauss(rng), gauss(rng));
    m = (m / kLsb_T).array().round().matrix() * kLsb_T;
    s.rpy.push_back(rpy);
    s.m_raw.push_back(m);
  }
  return s;
}

const Vec3 kHardIron_T =
    Vec3(12.0, -7.5, 21.0) * kMicroTesla;                     // tens of uT: a board with a battery
const Mat3 kDiagonalW = Vec3(1.10, 0.92, 1.03).asDiagonal();  // per-axis gains +-10 %
Mat3 symmetric_W() {
  Mat3 W;
  W << 1.10, 0.06, -0.04,  //
      0.06, 0.92, 0.05,    //
      -0.04, 0.05, 1.03;
  return W;
}

// RMS heading error over the readings with roll and pitch within +-max_tilt.
double rms_heading_error(const Sweep& s, const MagnetometerCalibration& cal, double max_tilt) {
  double sum_sq = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < s.rpy.size(); ++i) {
    if (std::abs(s.rpy[i].x()) > max_tilt || std::abs(s.rpy[i].y()) > max_tilt) continue;
    const double h = heading_from_magnetometer(cal.apply(s.m_raw[i]), s.rpy[i].x(), s.rpy[i].y(),
                                               site_field().declination_rad);
    sum_sq += std::pow(wrap_pi(h - s.rpy[i].z()), 2);
    ++count;
  }
  return std::sqrt(sum_sq / count);
}
}  // namespace

// Tolerances below come from the noise: the offset of N = 3000 readings with 0.3 uT noise is
// known to ~0.3 uT * sqrt(10 / N) = 0.02 uT for the fit; min/max depends on 6 extreme
// readings, each ~1-3 sigma off, so ~1 uT for it.

TEST(MagnetometerCalibration, DefaultsAreTheIdentity) {
  const MagnetometerCalibration cal;
  const Vec3 m(1e-5, -2e-5, 3e-5);
  EXPECT_EQ(cal.apply(m), m);
}

TEST(MagnetometerCalibration, MinMaxRecoversHardIronAndPerAxisScales) {
  // GIVEN a full rotation sweep with a hard-iron offset and per-axis gains
  const Sweep s = make_sweep(kDiagonalW, kHardIron_T, SweepKind::kFullSphere, 3000, 1);
  // WHEN calibrated with the thesis's min/max method scaled to the WMM field
  MinMaxCalibrationSettings settings;
  settings.reference_field_T = site_field().total_T;
  const MagnetometerCalibration cal = calibrate_min_max(s.m_raw, settings);
  // THEN the offset is within 1 uT and the scales within 1 % of the truth (K = W^-1)
  EXPECT_LT((cal.offset_T - kHardIron_T).cwiseAbs().maxCoeff(), 1.0 * kMicroTesla);
  const Mat3 expected = kDiagonalW.inverse();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(cal.soft_iron(i, i) / expected(i, i), 1.0, 0.01) << i;
  EXPECT_TRUE((cal.soft_iron - Mat3(cal.soft_iron.diagonal().asDiagonal())).isZero(0.0));
  EXPECT_TRUE(assess_calibration(s.m_raw, cal, site_field().total_T).acceptable);
}

TEST(MagnetometerCalibration, MinMaxWithoutReferenceScalesToTheMeanHalfRangeOfEq2_22) {
  const Sweep s = make_sweep(kDiagonalW, kHardIron_T, SweepKind::kFullSphere, 3000, 2);
  const MagnetometerCalibration cal = calibrate_min_max(s.m_raw);
  // Ratios of the scales are the inverse ratios of the gains; the mean corrected half-range is S_A
  // = mean(W_ii) F.
  EXPECT_NEAR(cal.soft_iron(0, 0) / cal.soft_iron(1, 1), 0.92 / 1.10, 0.01);
  EXPECT_NEAR(cal.soft_iron(2, 2) / cal.soft_iron(1, 1), 0.92 / 1.03, 0.01);
  const double s_a = kDiagonalW.diagonal().mean() * site_field().total_T;
  const CalibrationQuality q = assess_calibration(s.m_raw, cal, s_a);
  EXPECT_LT(q.magnitude_rms_error_ratio, 0.01);
}

TEST(MagnetometerCalibration, ThesisAsPrintedScaleDoublesTheDistortionInsteadOfRemovingIt) {
  // GIVEN per-axis gains WHEN S = p / S_A (eqs. 2.23-2.25 as printed) THEN the magnitude spread
  // grows past the uncorrected one (offset-only), while S = S_A / p removes it: our deviation.
  const Sweep s = make_sweep(kDiagonalW, kHardIron_T, SweepKind::kFullSphere, 3000, 3);
  MinMaxCalibrationSettings printed;
  printed.scale_form = MinMaxScaleForm::kThesisAsPrinted;
  const MagnetometerCalibration as_printed = calibrate_min_max(s.m_raw, printed);
  const MagnetometerCalibration corrected = calibrate_min_max(s.m_raw);
  MagnetometerCalibration offset_only;
  offset_only.offset_T = corrected.offset_T;
  auto spread = [&](const MagnetometerCalibration& c) {
    const CalibrationQuality q = assess_calibration(s.m_raw, c, site_field().total_T);
    return q.magnitude_std_T / q.magnitude_mean_T;
  };
  // First order: the printed form doubles the relative gain errors (2x); the corrected form
  // leaves the radial sensor noise, 0.3 uT / 45.6 uT = 0.0066 (1.5x allows for the extremes).
  EXPECT_GT(spread(as_printed), 1.8 * spread(offset_only));
  EXPECT_LT(spread(corrected), 1.5 * kNoise_T / site_field().total_T);
}

TEST(MagnetometerCalibration, EllipsoidFitRecoversHardIronAndAFullSymmetricSoftIronMatrix) {
  // GIVEN a full sweep through a symmetric soft-iron matrix with +-6 % cross-axis terms
  const Mat3 W = symmetric_W();
  const Sweep s = make_sweep(W, kHardIron_T, SweepKind::kFullSphere, 3000, 4);
  EllipsoidFitSettings settings;
  settings.reference_field_T = site_field().total_T;
  // WHEN fitted
  const EllipsoidFitResult fit = fit_ellipsoid(s.m_raw, settings);
  ASSERT_EQ(fit.status, EllipsoidFitStatus::kOk);
  // THEN the offset is within 0.1 uT, K = W^-1 element-wise within 0.002 (0.2 %),
  // and the semi-axes are the singular values of W times F
  EXPECT_LT((fit.calibration.offset_T - kHardIron_T).cwiseAbs().maxCoeff(), 0.1 * kMicroTesla);
  EXPECT_LT((fit.calibration.soft_iron - W.inverse()).cwiseAbs().maxCoeff(), 2e-3);
  const Vec3 expected_axes =
      Eigen::SelfAdjointEigenSolver<Mat3>(W).eigenvalues() * site_field().total_T;
  EXPECT_LT((fit.semi_axes_T - expected_axes).cwiseAbs().maxCoeff(), 0.1 * kMicroTesla);
  // A full sphere: the principal spreads of the readings are in the ratio of the axes of W.
  EXPECT_NEAR(fit.spread_ratio, expected_axes(0) / expected_axes(2), 0.05);
  // and the calibrated magnitude spread is the sensor noise, not the distortion
  const CalibrationQuality q = assess_calibration(s.m_raw, fit.calibration, site_field().total_T);
  EXPECT_LT(q.magnitude_rms_error_T, 2.0 * kNoise_T);
  EXPECT_TRUE(q.acceptable);
  // and headings at up to 60 deg tilt are as good as with the true calibration (K = W^-1, o):
  // both are limited by the noise, 0.3 uT on H = 24 uT, ~0.7 deg rms.
  MagnetometerCalibration truth;
  truth.offset_T = kHardIron_T;
  truth.soft_iron = W.inverse();
  const double rms_truth = rms_heading_error(s, truth, 60.0 * kRadPerDeg);
  EXPECT_LT(rms_truth, 1.0 * kRadPerDeg);
  EXPECT_LT(rms_heading_error(s, fit.calibration, 60.0 * kRadPerDeg), 1.05 * rms_truth);
}

TEST(MagnetometerCalibration, EllipsoidFitWithoutReferenceKeepsTheVolume) {
  const Mat3 W = symmetric_W();
  const Sweep s = make_sweep(W, kHardIron_T, SweepKind::kFullSphere, 2000, 5);
  const EllipsoidFitResult fit = fit_ellipsoid(s.m_raw);
  ASSERT_EQ(fit.status, EllipsoidFitStatus::kOk);
  // K = W^-1 * cbrt(det W): the common scale of the raw data is kept.
  const Mat3 expected = W.inverse() * std::cbrt(W.determinant());
  EXPECT_LT((fit.calibration.soft_iron - expected).cwiseAbs().maxCoeff(), 2e-3);
  EXPECT_NEAR(fit.calibration.soft_iron.determinant(), 1.0, 2e-3);
}

TEST(MagnetometerCalibration, EllipsoidFitBeatsMinMaxWhenTheSoftIronHasCrossTerms) {
  const Sweep s = make_sweep(symmetric_W(), kHardIron_T, SweepKind::kFullSphere, 3000, 6);
  const double F = site_field().total_T;
  MinMaxCalibrationSettings mm;
  mm.reference_field_T = F;
  EllipsoidFitSettings ef;
  ef.reference_field_T = F;
  const CalibrationQuality q_mm = assess_calibration(s.m_raw, calibrate_min_max(s.m_raw, mm), F);
  const CalibrationQuality q_ef =
      assess_calibration(s.m_raw, fit_ellipsoid(s.m_raw, ef).calibration, F);
  EXPECT_LT(q_ef.magnitude_rms_error_T, 0.5 * q_mm.magnitude_rms_error_T);
}

TEST(MagnetometerCalibration, YawOnlySweepIsDegenerateAndScoresLowCoverage) {
  // GIVEN readings from level yaw turns only: the field traces one circle in the body
  const Sweep s = make_sweep(symmetric_W(), kHardIron_T, SweepKind::kYawOnly, 1000, 7);
  // WHEN fitted THEN no ellipsoid is claimed, and the coverage score says why
  const EllipsoidFitResult fit = fit_ellipsoid(s.m_raw);
  EXPECT_EQ(fit.status, EllipsoidFitStatus::kDegenerate) << fit.spread_ratio;
  EXPECT_LT(fit.spread_ratio, 0.05);
  EXPECT_TRUE(fit.calibration.soft_iron.isIdentity(0.0));
  const CalibrationQuality q =
      assess_calibration(s.m_raw, MagnetometerCalibration{}, site_field().total_T);
  EXPECT_LE(q.coverage, 2.0 / 6.0);  // one or two of the six z bands
  EXPECT_FALSE(q.acceptable);
}

TEST(MagnetometerCalibration, QualityScoresCoverageAndMagnitudeSpreadAgainstTheReference) {
  const Sweep s = make_sweep(symmetric_W(), kHardIron_T, SweepKind::kFullSphere, 3000, 8);
  const double F = site_field().total_T;
  // Uncalibrated: the 25 uT offset makes the magnitude wrong by about half of F.
  const CalibrationQuality raw = assess_calibration(s.m_raw, MagnetometerCalibration{}, F);
  EXPECT_EQ(raw.bins_total, 72u);
  EXPECT_GT(raw.magnitude_rms_error_ratio, 0.2);
  EXPECT_FALSE(raw.acceptable);
  // Calibrated: 3000 uniform directions fill all 72 bins (expected ~42 readings per bin).
  EllipsoidFitSettings ef;
  ef.reference_field_T = F;
  const CalibrationQuality good =
      assess_calibration(s.m_raw, fit_ellipsoid(s.m_raw, ef).calibration, F);
  EXPECT_EQ(good.bins_covered, 72u);
  EXPECT_DOUBLE_EQ(good.coverage, 1.0);
  EXPECT_NEAR(good.magnitude_mean_T, F, 0.1 * kMicroTesla);
  EXPECT_LT(good.magnitude_max_abs_error_T, 6.0 * kNoise_T);
  EXPECT_TRUE(good.acceptable);
  // A reading exactly on +z falls in the top band, one on -z in the bottom band.
  const std::vector<Vec3> poles = {Vec3(0, 0, F), Vec3(0, 0, -F)};
  const CalibrationQuality q = assess_calibration(poles, MagnetometerCalibration{}, F);
  EXPECT_EQ(q.bins_covered, 2u);
  EXPECT_DOUBLE_EQ(q.magnitude_rms_error_T, 0.0);
}

TEST(MagnetometerCalibration, RejectsInputsThatCannotBeCalibrated) {
  EXPECT_EQ(fit_ellipsoid(std::vector<Vec3>(8, Vec3(1e-5, 0, 0))).status,
            EllipsoidFitStatus::kTooFewSamples);
  EXPECT_NE(fit_ellipsoid(std::vector<Vec3>(50, Vec3(1e-5, 0, 0))).status, EllipsoidFitStatus::kOk);
  EXPECT_THROW(calibrate_min_max(std::vector<Vec3>(1, Vec3::Zero())), std::invalid_argument);
  EXPECT_THROW(calibrate_min_max(std::vector<Vec3>{Vec3(0, 0, 0), Vec3(1e-5, 1e-5, 0)}),
               std::invalid_argument);
  EXPECT_THROW(assess_calibration(std::vector<Vec3>{}, MagnetometerCalibration{}, 0.0),
               std::invalid_argument);
}

TEST(MagnetometerCalibration, TiltedTurnsFitButTheCoverageScoreFlagsTheWeakAxis) {
  // GIVEN turns at roll and pitch within +-30 deg (what a tilting table can do), 3000 readings
  const Sweep s = make_sweep(symmetric_W(), kHardIron_T, SweepKind::kTiltedTurns, 3000, 9);
  EllipsoidFitSettings ef;
  ef.reference_field_T = site_field().total_T;
  // WHEN fitted THEN an ellipsoid is found, but body z is weakly observed (its field component
  // only swings by +-30 deg), so the offset is within 2 uT rather than 0.1 uT
  const EllipsoidFitResult fit = fit_ellipsoid(s.m_raw, ef);
  ASSERT_EQ(fit.status, EllipsoidFitStatus::kOk);
  EXPECT_NEAR(fit.spread_ratio, 0.33, 0.05);
  EXPECT_LT((fit.calibration.offset_T - kHardIron_T).cwiseAbs().maxCoeff(), 2.0 * kMicroTesla);
  // and within the tilts it was fitted on, headings stay near the noise-limited truth (the weak
  // z axis costs 10-35 % extra rms over five seeds tried; 1.5x bounds it)
  MagnetometerCalibration truth;
  truth.offset_T = kHardIron_T;
  truth.soft_iron = symmetric_W().inverse();
  EXPECT_LT(rms_heading_error(s, fit.calibration, 30.0 * kRadPerDeg),
            1.5 * rms_heading_error(s, truth, 30.0 * kRadPerDeg));
  // and the quality score reports the partial sphere: about 0.4 coverage, below the 0.5 needed
  const CalibrationQuality q = assess_calibration(s.m_raw, fit.calibration, site_field().total_T);
  EXPECT_GT(q.coverage, 0.3);
  EXPECT_LT(q.coverage, CalibrationQualitySettings{}.min_coverage);
  EXPECT_LT(q.magnitude_rms_error_T, 2.0 * kNoise_T);
  EXPECT_FALSE(q.acceptable);
}
