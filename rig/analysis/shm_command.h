#pragma once
// `rig analyze shm`: structural-monitoring analysis (thesis 3.4) of a recorded log of time and
// acceleration along the shaking axis. The maths is hikz::analyze_shm; this file owns the checks
// of the time base and the report. The log is read by the one log reader (rig/replay/log_reader.h)
// as its description says: a format file (--format, the same file `rig replay` and `rig calibrate`
// read the log with) or the column options, which build the same description of a one-axis log.
#include <iosfwd>
#include <optional>
#include <string>

namespace CLI {
class App;
}

namespace rig {

/// Exit codes of `rig analyze ...` beyond CLI11's own (usage errors).
inline constexpr int kExitBadInput = 2;  ///< unreadable file, missing column, bad cell, bad time
inline constexpr int kExitAnalysisFailed =
    3;  ///< valid input but no dominant frequency / full cycle

struct ShmCommandOptions {
  std::string input;
  std::string
      format_file;  ///< a format file describing the log (then the column options are not used)
  std::string axis = "x";    ///< the body axis along the shaking direction: x, y or z
  std::string time_column;   ///< NAME, 1-based INDEX, "none", or empty (= column 1 if >= 2 columns)
  std::string accel_column;  ///< NAME, 1-based INDEX, or empty (= first column that is not time)
  std::string unit = "m/s^2";            ///< an acceleration unit of the unit table (m/s^2, g, ...)
  std::optional<double> sample_rate_hz;  ///< required without a time column; checked against one
  std::string delimiter = ",";           ///< one character, or "tab", "space" (runs of blanks)
  enum class Format { kText, kJson } format = Format::kText;
  // Analysis settings exposed on the command line (the rest keep hikz::ShmSettings defaults).
  std::optional<double> highpass_hz, min_hz, max_hz;
  std::optional<int> highpass_order;
  std::optional<std::string> calibration;  ///< "c1,c2,c3,c4" of eq. 3.7
};

/// Runs the command; returns the process exit code. Errors go to err, the report to out.
int run_analyze_shm(const ShmCommandOptions& options, std::ostream& out, std::ostream& err);

/// Adds `analyze` (with its sub-subcommand `shm`) to app.
void add_analyze_commands(CLI::App& app);

}  // namespace rig
