#pragma once
// The report's table of statistics per scenario, algorithm and metric: computed from the run
// records themselves, or taken from a campaign's campaign.json where one covers them. The
// statistics are the campaign's (rig/campaign/statistics.h, one definition of each).
#include <compare>
#include <map>
#include <string>
#include <vector>

#include "rig/campaign/statistics.h"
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
  std::vector<MetricSample> samples;      ///< runs with a numeric value, in run-id order
  std::vector<std::string> null_run_ids;  ///< runs where the value is null (undefined)
  campaign::VerdictCount verdicts;        ///< over every run of the scenario, for the pass rate
};

/// Every numeric metric of every run, by (scenario, algorithm, metric).
std::map<MetricKey, MetricSamples> collect_samples(const ResultSet& set);

struct MetricStats {
  std::string unit;
  std::size_t n = 0;
  double mean = 0, std = 0, median = 0, p05 = 0, p25 = 0, p75 = 0, p95 = 0, min = 0, max = 0;
  /// NaN where campaign::summarize leaves a value empty: std and the interval need n >= 2.
  double ci95_low = 0, ci95_high = 0;  ///< Student-t interval of the mean
  double pass_rate = 0;                ///< campaign::pass_rate; NaN when no run was judged
  std::vector<std::string> run_ids;    ///< the runs behind the numbers
  /// Where the numbers come from: "records" (computed here) or
  /// "<campaign dir>/campaign.json:statistics[i]".
  std::string source;
};

/// The samples summarized by campaign::summarize, with their pass rate and run ids.
MetricStats summarize(const MetricSamples& samples);

/// The statistics table of a result set: every key of collect_samples(), summarized from the
/// records, except keys that one campaign's campaign.json covers and whose runs all belong to
/// that campaign: for those the campaign's numbers are used (the run ids still come from the
/// records). A campaign whose n disagrees with the records found adds a warning.
std::map<MetricKey, MetricStats> statistics_table(const ResultSet& set,
                                                  std::vector<std::string>* warnings = nullptr);

}  // namespace rig::report
