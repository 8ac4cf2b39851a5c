#pragma once
// `rig analyze shm`: structural-monitoring analysis (thesis 3.4) of a recorded CSV of time and
// acceleration along the shaking axis. The maths is hikz::analyze_shm; this file owns the file
// reading, unit conversion, checks of the time column and the report.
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
  std::string time_column;   ///< NAME, 1-based INDEX, "none", or empty (= column 1 if >= 2 columns)
  std::string accel_column;  ///< NAME, 1-based INDEX, or empty (= first column that is not time)
  std::string unit = "m/s^2";            ///< "g" or "m/s^2"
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
