// The results database: run records in, a metric's history out; and the terminal sparkline.
#include "rig/results/results_db.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "rig/results/history_plot.h"

using namespace rig::results;
namespace fs = std::filesystem;

namespace {
fs::path temp_db(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("rig_db_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d / "results.sqlite";
}

rig::record::RunRecord record(const std::string& id, const std::string& started, double value,
                              const std::string& firmware = "") {
  using rig::scoring::Verdict;
  rig::record::RunRecord r;
  r.run_id = id;
  r.scenario = {"exp1_x_plus", "scenarios/thesis/exp1_x_plus.yaml", "", 1};
  r.repetition = 0;
  r.seed = 18446744073709551615ull;
  r.rig.kind = "sim";
  r.rig.info.emplace();
  r.software = {"rig", "0.1.0"};
  r.outcome = "PASS";
  r.started_utc = r.finished_utc = started;
  if (!firmware.empty()) (*r.rig.info)["table.firmware"] = firmware;  // as the serial rigs write it
  auto& metrics = r.algorithms.emplace()["hikz"].metrics;
  metrics["final_position_error"] = rig::record::metric_record(
      value, "m", std::nullopt, 0.3, value <= 0.3 ? Verdict::kPass : Verdict::kFail);
  metrics["zero_velocity_precision"] = {std::nullopt, "1", std::nullopt, std::nullopt,
                                        Verdict::kNotJudged};
  return r;
}
}  // namespace

TEST(ResultsDb, AMetricsHistoryIsTheLastRunsOldestFirstWithTheirVersions) {
  const fs::path path = temp_db("history");
  {
    ResultsDb db(path);
    for (int k = 0; k < 5; ++k) {
      const std::string t = "2026-12-14T01:0" + std::to_string(k) + ":00Z";
      db.insert_run(
          record("run" + std::to_string(k), t, 0.1 * (k + 1), k < 3 ? "fw-1.0" : "fw-1.1"),
          "/tmp/run");
    }
  }
  ResultsDb db(path);  // reopened: the rows were committed
  EXPECT_EQ(db.run_count(), 5u);
  const auto h = db.history({"exp1_x_plus", "hikz", "final_position_error", 3, ""});
  ASSERT_EQ(h.size(), 3u);
  EXPECT_EQ(h[0].run_id, "run2");
  EXPECT_EQ(h[2].run_id, "run4");
  EXPECT_DOUBLE_EQ(*h[2].value, 0.5);
  EXPECT_EQ(h[2].verdict, "FAIL");
  EXPECT_EQ(h[0].firmware_version, "fw-1.0");
  EXPECT_EQ(h[1].firmware_version, "fw-1.1");
  EXPECT_EQ(h[0].seed, 18446744073709551615ull);  // unsigned seeds survive SQLite's signed integers
  EXPECT_EQ(h[0].unit, "m");
  // An undefined metric is stored as NULL, not as a number
  const auto p = db.history({"exp1_x_plus", "hikz", "zero_velocity_precision", 0, ""});
  ASSERT_EQ(p.size(), 5u);
  EXPECT_FALSE(p[0].value.has_value());
  fs::remove_all(path.parent_path());
}

TEST(ResultsDb, StoringARunAgainReplacesItInsteadOfDuplicatingIt) {
  const fs::path path = temp_db("replace");
  ResultsDb db(path);
  db.insert_run(record("same", "2026-12-14T01:00:00Z", 0.1), "/a");
  db.insert_run(record("same", "2026-12-14T01:00:00Z", 0.2), "/b");
  EXPECT_EQ(db.run_count(), 1u);
  const auto h = db.history({"exp1_x_plus", "hikz", "final_position_error", 0, ""});
  ASSERT_EQ(h.size(), 1u);
  EXPECT_DOUBLE_EQ(*h[0].value, 0.2);
  EXPECT_THROW(db.insert_run(rig::record::RunRecord{}, "/c"), ResultsDbError);
  fs::remove_all(path.parent_path());
}

TEST(ResultsDb, AFileThatIsNotADatabaseIsAnErrorNamingIt) {
  const fs::path path = temp_db("garbage");
  fs::create_directories(path.parent_path());
  {
    std::ofstream(path)
        << "this is not sqlite, just text that is long enough to be read as a header.......\n";
  }
  try {
    ResultsDb db(path);
    FAIL() << "opened a text file as a database";
  } catch (const ResultsDbError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
  fs::remove_all(path.parent_path());
}

TEST(HistoryPlot, TheSparklineSpansItsLevelsFromTheSmallestToTheLargestValue) {
  const std::string s = sparkline({0.0, 0.5, 1.0, std::nullopt, 0.25});
  ASSERT_EQ(s.size(), 5u);
  EXPECT_EQ(s[0], kSparkLevels[0]);
  EXPECT_EQ(s[2], kSparkLevels[7]);
  EXPECT_EQ(s[1], kSparkLevels[4]);  // half way: level floor(0.5 * 8)
  EXPECT_EQ(s[3], ' ');
  EXPECT_EQ(s[4], kSparkLevels[2]);
  EXPECT_EQ(sparkline({2.0, 2.0}), std::string(2, kSparkLevels[4]));
}

TEST(HistoryPlot, TheChartHasOnePointPerDefinedValueAndMarksVersionChanges) {
  const std::string svg =
      svg_chart({1.0, 2.0, std::nullopt, 3.0}, {"a", "a", "b", "b"}, "t <1>", "m");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  std::size_t circles = 0;
  for (std::size_t p = svg.find("<circle"); p != std::string::npos; p = svg.find("<circle", p + 1))
    ++circles;
  EXPECT_EQ(circles, 3u);
  EXPECT_NE(svg.find("stroke-dasharray"), std::string::npos);
  EXPECT_NE(svg.find("t &lt;1&gt;"), std::string::npos);
}
