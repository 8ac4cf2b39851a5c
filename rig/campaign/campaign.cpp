#include "rig/campaign/campaign.h"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <ctime>
#include <deque>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <thread>

#include "rig/campaign/statistics.h"
#include "rig/record/campaign_manifest.h"
#include "rig/record/run_record.h"
#include "rig/results/results_db.h"
#include "rig/rigs/rig_factory.h"
#include "rig/run/run_writer.h"
#include "rig/runner/scenario_runner.h"
#include "rig/scenario/scenario_loader.h"

namespace rig::campaign {

namespace fs = std::filesystem;

// ------------------------------------------------------------------------------------------------
// Plan, shards, pairs

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  auto bad = [&](const std::string& why) {
    return CampaignError("--shard '" + text + "': " + why +
                         " (expected i/N with 0 <= i < N, e.g. 0/4)");
  };
  if (slash == std::string::npos) throw bad("no '/'");
  Shard s;
  try {
    std::size_t used_i = 0, used_n = 0;
    const std::string i = text.substr(0, slash), n = text.substr(slash + 1);
    s.index = std::stoi(i, &used_i);
    s.count = std::stoi(n, &used_n);
    if (used_i != i.size() || used_n != n.size()) throw bad("not whole numbers");
  } catch (const std::logic_error&) {
    throw bad("not whole numbers");
  }
  if (s.count < 1) throw bad("N must be at least 1");
  if (s.index < 0 || s.index >= s.count) throw bad("i must be in [0, N)");
  return s;
}

std::vector<PlannedRun> plan_runs(std::size_t scenario_count, int repetitions,
                                  std::optional<Shard> shard) {
  std::vector<PlannedRun> plan;
  std::size_t k = 0;
  for (std::size_t s = 0; s < scenario_count; ++s) {
    for (int r = 0; r < repetitions; ++r, ++k) {
      if (!shard || static_cast<int>(k % static_cast<std::size_t>(shard->count)) == shard->index)
        plan.push_back({s, r});
    }
  }
  return plan;
}

AlgorithmPair parse_pair(const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    throw CampaignError("--pair '" + text + "': expected ALGORITHM:BASELINE, e.g. hikz:ikz");
  return {text.substr(0, colon), text.substr(colon + 1)};
}

bool is_error_metric(const std::string& name) {
  return name.find("error") != std::string::npos || name.find("rmse") != std::string::npos ||
         name.find("drift") != std::string::npos;
}

bool rig_runs_in_parallel(const std::string& rig_kind) { return rig_kind == "sim"; }

// ------------------------------------------------------------------------------------------------
// Statistics

namespace {

/// The metric's verdict in a record, "" when the run did not produce the metric.
std::string verdict_of(const record::RunRecord& rec, const std::string& alg,
                       const std::string& metric) {
  const record::MetricRecord* m = rec.metric(alg, metric);
  return m ? scoring::to_string(m->verdict) : std::string();
}

/// Algorithm -> its metric names, over every record of one scenario (sorted: deterministic).
std::map<std::string, std::set<std::string>> algorithms_and_metrics(
    const std::vector<const record::RunRecord*>& recs) {
  std::map<std::string, std::set<std::string>> out;
  for (const record::RunRecord* r : recs) {
    if (!r->algorithms) continue;
    for (const auto& [alg, a] : *r->algorithms) {
      auto& names = out[alg];
      for (const auto& [name, m] : a.metrics) names.insert(name);
    }
  }
  return out;
}
}  // namespace

