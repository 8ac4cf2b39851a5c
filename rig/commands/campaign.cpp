#include "rig/commands/campaign.h"

#include <fmt/core.h>
#include <malloc.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <ctime>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <thread>

#include "rig/campaign/campaign.h"
#include "rig/campaign/progress.h"
#include "rig/commands/rig_options.h"
#include "rig/report/report_writer.h"
#include "rig/run/stop_request.h"
#include "rig/scenario/scenario_loader.h"

namespace rig::commands {

namespace {

namespace fs = std::filesystem;

constexpr int kInvalidInput = 2;
constexpr int kRunErrors = 3;
constexpr int kInterrupted = 128 + SIGINT;

struct CampaignArgs {
  std::vector<std::string> files;
  std::string resume;
  int repetitions = 0;
  int jobs = 0;
  rigs::RigOptions rig;  ///< --rig and how to reach it (rig/commands/rig_options.h)
  std::string shard;
  std::string output;
  std::string results = "results";
  std::string db;
  bool no_db = false;
  bool no_series = false;
  int series_repetitions = -1;
  bool report = false;
  bool quiet = false;
  std::vector<std::string> pairs;
};

std::optional<fs::path> db_path(const CampaignArgs& a) {
  if (a.no_db) return std::nullopt;
  return a.db.empty() ? fs::path(a.results) / "results.sqlite" : fs::path(a.db);
}

/// Per scenario, every algorithm on the metrics the scenario judges (final_position_error when
/// it judges none); the manifest holds the rest.
void print_summary(const record::CampaignManifest& m, const fs::path& dir) {
  fmt::print("campaign {} {}: {} runs in {}\n", m.campaign_id, m.state, m.runs.size(),
             dir.string());
  std::map<std::string, std::set<std::string>> judged;
  for (const auto& s : m.statistics)
    if (s.pass_rate) judged[s.scenario].insert(s.metric);
  std::string last_scenario;
  for (const auto& s : m.statistics) {
    const std::string& scenario = s.scenario;
    const std::string& metric = s.metric;
    const auto j = judged.find(scenario);
    if (j != judged.end() ? !j->second.count(metric) : metric != "final_position_error") continue;
    if (scenario != last_scenario) {
      last_scenario = scenario;
      fmt::print("{}\n", scenario);
    }
    auto num = [](const std::optional<double>& v) {
      return v ? fmt::format("{:.4g}", *v) : std::string("-");
    };
    fmt::print(
        "  {:<10} {:<24} n {:>3}  mean {:>9}  std {:>9}  median {:>9}  95% CI [{}, {}] {}{}\n",
        s.algorithm, metric, s.n, num(s.mean), num(s.std), num(s.median), num(s.ci95_low),
        num(s.ci95_high), s.unit,
        s.pass_rate ? fmt::format("  pass {:.0f} %", 100.0 * *s.pass_rate) : "");
  }
  fmt::print("statistics: {}\n", (dir / campaign::kManifestName).string());
}

/// A run allocates its recording and tracks (megabytes) and frees them at the end. glibc serves
/// blocks above 128 KiB with mmap and returns them with munmap, so every run paid for its page
/// faults again: a third of a campaign's CPU time was the kernel's. Keeping the memory in the
/// heap between runs halves the system time (docs/performance.md).
void keep_freed_memory_for_the_next_run() {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

int run(const CampaignArgs& a) {
  keep_freed_memory_for_the_next_run();
  std::vector<campaign::AlgorithmPair> pairs;
  try {
    for (const auto& p : a.pairs) pairs.push_back(campaign::parse_pair(p));
  } catch (const campaign::CampaignError& e) {
    std::cerr << "rig campaign: " << e.what() << "\n";
    return kInvalidInput;
  }
  const int jobs =
      a.jobs > 0 ? a.jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const auto style = campaign::progress_style_for(stderr);
  const campaign::ProgressFn progress =
      a.quiet ? campaign::ProgressFn{} : campaign::make_progress_display(stderr, style);
  // The process's one SIGINT/SIGTERM handler (run::StopRequest): no new run once it is set; on
  // a rig with tables the run in flight ends with ESTOP (ABORTED); a second signal writes ESTOP
  // to the table and exits at once. The manifest is rewritten after every run, so even then
  // nothing finished is lost and --resume continues.
  run::StopRequest& stop = run::StopRequest::process();
  stop.reset();
  stop.install_signal_handlers();
  struct Restore {
    run::StopRequest& s;
    ~Restore() { s.restore_signal_handlers(); }
  } restore{stop};
  campaign::CampaignResult r;
  fs::path dir;
  try {
    if (!a.resume.empty()) {
      if (!a.files.empty() || !a.shard.empty() || a.repetitions != 0)
        throw campaign::CampaignError(
            "--resume takes the scenarios, repetitions and shard from the campaign's manifest");
      dir = a.resume;
      r = campaign::resume_campaign(dir, jobs, db_path(a), pairs, stop.flag(), progress);
    } else {
      if (a.files.empty()) throw campaign::CampaignError("no scenario files (or --resume DIR)");
      campaign::CampaignSettings c;
      c.scenario_files = a.files;
      c.rig = a.rig;  // unattended: no prompt for a latched alarm; --clear-alarm decides at launch
      c.jobs = jobs;
      c.pairs = pairs;
      c.write_series = !a.no_series;
      c.series_repetitions = a.series_repetitions;
      c.db = db_path(a);
      if (!a.shard.empty()) c.shard = campaign::parse_shard(a.shard);
      c.repetitions = a.repetitions;
      if (c.repetitions == 0) {
        // Each scenario's own `repetitions`, which must then agree.
        c.repetitions = -1;
        for (const auto& f : a.files) {
          const auto loaded = scenario::load_scenario_file(f);
          if (!loaded) continue;  // run_campaign reports it with the others
          if (c.repetitions >= 0 && loaded.value().repetitions != c.repetitions)
            throw campaign::CampaignError(
                "the scenarios ask for different repetitions; give --repetitions N");
          c.repetitions = loaded.value().repetitions;
        }
        if (c.repetitions < 0) c.repetitions = 1;
      }
      const std::time_t now =
          std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
      std::tm tm{};
      gmtime_r(&now, &tm);
      char stamp[48];
      std::strftime(stamp, sizeof stamp, "campaign-%Y%m%dT%H%M%SZ", &tm);
      dir = a.output.empty() ? fs::path(a.results) / stamp : fs::path(a.output);
      c.dir = dir;
      r = campaign::run_campaign(c, stop.flag(), progress);
    }
  } catch (const campaign::CampaignError& e) {
    std::cerr << "rig campaign: " << e.what() << "\n";
    return kInvalidInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "rig campaign: " << e.what() << "\n";
    return kInvalidInput;
  }
  if (style == campaign::ProgressStyle::kBar && !a.quiet) std::cerr << "\n";
  for (const auto& w : r.warnings) std::cerr << "rig campaign: warning: " << w << "\n";
  if (!r.fatal.empty()) std::cerr << "rig campaign: stopped: " << r.fatal << "\n";
  print_summary(r.manifest, dir);
  if (a.report && !r.interrupted) {
    // The campaign's own report, in DIR/report: every number in it traced to a run record.
    try {
      const report::ResultSet set = report::load_results({dir});
      report::ReportOptions opt;
      opt.out_dir = dir / "report";
      opt.title = "Campaign " + dir.filename().string();
      opt.inputs = {dir.string()};
      const auto written = report::write_report(set, opt);
      for (const auto& w : written.warnings)
        std::cerr << "rig campaign: report: warning: " << w << "\n";
      fmt::print("report: open file://{} ({} runs, {} figures, {} tables)\n",
                 fs::absolute(written.html).lexically_normal().string(), set.runs.size(),
                 written.figures, written.tables);
    } catch (const report::ResultsError& e) {
      std::cerr << "rig campaign: report: error: " << e.what() << "\n";
      return kRunErrors;
    }
  }
  if (r.interrupted) {
    fmt::print(
        "interrupted after {} runs of this session{}; continue with: rig campaign --resume {}\n",
        r.runs_this_session,
        r.aborted_runs > 0
            ? fmt::format(" ({} stopped mid-run with ESTOP by {}: ABORTED, it runs again)",
                          r.aborted_runs, stop.cause())
            : std::string(),
        dir.string());
    return r.fatal.empty() ? kInterrupted : kRunErrors;
  }
  return r.error_runs > 0 ? kRunErrors : 0;
}

struct MergeArgs {
  std::vector<std::string> shards;
  std::string output;
  std::string db;
  bool no_db = false;
  std::vector<std::string> pairs;
};

int merge(const MergeArgs& a) {
  try {
    std::vector<campaign::AlgorithmPair> pairs;
    for (const auto& p : a.pairs) pairs.push_back(campaign::parse_pair(p));
    std::vector<fs::path> shards(a.shards.begin(), a.shards.end());
    std::optional<fs::path> db;
    if (!a.no_db) db = a.db.empty() ? fs::path("results") / "results.sqlite" : fs::path(a.db);
    const auto m = campaign::merge_campaigns(shards, a.output, pairs, db);
    print_summary(m, a.output);
  } catch (const campaign::CampaignError& e) {
    std::cerr << "rig merge: " << e.what() << "\n";
    return kInvalidInput;
  }
  return 0;
}
}  // namespace

void add_campaign_command(CLI::App& app) {
  auto a = std::make_shared<CampaignArgs>();
  auto* cmd = app.add_subcommand(
      "campaign", "run scenarios many times with different seeds and compute statistics");
  cmd->add_option("files", a->files, "scenario YAML files");
  cmd->add_option("--resume", a->resume, "continue the interrupted campaign in DIR");
  cmd->add_option("--repetitions,-n", a->repetitions,
                  "runs per scenario (seeds seed..seed+N-1); default: the scenarios' own");
  cmd->add_option(
      "--jobs,-j", a->jobs,
      "parallel runs on the sim rig (default: hardware threads); other rigs run one at a time");
  add_rig_options(*cmd, a->rig, /*unattended=*/true);
  cmd->add_option("--shard", a->shard,
                  "run slice i of N (0 <= i < N); combine the slices with `rig merge`");
  cmd->add_option("--output,-o", a->output, "campaign folder (default: RESULTS/campaign-<time>)");
  cmd->add_option("--results", a->results,
                  "results folder (holds the default campaign folder and database)")
      ->capture_default_str();
  cmd->add_option("--db", a->db, "results database (default: RESULTS/results.sqlite)");
  cmd->add_flag("--no-db", a->no_db, "do not write the results database");
  cmd->add_option(
      "--pair", a->pairs,
      "paired improvement ALG:BASELINE (repeatable; default: every algorithm against ikz)");
  cmd->add_flag("--no-series", a->no_series, "write only record.json per run, not the CSV series");
  cmd->add_option(
         "--series-repetitions", a->series_repetitions,
         "write the CSV series only for the first K repetitions of each scenario (the report's "
         "figures need one); the others keep record.json only")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--quiet,-q", a->quiet, "no progress display");
  cmd->add_flag("--report", a->report,
                "when complete, write the campaign's report to DIR/report (as `rig report DIR`)");
  cmd->callback([a] {
    const int rc = run(*a);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

void add_merge_command(CLI::App& app) {
  auto a = std::make_shared<MergeArgs>();
  auto* cmd =
      app.add_subcommand("merge", "combine the shards of a campaign (rig campaign --shard i/N)");
  cmd->add_option("shards", a->shards, "shard campaign folders")->required();
  cmd->add_option("--output,-o", a->output, "merged campaign folder")->required();
  cmd->add_option("--db", a->db, "results database (default: results/results.sqlite)");
  cmd->add_flag("--no-db", a->no_db, "do not write the results database");
  cmd->add_option("--pair", a->pairs,
                  "paired improvement ALG:BASELINE (default: the shards' pairs)");
  cmd->callback([a] {
    const int rc = merge(*a);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace rig::commands
