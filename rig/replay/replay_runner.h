#pragma once
// Replays a recorded log through the estimators: the same estimate time series and run record
// (docs/run-record.md) as `rig run`, with rig.kind "replay" and no truth, so no truth metrics.
// What differs from a run's record is documented in docs/replay.md.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "hikz/pipelines.h"
#include "rig/env/site.h"
#include "rig/io/csv_table.h"
#include "rig/record/run_record.h"
#include "rig/replay/log_format.h"
#include "rig/replay/log_reader.h"

namespace rig::replay {

struct ReplayOptions {
  std::filesystem::path out_dir;        ///< written: record.json, imu.csv, mag.csv, estimates_*.csv
  std::vector<std::string> algorithms;  ///< empty: every pipeline
  bool write_files = true;
};

struct ReplayResult {
  record::RunRecord record;
  std::filesystem::path dir;                ///< empty when nothing was written
  std::string outcome;                      ///< PASS (every estimator ran), ERROR (one failed)
  std::optional<io::CsvError> input_error;  ///< the log could not be read (nothing was written) or
                                            ///< has no rest window (the record says so)
};

/// Reads the log, finds the rest window (format, record, or detected), runs the algorithms and
/// writes their estimates and the record into options.out_dir. A log that cannot be read gives
/// input_error and writes nothing; an out_dir that already holds a record.json is refused
/// (std::runtime_error) so that no earlier result is overwritten.
ReplayResult run_replay(const ReplaySource& source, const ReplayOptions& options);

}  // namespace rig::replay
