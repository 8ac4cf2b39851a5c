#pragma once
// Statistics of repeated runs: the summary of one metric over the repetitions of a scenario and
// the paired comparison of two algorithms on the same seeds. Pure functions on numbers; the
// definitions are in docs/campaign.md.
#include <cstddef>
#include <optional>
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

/// Paired improvement of an algorithm over a baseline on metrics where a smaller magnitude is
/// better: for each seed d_i = |baseline_i| - |algorithm_i|, positive when the algorithm is better.
struct PairedSummary {
  std::size_t n = 0;
  std::optional<double> mean_improvement, ci95_low, ci95_high;
  std::size_t wins = 0;  ///< seeds with d_i > 0
};

/// `algorithm[i]` and `baseline[i]` come from the same run (same seed); both vectors have the
/// same length.
PairedSummary paired_improvement(const std::vector<double>& algorithm, const std::vector<double>& baseline);

}  // namespace rig::campaign
