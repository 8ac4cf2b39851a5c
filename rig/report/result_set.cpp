#include "rig/report/result_set.h"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

namespace rig::report {

namespace fs = std::filesystem;

namespace {

struct Loader {
  ResultSet set;
  std::set<fs::path> seen_runs, seen_campaigns;

  void add_run(const fs::path& dir, const std::string& campaign_id) {
    const fs::path canonical = fs::weakly_canonical(dir);
    if (!seen_runs.insert(canonical).second) return;
    RunEntry e;
    e.dir = dir;
    e.record = read_run_record(dir / "record.json");
    e.run_id = e.record.run_id;
    if (e.run_id.empty()) e.run_id = dir.filename().string();
    e.campaign_id = campaign_id;
    set.runs.push_back(std::move(e));
  }

  void add_campaign(const fs::path& dir) {
    const fs::path canonical = fs::weakly_canonical(dir);
    if (!seen_campaigns.insert(canonical).second) return;
    Campaign c;
    c.dir = dir;
    c.manifest = read_campaign(dir / "campaign.json");
    c.campaign_id =
        c.manifest.campaign_id.empty() ? dir.filename().string() : c.manifest.campaign_id;
    const auto& runs = c.manifest.runs;
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const auto& r = runs[i];
      const std::string rel = r.dir.empty() ? r.run_id : r.dir;
      if (rel.empty()) {
        set.warnings.push_back((dir / "campaign.json").string() + ": runs[" + std::to_string(i) +
                               "] names no folder");
        continue;
      }
      const fs::path run_dir = fs::path(rel).is_absolute() ? fs::path(rel) : dir / rel;
      if (!fs::exists(run_dir / "record.json")) {
        set.warnings.push_back((dir / "campaign.json").string() + ": runs[" + std::to_string(i) +
                               "] (" + rel + ") has no record.json (outcome " +
                               (r.outcome.empty() ? std::string("?") : r.outcome) + ")");
        continue;
      }
      add_run(run_dir, c.campaign_id);
    }
    set.campaigns.push_back(std::move(c));
  }

  /// Returns how many runs the path contributed.
  std::size_t add_path(const fs::path& p, int depth) {
    const std::size_t before = set.runs.size() + set.campaigns.size();
    if (fs::exists(p / "campaign.json")) {
      add_campaign(p);
    } else if (fs::exists(p / "record.json")) {
      add_run(p, "");
    } else if (depth > 0 && fs::is_directory(p)) {
      std::vector<fs::path> children;
      for (const auto& entry : fs::directory_iterator(p))
        if (entry.is_directory()) children.push_back(entry.path());
      std::sort(children.begin(), children.end());
      // Campaigns first, so that their runs are attributed to them.
      std::stable_partition(children.begin(), children.end(),
                            [](const fs::path& c) { return fs::exists(c / "campaign.json"); });
      for (const auto& c : children) add_path(c, depth - 1);
    }
    return set.runs.size() + set.campaigns.size() - before;
  }
};

}  // namespace

record::RunRecord read_run_record(const fs::path& record_json) {
  try {
    return record::read_run_record(record_json);
  } catch (const record::RecordError& e) {
    throw ResultsError(e.what());
  }
}

record::CampaignManifest read_campaign(const fs::path& campaign_json) {
  try {
    return record::read_campaign_manifest(campaign_json);
  } catch (const record::RecordError& e) {
    throw ResultsError(e.what());
  }
}

ResultSet load_results(const std::vector<fs::path>& paths) {
  Loader loader;
  for (const auto& p : paths) {
    if (!fs::exists(p)) throw ResultsError(p.string() + ": no such file or folder");
    const fs::path dir = fs::is_directory(p) ? p : p.parent_path();  // record.json given
    if (loader.add_path(dir, 3) == 0)
      throw ResultsError(p.string() + ": holds no run (no record.json or campaign.json found)");
  }
  auto& runs = loader.set.runs;
  std::sort(runs.begin(), runs.end(), [](const RunEntry& a, const RunEntry& b) {
    return a.run_id != b.run_id ? a.run_id < b.run_id : a.dir < b.dir;
  });
  return std::move(loader.set);
}

const std::map<std::string, record::AlgorithmRecord>& algorithms_of(
    const record::RunRecord& record) {
  static const std::map<std::string, record::AlgorithmRecord> none;
  return record.algorithms ? *record.algorithms : none;
}

const std::vector<record::ReferenceRecord>& references_of(const record::RunRecord& record) {
  static const std::vector<record::ReferenceRecord> none;
  return record.references ? *record.references : none;
}

const std::vector<StepRecord>& steps_of(const record::RunRecord& record) {
  static const std::vector<StepRecord> none;
  return record.steps ? *record.steps : none;
}

std::string metric_field(const std::string& algorithm, const std::string& metric) {
  return "algorithms." + algorithm + ".metrics." + metric + ".value";
}

}  // namespace rig::report
