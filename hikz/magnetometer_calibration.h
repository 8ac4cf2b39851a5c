#pragma once
// Magnetometer hard- and soft-iron calibration (thesis 2.1.3, eqs. 2.16-2.28) and an ellipsoid
// fit, plus a quality score for either.
//
// Model: a raw reading is m_raw = W b + o + noise, with b the undistorted field in the body
// frame, o the hard-iron offset and W the soft-iron (and scale-factor/misalignment) matrix.
// A calibration estimates o and a correction K ~ W^-1 so that m_c = K (m_raw - o) ~ b.
#include <cstddef>
#include <span>

#include "hikz/types.h"

namespace hikz {

/// A hard/soft-iron correction. The defaults are the identity: m_c = m_raw.
struct MagnetometerCalibration {
  Vec3 offset_T = Vec3::Zero();  ///< hard-iron offset o, T (thesis 2.16-2.18)
  Mat3 soft_iron =
      Mat3::Identity();  ///< soft-iron correction K, dimensionless (diagonal for min/max)
  /// Calibrated field m_c = K (m_raw - o), T (thesis 2.26-2.28 when K is diagonal).
  Vec3 apply(const Vec3& m_raw_T) const { return soft_iron * (m_raw_T - offset_T); }
};

// ---------------------------------------------------------------------------------------------
// (a) The thesis's per-axis min/max method.

/// How the per-axis scale is formed from the half-ranges p_i (eqs. 2.19-2.21).
enum class MinMaxScaleForm {
  /// S_i = S_A / p_i: each axis' half-range is mapped onto the common S_A. This is what the
  /// method needs: an axis that reads long must be shrunk, not stretched.
  kNormaliseHalfRange,
  /// S_i = p_i / S_A exactly as printed in eqs. 2.23-2.25: it stretches the long axis further
  /// and doubles the distortion to first order. Kept only to reproduce the thesis's numbers.
  kThesisAsPrinted,
};

struct MinMaxCalibrationSettings {
  /// Target half-range. <= 0 (default): the mean half-range S_A of eq. 2.22, as in the thesis;
  /// > 0: S_i = reference / p_i, e.g. the WMM total field F, so that |m_c| is in tesla of the
  /// real field. Ignored by kThesisAsPrinted.
  double reference_field_T = 0.0;
  MinMaxScaleForm scale_form = MinMaxScaleForm::kNormaliseHalfRange;
};

/// Thesis eqs. 2.16-2.28: offset = (max + min) / 2, p = (max - min) / 2, S_A = mean(p),
/// S = diag(S_A / p) (see MinMaxScaleForm). Needs a sweep that reaches both extremes of every
/// axis; throws std::invalid_argument for fewer than 2 samples or a zero range on an axis.
MagnetometerCalibration calibrate_min_max(std::span<const Vec3> m_raw_T,
                                          const MinMaxCalibrationSettings& settings = {});

// ---------------------------------------------------------------------------------------------
// (b) Ellipsoid fit.

struct EllipsoidFitSettings {
  /// Radius the ellipsoid is mapped onto. <= 0 (default): the geometric mean of the fitted
  /// semi-axes (keeps the volume, so the raw scale factor survives); > 0: e.g. the WMM total
  /// field F, which also removes a common scale-factor error.
  double reference_field_T = 0.0;
  /// Readings whose smallest principal spread (rms about their mean along the least-spread
  /// direction) is below this fraction of the largest are reported kDegenerate: they lie near
  /// a plane, and the ellipsoid's extent across it would be set by the noise (a yaw-only sweep
  /// on a level table gives ~0.01; a full sphere 1; a cap tilted +-30 deg about 0.3).
  double min_spread_ratio = 0.1;
  /// Fits whose longest-to-shortest semi-axis ratio exceeds this are reported kImplausible:
  /// soft iron and gain mismatch of a board magnetometer stay within ~+-30 % (1.3:1 per axis
  /// pair at most in practice), so 2:1 means the fit has latched onto noise or disturbances.
  double max_axis_ratio = 2.0;
};

enum class EllipsoidFitStatus {
  kOk,
  kTooFewSamples,   ///< fewer than 9 readings: the quadric has 9 degrees of freedom
  kDegenerate,      ///< readings near a plane: they do not single out one ellipsoid
  kNotAnEllipsoid,  ///< the best quadric is not an ellipsoid (hyperboloid, cylinder, ...)
  kImplausible,     ///< an ellipsoid, but more elongated than max_axis_ratio allows
};

struct EllipsoidFitResult {
  EllipsoidFitStatus status = EllipsoidFitStatus::kTooFewSamples;
  MagnetometerCalibration calibration;  ///< identity unless status == kOk
  Vec3 semi_axes_T = Vec3::Zero();      ///< fitted semi-axes, ascending, T
  double spread_ratio = 0.0;            ///< smallest / largest principal rms spread of the readings
};

/// Least-squares fit of a general quadric x^T A x + 2 b^T x + c = 0 to the raw readings (the
/// right singular vector of the smallest singular value of the design matrix, on centred and
/// scaled data for conditioning), then centre o = -A^-1 b and the symmetric correction
/// K = R sqrt(A / (b^T A^-1 b - c)), so that |K (m - o)| = R on the ellipsoid. A symmetric K
/// is the unique correction that leaves no rotation: a general W is recovered up to the
/// rotation that the field magnitude cannot see.
EllipsoidFitResult fit_ellipsoid(std::span<const Vec3> m_raw_T,
                                 const EllipsoidFitSettings& settings = {});

// ---------------------------------------------------------------------------------------------
// (c) Quality score.

struct CalibrationQualitySettings {
  /// Direction bins: z_bands bands of equal height in z (equal area, Archimedes) times
  /// longitude_sectors sectors: 6 x 12 = 72 bins of ~573 square degrees (~24 deg across).
  int z_bands = 6;
  int longitude_sectors = 12;
  std::size_t min_samples_per_bin = 1;  ///< a bin counts as covered from this many readings
  /// Coverage needed to call the calibration acceptable: half the directions. A yaw-only
  /// sweep reaches about one band (1/6); the ellipsoid needs readings on both sides of every
  /// axis, which a half-covered sphere of scattered bins gives in practice.
  double min_coverage = 0.5;
  /// Largest acceptable rms(|m_c| - F) / F. An error e perpendicular to the horizontal field
  /// turns the heading by up to atan(e / H) = atan(0.02 / cos 58 deg) = 2.2 deg at I = 58 deg.
  double max_rms_magnitude_error_ratio = 0.02;
};

struct CalibrationQuality {
  std::size_t bins_total = 0;
  std::size_t bins_covered = 0;
  double coverage = 0.0;                   ///< bins_covered / bins_total, [0, 1]
  double magnitude_mean_T = 0.0;           ///< mean |m_c|, T
  double magnitude_std_T = 0.0;            ///< standard deviation of |m_c|, T
  double magnitude_rms_error_T = 0.0;      ///< rms(|m_c| - F), T
  double magnitude_max_abs_error_T = 0.0;  ///< max ||m_c| - F|, T
  double magnitude_rms_error_ratio = 0.0;  ///< rms(|m_c| - F) / F
  bool acceptable = false;                 ///< coverage and magnitude error both within settings
};

/// Applies `calibration` to the raw readings and scores it against the reference field
/// strength (the WMM total field F at the site): how much of the sphere of body directions the
/// calibrated readings cover, and how far their magnitudes stray from F. Throws
/// std::invalid_argument if the reference field or the bin counts are not positive.
CalibrationQuality assess_calibration(std::span<const Vec3> m_raw_T,
                                      const MagnetometerCalibration& calibration,
                                      double reference_field_T,
                                      const CalibrationQualitySettings& settings = {});

}  // namespace hikz
