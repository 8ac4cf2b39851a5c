#include <gtest/gtest.h>

#include <cmath>

#include "rig/report/compare.h"
#include "rig/report/statistics.h"

namespace rig::report {
namespace {

TEST(Summarize, GivesSampleStatisticsAndTheStudentTIntervalOfTheMean) {
  MetricSamples s;
  s.unit = "m";
  for (double v : {2.0, 4.0, 4.0, 4.0, 5.0})
    s.samples.push_back({v, "run-" + std::to_string(s.samples.size()), "PASS"});
  s.samples.back().verdict = "FAIL";
  for (const auto& x : s.samples) s.verdicts.add(x.verdict);
  const MetricStats st = summarize(s);
  EXPECT_EQ(st.n, 5u);
  EXPECT_DOUBLE_EQ(st.mean, 3.8);
  // Sample variance: (3.24 + 3 * 0.04 + 1.44) / 4 = 1.2.
  EXPECT_NEAR(st.std, std::sqrt(1.2), 1e-12);
  EXPECT_DOUBLE_EQ(st.median, 4.0);
  EXPECT_DOUBLE_EQ(st.min, 2.0);
  EXPECT_DOUBLE_EQ(st.max, 5.0);
  // t(0.975, 4) = 2.776445 (any table of Student's t).
  const double half = 2.776445 * std::sqrt(1.2) / std::sqrt(5.0);
  EXPECT_NEAR(st.ci95_low, 3.8 - half, 1e-5);
  EXPECT_NEAR(st.ci95_high, 3.8 + half, 1e-5);
  EXPECT_DOUBLE_EQ(st.pass_rate, 0.8);
  EXPECT_EQ(st.run_ids.size(), 5u);
  EXPECT_EQ(st.source, "records");
}

TEST(Summarize, WithNoJudgedRunHasNoPassRateAndOneRunNoSpread) {
  MetricSamples s;
  s.samples = {{1.0, "a", "NOT_JUDGED"}};
  s.verdicts.add("NOT_JUDGED");
  const MetricStats st = summarize(s);
  EXPECT_TRUE(std::isnan(st.pass_rate));
  // one run: a mean and a median, no standard deviation and no interval (the campaign's rule)
  EXPECT_DOUBLE_EQ(st.mean, 1.0);
  EXPECT_DOUBLE_EQ(st.median, 1.0);
  EXPECT_TRUE(std::isnan(st.std));
  EXPECT_TRUE(std::isnan(st.ci95_low));
}

TEST(Summarize, CountsARunWithoutTheMetricAsNotPassed) {
  // GIVEN four runs of a scenario: two PASS, one FAIL with a value, one that ended before scoring
  MetricSamples s;
  s.samples = {{1.0, "a", "PASS"}, {2.0, "b", "PASS"}, {9.0, "c", "FAIL"}};
  for (const char* v : {"PASS", "PASS", "FAIL", ""}) s.verdicts.add(v);
  // THEN the pass rate is 2 of 4, as campaign.json says (campaign::pass_rate)
  EXPECT_DOUBLE_EQ(summarize(s).pass_rate, 0.5);
}

MetricStats stats(double mean, double sd, std::size_t n) {
  MetricStats s;
  s.unit = "m";
  s.mean = mean, s.std = sd, s.n = n;
  return s;
}

TEST(CompareStatistics, FlagsOnlyChangesTheSpreadCannotExplain) {
  const MetricKey moved{"exp1", "hikz", "final_position_error"};
  const MetricKey same{"exp1", "eskf", "final_position_error"};
  const MetricKey single{"exp1", "ikz", "final_position_error"};
  const MetricKey only_b{"exp2", "ikz", "final_position_error"};
  const std::map<MetricKey, MetricStats> a{
      {moved, stats(0.20, 0.01, 10)}, {same, stats(0.005, 0.002, 10)}, {single, stats(0.5, 0, 1)}};
  const std::map<MetricKey, MetricStats> b{{moved, stats(0.10, 0.01, 10)},
                                           {same, stats(0.0052, 0.002, 10)},
                                           {single, stats(0.4, 0, 1)},
                                           {only_b, stats(0.3, 0.1, 3)}};
  const auto rows = compare_statistics(a, b);
  ASSERT_EQ(rows.size(), 4u);
  std::map<MetricKey, ComparisonRow> by;
  for (const auto& r : rows) by[r.key] = r;
  EXPECT_EQ(by[moved].significance, Significance::kSignificant);
  EXPECT_NEAR(by[moved].change, -0.10, 1e-12);
  EXPECT_NEAR(by[moved].relative_change, -0.5, 1e-12);
  EXPECT_EQ(by[same].significance, Significance::kNotSignificant);
  EXPECT_EQ(by[single].significance, Significance::kUndetermined);
  EXPECT_FALSE(by[only_b].a.has_value());
  EXPECT_EQ(by[only_b].significance, Significance::kUndetermined);

  CompareOptions only;
  only.significant_only = true;
  EXPECT_EQ(compare_statistics(a, b, only).size(), 1u);
  const std::string text = comparison_text(rows, {});
  EXPECT_NE(text.find("Welch"), std::string::npos);
  EXPECT_NE(text.find("-50%"), std::string::npos);
  const auto j = comparison_json(rows, {}, "A", "B");
  EXPECT_EQ(j["schema"], "hikz-rig/comparison");
  EXPECT_EQ(j["rows"].size(), 4u);
}

}  // namespace
}  // namespace rig::report
