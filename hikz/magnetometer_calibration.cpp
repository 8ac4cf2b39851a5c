#include "hikz/magnetometer_calibration.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace hikz {

MagnetometerCalibration calibrate_min_max(std::span<const Vec3> m_raw_T,
                                          const MinMaxCalibrationSettings& settings) {
  if (m_raw_T.size() < 2)
    throw std::invalid_argument("calibrate_min_max: needs at least 2 readings");
  Vec3 lo = m_raw_T.front(), hi = m_raw_T.front();
  for (const Vec3& m : m_raw_T) {
    lo = lo.cwiseMin(m);
    hi = hi.cwiseMax(m);
  }
  const Vec3 p = (hi - lo) / 2.0;  // eqs. 2.19-2.21
  if ((p.array() <= 0.0).any())
    throw std::invalid_argument("calibrate_min_max: an axis has zero range");
  MagnetometerCalibration cal;
  cal.offset_T = (hi + lo) / 2.0;  // eqs. 2.16-2.18
  const double s_a = p.mean();     // eq. 2.22
  Vec3 scale;
  if (settings.scale_form == MinMaxScaleForm::kThesisAsPrinted) {
    scale = p / s_a;  // eqs. 2.23-2.25 as printed
  } else {
    const double target = settings.reference_field_T > 0.0 ? settings.reference_field_T : s_a;
    scale = p.cwiseInverse() * target;  // corrected 2.23-2.25: S_i = S_A / p_i
  }
  cal.soft_iron = scale.asDiagonal();  // eqs. 2.26-2.28: m_c,i = (m_i - offset_i) S_i
  return cal;
}

EllipsoidFitResult fit_ellipsoid(std::span<const Vec3> m_raw_T,
                                 const EllipsoidFitSettings& settings) {
  EllipsoidFitResult result;
  const auto n = static_cast<Eigen::Index>(m_raw_T.size());
  if (n < 9) return result;  // kTooFewSamples

  // Centre and scale to unit rms radius: the design matrix mixes squares, products, linear terms
  // and 1, whose magnitudes in tesla differ by ~1e-10 and would ruin the SVD.
  Vec3 mean = Vec3::Zero();
  for (const Vec3& m : m_raw_T) mean += m;
  mean /= static_cast<double>(n);
  Mat3 scatter = Mat3::Zero();
  for (const Vec3& m : m_raw_T) scatter += (m - mean) * (m - mean).transpose();
  scatter /= static_cast<double>(n);
  const double scale = std::sqrt(scatter.trace());  // rms distance from the mean
  // Near-planar readings (one principal spread ~ noise) leave a family of quadrics through
  // the same ellipse, and the smallest singular vector then picks a pancake set by the noise.
  const Vec3 spread2 =
      Eigen::SelfAdjointEigenSolver<Mat3>(scatter, Eigen::EigenvaluesOnly).eigenvalues();
  result.spread_ratio = spread2(2) > 0.0 ? std::sqrt(std::max(0.0, spread2(0)) / spread2(2)) : 0.0;
  if (!(scale > 0.0) || result.spread_ratio < settings.min_spread_ratio) {
    result.status = EllipsoidFitStatus::kDegenerate;
    return result;
  }

  Eigen::Matrix<double, Eigen::Dynamic, 10> D(n, 10);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vec3 u = (m_raw_T[static_cast<std::size_t>(i)] - mean) / scale;
    D.row(i) << u.x() * u.x(), u.y() * u.y(), u.z() * u.z(), 2 * u.x() * u.y(), 2 * u.x() * u.z(),
        2 * u.y() * u.z(), 2 * u.x(), 2 * u.y(), 2 * u.z(), 1.0;
  }
  // Algebraic least squares with |v| = 1: v minimises |D v|, the last right singular vector.
  const Eigen::JacobiSVD<Eigen::Matrix<double, Eigen::Dynamic, 10>> svd(D, Eigen::ComputeFullV);
  const Eigen::Matrix<double, 10, 1> v = svd.matrixV().col(9);
  Mat3 A;
  A << v(0), v(3), v(4), v(3), v(1), v(5), v(4), v(5), v(2);
  const Vec3 b(v(6), v(7), v(8));
  const double c = v(9);

  // u^T A u + 2 b^T u + c = 0  <=>  (u - u0)^T A (u - u0) = b^T A^-1 b - c, u0 = -A^-1 b.
  const Eigen::FullPivLU<Mat3> lu(A);
  if (!lu.isInvertible()) {
    result.status = EllipsoidFitStatus::kNotAnEllipsoid;
    return result;
  }
  const Vec3 u0 = -lu.solve(b);
  const double k = -b.dot(u0) - c;  // b^T A^-1 b - c
  const Mat3 M = A / k;             // (u - u0)^T M (u - u0) = 1; sign of v cancels here
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(M);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues().array() > 0.0).all() ||
      !std::isfinite(k)) {
    result.status = EllipsoidFitStatus::kNotAnEllipsoid;
    return result;
  }
  const Vec3 lambda = eig.eigenvalues();                                       // ascending
  result.semi_axes_T = (lambda.cwiseSqrt().cwiseInverse() * scale).reverse();  // ascending axes
  if (result.semi_axes_T(2) > settings.max_axis_ratio * result.semi_axes_T(0)) {
    result.status = EllipsoidFitStatus::kImplausible;
    return result;
  }
  const double radius_T = settings.reference_field_T > 0.0 ? settings.reference_field_T
                                                           : std::cbrt(result.semi_axes_T.prod());
  // K = R sqrt(M_raw), M_raw = M / scale^2: maps the ellipsoid onto the sphere of radius R.
  const Mat3 sqrt_M =
      eig.eigenvectors() * lambda.cwiseSqrt().asDiagonal() * eig.eigenvectors().transpose();
  result.calibration.offset_T = mean + scale * u0;
  result.calibration.soft_iron = (radius_T / scale) * sqrt_M;
  result.status = EllipsoidFitStatus::kOk;
  return result;
}

