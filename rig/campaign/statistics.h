#pragma once
// Statistics of repeated runs, the one place they are defined (docs/campaign.md, "Statistics"):
// the summary of one metric over the repetitions of a scenario, its pass rate, the paired
// comparison of two algorithms on the same seeds, and Welch's test between two sets of runs.
// Pure functions on numbers. `campaign.json`, the report and `rig compare` all use them.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace rig::campaign {

/// Summary of a sample. Fields that need more values than the sample has are empty: std and the
/// confidence interval need n >= 2, everything else n >= 1.
struct SampleSummary {
  std::size_t n = 0;
  std::optional<double> mean, std, median, p05, p25, p75, p95, min, max;
  std::optional<double> ci95_low, ci95_high;  ///< Student-t interval for the mean
};

/// Quantile p in [0, 1] of an ascending, non-empty sample, interpolating linearly between order
/// statistics at h = (n - 1) p (Hyndman and Fan's definition 7, numpy's and R's default).
double quantile_of_sorted(const std::vector<double>& sorted, double p);

/// The 97.5 % quantile of Student's t distribution with `dof` >= 1 degrees of freedom.
double student_t_975(double dof);

/// Mean, sample standard deviation (n - 1), median, 5/25/75/95 % quantiles, extremes and the 95 %
/// confidence interval of the mean, mean -+ t(0.975, n - 1) s / sqrt(n). Values are summed in
/// the order given, so the same sample in the same order gives bit-identical results.
SampleSummary summarize(const std::vector<double>& values);

/// The verdicts of one metric over a scenario's runs, counted for its pass rate.
struct VerdictCount {
  std::size_t runs = 0;    ///< every run of the scenario, whether it has the metric or not
  std::size_t passed = 0;  ///< runs whose verdict is PASS
  std::size_t judged = 0;  ///< runs whose verdict is PASS, FAIL or MISSING
  /// One run's verdict on the metric ("" when the run has none: it ended before scoring).
  void add(const std::string& verdict);
};

/// The pass rate: passed / runs. Every run of the scenario counts, one that ended before producing
/// the metric (ERROR) or produced no value (null) too: it did not pass. Undefined (empty) when no
/// run judged the metric (it has no limit).
std::optional<double> pass_rate(const VerdictCount& count);

/// Paired improvement of an algorithm over a baseline on metrics where a smaller magnitude is
/// better: for each seed d_i = |baseline_i| - |algorithm_i|, positive when the algorithm is better.
struct PairedSummary {
  std::size_t n = 0;
  std::optional<double> mean_improvement, ci95_low, ci95_high;
  std::size_t wins = 0;  ///< seeds with d_i > 0
};

/// `algorithm[i]` and `baseline[i]` come from the same run (same seed); both vectors have the
/// same length.
PairedSummary paired_improvement(const std::vector<double>& algorithm,
                                 const std::vector<double>& baseline);

/// Welch's unequal-variance t-test of mean_b - mean_a.
struct WelchTest {
  bool defined = false;  ///< needs n >= 2 on both sides and a nonzero pooled standard error
  double t = 0, df = 0, p_two_sided = 1;
};
WelchTest welch_t_test(double mean_a, double std_a, std::size_t n_a, double mean_b, double std_b,
                       std::size_t n_b);

}  // namespace rig::campaign
