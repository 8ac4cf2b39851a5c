#pragma once
// The calibration file `rig calibrate` writes (docs/calibration.md has the schema): one YAML
// document with a section per calibration (imu_bias, six_position, mag, allan). Writing a
// section keeps the others, so the steps of a calibration can run one after another into the
// same file; the file is replaced atomically.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <optional>
#include <string>

#include "hikz/magnetometer_calibration.h"
#include "hikz/types.h"
#include "rig/io/csv_table.h"

namespace rig::calibration {

inline constexpr const char* kCalibrationSchema = "hikz-rig/calibration";
inline constexpr int kCalibrationSchemaVersion = 1;

/// A YAML sequence in flow style: [x, y, z].
YAML::Node yaml_vector(const hikz::Vec3& v);
/// Three rows in flow style.
YAML::Node yaml_matrix(const hikz::Mat3& m);

/// Replaces or adds `section` of `file`, keeping the other sections. A file that exists but is
/// not YAML, or is not a calibration file of this schema, is an error (file, line, column) and is
/// left as it was.
io::CsvResult<bool> write_calibration_section(const std::filesystem::path& file,
                                              const std::string& section, const YAML::Node& body);

/// What an estimator's input takes from a calibration file: the corrections to apply to raw
/// readings. A part is absent when the file has no section for it.
struct ImuCorrection {
  std::optional<hikz::Vec3> gyro_bias_radps;         ///< imu_bias (else six_position) gyro bias
  std::optional<hikz::Vec3> accel_bias_mps2;         ///< six_position (else imu_bias) accel bias
  std::optional<hikz::Mat3> accel_gain;              ///< six_position gain matrix M
  std::optional<hikz::MagnetometerCalibration> mag;  ///< mag's recommended method
  /// f_c = M^-1 (f - b_a), omega_c = omega - b_g.
  hikz::ImuSample apply(const hikz::ImuSample& raw) const;
  /// m_c = K (m - o).
  hikz::MagSample apply(const hikz::MagSample& raw) const;
  bool empty() const { return !gyro_bias_radps && !accel_bias_mps2 && !accel_gain && !mag; }
};

/// Reads the corrections of a calibration file. Errors name the file and, for a bad value, the
/// line and column.
io::CsvResult<ImuCorrection> load_imu_correction(const std::filesystem::path& file);

}  // namespace rig::calibration
