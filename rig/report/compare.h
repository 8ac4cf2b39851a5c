#pragma once
// `rig compare A B`: what changed between two result sets (campaigns or folders of runs), per
// scenario, algorithm and metric, with Welch's t-test for the difference of the means.
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "rig/report/statistics.h"

namespace rig::report {

enum class Significance {
  kSignificant,     ///< Welch p < alpha
  kNotSignificant,  ///< Welch p >= alpha
  kUndetermined,    ///< fewer than 2 runs on a side, zero spread on both, or missing on a side
};
const char* to_string(Significance s);

struct ComparisonRow {
  MetricKey key;
  std::string unit;
  std::optional<MetricStats> a, b;  ///< absent when the set has no such metric
  double change = 0;                ///< mean_b - mean_a
  double relative_change = 0;       ///< change / |mean_a| (NaN when mean_a is 0)
  campaign::WelchTest welch;
  Significance significance = Significance::kUndetermined;
};

struct CompareOptions {
  double alpha = 0.05;
  bool significant_only = false;  ///< keep only rows with a significant change
};

/// One row per key present in either table, in key order.
std::vector<ComparisonRow> compare_statistics(const std::map<MetricKey, MetricStats>& a,
                                              const std::map<MetricKey, MetricStats>& b,
                                              const CompareOptions& options = {});

/// Fixed-width text table, a Markdown table, and JSON (schema "hikz-rig/comparison", 1).
std::string comparison_text(const std::vector<ComparisonRow>& rows, const CompareOptions& o);
std::string comparison_markdown(const std::vector<ComparisonRow>& rows, const CompareOptions& o);
nlohmann::json comparison_json(const std::vector<ComparisonRow>& rows, const CompareOptions& o,
                               const std::string& label_a, const std::string& label_b);

}  // namespace rig::report
