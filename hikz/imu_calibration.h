#pragma once
// Accelerometer and gyroscope calibration from static data: the biases of one static log, the
// rests of a log that turns the IMU between static positions, and the six-position test
// (IEEE Std 1293-1998 annex A's up/down method for each axis).
//
// Model: f_meas = M f_true + b_a + noise, omega_meas = omega_true + b_g + noise, with M the
// accelerometer's gain matrix (scale factors on the diagonal, cross-axis coupling off it). At
// rest the specific force is g times the body's up direction (docs/conventions.md: +g on an axis
// that points up) and the rate is the Earth's rotation.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "hikz/types.h"

namespace hikz {

/// Mean, spread and standard error of the mean of each axis over a run of samples.
struct StaticStatistics {
  std::size_t samples = 0;
  double start_s = 0.0, end_s = 0.0;
  Vec3 mean_specific_force_b = Vec3::Zero();  ///< m/s^2
  Vec3 mean_omega_b = Vec3::Zero();           ///< rad/s
  Vec3 std_specific_force_b = Vec3::Zero();   ///< per-sample standard deviation, m/s^2
  Vec3 std_omega_b = Vec3::Zero();            ///< rad/s
};

/// Statistics of samples[begin, end). Throws std::invalid_argument for fewer than 2 samples.
StaticStatistics static_statistics(std::span<const ImuSample> samples);

/// Biases of a static log in a known orientation.
struct StaticBiasEstimate {
  StaticStatistics statistics;
  Vec3 gyro_bias_radps = Vec3::Zero();  ///< mean rate minus the Earth rate given
  Vec3 accel_bias_mps2 = Vec3::Zero();  ///< mean specific force minus g * up_b
  /// Standard error of the biases as if the noise were white (sigma / sqrt(n)); correlated
  /// noise (bias instability) makes the real error larger: the Allan deviation at the log's
  /// length is the honest figure.
  Vec3 gyro_bias_white_error_radps = Vec3::Zero();
  Vec3 accel_bias_white_error_mps2 = Vec3::Zero();
};

/// gyro bias = mean(omega_b) - earth_rate_b, accel bias = mean(f_b) - gravity_mps2 * up_b.
/// A tilt of the log's orientation away from up_b by a small angle e shows as a horizontal
/// accel bias of g e: a static log cannot separate the two (the six-position test can).
/// Throws std::invalid_argument for fewer than 2 samples, a non-unit up_b or gravity <= 0.
StaticBiasEstimate estimate_static_bias(std::span<const ImuSample> samples, const Vec3& up_b,
                                        double gravity_mps2,
                                        const Vec3& earth_rate_b = Vec3::Zero());

// ---------------------------------------------------------------------------------------------
// Rests in a log that moves between static positions.

struct RestDetectionSettings {
  /// Length of the blocks the log is cut into; a rest is a run of still blocks.
  double block_s = 0.5;
  /// A block is still when the per-axis spread of each sensor is at most this times the
  /// quietest blocks' (their 10th percentile: the sensor's own noise) and its mean specific
  /// force is within max_step_mps2 of the previous still block's.
  double spread_factor = 3.0;
  double max_step_mps2 = 0.05;
  /// Rests shorter than this are dropped; the first and last trim_s of each rest are left out
  /// (the table's settling, the DLPF's delay).
  double min_rest_s = 3.0;
  double trim_s = 0.5;
};

/// Still intervals, in time order, each with its statistics. Throws std::invalid_argument for
/// non-increasing timestamps or a log shorter than two blocks.
std::vector<StaticStatistics> find_rests(std::span<const ImuSample> samples,
                                         const RestDetectionSettings& settings = {});

// ---------------------------------------------------------------------------------------------
// Six-position test.

/// One of the six orientations: which body axis points up (+) or down (-).
struct AxisDirection {
  int axis = 0;              ///< 0 x, 1 y, 2 z
  int sign = +1;             ///< +1: the axis points up (reads +g), -1: down
  std::string name() const;  ///< "+x", "-z"
};

struct SixPositionSettings {
  /// A rest counts as one of the six when its mean specific force is within this angle of a
  /// body axis (a hand-held cube is set within a few degrees; 10 deg leaves room for that
  /// and rejects the intermediate rests of a tumble).
  double max_axis_angle_rad = 0.1745;
};

struct SixPositionResult {
  Vec3 accel_bias_mps2 = Vec3::Zero();  ///< b = mean of the six rests' f (the +-g terms cancel)
  Vec3 accel_scale = Vec3::Ones();      ///< M_ii = (f_i(+i) - f_i(-i)) / (2 g): 1 is nominal
  /// Full gain matrix, column j = (f(+j) - f(-j)) / (2 g); off-diagonal terms are cross-axis
  /// coupling plus the fixture's misalignment (which the test cannot tell apart).
  Mat3 accel_gain = Mat3::Identity();
  Vec3 gyro_bias_radps = Vec3::Zero();  ///< mean rate over the six rests (Earth rate included)
  /// The rest used for each of +x, -x, +y, -y, +z, -z (index into the rests given).
  std::vector<std::size_t> rest_used;
  std::vector<AxisDirection> directions;  ///< direction of each rest given (axis -1: none)
};

/// Which body axis a rest's mean specific force points along, or axis -1 when none is within
/// max_axis_angle_rad.
AxisDirection classify_rest(const StaticStatistics& rest, const SixPositionSettings& settings = {});

/// The six-position solution from rests (any order, extra rests ignored; with several on one
/// direction the longest is used). Throws std::invalid_argument naming the directions that
/// have no rest, or for gravity <= 0.
SixPositionResult six_position_calibration(std::span<const StaticStatistics> rests,
                                           double gravity_mps2,
                                           const SixPositionSettings& settings = {});

}  // namespace hikz