CampaignStatistics compute_statistics(const std::vector<std::string>& scenario_names,
                                      const std::vector<record::RunRecord>& records,
                                      const std::vector<AlgorithmPair>& pairs) {
  CampaignStatistics out;
  for (const auto& sc : scenario_names) {
    std::vector<const record::RunRecord*> recs;
    for (const auto& r : records)
      if (r.scenario.name == sc) recs.push_back(&r);
    if (recs.empty()) continue;
    const auto algs = algorithms_and_metrics(recs);
    for (const auto& [alg, metrics] : algs) {
      for (const auto& metric : metrics) {
        std::vector<double> values;
        std::string unit;
        VerdictCount verdicts;
        for (const record::RunRecord* r : recs) {
          if (const auto v = r->metric_value(alg, metric)) values.push_back(*v);
          if (const record::MetricRecord* m = r->metric(alg, metric); unit.empty() && m)
            unit = m->unit;
          verdicts.add(verdict_of(*r, alg, metric));
        }
        const SampleSummary s = summarize(values);
        out.statistics.push_back({sc, alg, metric, unit, s.n, s.mean, s.std, s.median, s.p05, s.p25,
                                  s.p75, s.p95, s.min, s.max, s.ci95_low, s.ci95_high,
                                  campaign::pass_rate(verdicts)});
      }
    }
    std::vector<AlgorithmPair> used = pairs;
    if (used.empty() && algs.count("ikz")) {
      for (const auto& [alg, m] : algs)
        if (alg != "ikz") used.push_back({alg, "ikz"});
    }
    for (const auto& pair : used) {
      if (!algs.count(pair.algorithm) || !algs.count(pair.baseline)) continue;
      const auto& ma = algs.at(pair.algorithm);
      const auto& mb = algs.at(pair.baseline);
      for (const auto& metric : ma) {
        if (!mb.count(metric) || !is_error_metric(metric)) continue;
        std::vector<double> a, b;
        for (const record::RunRecord* r : recs) {
          const auto va = r->metric_value(pair.algorithm, metric);
          const auto vb = r->metric_value(pair.baseline, metric);
          if (va && vb) {
            a.push_back(*va);
            b.push_back(*vb);
          }
        }
        const PairedSummary p = paired_improvement(a, b);
        out.paired.push_back({sc, metric, pair.algorithm, pair.baseline, p.n, p.mean_improvement,
                              p.ci95_low, p.ci95_high, p.wins});
      }
    }
  }
  return out;
}

// ------------------------------------------------------------------------------------------------
// Manifest

