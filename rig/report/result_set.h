#pragma once
// The runs a report or a comparison is made of: run folders written by `rig run` (record.json
// per docs/run-record.md beside the CSV series), folders holding many of them, and campaign
// folders (campaign.json and one run folder per run).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "rig/record/campaign_manifest.h"
#include "rig/record/run_record.h"

namespace rig::report {

/// A results path that cannot be read: the message names the file (and, for JSON, the line and
/// column the parser stopped at).
class ResultsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RunEntry {
  std::string run_id;  ///< record.json's run_id (the folder name when the record has none)
  std::filesystem::path dir;
  record::RunRecord record;
  std::string campaign_id;  ///< the campaign that lists this run, empty for loose runs
};

struct Campaign {
  std::string campaign_id;
  std::filesystem::path dir;
  record::CampaignManifest manifest;  ///< campaign.json as read
};

struct ResultSet {
  std::vector<RunEntry> runs;  ///< sorted by run id, each folder once
  std::vector<Campaign> campaigns;
  std::vector<std::string> warnings;  ///< e.g. a campaign run whose folder is missing
};

/// Reads a run record (schema "hikz-rig/run-record", version 1) or throws ResultsError.
record::RunRecord read_run_record(const std::filesystem::path& record_json);
/// Reads campaign.json (schema "hikz-rig/campaign", version 1) or throws ResultsError.
record::CampaignManifest read_campaign(const std::filesystem::path& campaign_json);

/// Loads every run under the given paths. A path is a run folder (has record.json), a campaign
/// folder (has campaign.json: its runs are those it lists) or a folder searched for both, up to
/// three levels down. A path holding no run is an error.
ResultSet load_results(const std::vector<std::filesystem::path>& paths);

/// The record's algorithms (empty when the run produced none).
const std::map<std::string, record::AlgorithmRecord>& algorithms_of(
    const record::RunRecord& record);
/// The record's references and steps (empty when it has none).
const std::vector<record::ReferenceRecord>& references_of(const record::RunRecord& record);
const std::vector<StepRecord>& steps_of(const record::RunRecord& record);

/// "algorithms.<alg>.metrics.<metric>.value": where a metric's value sits in record.json.
std::string metric_field(const std::string& algorithm, const std::string& metric);

}  // namespace rig::report
