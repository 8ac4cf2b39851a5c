#include "rig/report/statistics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "rig/report/compare.h"

namespace rig::report {
namespace {

TEST(Quantile, MatchesLinearInterpolationBetweenOrderStatistics) {
  // numpy.quantile([1, 2, 3, 4], [0, .05, .25, .5, .75, .95, 1]) (type 7), by hand:
  // h = p (n - 1); x[floor h] + frac(h) (x[floor h + 1] - x[floor h]).
  const std::vector<double> v{1, 2, 3, 4};
  EXPECT_DOUBLE_EQ(quantile_sorted(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(quantile_sorted(v, 0.05), 1.15);
  EXPECT_DOUBLE_EQ(quantile_sorted(v, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(quantile_sorted(v, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile_sorted(v, 0.95), 3.85);
  EXPECT_DOUBLE_EQ(quantile_sorted(v, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(quantile_sorted({7.0}, 0.3), 7.0);
}

TEST(Summarize, GivesSampleStatisticsAndTheStudentTIntervalOfTheMean) {
  MetricSamples s;
  s.unit = "m";
  for (double v : {2.0, 4.0, 4.0, 4.0, 5.0})
    s.samples.push_back({v, "run-" + std::to_string(s.samples.size()), "PASS"});
  s.samples.back().verdict = "FAIL";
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

TEST(Summarize, WithNoJudgedRunHasNoPassRate) {
  MetricSamples s;
  s.samples = {{1.0, "a", "NOT_JUDGED"}};
  const MetricStats st = summarize(s);
  EXPECT_TRUE(std::isnan(st.pass_rate));
  EXPECT_DOUBLE_EQ(st.ci95_low, 1.0);
  EXPECT_DOUBLE_EQ(st.std, 0.0);
}

/// Two-sided tail probability of Student's t by Simpson integration of its density, an oracle
/// independent of Boost's incomplete beta function.
double t_two_sided_by_quadrature(double t, double df) {
  const double c = std::exp(std::lgamma((df + 1) / 2) - std::lgamma(df / 2)) /
                   std::sqrt(df * std::numbers::pi);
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