namespace {

std::tm utc_tm() {
  const auto now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  return tm;
}

std::string utc_now() {
  const std::tm tm = utc_tm();
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

/// The start time and 24 random bits: unique across the shards of a cluster job.
std::string new_campaign_id() {
  const std::tm tm = utc_tm();
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%SZ", &tm);
  std::random_device rd;
  return fmt::format("{}-{:06x}", buf, rd() & 0xFFFFFFu);
}

/// A run folder's record; a record that does not read is the campaign's error (file and field).
record::RunRecord read_record(const fs::path& run_dir) {
  try {
    return record::read_run_record(run_dir / "record.json");
  } catch (const record::RecordError& e) {
    throw CampaignError(e.what());
  }
}

void write_manifest(const fs::path& dir, const record::CampaignManifest& m) {
  record::write_campaign_manifest(dir / kManifestName, m);
}

/// Only what the statistics need from a record (keeps a 450-run campaign small in memory).
record::RunRecord statistics_slice(const record::RunRecord& rec) {
  record::RunRecord slice;
  slice.scenario.name = rec.scenario.name;
  slice.repetition = rec.repetition;
  slice.outcome = rec.outcome;
  slice.algorithms = rec.algorithms;
  return slice;
}

/// What a resumed campaign or a merge must do as the first session did, beyond the manifest's
/// contract: the --pair list (empty: the default) and whether series are written.
constexpr const char* kSettingsName = ".campaign-settings.json";

struct StoredSettings {
  std::vector<AlgorithmPair> pairs;
  bool write_series = true;
  int series_repetitions = -1;
  rigs::RigOptions rig;  ///< ports, rig config and faults; the kind is the manifest's `rig`
};

void write_settings(const fs::path& dir, const StoredSettings& st) {
  record::CampaignSettingsRecord r;
  for (const auto& p : st.pairs) r.pairs.push_back(p.algorithm + ":" + p.baseline);
  r.write_series = st.write_series;
  r.series_repetitions = st.series_repetitions;
  r.table_port = st.rig.table_port;
  r.imu_port = st.rig.imu_port;
  r.rig_config = st.rig.rig_config;
  r.faults = st.rig.faults;
  r.clear_alarm = st.rig.clear_alarm;
  record::write_campaign_settings(dir / kSettingsName, r);
}

StoredSettings read_settings(const fs::path& dir) {
  StoredSettings st;
  if (!fs::exists(dir / kSettingsName)) return st;
  record::CampaignSettingsRecord r;
  try {
    r = record::read_campaign_settings(dir / kSettingsName);
  } catch (const record::RecordError& e) {
    throw CampaignError(e.what());
  }
  for (const auto& p : r.pairs) st.pairs.push_back(parse_pair(p));
  st.write_series = r.write_series;
  st.series_repetitions = r.series_repetitions;
  st.rig.table_port = r.table_port;
  st.rig.imu_port = r.imu_port;
  st.rig.rig_config = r.rig_config;
  st.rig.faults = r.faults;
  st.rig.clear_alarm = r.clear_alarm;
  return st;
}
}  // namespace

record::CampaignManifest read_manifest(const fs::path& dir) {
  const fs::path path = dir / kManifestName;
  if (!fs::exists(path))
    throw CampaignError(dir.string() + ": no " + kManifestName + " (not a campaign folder)");
  try {
    return record::read_campaign_manifest(path);
  } catch (const record::RecordError& e) {
    throw CampaignError(e.what());
  }
}

// ------------------------------------------------------------------------------------------------
// Running

namespace {

using Clock = std::chrono::steady_clock;

struct Finished {
  std::size_t plan_index = 0;
  runner::RunResult result;
  std::string error;  ///< the runner threw (a file could not be written)
};

struct Session {
  fs::path dir;
  record::CampaignManifest manifest;  ///< the manifest being kept up to date
  std::vector<scenario::Scenario> scenarios;
  std::vector<PlannedRun> plan;
  std::map<std::pair<std::size_t, int>, record::RunRecord>
      records;  ///< (scenario, repetition) -> statistics slice
  std::vector<AlgorithmPair> pairs;
  rigs::RigOptions rig;
  int jobs = 1;
  bool write_series = true;
  int series_repetitions = -1;
  std::unique_ptr<results::ResultsDb> db;
  CampaignResult result;
};

std::vector<scenario::Scenario> load_scenarios(const std::vector<std::string>& files) {
  std::vector<scenario::Scenario> out;
  std::string errors;
  for (const auto& f : files) {
    const auto loaded = scenario::load_scenario_file(f);
    if (!loaded) {
      for (const auto& d : loaded.errors()) errors += d.to_string() + "\n";
      continue;
    }
    out.push_back(loaded.value());
  }
  if (!errors.empty()) throw CampaignError(errors.substr(0, errors.size() - 1));
  std::set<std::string> names;
  for (const auto& s : out)
    if (!names.insert(s.name).second)
      throw CampaignError("two scenarios are named '" + s.name + "' (" + s.file +
                          "): a campaign keys its statistics by scenario name");
  return out;
}

std::optional<std::size_t> scenario_index(const Session& s, const std::string& name) {
  for (std::size_t i = 0; i < s.scenarios.size(); ++i)
    if (s.scenarios[i].name == name) return i;
  return std::nullopt;
}

void store_in_db(Session& s, const record::RunRecord& rec, const fs::path& dir) {
  if (!s.db) return;
  try {
    s.db->insert_run(rec, dir);
  } catch (const std::exception& e) {
    s.result.warnings.push_back(std::string("results database: ") + e.what() + " (run " +
                                rec.run_id + " is in its folder)");
    s.db.reset();  // one warning, then the campaign goes on without the database
  }
}

void add_run(Session& s, const PlannedRun& p, const record::RunRecord& rec,
             const std::string& dir_name) {
  s.manifest.runs.push_back({rec.run_id, s.scenarios[p.scenario_index].name, p.repetition, rec.seed,
                             dir_name, rec.outcome});
  s.records[{p.scenario_index, p.repetition}] = statistics_slice(rec);
}

/// Final statistics and state, written to the manifest and the database.
void finish(Session& s) {
  std::vector<record::RunRecord> ordered;
  std::vector<std::string> names;
  for (const auto& sc : s.scenarios) names.push_back(sc.name);
  for (const auto& [key, rec] : s.records) ordered.push_back(rec);  // map order = plan order
  CampaignStatistics st = compute_statistics(names, ordered, s.pairs);
  s.manifest.statistics = std::move(st.statistics);
  s.manifest.paired = std::move(st.paired);
  // Complete when every planned run is there, even if a stop came after the last one.
  const bool complete = s.records.size() == s.plan.size();
  s.manifest.state = complete ? "complete" : "interrupted";
  s.manifest.finished_utc = utc_now();
  write_manifest(s.dir, s.manifest);
  if (s.db) {
    try {
      s.db->upsert_campaign(s.manifest, fs::absolute(s.dir));
    } catch (const std::exception& e) {
      s.result.warnings.push_back(std::string("results database: ") + e.what());
    }
  }
  s.result.interrupted = s.manifest.state != "complete";
  s.result.error_runs = 0;
  for (const auto& r : s.manifest.runs) s.result.error_runs += r.outcome == "ERROR";
  s.result.manifest = s.manifest;
}

std::string describe(const scenario::Scenario& sc, int repetition, const std::string& outcome) {
  return fmt::format("{} r{} {}", sc.name, repetition, outcome);
}

/// Runs what is left of the plan on `jobs` workers; the calling thread keeps the manifest.
void execute(Session& s, const std::atomic<bool>& stop, const ProgressFn& progress) {
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < s.plan.size(); ++i)
    if (!s.records.count({s.plan[i].scenario_index, s.plan[i].repetition})) todo.push_back(i);
  const std::size_t total = s.plan.size();
  const int jobs = std::max(
      1, rig_runs_in_parallel(s.rig.kind)
             ? std::min<int>(s.jobs, static_cast<int>(std::max<std::size_t>(todo.size(), 1)))
             : 1);

