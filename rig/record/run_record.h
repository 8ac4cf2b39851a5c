#pragma once
// The run record (record.json of every run folder, docs/run-record.md) as a type: the runner and
// the replay fill one in and write it with to_json; every reader (campaign, database, report,
// replay of a run folder, the commands) reads it with read_run_record / from_json, which checks
// the schema once and names the file and the field of the first thing wrong. A field read by
// name nowhere else: renaming a member breaks the build instead of reading a default.
//
// Schema version 1. to_json writes exactly what the writers wrote before this type existed:
// the same members, the same JSON types (integers stay integers, a value that is not finite is
// null), members that a run did not reach left out.
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "rig/env/site.h"
#include "rig/run/rig_backend.h"
#include "rig/scoring/scorer.h"

namespace rig::record {

inline constexpr const char* kRunRecordSchema = "hikz-rig/run-record";
inline constexpr int kRunRecordSchemaVersion = 1;

/// A record or manifest that does not read: the message names the file (when there is one) and
/// the field ("steps[2].start_s"), and what was expected there.
class RecordError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// algorithms.<alg>.metrics.<metric>: value null when undefined, limits null when none. A
/// MISSING metric (a limit named a metric the algorithm does not produce) has no limits.
struct MetricRecord {
  std::optional<double> value;
  std::string unit;
  std::optional<double> min, max;
  scoring::Verdict verdict = scoring::Verdict::kNotJudged;
};

/// A replay's fit of the estimate to the log's reference orientation (docs/replay.md).
struct OrientationFit {
  std::array<double, 4> left_wxyz{}, right_wxyz{};
};

struct AlgorithmRecord {
  std::string outcome;  ///< PASS, FAIL; NOT_JUDGED in a replay
  std::map<std::string, MetricRecord> metrics;
  // a replay's only:
  std::optional<std::uint64_t> rejected_imu_samples, rejected_mag_samples;
  std::optional<OrientationFit> orientation_fit;
  /// The metric, or nullptr.
  const MetricRecord* find(const std::string& metric) const;
};

struct SoftwareRecord {
  std::string name, version;
};

struct ScenarioRecord {
  std::string name, file, description;
  int schema_version = 0;
};

struct RigRecord {
  std::string kind;  ///< sim, firmware-sim, serial, replay
  /// Device versions, ports, link statistics ("table.firmware": "table_controller 1.2.0").
  std::optional<std::map<std::string, std::string>> info;
};

/// The site and what the environment models gave there (run::site_record's fields).
struct SiteRecord {
  std::string name;
  double latitude_deg = 0.0, longitude_deg = 0.0, height_m = 0.0, decimal_year = 0.0;
  double gravity_mps2 = 0.0;
  std::string magnetic_model;
  bool magnetic_model_valid = true;
  double declination_deg = 0.0, inclination_deg = 0.0, field_uT = 0.0;
};

struct RecordingRecord {
  std::uint64_t imu_samples = 0, mag_samples = 0;
  double rest_begin_s = 0.0, rest_end_s = 0.0;  ///< rest_window_s: [begin, end]
};

struct ReferenceRecord {
  std::string source, algorithm, metric;
  double value = 0.0;
  std::string unit;
};

/// The files a run wrote (names inside its folder); a member is absent when not written.
struct FilesRecord {
  std::optional<std::string> imu, mag, truth;
  std::map<std::string, std::string> estimates;  ///< algorithm -> CSV; written when not empty
};

struct TimingRecord {
  std::optional<double> execute_s, estimate_and_score_s, total_s;
};

/// A replay's input rows (rig::replay::RowCounts, with their sum `dropped`).
struct RowCountsRecord {
  std::uint64_t read = 0, dropped = 0, dropped_first = 0, dropped_repeated_time = 0,
                dropped_backwards_time = 0, dropped_non_finite = 0, dropped_unchanged = 0,
                dropped_truncated_last = 0;
};

struct ReplayRestWindowRecord {
  std::string source;  ///< record, format, detected, none
  std::optional<double> accel_std_threshold_mps2, gyro_std_threshold_radps;  ///< detected only
  double begin_s = 0.0, end_s = 0.0;
  std::uint64_t imu_samples = 0;
};

/// The record's `replay` object: only in a replay's record.
struct ReplayRecord {
  std::vector<std::string> inputs;
  std::string format_name, format_file;  ///< format: {name, file}
  std::string origin;                    ///< "format" or "rig run record"
  RowCountsRecord imu_rows, mag_rows;    ///< rows: {imu, mag}
  ReplayRestWindowRecord rest_window;
  /// reference: {orientation_samples, orientation_rows_missing} when the format has one
  std::optional<std::pair<std::uint64_t, std::uint64_t>> reference;
};

struct RunRecord {
  // schema and schema_version are written by to_json and checked by from_json
  std::string run_id;
  std::string outcome;  ///< PASS, FAIL, ERROR, ABORTED
  std::string reason;
  std::string started_utc, finished_utc;
  SoftwareRecord software;
  ScenarioRecord scenario;
  int repetition = 0;
  std::uint64_t seed = 0;
  RigRecord rig;
  std::optional<ReplayRecord> replay;
  std::optional<SiteRecord> site;
  std::optional<std::vector<StepRecord>> steps;
  std::optional<RecordingRecord> recording;
  std::optional<std::map<std::string, AlgorithmRecord>> algorithms;
  std::optional<std::vector<ReferenceRecord>> references;
  std::optional<FilesRecord> files;
  std::optional<std::string> calibration;
  std::optional<TimingRecord> timing;
  std::optional<RunProgress> progress;

  /// algorithms.<alg>.metrics.<metric>, or nullptr.
  const MetricRecord* metric(const std::string& algorithm, const std::string& name) const;
  /// The metric's value when the run produced a finite one.
  std::optional<double> metric_value(const std::string& algorithm, const std::string& name) const;
};

/// "PASS", "FAIL", "NOT_JUDGED", "MISSING" and back; from_string: nullopt for anything else.
std::optional<scoring::Verdict> verdict_from_string(const std::string& text);

/// A metric's record: a value that is not finite is stored as undefined (null).
MetricRecord metric_record(double value, std::string unit, std::optional<double> min,
                           std::optional<double> max, scoring::Verdict verdict);

/// The record's `site`: the site and what the environment models gave there (gravity, the field,
/// and which magnetic model), for every writer of a record.
SiteRecord site_record(const env::Environment& environment);

nlohmann::json to_json(const RunRecord& record);
/// The record as written to record.json (and printed by `--json`): to_json, indented by 2.
std::string to_text(const RunRecord& record);
/// Checks schema, schema_version and every field's type; `where` names the source in errors.
RunRecord from_json(const nlohmann::json& j, const std::string& where = "record");
/// Reads and checks a record.json; RecordError names the file (and the parser's line and column).
RunRecord read_run_record(const std::filesystem::path& record_json);
/// Writes record.json atomically (to_text).
void write_run_record(const std::filesystem::path& record_json, const RunRecord& record);

}  // namespace rig::record
