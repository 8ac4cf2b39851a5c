#pragma once
// The campaign manifest (DIR/campaign.json, docs/campaign.md) as a type: the campaign writes it,
// the campaign's resume and merge, the database, the report and `rig campaign` read it, all
// through to_json / read_campaign_manifest, which checks the schema once (file and field named).
// Schema version 1; to_json writes what the campaign wrote before this type existed.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "rig/record/run_record.h"

namespace rig::record {

inline constexpr const char* kCampaignSchema = "hikz-rig/campaign";
inline constexpr int kCampaignSchemaVersion = 1;

struct CampaignScenario {
  std::string name, file;
};

/// One entry of `runs`: in the order they finished; `dir` relative to the campaign folder.
struct CampaignRun {
  std::string run_id;
  std::string scenario;
  int repetition = 0;
  std::uint64_t seed = 0;
  std::string dir;
  std::string outcome;
};

/// One entry of `statistics` (rig/campaign/statistics.h defines each number; null: undefined).
struct StatisticEntry {
  std::string scenario, algorithm, metric, unit;
  std::size_t n = 0;
  std::optional<double> mean, std, median, p05, p25, p75, p95, min, max, ci95_low, ci95_high,
      pass_rate;
};

/// One entry of `paired`: algorithm against baseline on one error metric, over the same runs.
struct PairedEntry {
  std::string scenario, metric, algorithm, baseline;
  std::size_t n = 0;
  std::optional<double> mean_improvement, ci95_low, ci95_high;
  std::size_t wins = 0;
};

struct ShardRecord {
  int index = 0;
  int count = 1;
};

struct CampaignManifest {
  std::string campaign_id;
  std::string state;  ///< running, interrupted, complete
  std::string started_utc;
  std::optional<std::string> finished_utc;  ///< null while running
  std::string rig;
  int repetitions = 1;
  std::optional<ShardRecord> shard;
  std::vector<CampaignScenario> scenarios;
  std::vector<CampaignRun> runs;
  std::vector<StatisticEntry> statistics;
  std::vector<PairedEntry> paired;
};

/// DIR/.campaign-settings.json: what a resumed campaign or a merge must do as the first session
/// did, beyond the manifest's contract. Every member is optional on read (older campaigns wrote
/// fewer): a missing one keeps its default.
struct CampaignSettingsRecord {
  std::vector<std::string> pairs;  ///< "algorithm:baseline"; empty: the default
  bool write_series = true;
  int series_repetitions = -1;
  // the rig's ports, config and faults (its kind is the manifest's `rig`)
  std::string table_port, imu_port, rig_config;
  std::vector<std::string> faults;
  bool clear_alarm = false;
};

nlohmann::json to_json(const CampaignManifest& manifest);
nlohmann::json to_json(const StatisticEntry& entry);
nlohmann::json to_json(const PairedEntry& entry);
/// Checks schema, schema_version and every field; `where` names the source in errors.
CampaignManifest manifest_from_json(const nlohmann::json& j,
                                    const std::string& where = "campaign.json");
/// Reads and checks a campaign.json; RecordError names the file and the field.
CampaignManifest read_campaign_manifest(const std::filesystem::path& campaign_json);
nlohmann::json to_json(const CampaignSettingsRecord& settings);
CampaignSettingsRecord settings_from_json(const nlohmann::json& j, const std::string& where);
CampaignSettingsRecord read_campaign_settings(const std::filesystem::path& settings_json);
void write_campaign_settings(const std::filesystem::path& settings_json,
                             const CampaignSettingsRecord& settings);
/// Writes campaign.json atomically (indented by 1, as campaigns always wrote it).
void write_campaign_manifest(const std::filesystem::path& campaign_json,
                             const CampaignManifest& manifest);

}  // namespace rig::record