  std::mutex mu;
  std::condition_variable cv;
  std::deque<Finished> finished;
  std::atomic<std::size_t> next{0};
  std::atomic<bool> abort_workers{false};  // a write failed: take no new runs
  int running_workers = jobs;

  auto worker = [&] {
    std::unique_ptr<RigBackend> rig;
    for (;;) {
      if (stop.load() || abort_workers.load()) break;
      const std::size_t k = next.fetch_add(1);
      if (k >= todo.size()) break;
      Finished f;
      f.plan_index = todo[k];
      const PlannedRun& p = s.plan[f.plan_index];
      try {
        if (!rig) rig = rigs::make_rig(s.rig);
        runner::RunOptions opt;
        opt.results_dir = s.dir;
        opt.write_series =
            s.write_series && (s.series_repetitions < 0 || p.repetition < s.series_repetitions);
        f.result = runner::run_scenario(s.scenarios[p.scenario_index], *rig, p.repetition, opt);
      } catch (const std::exception& e) {
        f.error = e.what();
        abort_workers = true;
      }
      std::lock_guard lock(mu);
      finished.push_back(std::move(f));
      cv.notify_one();
    }
    std::lock_guard lock(mu);
    --running_workers;
    cv.notify_one();
  };

  std::vector<std::thread> pool;
  const auto t0 = Clock::now();
  for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
  std::size_t done_now = 0;
  bool told_stopping = false;
  for (;;) {
    std::unique_lock lock(mu);
    cv.wait_for(lock, std::chrono::milliseconds(200),
                [&] { return !finished.empty() || running_workers == 0; });
    std::deque<Finished> batch;
    batch.swap(finished);
    const bool all_done = running_workers == 0 && batch.empty();
    lock.unlock();
    for (auto& f : batch) {
      const PlannedRun& p = s.plan[f.plan_index];
      if (!f.error.empty()) {
        if (s.result.fatal.empty())
          s.result.fatal =
              fmt::format("{} r{}: {}", s.scenarios[p.scenario_index].name, p.repetition, f.error);
        continue;
      }
      if (f.result.outcome == "ABORTED") {
        // Stopped by the operator mid-run: its folder stays (what it did, how far it got), but
        // it is not one of the campaign's runs; --resume runs the repetition again.
        ++s.result.aborted_runs;
        if (progress) {
          ProgressUpdate u;
          u.done = s.records.size();
          u.total = total;
          u.stopping = true;
          u.last = describe(s.scenarios[p.scenario_index], p.repetition,
                            "ABORTED (stopped by the operator)");
          progress(u);
        }
        continue;
      }
      add_run(s, p, f.result.record, f.result.dir.filename().string());
      write_manifest(s.dir, s.manifest);
      store_in_db(s, f.result.record, fs::absolute(f.result.dir));
      ++done_now;
      ++s.result.runs_this_session;
      if (progress) {
        ProgressUpdate u;
        u.done = s.records.size();
        u.total = total;
        const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
        u.eta_s = elapsed / static_cast<double>(done_now) * static_cast<double>(total - u.done);
        u.last = describe(s.scenarios[p.scenario_index], p.repetition, f.result.outcome);
        u.stopping = stop.load();
        progress(u);
      }
    }
    if (stop.load() && !told_stopping && progress) {
      told_stopping = true;
      ProgressUpdate u;
      u.done = s.records.size();
      u.total = total;
      u.stopping = true;
      u.last = "stopping: finishing the runs in flight";
      progress(u);
    }
    if (all_done) break;
  }
  for (auto& t : pool) t.join();
}

record::CampaignManifest new_manifest(const std::string& id, const CampaignSettings& c,
                                      const std::vector<scenario::Scenario>& scs) {
  record::CampaignManifest m;
  m.campaign_id = id;
  m.state = "running";
  m.started_utc = utc_now();
  m.rig = c.rig.kind;
  m.repetitions = c.repetitions;
  if (c.shard) m.shard = record::ShardRecord{c.shard->index, c.shard->count};
  for (std::size_t i = 0; i < scs.size(); ++i)
    m.scenarios.push_back({scs[i].name, c.scenario_files[i]});
  return m;
}

void open_db(Session& s, const std::optional<fs::path>& db) {
  if (db) s.db = std::make_unique<results::ResultsDb>(*db);
}
}  // namespace

