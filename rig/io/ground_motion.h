#pragma once
// Ground acceleration records (earthquakes) and their conversion into a displacement command
// for the shaking table.
//
// Readers: a CSV (a time column and an acceleration column, or an acceleration column and a
// given dt; through rig/io/csv_table.h) and the PEER NGA .AT2 format (four header lines, the
// fourth holding "NPTS= n, DT= dt SEC" or the older "n dt NPTS, DT", then the values in g, any
// number per line). Errors name the file, line and column.
//
// Command: baseline correction by a zero-phase high-pass (Chebyshev type I, run forward and
// backward over a zero-padded record), double integration (trapezoidal) with drift removal
// (the same high-pass on the velocity and the displacement, then the least-squares line of the
// displacement over the record), a raised-cosine taper so that the table starts and
// ends at rest at home, and scaling so that the command fits the stroke.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "rig/io/csv_table.h"

namespace rig::io {

/// A ground acceleration record, evenly sampled, SI.
struct GroundMotion {
  std::string source;  ///< file it came from
  double dt_s = 0.0;
  std::vector<double> accel_mps2;
  double duration_s() const {
    return accel_mps2.empty() ? 0.0 : dt_s * static_cast<double>(accel_mps2.size() - 1);
  }
  /// Peak ground acceleration |a|max, m/s^2.
  double pga_mps2() const;
};

enum class AccelUnit { kG, kMetresPerSecond2 };

/// "g" or "m/s^2" (also "mps2", "m/s2"); std::nullopt for anything else.
std::optional<AccelUnit> parse_accel_unit(std::string_view text);

inline constexpr double kStandardGravity = 9.80665;  ///< m/s^2 per g

struct GroundMotionCsvOptions {
  /// Acceleration column: a header name or a 1-based index. Empty: the second column if the
  /// table has two or more, else the first.
  std::string accel_column;
  /// Time column (s), used when dt_s is not given. Empty: the first column.
  std::string time_column;
  /// Sample interval; given, no time column is read.
  std::optional<double> dt_s;
  AccelUnit unit = AccelUnit::kG;
  /// Allowed deviation of a time step from the mean step, as a fraction of it.
  double dt_tolerance = 1e-3;
};

CsvResult<GroundMotion> read_ground_motion_csv(const std::filesystem::path& file,
                                               const GroundMotionCsvOptions& options = {});
/// PEER NGA .AT2 from text in memory (source names it in errors) or from a file.
CsvResult<GroundMotion> parse_peer_at2(std::string_view text, std::string source);
CsvResult<GroundMotion> read_peer_at2(const std::filesystem::path& file);
/// By extension: ".at2" (any case) is PEER, anything else CSV.
CsvResult<GroundMotion> read_ground_motion(const std::filesystem::path& file,
                                           const GroundMotionCsvOptions& csv_options = {});

struct TableCommandSettings {
  double highpass_hz = 0.1;          ///< baseline-correction corner
  int highpass_order = 4;            ///< run twice (zero phase): 8th-order magnitude roll-off
  double highpass_ripple_db = 0.05;  ///< Chebyshev type I passband ripple (3 passes: <= 0.3 dB)
  /// The command is scaled so that it stays within +-stroke_m / 2 of home (its peak-to-peak is
  /// then at most stroke_m, exactly stroke_m for a record symmetric about home).
  double stroke_m = 0.02;
  double duration_s = 0.0;  ///< 0: the whole record; else its first duration_s
  double taper_s = 0.5;     ///< raised-cosine taper at each end (start and end at rest)
};

/// A displacement command for the table, evenly sampled, starting and ending at home (0).
struct TableCommand {
  std::string source;
  double dt_s = 0.0;
  std::vector<double> x_m;     ///< position from home
  std::vector<double> v_mps;   ///< its derivative (central differences)
  std::vector<double> a_mps2;  ///< its second derivative
  double scale = 0.0;          ///< table displacement per metre of corrected ground displacement
  double peak_to_peak_m = 0.0;
  double peak_abs_m = 0.0;
  double peak_speed_mps = 0.0;
  double peak_accel_mps2 = 0.0;
  double duration_s() const {
    return x_m.empty() ? 0.0 : dt_s * static_cast<double>(x_m.size() - 1);
  }
};

/// What a table can do along its axis.
struct TableLimits {
  double stroke_m = 0.03;  ///< full travel, centred on home: |x| <= stroke_m / 2
  double max_speed_mps = 0.5;
  double max_accel_mps2 = 20.0;
};

/// Corrected, integrated, tapered and scaled command; an error for a record too short or
/// settings that cannot be met (corner above Nyquist, non-positive stroke).
CsvResult<TableCommand> to_table_command(const GroundMotion& record,
                                         const TableCommandSettings& settings = {});

/// Every limit the command exceeds, one message each; empty when it is within limits.
std::vector<std::string> check_table_limits(const TableCommand& command, const TableLimits& limits);

}  // namespace rig::io