CalibrationQuality assess_calibration(std::span<const Vec3> m_raw_T,
                                      const MagnetometerCalibration& calibration,
                                      double reference_field_T,
                                      const CalibrationQualitySettings& settings) {
  if (!(reference_field_T > 0.0))
    throw std::invalid_argument("assess_calibration: reference field must be > 0");
  if (settings.z_bands < 1 || settings.longitude_sectors < 1)
    throw std::invalid_argument("assess_calibration: bin counts must be >= 1");
  CalibrationQuality q;
  const auto bands = static_cast<std::size_t>(settings.z_bands);
  const auto sectors = static_cast<std::size_t>(settings.longitude_sectors);
  q.bins_total = bands * sectors;
  if (m_raw_T.empty()) return q;

  std::vector<std::size_t> counts(q.bins_total, 0);
  double sum = 0.0, sum_sq = 0.0, sum_err_sq = 0.0;
  for (const Vec3& m : m_raw_T) {
    const Vec3 mc = calibration.apply(m);
    const double r = mc.norm();
    sum += r;
    sum_sq += r * r;
    const double err = r - reference_field_T;
    sum_err_sq += err * err;
    q.magnitude_max_abs_error_T = std::max(q.magnitude_max_abs_error_T, std::abs(err));
    if (!(r > 0.0)) continue;
    const Vec3 d = mc / r;
    // Equal-area bins: uniform in z (Archimedes' hat-box theorem) and in longitude.
    const double z01 = (d.z() + 1.0) / 2.0;
    const double lon01 = (std::atan2(d.y(), d.x()) + std::numbers::pi) / (2.0 * std::numbers::pi);
    const auto band =
        std::min(bands - 1, static_cast<std::size_t>(z01 * static_cast<double>(bands)));
    const auto sector =
        std::min(sectors - 1, static_cast<std::size_t>(lon01 * static_cast<double>(sectors)));
    ++counts[band * sectors + sector];
  }
  const auto count = static_cast<double>(m_raw_T.size());
  for (std::size_t c : counts)
    if (c >= std::max<std::size_t>(settings.min_samples_per_bin, 1)) ++q.bins_covered;
  q.coverage = static_cast<double>(q.bins_covered) / static_cast<double>(q.bins_total);
  q.magnitude_mean_T = sum / count;
  q.magnitude_std_T =
      std::sqrt(std::max(0.0, sum_sq / count - q.magnitude_mean_T * q.magnitude_mean_T));
  q.magnitude_rms_error_T = std::sqrt(sum_err_sq / count);
  q.magnitude_rms_error_ratio = q.magnitude_rms_error_T / reference_field_T;
  q.acceptable = q.coverage >= settings.min_coverage &&
                 q.magnitude_rms_error_ratio <= settings.max_rms_magnitude_error_ratio;
  return q;
}

}  // namespace hikz
