// Statistics of a campaign: summary definitions against hand-computed values, the confidence
// interval's coverage on simulated samples, the paired improvement, and the shard plan.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <set>

#include "rig/campaign/campaign.h"
#include "rig/campaign/statistics.h"
#include "rig/report/statistics.h"

using namespace rig::campaign;

TEST(CampaignStatistics, QuantilesInterpolateBetweenOrderStatisticsLikeNumpy) {
  // GIVEN 1..5 (numpy.percentile([1,2,3,4,5], [5,25,50,75,95]) = 1.2, 2, 3, 4, 4.8)
  const std::vector<double> v = {1, 2, 3, 4, 5};
  EXPECT_DOUBLE_EQ(quantile_of_sorted(v, 0.05), 1.2);
  EXPECT_DOUBLE_EQ(quantile_of_sorted(v, 0.25), 2.0);
  EXPECT_DOUBLE_EQ(quantile_of_sorted(v, 0.50), 3.0);
  EXPECT_DOUBLE_EQ(quantile_of_sorted(v, 0.95), 4.8);
  // and between two values: numpy.percentile([10, 20], 30) = 13
  EXPECT_DOUBLE_EQ(quantile_of_sorted({10, 20}, 0.30), 13.0);
}

TEST(CampaignStatistics, StudentTQuantileMatchesPublishedTables) {
  // t(0.975) for 1, 4, 29 degrees of freedom (any statistics table), and the normal limit.
  EXPECT_NEAR(student_t_975(1), 12.7062, 1e-4);
  EXPECT_NEAR(student_t_975(4), 2.7764, 1e-4);
  EXPECT_NEAR(student_t_975(29), 2.0452, 1e-4);
  EXPECT_NEAR(student_t_975(1e7), 1.95996, 1e-4);
}

TEST(CampaignStatistics, SummaryOfASmallSampleFollowsTheDefinitions) {
  const auto s = summarize({5, 1, 4, 2, 3});
  EXPECT_EQ(s.n, 5u);
  EXPECT_DOUBLE_EQ(*s.mean, 3.0);
  EXPECT_DOUBLE_EQ(*s.std, std::sqrt(2.5));  // sum of squares 10 over n - 1 = 4
  EXPECT_DOUBLE_EQ(*s.median, 3.0);
  EXPECT_DOUBLE_EQ(*s.min, 1.0);
  EXPECT_DOUBLE_EQ(*s.max, 5.0);
  const double half = 2.776445105 * std::sqrt(2.5) / std::sqrt(5.0);
  EXPECT_NEAR(*s.ci95_low, 3.0 - half, 1e-8);
  EXPECT_NEAR(*s.ci95_high, 3.0 + half, 1e-8);
}

TEST(CampaignStatistics, OneValueHasNoSpreadAndNoIntervalAndNoneHasNothing) {
  const auto one = summarize({0.25});
  EXPECT_EQ(one.n, 1u);
  EXPECT_DOUBLE_EQ(*one.mean, 0.25);
  EXPECT_DOUBLE_EQ(*one.p95, 0.25);
  EXPECT_FALSE(one.std.has_value());
  EXPECT_FALSE(one.ci95_low.has_value());
  const auto none = summarize({});
  EXPECT_EQ(none.n, 0u);
  EXPECT_FALSE(none.mean.has_value());
}

TEST(CampaignStatistics, TheIntervalCoversTheTrueMeanNinetyFivePercentOfTheTime) {
  // GIVEN 4000 samples of 10 normal values with mean 2 (a fixed seed)
  std::mt19937_64 rng(7);
  std::normal_distribution<double> d(2.0, 0.5);
  int covered = 0;
  constexpr int kTrials = 4000;
  for (int t = 0; t < kTrials; ++t) {
    std::vector<double> v(10);
    for (double& x : v) x = d(rng);
    const auto s = summarize(v);
    covered += *s.ci95_low <= 2.0 && 2.0 <= *s.ci95_high;
  }
  // THEN the coverage is 95 % within 4 binomial standard deviations (sqrt(.95 .05 / 4000) = 0.0034)
  EXPECT_NEAR(static_cast<double>(covered) / kTrials, 0.95, 4 * 0.0034);
}

TEST(CampaignStatistics, PairedImprovementIsTheBaselinesMagnitudeMinusTheAlgorithmsPerSeed) {
  // GIVEN signed errors on three seeds: the algorithm is better on two, equal on one
  const auto p = paired_improvement({-1.0, 2.0, 3.0}, {2.0, -2.0, 5.0});
  EXPECT_EQ(p.n, 3u);
  EXPECT_DOUBLE_EQ(*p.mean_improvement, 1.0);  // d = {1, 0, 2}
  EXPECT_EQ(p.wins, 2u);
  const double half = student_t_975(2) * 1.0 / std::sqrt(3.0);  // std of {1, 0, 2} is 1
  EXPECT_NEAR(*p.ci95_low, 1.0 - half, 1e-12);
  EXPECT_NEAR(*p.ci95_high, 1.0 + half, 1e-12);
}

