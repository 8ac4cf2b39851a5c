#pragma once
// The description of a recorded IMU log from any device: how its table is laid out, which
// columns hold time, gyroscope, accelerometer and magnetometer readings and in which units, how
// the sensor's axes map to the body frame, which rows to drop, and where the rest window is. Its
// file form is the format file (FORMAT.yaml); the command-line shorthands of `rig calibrate
// --columns` and `rig analyze shm` build the same description. One table of unit names serves
// them all. Every key, unit and default is documented in docs/replay.md.
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hikz/pipelines.h"
#include "hikz/types.h"
#include "rig/env/site.h"
#include "rig/scenario/diagnostic.h"

namespace rig::replay {

inline constexpr int kLogFormatSchemaVersion = 1;
inline constexpr double kStandardGravity = 9.80665;  ///< the unit "g", m/s^2

/// How the table of one file is laid out.
enum class HeaderLine { kAuto, kPresent, kAbsent };
struct TableLayout {
  char delimiter = ',';                   ///< ' ' = any run of blanks (whitespace-aligned tables)
  int skip_lines = 0;                     ///< lines dropped before the table (a preamble)
  HeaderLine header = HeaderLine::kAuto;  ///< whether the first line after them names the columns
};

/// The time of each row: a column (scaled to s) or a fixed sample rate from t = 0.
struct TimeSpec {
  std::string column;       ///< header name or 1-based index; empty: rate_hz
  double scale_to_s = 1.0;  ///< s per unit of the column
  double rate_hz = 0.0;     ///< > 0 when the rows carry no time
};

/// What a column of a log holds. Each quantity has one table of unit names: the format file's
/// `unit:` keys and the unit options of the command lines (`rig calibrate --accel-unit`, `rig
/// analyze shm --unit`) read the same table, so a name means the same everywhere.
enum class Quantity { kTime, kAngularRate, kSpecificForce, kMagneticField };
struct UnitName {
  std::string_view name;
  double to_si;  ///< SI units (s, rad/s, m/s^2, T) per unit of this name
};
/// The unit names of a quantity, in the order they are listed in messages.
const std::vector<UnitName>& units_of(Quantity q);
/// SI per unit of `name`; std::nullopt for a name the table does not have (names are exact:
/// mg is milli-g, mG milligauss).
std::optional<double> unit_to_si(Quantity q, std::string_view name);
/// The names, "s, ms, us, ns", for messages and help texts.
std::string unit_list(Quantity q);

/// A cell delimiter by name: one character (not a line end or '#'), "\t", or one of comma,
/// semicolon, tab, space (space and whitespace: any run of blanks, stored as ' ').
std::optional<char> delimiter_named(std::string_view name);
/// What delimiter_named accepts, for messages.
inline constexpr std::string_view kDelimiterNames =
    "one character (\",\", \";\", \"\\t\") or one of comma, semicolon, tab, space (any run of "
    "blanks)";

/// A three-axis sensor: its columns, the factor from its unit to SI, and a signed permutation
/// from its own axes to the common sensor axes (a device whose accelerometer reads -1 g up, or
/// whose gyro x is flipped, says so here; may be a reflection). A format file names all three
/// columns; a description built on the command line may leave an axis out (an empty name: a
/// one-axis log for `rig analyze shm`), which then reads 0, or the whole sensor (not in the log).
struct SensorSpec {
  std::array<std::string, 3> columns;
  double scale_to_si = 1.0;
  hikz::Mat3 C_sensor_raw = hikz::Mat3::Identity();
  /// Whether the log holds this sensor (a column for at least one axis).
  bool present() const { return !columns[0].empty() || !columns[1].empty() || !columns[2].empty(); }
};

/// Where the magnetometer readings are.
enum class MagSource { kNone, kSameFile, kSecondFile };

struct MagSpec {
  MagSource source = MagSource::kNone;
  SensorSpec sensor;  ///< scale_to_si: from the unit's entry in the unit table
  /// `unit: normalised` (unit-less, e.g. |m| = 1): the readings are multiplied by the site's total
  /// field intensity from the WMM, so that magnitude gates see tesla.
  bool normalised = false;
  TableLayout layout;                ///< kSecondFile: the layout of the second file
  TimeSpec time;                     ///< kSecondFile: its time column
  bool only_changed_values = false;  ///< keep a row only when the reading differs from the last
};

/// Rows removed before estimation, counted in the record. Without them a row that breaks the
/// rule is an error naming its file and line.
struct DropRows {
  int first = 0;                ///< the first N data rows (a start-up transient)
  bool repeated_time = false;   ///< a row whose time equals the previous kept row's
  bool backwards_time = false;  ///< a row whose time is before the previous kept row's
  bool non_finite = false;      ///< a row with a nan/inf reading
};

/// What the log holds besides the IMU readings to score the estimates against (docs/replay.md,
/// "Scoring a replay"): a reference orientation in four columns of the IMU file, and what is known
/// of the motion (a closed loop, a log at rest). Each gives the replay record metrics.
struct ReferenceSpec {
  /// The reference quaternion's columns in the order w, x, y, z (whatever order the file has);
  /// empty: no reference orientation.
  std::optional<std::array<std::string, 4>> orientation_columns;
  /// false: the quaternion rotates the reference body's vectors into the reference frame (as the
  /// estimates' q_nb does); true: the inverse (reference frame into body).
  bool orientation_inverse = false;
  bool closed_loop = false;  ///< the log ends where it started: score the closure of the track
  bool stationary =
      false;  ///< the sensor never moves: score the tilt against the mean specific force
};

struct LogFormat {
  int schema_version = kLogFormatSchemaVersion;
  std::string name;  ///< the format file's stem unless given
  std::string description;
  std::string file;  ///< the format file ("" for the built-in rig-run format)
  TableLayout layout;
  TimeSpec time;
  SensorSpec gyro, accel;
  MagSpec mag;
  hikz::Mat3 C_bs = hikz::Mat3::Identity();  ///< sensor axes -> body frame (FRD), a rotation
  DropRows drop;
  std::optional<hikz::TimeInterval> rest;  ///< in the log's time base, s; absent = detect
  std::optional<env::Site> site;           ///< absent: the default site
  ReferenceSpec reference;
};

using FormatResult = scenario::Result<LogFormat>;

/// Reads and validates a format file; never throws. Diagnostics name file, line and column.
FormatResult load_log_format_file(const std::filesystem::path& file);
/// Validates format YAML text; `file_name` names it in diagnostics.
FormatResult load_log_format_text(std::string_view text, const std::string& file_name);

/// The built-in format of a `rig run` folder: imu.csv `t,fx,fy,fz,wx,wy,wz` and mag.csv
/// `t,mx,my,mz`, SI units, already in the body frame.
LogFormat rig_run_format();
/// Our own mag.csv (`t,mx,my,mz`, T, body frame) read on its own: a log of the magnetometer alone.
LogFormat rig_mag_csv_format();

/// A signed axis permutation such as "[+y, -x, +z]" as a matrix: row i of the result picks the
/// source axis that becomes axis i. std::nullopt (with the reason in `why`) when a word is not
/// [+|-]x/y/z or an axis repeats.
std::optional<hikz::Mat3> parse_axis_permutation(const std::array<std::string, 3>& words,
                                                 std::string& why);

}  // namespace rig::replay
