// `rig campaign`, `rig merge` and `rig history` end to end, through the built binary: a campaign
// interrupted by SIGINT resumes without repeating or losing runs, and shards merge to exactly the
// statistics of one unsharded campaign with the same seeds.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "support/rig_command.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kRepetitions = 12;

// Two short scenarios (5 s and 6 s recordings) without the eskf's RTS pass, so that a run
// takes a few milliseconds; limits on hikz so that pass rates are computed.
constexpr const char* kMove = R"(schema_version: 1
name: camp_move
description: "campaign test: 5 cm along x"
site: {name: Mexicali, latitude_deg: 32.62, longitude_deg: -115.45, height_m: 0, date: 2026-06-01}
tables:
  linear: {}
mount: {on: linear}
steps:
  - rest: {duration_s: 2}
  - move: {axis: x, distance_m: 0.05, speed_mps: 0.1, accel_mps2: 0.2}
  - rest: {duration_s: 2}
algorithms: [strapdown, ikz, hikz]
metrics:
  - {name: final_position_error, algorithm: hikz, max: 0.06}
seed: 11
)";
constexpr const char* kTurn = R"(schema_version: 1
name: camp_turn
description: "campaign test: 45 deg turn"
site: {name: Mexicali, latitude_deg: 32.62, longitude_deg: -115.45, height_m: 0, date: 2026-06-01}
tables:
  rotary: {}
mount: {on: rotary}
steps:
  - rest: {duration_s: 2}
  - turn: {angle_deg: 45, rate_dps: 45, accel_dps2: 90}
  - rest: {duration_s: 2}
algorithms: [ikz, ikz_cf, hikz]
metrics:
  - {name: max_abs_yaw_error_turns, algorithm: hikz, max: 0.01}
)";

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

