#pragma once
// The logs `rig calibrate` works on, read through the one description of a log
// (rig/replay/log_format.h) and its reader (rig/replay/log_reader.h):
// - a run folder: its imu.csv and mag.csv, and the site of its record.json;
// - one of our own CSV files (docs/run-record.md: `t,fx,fy,fz,wx,wy,wz` in SI, `t,mx,my,mz` in
// tesla);
// - a foreign log described by a format file (`--format FORMAT.yaml LOG [MAGLOG]`, docs/replay.md),
//   the same file `rig replay` reads it with;
// - a foreign one-file CSV described on the command line by the `--columns` shorthand, which
//   builds the same description:
//     --columns
//     t=time_s,fx=-acc_x_g,fy=-acc_y_g,fz=-acc_z_g,wx=-gyr_x_dps,wy=gyr_y_dps,wz=gyr_z_dps
//     --time-unit s --accel-unit g --gyro-unit deg/s
//   A column is a header name or a 1-based index; a leading '-' flips its sign (a sensor whose
//   axes or sign convention differ from the body frame's, docs/conventions.md). The unit names are
//   those of the format file (one table, rig::replay::units_of).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "hikz/types.h"
#include "rig/io/csv_table.h"
#include "rig/replay/log_format.h"
#include "rig/replay/log_reader.h"

namespace rig::analysis {

/// What a calibration needs from the log.
enum class LogContent { kImu, kMag };

/// The `--columns` shorthand of a one-file log, with its unit and delimiter options.
/// Column keys: t; fx, fy, fz (accelerometer; ax, ay, az are accepted for them); wx, wy, wz
/// (gyroscope; gx, gy, gz); mx, my, mz (magnetometer). A triad is all three axes or none.
struct ColumnShorthand {
  std::string columns;  ///< "KEY=COLUMN,..."; empty: our own headers (of imu.csv or mag.csv)
  std::string time_unit = "s", accel_unit = "m/s^2", gyro_unit = "rad/s", mag_unit = "T";
  std::string delimiter = ",";
};

/// The description the shorthand stands for: one file, the mapped columns (or, without
/// --columns, our own imu.csv or mag.csv headers for `content`) in the given units, each axis
/// with its sign, body frame as mapped. Errors name the option: "--columns: unknown key 'qx' ...",
/// "--mag-unit: unknown unit 'tesla' (known: T, mT, ...)".
io::CsvResult<replay::LogFormat> columns_format(const ColumnShorthand& shorthand,
                                                LogContent content);

/// Where a calibration's log is and how it is described. `files`: a run folder (described by
/// the rig-run format, its site from its record.json), or a log and, when the description's
/// magnetometer is in a second file, that file. `description`: a format file or the shorthand's.
io::CsvResult<replay::ReplaySource> sensor_source(const std::vector<std::filesystem::path>& files,
                                                  LogContent content,
                                                  const replay::LogFormat& description);

struct SensorLog {
  std::string source;  ///< the file the samples came from
  std::vector<hikz::ImuSample> imu;
  std::vector<hikz::MagSample> mag;
};

/// Reads the content wanted of the source with the log reader (samples in SI units and the body
/// frame; `field_T` scales a normalised magnetometer). Time must increase strictly (unless the
/// format drops such rows); every bad cell is an error with file, line and column; fewer than two
/// samples is an error.
io::CsvResult<SensorLog> read_sensor_log(const replay::ReplaySource& source, LogContent content,
                                         double field_T);

}  // namespace rig::analysis