CampaignResult run_campaign(const CampaignSettings& c, const std::atomic<bool>& stop,
                            const ProgressFn& progress) {
  if (c.repetitions < 1) throw CampaignError("--repetitions must be at least 1");
  if (fs::exists(c.dir / kManifestName))
    throw CampaignError(c.dir.string() +
                        " already holds a campaign: continue it with `rig campaign --resume " +
                        c.dir.string() + "` or choose another --output");
  Session s;
  s.scenarios = load_scenarios(c.scenario_files);
  s.dir = c.dir;
  s.rig = c.rig;
  s.jobs = c.jobs;
  s.write_series = c.write_series;
  s.series_repetitions = c.series_repetitions;
  s.pairs = c.pairs;
  rigs::make_rig(c.rig);  // an unknown rig or a bad fault is an error before anything is written
  s.plan = plan_runs(s.scenarios.size(), c.repetitions, c.shard);
  open_db(s, c.db);
  fs::create_directories(c.dir);
  s.manifest = new_manifest(new_campaign_id(), c, s.scenarios);
  write_settings(s.dir, {c.pairs, c.write_series, c.series_repetitions, c.rig});
  write_manifest(s.dir, s.manifest);
  execute(s, stop, progress);
  finish(s);
  return s.result;
}

CampaignResult resume_campaign(const fs::path& dir, int jobs, std::optional<fs::path> db,
                               std::vector<AlgorithmPair> pairs, const std::atomic<bool>& stop,
                               const ProgressFn& progress) {
  Session s;
  s.dir = dir;
  s.manifest = read_manifest(dir);
  std::vector<std::string> files;
  for (const auto& sc : s.manifest.scenarios) files.push_back(sc.file);
  s.scenarios = load_scenarios(files);
  for (std::size_t i = 0; i < s.scenarios.size(); ++i) {
    const std::string expected = s.manifest.scenarios[i].name;
    if (s.scenarios[i].name != expected)
      throw CampaignError(files[i] + " now names scenario '" + s.scenarios[i].name +
                          "', the campaign ran '" + expected + "'");
  }
  s.rig = read_settings(dir).rig;
  s.rig.kind = s.manifest.rig;
  s.jobs = jobs;
  const StoredSettings stored = read_settings(dir);
  s.pairs = pairs.empty() ? stored.pairs : pairs;
  s.write_series = stored.write_series;
  s.series_repetitions = stored.series_repetitions;
  std::optional<Shard> shard;
  if (s.manifest.shard) shard = Shard{s.manifest.shard->index, s.manifest.shard->count};
  s.plan = plan_runs(s.scenarios.size(), s.manifest.repetitions, shard);
  open_db(s, db);

  // Runs the manifest lists.
  const std::vector<record::CampaignRun> listed = std::move(s.manifest.runs);
  s.manifest.runs.clear();
  std::set<std::string> known_dirs;
  for (const auto& r : listed) {
    const auto idx = scenario_index(s, r.scenario);
    const fs::path rd = dir / r.dir;
    if (!idx || !fs::exists(rd / "record.json")) {
      s.result.warnings.push_back("manifest lists run '" + r.run_id +
                                  "' but its folder is missing: it runs again");
      continue;
    }
    const record::RunRecord rec = read_record(rd);
    if (s.records.count({*idx, r.repetition})) continue;
    add_run(s, PlannedRun{*idx, r.repetition}, rec, r.dir);
    known_dirs.insert(r.dir);
  }
  // Whole run folders the manifest did not list yet (finished as the last session was killed),
  // and unfinished ones.
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory()) entries.push_back(e.path());
  std::sort(entries.begin(), entries.end());
  for (const auto& e : entries) {
    const std::string name = e.filename().string();
    if (run::is_staging_dir_name(name)) {
      fs::remove_all(e);
      continue;
    }
    if (known_dirs.count(name) || !fs::exists(e / "record.json")) continue;
    const record::RunRecord rec = read_record(e);
    if (rec.outcome == "ABORTED") continue;  // stopped by the operator: runs again
    const auto idx = scenario_index(s, rec.scenario.name);
    const PlannedRun p{idx.value_or(0), rec.repetition};
    const bool planned = idx && std::find(s.plan.begin(), s.plan.end(), p) != s.plan.end();
    if (!planned || s.records.count({p.scenario_index, p.repetition})) continue;
    add_run(s, p, rec, name);
    if (s.db) store_in_db(s, rec, fs::absolute(e));
  }
  s.manifest.state = "running";
  s.manifest.finished_utc.reset();
  write_manifest(s.dir, s.manifest);
  execute(s, stop, progress);
  finish(s);
  return s.result;
}

