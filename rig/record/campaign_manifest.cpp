#include "rig/record/campaign_manifest.h"

#include "rig/io/files.h"
#include "rig/record/json_fields.h"

namespace rig::record {

using detail::Field;
using detail::number_or_null;
using nlohmann::json;

json to_json(const StatisticEntry& e) {
  return {{"scenario", e.scenario},
          {"algorithm", e.algorithm},
          {"metric", e.metric},
          {"unit", e.unit},
          {"n", e.n},
          {"mean", number_or_null(e.mean)},
          {"std", number_or_null(e.std)},
          {"median", number_or_null(e.median)},
          {"p05", number_or_null(e.p05)},
          {"p25", number_or_null(e.p25)},
          {"p75", number_or_null(e.p75)},
          {"p95", number_or_null(e.p95)},
          {"min", number_or_null(e.min)},
          {"max", number_or_null(e.max)},
          {"ci95_low", number_or_null(e.ci95_low)},
          {"ci95_high", number_or_null(e.ci95_high)},
          {"pass_rate", number_or_null(e.pass_rate)}};
}

json to_json(const PairedEntry& e) {
  return {{"scenario", e.scenario},
          {"metric", e.metric},
          {"algorithm", e.algorithm},
          {"baseline", e.baseline},
          {"n", e.n},
          {"mean_improvement", number_or_null(e.mean_improvement)},
          {"ci95_low", number_or_null(e.ci95_low)},
          {"ci95_high", number_or_null(e.ci95_high)},
          {"wins", e.wins}};
}

json to_json(const CampaignManifest& m) {
  json scenarios = json::array();
  for (const auto& s : m.scenarios) scenarios.push_back({{"name", s.name}, {"file", s.file}});
  json runs = json::array();
  for (const auto& r : m.runs)
    runs.push_back({{"run_id", r.run_id},
                    {"scenario", r.scenario},
                    {"repetition", r.repetition},
                    {"seed", r.seed},
                    {"dir", r.dir},
                    {"outcome", r.outcome}});
  json statistics = json::array();
  for (const auto& e : m.statistics) statistics.push_back(to_json(e));
  json paired = json::array();
  for (const auto& e : m.paired) paired.push_back(to_json(e));
  return {{"schema", kCampaignSchema},
          {"schema_version", kCampaignSchemaVersion},
          {"campaign_id", m.campaign_id},
          {"state", m.state},
          {"started_utc", m.started_utc},
          {"finished_utc", m.finished_utc ? json(*m.finished_utc) : json(nullptr)},
          {"rig", m.rig},
          {"repetitions", m.repetitions},
          {"shard",
           m.shard ? json{{"index", m.shard->index}, {"count", m.shard->count}} : json(nullptr)},
          {"scenarios", scenarios},
          {"runs", runs},
          {"statistics", statistics},
          {"paired", paired}};
}

namespace {
std::optional<std::string> string_or_null(const Field& f) {
  if (f.j.is_null()) return std::nullopt;
  return f.string();
}
}  // namespace

CampaignManifest manifest_from_json(const json& j, const std::string& where) {
  const Field top{j, where, ""};
  detail::check_schema(top, kCampaignSchema, kCampaignSchemaVersion);
  CampaignManifest m;
  m.campaign_id = top.at("campaign_id").string();
  m.state = top.at("state").string();
  m.started_utc = top.at("started_utc").string();
  m.finished_utc = string_or_null(top.at("finished_utc"));
  m.rig = top.at("rig").string();
  m.repetitions = top.at("repetitions").int32();
  if (const Field shard = top.at("shard"); !shard.j.is_null())
    m.shard = ShardRecord{shard.at("index").int32(), shard.at("count").int32()};
  const Field scenarios = top.at("scenarios");
  for (std::size_t i = 0; i < scenarios.array().size(); ++i) {
    const Field s = scenarios.index(i);
    m.scenarios.push_back({s.at("name").string(), s.at("file").string()});
  }
  const Field runs = top.at("runs");
  for (std::size_t i = 0; i < runs.array().size(); ++i) {
    const Field r = runs.index(i);
    m.runs.push_back({r.at("run_id").string(), r.at("scenario").string(),
                      r.at("repetition").int32(), r.at("seed").unsigned_integer(),
                      r.at("dir").string(), r.at("outcome").string()});
  }
  const Field statistics = top.at("statistics");
  for (std::size_t i = 0; i < statistics.array().size(); ++i) {
    const Field e = statistics.index(i);
    StatisticEntry s;
    s.scenario = e.at("scenario").string();
    s.algorithm = e.at("algorithm").string();
    s.metric = e.at("metric").string();
    s.unit = e.at("unit").string();
    s.n = e.at("n").unsigned_integer();
    s.mean = e.at("mean").number_or_null();
    s.std = e.at("std").number_or_null();
    s.median = e.at("median").number_or_null();
    s.p05 = e.at("p05").number_or_null();
    s.p25 = e.at("p25").number_or_null();
    s.p75 = e.at("p75").number_or_null();
    s.p95 = e.at("p95").number_or_null();
    s.min = e.at("min").number_or_null();
    s.max = e.at("max").number_or_null();
    s.ci95_low = e.at("ci95_low").number_or_null();
    s.ci95_high = e.at("ci95_high").number_or_null();
    s.pass_rate = e.at("pass_rate").number_or_null();
    m.statistics.push_back(std::move(s));
  }
  const Field paired = top.at("paired");
  for (std::size_t i = 0; i < paired.array().size(); ++i) {
    const Field e = paired.index(i);
    PairedEntry p;
    p.scenario = e.at("scenario").string();
    p.metric = e.at("metric").string();
    p.algorithm = e.at("algorithm").string();
    p.baseline = e.at("baseline").string();
    p.n = e.at("n").unsigned_integer();
    p.mean_improvement = e.at("mean_improvement").number_or_null();
    p.ci95_low = e.at("ci95_low").number_or_null();
    p.ci95_high = e.at("ci95_high").number_or_null();
    p.wins = e.at("wins").unsigned_integer();
    m.paired.push_back(std::move(p));
  }
  return m;
}

CampaignManifest read_campaign_manifest(const std::filesystem::path& campaign_json) {
  return manifest_from_json(detail::read_json_file(campaign_json), campaign_json.string());
}

void write_campaign_manifest(const std::filesystem::path& campaign_json,
                             const CampaignManifest& manifest) {
  io::write_file_atomically(campaign_json, to_json(manifest).dump(1) + "\n");
}

json to_json(const CampaignSettingsRecord& st) {
  const json rig = {{"table_port", st.table_port},
                    {"imu_port", st.imu_port},
                    {"rig_config", st.rig_config},
                    {"faults", st.faults},
                    {"clear_alarm", st.clear_alarm}};
  return json{{"pairs", st.pairs},
              {"write_series", st.write_series},
              {"series_repetitions", st.series_repetitions},
              {"rig", rig}};
}

CampaignSettingsRecord settings_from_json(const json& j, const std::string& where) {
  const Field top{j, where, ""};
  CampaignSettingsRecord st;
  if (const auto pairs = top.find("pairs"))
    for (std::size_t i = 0; i < pairs->array().size(); ++i)
      st.pairs.push_back(pairs->index(i).string());
  if (const auto x = top.find("write_series")) st.write_series = x->boolean();
  if (const auto x = top.find("series_repetitions")) st.series_repetitions = x->int32();
  if (const auto rig = top.find("rig")) {
    if (const auto x = rig->find("table_port")) st.table_port = x->string();
    if (const auto x = rig->find("imu_port")) st.imu_port = x->string();
    if (const auto x = rig->find("rig_config")) st.rig_config = x->string();
    if (const auto faults = rig->find("faults"))
      for (std::size_t i = 0; i < faults->array().size(); ++i)
        st.faults.push_back(faults->index(i).string());
    if (const auto x = rig->find("clear_alarm")) st.clear_alarm = x->boolean();
  }
  return st;
}

CampaignSettingsRecord read_campaign_settings(const std::filesystem::path& settings_json) {
  return settings_from_json(detail::read_json_file(settings_json), settings_json.string());
}

void write_campaign_settings(const std::filesystem::path& settings_json,
                             const CampaignSettingsRecord& settings) {
  io::write_file_atomically(settings_json, to_json(settings).dump(1) + "\n");
}

}  // namespace rig::record
