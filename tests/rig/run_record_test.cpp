// The run record and the campaign manifest as types (rig/record/): what the runner, the replay
// and a campaign write reads back into the type and writes out byte for byte the same; a
// missing or mistyped field is refused with the file and the field named; another schema
// version is refused.
#include "rig/record/run_record.h"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>

#include "report_fixture.h"
#include "rig/campaign/campaign.h"
#include "rig/record/campaign_manifest.h"
#include "rig/replay/log_reader.h"
#include "rig/replay/replay_runner.h"
#include "rig/runner/scenario_runner.h"
#include "rig/sim/sim_rig.h"

namespace fs = std::filesystem;
using rig_test::read_text;
using rig_test::write_text;

namespace {

rig::scenario::Scenario x_plus() {
  rig::scenario::Scenario s;
  s.name = "record_x_plus";
  s.tables.linear.present = true;
  s.algorithms = {"strapdown", "hikz"};
  s.steps.push_back({"rest", rig::scenario::RestStep{3.0}, {}});
  rig::scenario::MoveStep m;
  m.distance_m = 0.2;
  s.steps.push_back({"X+", m, {}});
  s.steps.push_back({"rest", rig::scenario::RestStep{3.0}, {}});
  s.limits.push_back({"final_position_error", "hikz", std::nullopt, 0.5, {}});
  s.limits.push_back({"no_such_metric", "strapdown", std::nullopt, 1.0, {}});  // a MISSING metric
  s.references.push_back({"a test", "hikz", "final_position_error", 0.01, "m"});
  return s;
}

/// A run folder written by the runner on the sim rig.
fs::path run_folder(const fs::path& results) {
  rig::sim::SimRig rig;
  rig::runner::RunOptions opt;
  opt.results_dir = results;
  const auto r = rig::runner::run_scenario(x_plus(), rig, 1, opt);
  EXPECT_EQ(r.outcome, "FAIL") << r.record.reason;  // the MISSING metric fails the run
  return r.dir;
}

/// `text` with the first occurrence of `from` replaced by `to` (which must be there).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string error_of(const fs::path& file, bool manifest = false) {
  try {
    if (manifest)
      rig::record::read_campaign_manifest(file);
    else
      rig::record::read_run_record(file);
  } catch (const rig::record::RecordError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(RunRecord, ARecordTheRunnerWroteReadsBackAndWritesOutTheSameBytes) {
  rig_test::TempDir d("rig-record-roundtrip");
  const fs::path dir = run_folder(d.path());
  const std::string text = read_text(dir / "record.json");
  const rig::record::RunRecord rec = rig::record::read_run_record(dir / "record.json");
  EXPECT_EQ(rig::record::to_text(rec), text);
  // and the typed fields are what the run did
  EXPECT_EQ(rec.scenario.name, "record_x_plus");
  EXPECT_EQ(rec.repetition, 1);
  EXPECT_EQ(rec.rig.kind, "sim");
  ASSERT_TRUE(rec.steps);
  EXPECT_EQ(rec.steps->size(), 3u);
  EXPECT_EQ(rec.steps->at(1).commanded.at("distance_m"), 0.2);
  ASSERT_TRUE(rec.files && rec.files->truth);
  EXPECT_EQ(*rec.files->truth, "truth.csv");
  EXPECT_EQ(rec.files->estimates.at("hikz"), "estimates_hikz.csv");
  const rig::record::MetricRecord* missing = rec.metric("strapdown", "no_such_metric");
  ASSERT_NE(missing, nullptr);
  EXPECT_EQ(missing->verdict, rig::scoring::Verdict::kMissing);
  EXPECT_EQ(rec.metric("hikz", "final_position_error")->max, 0.5);
  ASSERT_TRUE(rec.references);
  EXPECT_EQ(rec.references->at(0).source, "a test");

  // A replay of that folder writes a record with a `replay` object: the same round trip.
  rig::replay::ReplayOptions opt;
  opt.out_dir = d.path() / "replayed";
  opt.algorithms = {"hikz"};
  const auto r = rig::replay::run_replay(rig::replay::rig_run_source(dir), opt);
  ASSERT_EQ(r.outcome, "PASS") << r.record.reason;
  const std::string replay_text = read_text(opt.out_dir / "record.json");
  const rig::record::RunRecord replayed = rig::record::read_run_record(opt.out_dir / "record.json");
  EXPECT_EQ(rig::record::to_text(replayed), replay_text);
  ASSERT_TRUE(replayed.replay);
  EXPECT_EQ(replayed.replay->rest_window.source, "record");
  EXPECT_EQ(replayed.recording->imu_samples, rec.recording->imu_samples);
}

TEST(RunRecord, AMissingOrMistypedFieldIsRefusedWithTheFileAndTheField) {
  rig_test::TempDir d("rig-record-errors");
  const fs::path dir = run_folder(d.path());
  const std::string text = read_text(dir / "record.json");
  const fs::path bad = d.path() / "bad.json";

  write_text(bad, replaced(text, "\"seed\": 2,", ""));
  std::string e = error_of(bad);
  EXPECT_NE(e.find(bad.string()), std::string::npos) << e;
  EXPECT_NE(e.find("field \"seed\": missing"), std::string::npos) << e;

  write_text(bad, replaced(text, "\"end_s\": ", "\"end_s\": \"x\", \"was\": "));
  e = error_of(bad);
  EXPECT_NE(e.find(bad.string()), std::string::npos) << e;
  EXPECT_NE(e.find("field \"steps[0].end_s\": expected a number"), std::string::npos) << e;

  write_text(bad, replaced(text, "\"verdict\": \"MISSING\"", "\"verdict\": \"MAYBE\""));
  e = error_of(bad);
  EXPECT_NE(e.find("field \"algorithms.strapdown.metrics.no_such_metric.verdict\""),
            std::string::npos)
      << e;

  write_text(bad, replaced(text, "\"unit\": \"m\"", "\"units\": \"m\""));
  e = error_of(bad);
  EXPECT_NE(e.find(".unit\": missing"), std::string::npos) << e;

  write_text(bad, "{\"schema\": \"hikz-rig/run-record\",\n \"x\": [1,,2]}");
  e = error_of(bad);
  EXPECT_NE(e.find(bad.string()), std::string::npos) << e;
  EXPECT_NE(e.find("line 2, column"), std::string::npos) << e;
}

TEST(RunRecord, AnotherSchemaOrSchemaVersionIsRefused) {
  rig_test::TempDir d("rig-record-version");
  const fs::path dir = run_folder(d.path());
  const std::string text = read_text(dir / "record.json");
  const fs::path bad = d.path() / "v2.json";
  write_text(bad, replaced(text, "\"schema_version\": 1,\n  \"seed\"",
                           "\"schema_version\": 2,\n  \"seed\""));
  std::string e = error_of(bad);
  EXPECT_NE(e.find(bad.string()), std::string::npos) << e;
  EXPECT_NE(e.find("schema_version must be 1"), std::string::npos) << e;
  EXPECT_NE(e.find("found 2"), std::string::npos) << e;

  write_text(bad, replaced(text, "\"hikz-rig/run-record\"", "\"hikz-rig/campaign\""));
  e = error_of(bad);
  EXPECT_NE(e.find("field \"schema\""), std::string::npos) << e;
}

TEST(CampaignManifest, ACampaignsManifestReadsBackAndWritesOutTheSameBytesAndIsChecked) {
  rig_test::TempDir d("rig-record-manifest");
  const fs::path scenario = d.path() / "move.yaml";
  write_text(scenario,
             "schema_version: 1\nname: record_move\nalgorithms: [hikz, ikz]\ntables: {linear: "
             "{}}\nsteps:\n"
             "  - rest: {duration_s: 3}\n  - move: {axis: x, distance_m: 0.2}\n  - rest: "
             "{duration_s: 3}\n");
  rig::campaign::CampaignSettings settings;
  settings.dir = d.path() / "campaign";
  settings.scenario_files = {scenario.string()};
  settings.repetitions = 2;
  settings.write_series = false;
  const std::atomic<bool> stop{false};
  const auto result = rig::campaign::run_campaign(settings, stop);
  ASSERT_TRUE(result.fatal.empty()) << result.fatal;
  const fs::path file = settings.dir / "campaign.json";
  const std::string text = read_text(file);
  const rig::record::CampaignManifest m = rig::record::read_campaign_manifest(file);
  EXPECT_EQ(rig::record::to_json(m).dump(1) + "\n", text);
  EXPECT_EQ(m.state, "complete");
  ASSERT_EQ(m.runs.size(), 2u);
  EXPECT_FALSE(m.statistics.empty());
  EXPECT_FALSE(m.paired.empty());  // hikz against ikz, the default pair
  // every run it lists reads as a record
  for (const auto& r : m.runs)
    EXPECT_EQ(rig::record::read_run_record(settings.dir / r.dir / "record.json").run_id, r.run_id);

  const fs::path bad = d.path() / "bad.json";
  write_text(bad, replaced(text, "\"dir\"", "\"folder\""));
  std::string e = error_of(bad, true);
  EXPECT_NE(e.find(bad.string()), std::string::npos) << e;
  EXPECT_NE(e.find("field \"runs[0].dir\": missing"), std::string::npos) << e;
  write_text(bad, replaced(text, "\"schema_version\": 1", "\"schema_version\": 3"));
  e = error_of(bad, true);
  EXPECT_NE(e.find("schema_version must be 1"), std::string::npos) << e;
}
