#pragma once
// Runs one repetition of a scenario on a rig: execute the steps, record, run the estimators,
// score them, judge the limits, and write the run's files. The record's schema is documented in
// docs/run-record.md.
#include <filesystem>
#include <string>

#include "rig/record/run_record.h"
#include "rig/run/rig_backend.h"

namespace rig::runner {

using record::kRunRecordSchemaVersion;

struct RunOptions {
  std::filesystem::path results_dir = "results";
  bool write_files = true;   ///< false: compute the record only (campaign statistics, tests)
  bool write_series = true;  ///< raw IMU, magnetometer, truth and estimate CSVs
};

struct RunResult {
  record::RunRecord record;
  std::filesystem::path dir;  ///< empty when nothing was written
  std::string outcome;        ///< PASS, FAIL, ERROR or ABORTED
};

/// Repetition r (0-based) uses seed scenario.seed + r.
RunResult run_scenario(const scenario::Scenario& scenario, RigBackend& rig, int repetition,
                       const RunOptions& options = {});

}  // namespace rig::runner
