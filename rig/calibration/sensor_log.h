#pragma once
// Reads the logs `rig calibrate` works on: a run folder (its imu.csv and mag.csv), one of our
// own CSV files (docs/run-record.md: `t,fx,fy,fz,wx,wy,wz` in SI, `t,mx,my,mz` in tesla), or a
// foreign CSV whose columns and units are given on the command line:
//   --columns t=time_s,fx=-acc_x_g,fy=-acc_y_g,fz=-acc_z_g,wx=-gyr_x_dps,wy=gyr_y_dps,wz=gyr_z_dps
//   --time-unit s --accel-unit g --gyro-unit deg/s
// A column is a header name or a 1-based index; a leading '-' flips its sign (a sensor whose
// axes or sign convention differ from the body frame's, docs/conventions.md).
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "hikz/types.h"
#include "rig/io/csv_table.h"

namespace rig::calibration {

/// One mapped column: a header name or 1-based index, and the sign it is read with.
struct ColumnRef {
  std::string column;
  double sign = 1.0;
};

/// Column keys: t; fx, fy, fz (accelerometer; ax, ay, az are accepted for them); wx, wy, wz
/// (gyroscope; gx, gy, gz); mx, my, mz (magnetometer). A triad is all three axes or none.
struct LogFormat {
  std::map<std::string, ColumnRef> columns;  ///< empty: our own headers
  double time_scale_s = 1.0;                 ///< seconds per time unit
  double accel_scale_mps2 = 1.0;             ///< m/s^2 per accelerometer unit
  double gyro_scale_radps = 1.0;             ///< rad/s per gyroscope unit
  double mag_scale_T = 1.0;                  ///< tesla per magnetometer unit
  char delimiter = ',';
};

/// Parses "t=time_s,fx=-2,..." into a LogFormat's columns. Errors name the item.
io::CsvResult<std::map<std::string, ColumnRef>> parse_column_mapping(const std::string& text);
/// Unit names: time s, ms, us, ns; accel m/s^2 (mps2), g, mg; gyro rad/s (radps), deg/s (dps);
/// mag T, mT, uT, nT, G (gauss), mG. Returns the factor to SI, or an error listing the names.
io::CsvResult<double> time_unit_scale(const std::string& unit);
io::CsvResult<double> accel_unit_scale(const std::string& unit);
io::CsvResult<double> gyro_unit_scale(const std::string& unit);
io::CsvResult<double> mag_unit_scale(const std::string& unit);

/// What a calibration needs from the log.
enum class LogContent { kImu, kMag };

struct SensorLog {
  std::string source;  ///< the file the samples came from
  std::vector<hikz::ImuSample> imu;
  std::vector<hikz::MagSample> mag;
  /// A run folder's record.json, when the log is one (its site, for the environment).
  std::optional<std::filesystem::path> run_record;
};

/// Reads `path` for the content wanted. A folder is a run folder: imu.csv or mag.csv inside it.
/// Time must increase strictly; every bad cell is an error with file, line and column.
io::CsvResult<SensorLog> read_sensor_log(const std::filesystem::path& path, LogContent content,
                                         const LogFormat& format = {});

}  // namespace rig::calibration
