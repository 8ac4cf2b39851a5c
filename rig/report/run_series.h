#pragma once
// The time series of one run folder (truth.csv, imu.csv, estimates_<alg>.csv), read by header
// name as docs/run-record.md lists them.
#include <map>
#include <string>
#include <vector>

#include "rig/report/result_set.h"

namespace rig::report {

/// One CSV file: its name in the run folder and every column by header name.
struct SeriesFile {
  std::string file;
  std::map<std::string, std::vector<double>> columns;
  const std::vector<double>& column(const std::string& name) const;  ///< throws ResultsError
  bool has(const std::string& name) const { return columns.count(name) != 0; }
};

struct RunSeries {
  SeriesFile truth;
  SeriesFile imu;
  std::map<std::string, SeriesFile> estimates;  ///< by algorithm, as record.json's files lists
};

/// Reads the run's CSV files named in record.json's `files` (a replay's record names no truth:
/// its truth is left empty). A missing or malformed file throws
/// ResultsError naming file, line and column. Only algorithms in `algorithms` are read (all
/// when empty).
RunSeries load_run_series(const RunEntry& run, const std::vector<std::string>& algorithms = {});

/// y sampled at the times t_query by linear interpolation over (t, y) (t increasing); values
/// outside the range hold the end values.
std::vector<double> interpolate(const std::vector<double>& t, const std::vector<double>& y,
                                const std::vector<double>& t_query);

}  // namespace rig::report