TEST(CampaignPlan, ShardsAreDisjointCoverThePlanAndMixScenarios) {
  const auto all = plan_runs(3, 7, std::nullopt);
  ASSERT_EQ(all.size(), 21u);
  std::set<std::pair<std::size_t, int>> seen;
  for (int i = 0; i < 4; ++i) {
    const auto part = plan_runs(3, 7, Shard{i, 4});
    EXPECT_GE(part.size(), 5u);
    EXPECT_LE(part.size(), 6u);
    std::set<std::size_t> scenarios;
    for (const auto& p : part) {
      EXPECT_TRUE(seen.insert({p.scenario_index, p.repetition}).second) << "run in two shards";
      scenarios.insert(p.scenario_index);
    }
    EXPECT_EQ(scenarios.size(), 3u);
  }
  EXPECT_EQ(seen.size(), all.size());
}

TEST(CampaignPlan, ShardAndPairTextsAreCheckedWithTheReason) {
  EXPECT_EQ(parse_shard("2/5").index, 2);
  EXPECT_EQ(parse_shard("2/5").count, 5);
  for (const char* bad : {"5/5", "-1/3", "1", "a/b", "1/0", "1/2x"})
    EXPECT_THROW(parse_shard(bad), CampaignError) << bad;
  EXPECT_EQ(parse_pair("hikz:ikz"), (AlgorithmPair{"hikz", "ikz"}));
  EXPECT_THROW(parse_pair("hikz"), CampaignError);
  EXPECT_THROW(parse_pair(":ikz"), CampaignError);
}

namespace {
rig::record::RunRecord record(const std::string& scenario, int rep, const std::string& outcome,
                              double ikz, double hikz, const char* hikz_verdict) {
  using rig::scoring::Verdict;
  rig::record::RunRecord r;
  r.scenario.name = scenario;
  r.repetition = rep;
  r.outcome = outcome;
  if (outcome == "ERROR") return r;
  auto& algorithms = r.algorithms.emplace();
  const auto metric = [](double v, const char* unit, Verdict verdict) {
    return rig::record::metric_record(v, unit, std::nullopt, std::nullopt, verdict);
  };
  algorithms["ikz"].metrics["final_position_error"] = metric(ikz, "m", Verdict::kNotJudged);
  algorithms["hikz"].metrics["final_position_error"] =
      metric(hikz, "m", rig::record::verdict_from_string(hikz_verdict).value());
  algorithms["hikz"].metrics["final_roll_deg"] = metric(1.0, "deg", Verdict::kNotJudged);
  return r;
}
}  // namespace

TEST(CampaignStatistics, PassRateCountsEveryRunAndPairsOnlyErrorMetrics) {
  // GIVEN four runs of one scenario: two pass, one fails, one ended in ERROR
  const std::vector<rig::record::RunRecord> recs = {
      record("s", 0, "PASS", 0.4, 0.1, "PASS"), record("s", 1, "FAIL", 0.3, 0.5, "FAIL"),
      record("s", 2, "PASS", 0.2, 0.1, "PASS"), record("s", 3, "ERROR", 0, 0, "")};
  const auto st = compute_statistics({"s"}, recs, {});
  const rig::record::StatisticEntry* hikz = nullptr;
  const rig::record::StatisticEntry* ikz = nullptr;
  for (const auto& s : st.statistics) {
    if (s.metric != "final_position_error") continue;
    (s.algorithm == "hikz" ? hikz : ikz) = &s;
  }
  ASSERT_TRUE(hikz && ikz);
  EXPECT_EQ(hikz->n, 3u);
  EXPECT_DOUBLE_EQ(hikz->pass_rate.value(), 0.5);  // 2 of 4 runs
  EXPECT_FALSE(ikz->pass_rate.has_value());        // no limit on ikz
  EXPECT_EQ(hikz->unit, "m");
  // THEN the default pair is hikz against ikz, on the error metric only
  ASSERT_EQ(st.paired.size(), 1u);
  const auto& p = st.paired[0];
  EXPECT_EQ(p.algorithm, "hikz");
  EXPECT_EQ(p.baseline, "ikz");
  EXPECT_EQ(p.metric, "final_position_error");
  EXPECT_EQ(p.n, 3u);
  EXPECT_EQ(p.wins, 2u);
  EXPECT_NEAR(p.mean_improvement.value(), (0.3 - 0.2 + 0.1) / 3.0, 1e-15);
}

/// Two-sided tail probability of Student's t by Simpson integration of its density, an oracle
/// independent of Boost's incomplete beta function.
static double t_two_sided_by_quadrature(double t, double df) {
  const double c =
      std::exp(std::lgamma((df + 1) / 2) - std::lgamma(df / 2)) / std::sqrt(df * std::numbers::pi);
  auto pdf = [&](double x) { return c * std::pow(1 + x * x / df, -(df + 1) / 2); };
  const int n = 200000;
  const double h = std::abs(t) / n;
  double sum = pdf(0) + pdf(std::abs(t));
  for (int i = 1; i < n; ++i) sum += (i % 2 ? 4 : 2) * pdf(i * h);
  return 1.0 - 2.0 * sum * h / 3;
}

