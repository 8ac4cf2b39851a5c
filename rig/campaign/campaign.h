#pragma once
// A campaign: every scenario of a set run many times with different seeds, its manifest
// (DIR/campaign.json, rewritten atomically after every run so that an interrupted campaign
// resumes where it stopped) and the statistics over its runs. The manifest's schema is in
// docs/campaign.md; each run folder is what `rig run` writes.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "rig/record/campaign_manifest.h"
#include "rig/record/run_record.h"
#include "rig/rigs/rig_factory.h"

namespace rig::campaign {

using record::kCampaignSchemaVersion;
inline constexpr const char* kManifestName = "campaign.json";

/// A campaign's mistake the user can fix (bad shard, mismatched shards, missing file).
class CampaignError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Slice `index` (0-based) of `count`: `--shard i/N`.
struct Shard {
  int index = 0;
  int count = 1;
};
/// Parses "i/N" with 0 <= i < N; throws CampaignError naming what is wrong.
Shard parse_shard(const std::string& text);

/// One run of the plan: a scenario (by its position in the campaign) and a repetition.
struct PlannedRun {
  std::size_t scenario_index = 0;
  int repetition = 0;
  friend bool operator==(const PlannedRun&, const PlannedRun&) = default;
};

/// Every (scenario, repetition), scenario-major. A shard keeps the k-th item of that list when
/// k mod count == index, so the shards are disjoint, cover the plan, and mix scenarios.
std::vector<PlannedRun> plan_runs(std::size_t scenario_count, int repetitions,
                                  std::optional<Shard> shard);

/// "algorithm:baseline", as given to `--pair`.
struct AlgorithmPair {
  std::string algorithm;
  std::string baseline;
  friend bool operator==(const AlgorithmPair&, const AlgorithmPair&) = default;
};
AlgorithmPair parse_pair(const std::string& text);

/// Metrics where a smaller magnitude is better (errors, RMSEs, drifts): the only ones a paired
/// improvement is computed for.
bool is_error_metric(const std::string& name);

/// The `statistics` and `paired` arrays of a manifest from run records. `records` must be in plan
/// order (scenario order, then repetition), so that the same runs always give the same numbers
/// whichever order they finished in. Without pairs, every algorithm is compared with `ikz` (the
/// thesis's baseline in Table 4.2) where a scenario runs it.
struct CampaignStatistics {
  std::vector<record::StatisticEntry> statistics;
  std::vector<record::PairedEntry> paired;
};
CampaignStatistics compute_statistics(const std::vector<std::string>& scenario_names,
                                      const std::vector<record::RunRecord>& records,
                                      const std::vector<AlgorithmPair>& pairs);

/// What a progress display is told after every finished run.
struct ProgressUpdate {
  std::size_t done = 0;   ///< runs of the plan finished (including those of earlier sessions)
  std::size_t total = 0;  ///< runs in the plan (this shard)
  double eta_s = -1.0;    ///< estimated time to finish; negative when not known yet
  std::string last;       ///< "exp1_x_plus r5 PASS"
  bool stopping = false;  ///< a stop was requested; in-flight runs are finishing
};
using ProgressFn = std::function<void(const ProgressUpdate&)>;

struct CampaignSettings {
  std::filesystem::path dir;  ///< the campaign folder
  std::vector<std::string> scenario_files;
  /// The rig and how to reach it (ports, rig config, faults): one instance for the whole
  /// campaign on a rig that has tables (its ports opened by each run), a pool on `sim`.
  rigs::RigOptions rig;
  int repetitions = 1;
  std::optional<Shard> shard;
  std::vector<AlgorithmPair> pairs;
  int jobs = 1;                 ///< worker threads (the sim rig only; others run one at a time)
  bool write_series = true;     ///< the CSV series of every run, as `rig run` writes them
  int series_repetitions = -1;  ///< >= 0: series only for repetitions below this
  std::optional<std::filesystem::path> db;  ///< the results database, if any
};

struct CampaignResult {
  record::CampaignManifest manifest;
  std::size_t runs_this_session = 0;
  std::size_t error_runs = 0;    ///< runs whose outcome is ERROR (all sessions)
  std::size_t aborted_runs = 0;  ///< runs the operator stopped (not in the manifest's runs)
  bool interrupted = false;
  std::string fatal;  ///< why the campaign stopped by itself (a write failed)
  std::vector<std::string> warnings;
};

/// Starts a new campaign in `settings.dir` (which must not hold a campaign yet). Stops taking new
/// runs once `stop` is true; runs in flight finish and are kept (on a rig with tables the run in
/// flight ends at once with ESTOP: its record says ABORTED, and it is not one of the campaign's
/// runs: --resume runs that repetition again). Throws CampaignError for
/// scenarios that do not load (with every diagnostic) or a folder that already holds a campaign.
CampaignResult run_campaign(const CampaignSettings& settings, const std::atomic<bool>& stop,
                            const ProgressFn& progress = {});

/// Continues the campaign in `dir`: runs what its manifest does not list, adopting whole run
/// folders that finished after the last manifest was written and removing unfinished
/// (`.*.partial`) ones. `jobs` and `db` come from the command line; everything else from the
/// manifest. Pairs: those given, else those the campaign was started with (kept beside the
/// manifest in `.campaign-settings.json`), else the default.
CampaignResult resume_campaign(const std::filesystem::path& dir, int jobs,
                               std::optional<std::filesystem::path> db,
                               std::vector<AlgorithmPair> pairs, const std::atomic<bool>& stop,
                               const ProgressFn& progress = {});

/// Combines complete shards (same scenarios, repetitions and rig; every index of one count)
/// into `output`: the run folders are hard-linked (copied across file systems) and the
/// statistics recomputed from the records, so the result equals one unsharded campaign's.
/// Pairs: those given, else those the shards were started with.
record::CampaignManifest merge_campaigns(const std::vector<std::filesystem::path>& shards,
                                         const std::filesystem::path& output,
                                         std::vector<AlgorithmPair> pairs,
                                         std::optional<std::filesystem::path> db);

/// Reads and checks DIR/campaign.json.
record::CampaignManifest read_manifest(const std::filesystem::path& dir);

/// True for rigs whose runs may execute in parallel (the simulated rig only: a physical or
/// emulated rig has one set of tables).
bool rig_runs_in_parallel(const std::string& rig_kind);

}  // namespace rig::campaign
