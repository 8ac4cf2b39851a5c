#pragma once
// The results database: every run record and metric in SQLite (results/results.sqlite by
// default), so that questions over many runs ("how has hikz's final error on exp1 changed over
// the last 200 runs, or across firmware versions") are one query. The run folders stay the
// source of truth; the database can be rebuilt from them. Schema: docs/campaign.md.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "rig/record/campaign_manifest.h"
#include "rig/record/run_record.h"

struct sqlite3;

namespace rig::results {

inline constexpr int kResultsDbSchemaVersion = 1;

class ResultsDbError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One point of a metric's history.
struct HistoryPoint {
  std::string run_id;
  std::string started_utc;
  std::string scenario;
  std::string software_version;
  std::string firmware_version;  ///< empty when the rig reports none (the sim rig)
  std::string rig;
  std::string campaign_id;  ///< the latest campaign the run belongs to; empty for `rig run`
  std::uint64_t seed = 0;
  std::optional<double> value;  ///< empty when the metric was undefined in that run
  std::string unit;
  std::string verdict;
};

struct HistoryQuery {
  std::string scenario;
  std::string algorithm;
  std::string metric;
  std::size_t last = 200;  ///< the most recent runs; 0: all
  std::string rig;         ///< empty: any
};

class ResultsDb {
 public:
  /// Opens (creating the file, its folder and the tables when missing) the database at `path`.
  /// Waits up to `busy_timeout_ms` for another writer (parallel shards on one machine).
  explicit ResultsDb(const std::filesystem::path& path, int busy_timeout_ms = 30000);
  ~ResultsDb();
  ResultsDb(const ResultsDb&) = delete;
  ResultsDb& operator=(const ResultsDb&) = delete;

  /// Inserts (or replaces, keyed by run id) a run record and all its metrics in one transaction.
  /// `dir` is where the run's folder is. Records without a run id are rejected.
  void insert_run(const record::RunRecord& record, const std::filesystem::path& dir);

  /// Inserts or updates a campaign (from its campaign.json) and links the runs it lists.
  void upsert_campaign(const record::CampaignManifest& manifest, const std::filesystem::path& dir);

  /// The metric over the last `query.last` runs of the scenario, oldest first.
  std::vector<HistoryPoint> history(const HistoryQuery& query) const;

  std::size_t run_count() const;

 private:
  void exec(const char* sql) const;
  sqlite3* db_ = nullptr;
  std::filesystem::path path_;
};

}  // namespace rig::results
