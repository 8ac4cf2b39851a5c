#pragma once
// Reads a recorded log as its description says (a format file, a command-line shorthand, or one
// of our own formats; rig/replay/log_format.h): IMU (and magnetometer) samples in SI units and the
// body frame, with every dropped row counted and every bad row reported with its file, line and
// column. The one reader of foreign logs: `rig replay`, `rig calibrate` and `rig analyze shm` read
// through it.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "hikz/types.h"
#include "rig/env/site.h"
#include "rig/io/csv_table.h"
#include "rig/replay/log_format.h"

namespace rig::replay {

/// Rows of one file: how many were read and why some were dropped.
struct RowCounts {
  std::size_t read = 0;           ///< data rows in the file
  std::size_t dropped_first = 0;  ///< drop_rows.first
  std::size_t dropped_repeated_time = 0;
  std::size_t dropped_backwards_time = 0;
  std::size_t dropped_non_finite = 0;
  std::size_t dropped_unchanged = 0;  ///< magnetometer.only_changed_values
  /// The file's last line, cut off mid-write (no line end, fewer cells than a whole row, or a
  /// cell that does not read): what a logger leaves when it stops. Any other short row is an error.
  std::size_t dropped_truncated_last = 0;
  std::size_t dropped() const {
    return dropped_first + dropped_repeated_time + dropped_backwards_time + dropped_non_finite +
           dropped_unchanged + dropped_truncated_last;
  }
};

/// A reference orientation read with an IMU row: the reference body's attitude in the reference
/// frame (body-to-reference, whatever the file's convention), at the row's time.
struct ReferenceSample {
  double t_s = 0.0;
  hikz::Quat q_rb = hikz::Quat::Identity();
};

struct ReplayLog {
  std::vector<hikz::ImuSample> imu;
  /// The file line of each IMU sample, and the 1-based column of the time (0: a fixed rate), for
  /// the errors a command finds in the samples afterwards (a gap in the time of an analysis).
  std::vector<std::size_t> imu_line;
  std::size_t imu_time_column = 0;
  /// The format's reference orientation, one per kept IMU row whose four cells read as a
  /// quaternion of norm 0.5-1.5 (normalised); rows without one (an empty or non-numeric cell, a
  /// zero quaternion: a tracking dropout) are counted in reference_rows_missing, not errors.
  std::vector<ReferenceSample> reference;
  std::size_t reference_rows_missing = 0;
  std::vector<hikz::MagSample> mag;
  RowCounts imu_rows;
  RowCounts mag_rows;  ///< the magnetometer's rows (of the second file, or of the main one)
};

/// The sensors a command uses of a log: `rig replay` everything the description has, a
/// calibration or an analysis only its own. The columns of the others are not looked up, and a
/// file that holds only them (a second, magnetometer file) is not opened.
struct LogParts {
  bool gyroscope = true;
  bool accelerometer = true;
  bool magnetometer = true;
  bool reference = true;  ///< the reference orientation (read with the IMU rows)
};

/// Reads `imu_file` (and `mag_file` when the format's magnetometer is in a second file).
/// `field_T` is the site's total field intensity, which scales a normalised magnetometer.
/// Errors name the file and line (and column for a bad cell); every column the description names
/// that the file lacks is reported at once, one per line.
io::CsvResult<ReplayLog> read_log(const LogFormat& format, const std::filesystem::path& imu_file,
                                  const std::optional<std::filesystem::path>& mag_file,
                                  double field_T, const LogParts& parts = {});

/// A log to read: its file(s), its description, and what a run record beside it tells.
struct ReplaySource {
  LogFormat format;
  std::filesystem::path input;                     ///< IMU (and same-file magnetometer) log
  std::optional<std::filesystem::path> mag_input;  ///< magnetometer log (magnetometer.file: second)
  /// A rest window and site that override the format's (a `rig run` folder's record.json).
  std::optional<hikz::TimeInterval> rest;
  std::optional<env::Site> site;
  std::string origin = "format";  ///< "format" or "rig run record"
};

/// The source of a folder written by `rig run` (or of its imu.csv): imu.csv, mag.csv and, when
/// present, the rest window and site of its record.json. Throws std::runtime_error naming the
/// file when one is missing or the record is not a run record.
ReplaySource rig_run_source(const std::filesystem::path& folder_or_imu_csv);

}  // namespace rig::replay