TEST(WelchTTest, EqualSizesAndSpreadsGiveThePooledDegreesOfFreedom) {
  // n = 6 per side and equal spreads: df = 2 (n - 1) = 10. The table value t(0.975, 10) =
  // 2.228139 must then give p = 0.05.
  const double sd = 1.0, n = 6;
  const double diff = 2.228139 * std::sqrt(2 * sd * sd / n);
  const WelchTest w = welch_t_test(0.0, sd, 6, diff, sd, 6);
  ASSERT_TRUE(w.defined);
  EXPECT_NEAR(w.df, 10.0, 1e-12);
  EXPECT_NEAR(w.t, 2.228139, 1e-9);
  EXPECT_NEAR(w.p_two_sided, 0.05, 1e-6);
}

TEST(WelchTTest, UnequalSpreadsMatchTheSatterthwaiteFormulaAndTheDensityIntegral) {
  // a: n 5, sd 0.5; b: n 12, sd 2.0.
  const double va = 0.25 / 5, vb = 4.0 / 12;
  const double df = (va + vb) * (va + vb) / (va * va / 4 + vb * vb / 11);
  const WelchTest w = welch_t_test(10.0, 0.5, 5, 11.5, 2.0, 12);
  ASSERT_TRUE(w.defined);
  EXPECT_NEAR(w.t, 1.5 / std::sqrt(va + vb), 1e-12);
  EXPECT_NEAR(w.df, df, 1e-12);
  EXPECT_NEAR(w.p_two_sided, t_two_sided_by_quadrature(w.t, w.df), 1e-7);
}

TEST(WelchTTest, IsUndefinedWithOneRunOrNoSpread) {
  EXPECT_FALSE(welch_t_test(1, 1, 1, 2, 1, 5).defined);
  EXPECT_FALSE(welch_t_test(1, 0, 5, 2, 0, 5).defined);
}

TEST(CampaignStatistics, TheReportRecomputesEveryFieldOfACampaignEntryFromTheRecords) {
  // GIVEN the records of one scenario: runs that pass and fail, one ERROR, one metric without a
  // limit, five numeric values so that every field is defined
  std::vector<rig::record::RunRecord> recs;
  const double ikz[] = {0.4, 0.3, 0.2, 0.35, 0.25, 0.0}, hikz[] = {0.1, 0.5, 0.1, 0.15, 0.12, 0.0};
  const char* verdicts[] = {"PASS", "FAIL", "PASS", "PASS", "FAIL", ""};
  for (int k = 0; k < 6; ++k)
    recs.push_back(record("s", k, k == 5 ? "ERROR" : verdicts[k], ikz[k], hikz[k], verdicts[k]));
  // WHEN campaign.json's entries are computed, and the report summarizes the same records itself
  const auto campaign_side = compute_statistics({"s"}, recs, {});
  rig::report::ResultSet set;
  for (std::size_t k = 0; k < recs.size(); ++k)
    set.runs.push_back({"run-" + std::to_string(k), {}, recs[k], ""});
  const auto samples = rig::report::collect_samples(set);
  // THEN every field of every entry is the same number (or both undefined)
  ASSERT_FALSE(campaign_side.statistics.empty());
  for (const auto& e : campaign_side.statistics) {
    const rig::report::MetricKey key{e.scenario, e.algorithm, e.metric};
    ASSERT_TRUE(samples.count(key)) << key.algorithm << " " << key.metric;
    const rig::report::MetricStats r = rig::report::summarize(samples.at(key));
    EXPECT_EQ(e.n, r.n);
    EXPECT_EQ(e.unit, r.unit);
    const std::tuple<const char*, std::optional<double>, double> fields[] = {
        {"mean", e.mean, r.mean},
        {"std", e.std, r.std},
        {"median", e.median, r.median},
        {"p05", e.p05, r.p05},
        {"p25", e.p25, r.p25},
        {"p75", e.p75, r.p75},
        {"p95", e.p95, r.p95},
        {"min", e.min, r.min},
        {"max", e.max, r.max},
        {"ci95_low", e.ci95_low, r.ci95_low},
        {"ci95_high", e.ci95_high, r.ci95_high},
        {"pass_rate", e.pass_rate, r.pass_rate}};
    for (const auto& [name, campaign_value, value] : fields) {
      if (!campaign_value) {
        EXPECT_TRUE(std::isnan(value)) << key.algorithm << " " << key.metric << " " << name;
      } else {
        EXPECT_DOUBLE_EQ(*campaign_value, value)
            << key.algorithm << " " << key.metric << " " << name;
      }
    }
  }
  // AND the pass rate counts the ERROR run as not passed: 3 of 6
  const auto& h = rig::report::summarize(samples.at({"s", "hikz", "final_position_error"}));
  EXPECT_DOUBLE_EQ(h.pass_rate, 0.5);
}
