#pragma once
// Distributions of run metrics per scenario, algorithm and metric: computed from the run records
// themselves, or taken from a campaign's campaign.json where one covers them, and Welch's t-test
// between two of them (`rig compare`).
#include <compare>
#include <map>
#include <string>
#include <vector>

#include "rig/report/result_set.h"

namespace rig::report {

struct MetricKey {
  std::string scenario, algorithm, metric;
  auto operator<=>(const MetricKey&) const = default;
};

/// One run's value of one metric.
struct MetricSample {
  double value = 0.0;
  std::string run_id;
  std::string verdict;  ///< PASS, FAIL, NOT_JUDGED, MISSING
};

struct MetricSamples {
  std::string unit;
  std::vector<MetricSample> samples;       ///< runs with a numeric value, in run-id order
  std::vector<std::string> null_run_ids;  ///< runs where the value is null (undefined)
};

/// Every numeric metric of every run, by (scenario, algorithm, metric).
std::map<MetricKey, MetricSamples> collect_samples(const ResultSet& set);

struct MetricStats {
  std::string unit;
  std::size_t n = 0;
  double mean = 0, std = 0, median = 0, p05 = 0, p25 = 0, p75 = 0, p95 = 0, min = 0, max = 0;
  double ci95_low = 0, ci95_high = 0;  ///< Student-t interval of the mean (n >= 2, else = mean)
  double pass_rate = 0;                ///< PASS / judged runs; NaN when no run was judged
  std::vector<std::string> run_ids;    ///< the runs behind the numbers
  /// Where the numbers come from: "records" (computed here) or
  /// "<campaign dir>/campaign.json:statistics[i]".
  std::string source;
};

/// Quantile p in [0, 1] of sorted values, linear interpolation between order statistics
/// (Hyndman and Fan's type 7, numpy's default).
double quantile_sorted(const std::vector<double>& sorted, double p);

/// Summary of the samples (std is the sample standard deviation, n - 1).
MetricStats summarize(const MetricSamples& samples);

/// The statistics table of a result set: every key of collect_samples(), summarized from the
/// records, except keys that one campaign's campaign.json covers and whose runs all belong to
/// that campaign: for those the campaign's numbers are used (the run ids still come from the
/// records). A campaign whose n disagrees with the records found adds a warning.
std::map<MetricKey, MetricStats> statistics_table(const ResultSet& set,
                                                  std::vector<std::string>* warnings = nullptr);

/// Welch's unequal-variance t-test of mean_b - mean_a.
struct WelchTest {
  bool defined = false;  ///< needs n >= 2 on both sides and a nonzero pooled standard error
  double t = 0, df = 0, p_two_sided = 1;
};
WelchTest welch_t_test(double mean_a, double std_a, std::size_t n_a, double mean_b, double std_b,
                       std::size_t n_b);

}  // namespace rig::report