/// Starts `rig ARGS...` with stdout and stderr into `log`; returns its pid.
pid_t spawn_rig(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> argv;
    std::string bin = RIG_BINARY;
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(bin.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

int wait_exit_code(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

/// Run folders in a campaign folder (whole runs: named by a run id, holding record.json).
std::vector<fs::path> run_dirs(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && e.path().filename().string()[0] != '.') out.push_back(e.path());
  return out;
}

std::size_t staging_dirs(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    n += e.is_directory() && e.path().filename().string()[0] == '.';
  return n;
}

/// (scenario, repetition) -> seed of every run a manifest lists; fails on a duplicate.
std::map<std::pair<std::string, int>, std::uint64_t> runs_of(const json& m) {
  std::map<std::pair<std::string, int>, std::uint64_t> out;
  for (const auto& r : m["runs"]) {
    const auto key = std::make_pair(r["scenario"].get<std::string>(), r["repetition"].get<int>());
    EXPECT_FALSE(out.count(key)) << "run listed twice: " << key.first << " r" << key.second;
    out[key] = r["seed"].get<std::uint64_t>();
  }
  return out;
}

class CampaignCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("rig_campaign_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    std::ofstream(root_ / "move.yaml") << kMove;
    std::ofstream(root_ / "turn.yaml") << kTurn;
    // The reference: one unsharded campaign on two workers.
    const auto r = rig_test::run_rig(files() + " -n " + std::to_string(kRepetitions) + " -j 2 -o " +
                                     (root_ / "full").string() + " --db " + db().string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    reference_ = read_json(root_ / "full" / "campaign.json");
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static std::string files() {
    return "campaign " + (root_ / "move.yaml").string() + " " + (root_ / "turn.yaml").string();
  }
  static fs::path db() { return root_ / "results.sqlite"; }

  static fs::path root_;
  static json reference_;
};
fs::path CampaignCommand::root_;
json CampaignCommand::reference_;

}  // namespace

TEST_F(CampaignCommand, ACompleteCampaignWritesTheManifestOfTheContract) {
  const json& m = reference_;
  EXPECT_EQ(m["schema"], "hikz-rig/campaign");
  EXPECT_EQ(m["schema_version"], 1);
  EXPECT_EQ(m["state"], "complete");
  EXPECT_EQ(m["rig"], "sim");
  EXPECT_EQ(m["repetitions"], kRepetitions);
  EXPECT_TRUE(m["shard"].is_null());
  EXPECT_TRUE(m["finished_utc"].is_string());
  ASSERT_EQ(m["scenarios"].size(), 2u);
  EXPECT_EQ(m["scenarios"][0]["name"], "camp_move");
  // Every run once, seed = scenario seed + repetition, each in its own folder with its record
  const auto runs = runs_of(m);
  ASSERT_EQ(runs.size(), 2u * kRepetitions);
  for (int k = 0; k < kRepetitions; ++k) {
    EXPECT_EQ(runs.at({"camp_move", k}), 11u + static_cast<unsigned>(k));
    EXPECT_EQ(runs.at({"camp_turn", k}), 1u + static_cast<unsigned>(k));
  }
  EXPECT_EQ(run_dirs(root_ / "full").size(), runs.size());
  for (const auto& r : m["runs"]) {
    const json rec = read_json(root_ / "full" / r["dir"].get<std::string>() / "record.json");
    EXPECT_EQ(rec["run_id"], r["run_id"]);
    EXPECT_EQ(rec["outcome"], r["outcome"]);
    EXPECT_TRUE(fs::exists(root_ / "full" / r["dir"].get<std::string>() / "imu.csv"));
  }
  // The statistics of hikz's judged metric agree with the records they come from
  std::vector<double> values;
  int passed = 0;
  for (const auto& r : m["runs"]) {
    if (r["scenario"] != "camp_move") continue;
    const json rec = read_json(root_ / "full" / r["dir"].get<std::string>() / "record.json");
    const auto& metric = rec["algorithms"]["hikz"]["metrics"]["final_position_error"];
    values.push_back(metric["value"].get<double>());
    passed += metric["verdict"] == "PASS";
  }
  bool found = false;
  for (const auto& s : m["statistics"]) {
    if (s["scenario"] != "camp_move" || s["algorithm"] != "hikz" ||
        s["metric"] != "final_position_error")
      continue;
    found = true;
    double sum = 0;
    for (double v : values) sum += v;
    EXPECT_NEAR(s["mean"].get<double>(), sum / static_cast<double>(values.size()), 1e-12);
    EXPECT_EQ(s["n"], kRepetitions);
    EXPECT_DOUBLE_EQ(s["pass_rate"].get<double>(), passed / static_cast<double>(kRepetitions));
    EXPECT_LE(s["ci95_low"].get<double>(), s["mean"].get<double>());
    EXPECT_LE(s["p05"].get<double>(), s["median"].get<double>());
    EXPECT_EQ(s["unit"], "m");
    for (const char* k : {"std", "p25", "p75", "p95", "min", "max", "ci95_high"})
      EXPECT_TRUE(s[k].is_number()) << k;
  }
  EXPECT_TRUE(found);
  bool paired = false;
  for (const auto& p : m["paired"])
    paired |= p["scenario"] == "camp_move" && p["algorithm"] == "hikz" && p["baseline"] == "ikz" &&
              p["metric"] == "final_position_error" && p["n"] == kRepetitions;
  EXPECT_TRUE(paired);
}

TEST_F(CampaignCommand, AnInterruptedCampaignResumesWithoutRepeatingOrLosingRuns) {
  const fs::path dir = root_ / "interrupted";
  // GIVEN a campaign on one worker, interrupted by SIGINT once a few runs are in its manifest
  const pid_t pid =
      spawn_rig({"campaign", (root_ / "move.yaml").string(), (root_ / "turn.yaml").string(), "-n",
                 std::to_string(kRepetitions), "-j", "1", "-o", dir.string(), "--no-db"},
                root_ / "interrupted.log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  std::size_t seen = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    try {
      if (fs::exists(dir / "campaign.json")) seen = read_json(dir / "campaign.json")["runs"].size();
    } catch (const json::exception&) {
      // never: the manifest is replaced atomically; a parse error fails the test below
      ADD_FAILURE() << "a half-written manifest was seen";
    }
    if (seen >= 3) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_GE(seen, 3u);
  kill(pid, SIGINT);
  EXPECT_EQ(wait_exit_code(pid), 130) << slurp(root_ / "interrupted.log");
  // THEN it is marked interrupted, keeps every finished run, and left no half-written run folder
  const json stopped = read_json(dir / "campaign.json");
  EXPECT_EQ(stopped["state"], "interrupted");
  const auto before = runs_of(stopped);
  EXPECT_GE(before.size(), seen);
  ASSERT_LT(before.size(), 2u * kRepetitions) << "the campaign finished before it was interrupted";
  EXPECT_EQ(run_dirs(dir).size(), before.size());
  EXPECT_EQ(staging_dirs(dir), 0u);
  EXPECT_FALSE(stopped["statistics"].empty());  // statistics of the runs so far
  EXPECT_NE(slurp(root_ / "interrupted.log").find("--resume"), std::string::npos);

  // WHEN it is resumed
  const auto r = rig_test::run_rig("campaign --resume " + dir.string() + " -j 2 --no-db");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json done = read_json(dir / "campaign.json");
  EXPECT_EQ(done["state"], "complete");
  // THEN the runs done before are kept as they were, each run exists once, and the statistics are
  // those of the uninterrupted campaign
  const auto after = runs_of(done);
  EXPECT_EQ(after, runs_of(reference_));
  for (const auto& r0 : stopped["runs"]) {
    bool kept = false;
    for (const auto& r1 : done["runs"]) kept |= r1["run_id"] == r0["run_id"];
    EXPECT_TRUE(kept) << r0["run_id"];
  }
  EXPECT_EQ(run_dirs(dir).size(), after.size());
  EXPECT_EQ(done["statistics"], reference_["statistics"]);
  EXPECT_EQ(done["paired"], reference_["paired"]);
}

TEST_F(CampaignCommand, ResumeAdoptsARunThatFinishedAfterTheLastManifestAndDropsUnfinishedOnes) {
  const fs::path dir = root_ / "killed";
  ASSERT_EQ(rig_test::run_rig(files() + " -n 3 -j 2 --no-db -o " + dir.string()).exit_code, 0);
  // GIVEN the state a SIGKILL can leave: the last run's folder renamed into place but not yet in
  // the manifest, and a run still being written
  json m = read_json(dir / "campaign.json");
  const json last = m["runs"].back();
  m["runs"].erase(m["runs"].size() - 1);
  m["state"] = "running";
  std::ofstream(dir / "campaign.json") << m.dump(1);
  fs::create_directories(dir / ".20261214T000000Z-camp_move-r9-s20.partial");
  std::ofstream(dir / ".20261214T000000Z-camp_move-r9-s20.partial" / "imu.csv") << "t,fx\n";
  // WHEN resumed
  const auto r = rig_test::run_rig("campaign --resume " + dir.string() + " --no-db");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // THEN the finished folder is adopted (not run again) and the unfinished one is gone
  const json done = read_json(dir / "campaign.json");
  EXPECT_EQ(done["runs"].size(), 6u);
  bool adopted = false;
  for (const auto& x : done["runs"]) adopted |= x["run_id"] == last["run_id"];
  EXPECT_TRUE(adopted);
  EXPECT_EQ(run_dirs(dir).size(), 6u);
  EXPECT_EQ(staging_dirs(dir), 0u);
}

TEST_F(CampaignCommand, ShardsMergeToExactlyTheStatisticsOfOneUnshardedCampaign) {
  // GIVEN three shards run separately (one after the other, as three cluster jobs would)
  std::string shards;
  for (int i = 0; i < 3; ++i) {
    std::string name = "shard";
    name += std::to_string(i);  // (not "shard" + to_string: g++ 12 -O3 warns -Wrestrict on it)
    const fs::path d = root_ / name;
    const auto r = rig_test::run_rig(files() + " -n " + std::to_string(kRepetitions) + " --shard " +
                                     std::to_string(i) + "/3 -j 1 --no-db -o " + d.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const json m = read_json(d / "campaign.json");
    EXPECT_EQ(m["shard"]["index"], i);
    EXPECT_EQ(m["shard"]["count"], 3);
    EXPECT_EQ(m["runs"].size(), 8u);
    shards += ' ';
    shards += d.string();
  }
  // WHEN merged
  const fs::path merged = root_ / "merged";
  const auto r = rig_test::run_rig("merge" + shards + " -o " + merged.string() + " --no-db");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json m = read_json(merged / "campaign.json");
  // THEN it is the unsharded campaign: the same runs and seeds, bit-identical statistics
  EXPECT_EQ(m["state"], "complete");
  EXPECT_TRUE(m["shard"].is_null());
  EXPECT_EQ(runs_of(m), runs_of(reference_));
  EXPECT_EQ(m["statistics"], reference_["statistics"]);
  EXPECT_EQ(m["paired"], reference_["paired"]);
  EXPECT_EQ(run_dirs(merged).size(), 2u * kRepetitions);
  // and a shard missing or given twice is refused by name
  const auto missing =
      rig_test::run_rig("merge " + (root_ / "shard0").string() + " " + (root_ / "shard2").string() +
                        " -o " + (root_ / "merged_bad").string() + " --no-db");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("shard(s) 1 of 3 are missing"), std::string::npos)
      << missing.output;
  const auto twice =
      rig_test::run_rig("merge " + (root_ / "shard0").string() + " " + (root_ / "shard0").string() +
                        " -o " + (root_ / "merged_bad2").string() + " --no-db");
  EXPECT_EQ(twice.exit_code, 2);
  EXPECT_NE(twice.output.find("given twice"), std::string::npos) << twice.output;
}

TEST_F(CampaignCommand, HistoryShowsAMetricOverTheRunsInTheDatabaseAsTextCsvAndSvg) {
  const fs::path csv = root_ / "h.csv", svg = root_ / "h.svg";
  const auto r = rig_test::run_rig(
      "history --db " + db().string() +
      " -s camp_move -a hikz -m final_position_error --last 5 --by campaign --csv " + csv.string() +
      " --svg " + svg.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("last 5 runs"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(reference_["campaign_id"].get<std::string>()), std::string::npos)
      << r.output;
  // The CSV holds the last 5 runs of the campaign with the values of their records
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("run_id,started_utc,scenario,algorithm,metric,value,", 0), 0u);
  std::map<std::string, double> from_records;
  for (const auto& run : reference_["runs"]) {
    if (run["scenario"] != "camp_move") continue;
    const json rec = read_json(root_ / "full" / run["dir"].get<std::string>() / "record.json");
    from_records[run["run_id"]] =
        rec["algorithms"]["hikz"]["metrics"]["final_position_error"]["value"];
  }
  int rows = 0;
  for (std::string line; std::getline(in, line); ++rows) {
    const std::string id = line.substr(0, line.find(','));
    ASSERT_TRUE(from_records.count(id)) << line;
    std::string rest = line;
    for (int k = 0; k < 5; ++k) rest = rest.substr(rest.find(',') + 1);
    EXPECT_DOUBLE_EQ(std::stod(rest.substr(0, rest.find(','))), from_records[id]);
  }
  EXPECT_EQ(rows, 5);
  EXPECT_EQ(slurp(svg).rfind("<svg", 0), 0u);
  // An unknown metric says what it looked for
  const auto none = rig_test::run_rig("history --db " + db().string() +
                                      " -s camp_move -a hikz -m no_such_metric");
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.output.find("no_such_metric"), std::string::npos);
}

TEST_F(CampaignCommand, ProgressIsPlainLinesWhenNotATerminalAndBadInputIsRefused) {
  const auto r = rig_test::run_rig(files() + " -n 1 -j 1 --no-db -o " + (root_ / "lines").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("[1/2] camp_move r0"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\r'), std::string::npos);
  // A folder that holds a campaign is not overwritten
  const auto again = rig_test::run_rig(files() + " -n 1 --no-db -o " + (root_ / "lines").string());
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.output.find("--resume"), std::string::npos) << again.output;
  // A bad shard is named
  const auto shard =
      rig_test::run_rig(files() + " -n 1 --shard 3/3 --no-db -o " + (root_ / "bad_shard").string());
  EXPECT_EQ(shard.exit_code, 2);
  EXPECT_NE(shard.output.find("3/3"), std::string::npos) << shard.output;
}