// ------------------------------------------------------------------------------------------------
// Merging shards

namespace {
/// Hard-links every file of `from` into the new folder `to`, copying when links are not possible.
void link_tree(const fs::path& from, const fs::path& to) {
  fs::create_directories(to);
  for (const auto& e : fs::directory_iterator(from)) {
    const fs::path target = to / e.path().filename();
    if (e.is_directory()) {
      link_tree(e.path(), target);
      continue;
    }
    std::error_code ec;
    fs::create_hard_link(e.path(), target, ec);
    if (ec) fs::copy_file(e.path(), target, fs::copy_options::overwrite_existing);
  }
}
}  // namespace

record::CampaignManifest merge_campaigns(const std::vector<fs::path>& shards,
                                         const fs::path& output, std::vector<AlgorithmPair> pairs,
                                         std::optional<fs::path> db) {
  if (shards.empty()) throw CampaignError("rig merge: no shard folders given");
  if (fs::exists(output / kManifestName))
    throw CampaignError(output.string() + " already holds a campaign");
  std::vector<record::CampaignManifest> ms;
  for (const auto& d : shards) ms.push_back(read_manifest(d));
  const record::CampaignManifest& first = ms.front();
  std::set<int> indices;
  int count = -1;
  for (std::size_t i = 0; i < ms.size(); ++i) {
    const record::CampaignManifest& m = ms[i];
    const std::string where = shards[i].string();
    auto names = [](const record::CampaignManifest& mm) {
      std::vector<std::string> v;
      for (const auto& s : mm.scenarios) v.push_back(s.name);
      return v;
    };
    if (names(m) != names(first))
      throw CampaignError(where + ": its scenarios differ from " + shards[0].string() + "'s");
    if (m.repetitions != first.repetitions)
      throw CampaignError(where + ": " + std::to_string(m.repetitions) + " repetitions, " +
                          shards[0].string() + " has " + std::to_string(first.repetitions));
    if (m.rig != first.rig) throw CampaignError(where + ": ran on another rig");
    if (m.state != "complete")
      throw CampaignError(where + ": the shard is " + m.state +
                          "; finish it with `rig campaign --resume " + where + "`");
    const int c = m.shard ? m.shard->count : 1;
    const int idx = m.shard ? m.shard->index : 0;
    if (count >= 0 && c != count)
      throw CampaignError(where + ": shard of " + std::to_string(c) + ", others of " +
                          std::to_string(count));
    count = c;
    if (!indices.insert(idx).second)
      throw CampaignError(where + ": shard " + std::to_string(idx) + " is given twice");
  }
  std::string missing;
  for (int i = 0; i < count; ++i)
    if (!indices.count(i)) missing += (missing.empty() ? "" : ", ") + std::to_string(i);
  if (!missing.empty())
    throw CampaignError("rig merge: shard(s) " + missing + " of " + std::to_string(count) +
                        " are missing");

  std::vector<std::string> names;
  for (const auto& s : first.scenarios) names.push_back(s.name);
  std::map<std::pair<std::size_t, int>, std::pair<record::CampaignRun, record::RunRecord>>
      runs;  // plan key -> (manifest entry, slice)
  fs::create_directories(output);
  for (std::size_t i = 0; i < ms.size(); ++i) {
    for (const auto& r : ms[i].runs) {
      const auto it = std::find(names.begin(), names.end(), r.scenario);
      const std::pair<std::size_t, int> key{static_cast<std::size_t>(it - names.begin()),
                                            r.repetition};
      if (it == names.end())
        throw CampaignError(shards[i].string() + ": run of unknown scenario " + r.scenario);
      if (runs.count(key))
        throw CampaignError(fmt::format("{}: {} r{} is also in another shard", shards[i].string(),
                                        *it, key.second));
      const fs::path src = shards[i] / r.dir;
      const record::RunRecord rec = read_record(src);
      const fs::path dst = output / r.dir;
      if (!fs::exists(dst)) link_tree(src, dst);
      runs[key] = {r, statistics_slice(rec)};
    }
  }
  // The shards' --pair list, which a campaign run as shards gives each of them alike.
  if (pairs.empty()) pairs = read_settings(shards.front()).pairs;
  const auto plan = plan_runs(names.size(), first.repetitions, std::nullopt);
  if (runs.size() != plan.size())
    throw CampaignError(fmt::format("rig merge: the shards hold {} runs, the campaign has {}",
                                    runs.size(), plan.size()));

  record::CampaignManifest m = first;
  m.campaign_id = new_campaign_id();
  m.shard.reset();
  m.state = "complete";
  std::string started = first.started_utc, finished;
  for (const auto& x : ms) {
    started = std::min(started, x.started_utc);
    finished = std::max(finished, x.finished_utc.value_or(std::string()));
  }
  m.started_utc = started;
  m.finished_utc = finished;
  m.runs.clear();
  std::vector<record::RunRecord> ordered;
  for (const auto& [key, v] : runs) {
    m.runs.push_back(v.first);
    ordered.push_back(v.second);
  }
  CampaignStatistics st = compute_statistics(names, ordered, pairs);
  m.statistics = std::move(st.statistics);
  m.paired = std::move(st.paired);
  const StoredSettings first_settings = read_settings(shards.front());
  write_settings(output, {pairs, first_settings.write_series, first_settings.series_repetitions,
                          first_settings.rig});
  write_manifest(output, m);
  if (db) {
    results::ResultsDb rdb(*db);
    for (const auto& r : m.runs) {
      const fs::path rd = output / r.dir;
      rdb.insert_run(read_record(rd), fs::absolute(rd));
    }
    rdb.upsert_campaign(m, fs::absolute(output));
  }
  return m;
}

}  // namespace rig::campaign
