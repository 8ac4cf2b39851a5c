#include "rig/report/compare.h"

#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "rig/report/svg_plot.h"

namespace rig::report {

const char* to_string(Significance s) {
  switch (s) {
    case Significance::kSignificant:
      return "yes";
    case Significance::kNotSignificant:
      return "no";
    case Significance::kUndetermined:
      break;
  }
  return "n/a";
}

std::vector<ComparisonRow> compare_statistics(const std::map<MetricKey, MetricStats>& a,
                                              const std::map<MetricKey, MetricStats>& b,
                                              const CompareOptions& options) {
  std::set<MetricKey> keys;
  for (const auto& [k, v] : a) keys.insert(k);
  for (const auto& [k, v] : b) keys.insert(k);
  std::vector<ComparisonRow> rows;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto& k : keys) {
    ComparisonRow r;
    r.key = k;
    if (const auto it = a.find(k); it != a.end() && it->second.n > 0) r.a = it->second;
    if (const auto it = b.find(k); it != b.end() && it->second.n > 0) r.b = it->second;
    r.unit = r.a ? r.a->unit : (r.b ? r.b->unit : "");
    r.change = r.relative_change = nan;
    if (r.a && r.b) {
      r.change = r.b->mean - r.a->mean;
      r.relative_change = r.a->mean != 0 ? r.change / std::abs(r.a->mean) : nan;
      r.welch = campaign::welch_t_test(r.a->mean, r.a->std, r.a->n, r.b->mean, r.b->std, r.b->n);
      if (r.welch.defined)
        r.significance = r.welch.p_two_sided < options.alpha ? Significance::kSignificant
                                                             : Significance::kNotSignificant;
    }
    if (options.significant_only && r.significance != Significance::kSignificant) continue;
    rows.push_back(std::move(r));
  }
  return rows;
}

namespace {

std::string num(double v, int digits = 4) {
  return std::isfinite(v) ? format_number(v, digits) : "-";
}

std::string mean_text(const std::optional<MetricStats>& s) {
  return s ? num(s->mean) + " (n=" + std::to_string(s->n) + ")" : "-";
}

std::string percent(double rel) { return std::isfinite(rel) ? num(100 * rel, 3) + "%" : "-"; }

const char* kMethod =
    "significance: Welch's t-test (unequal variances, Welch-Satterthwaite df), two-sided";

}  // namespace

std::string comparison_text(const std::vector<ComparisonRow>& rows, const CompareOptions& o) {
  std::vector<std::vector<std::string>> cells;
  cells.push_back({"scenario", "algorithm", "metric", "unit", "mean A", "mean B", "change",
                   "change %", "p", "significant"});
  for (const auto& r : rows)
    cells.push_back({r.key.scenario, r.key.algorithm, r.key.metric, r.unit, mean_text(r.a),
                     mean_text(r.b), num(r.change), percent(r.relative_change),
                     r.welch.defined ? num(r.welch.p_two_sided, 3) : "-",
                     to_string(r.significance)});
  std::vector<std::size_t> width(cells.front().size(), 0);
  for (const auto& row : cells)
    for (std::size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  std::ostringstream out;
  for (const auto& row : cells) {
    std::string line;
    for (std::size_t c = 0; c < row.size(); ++c) {
      line += row[c] + std::string(width[c] - row[c].size() + (c + 1 < row.size() ? 2 : 0), ' ');
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out << line << '\n';
  }
  out << kMethod << ", alpha " << num(o.alpha) << "; change = mean B - mean A\n";
  return out.str();
}

std::string comparison_markdown(const std::vector<ComparisonRow>& rows, const CompareOptions& o) {
  std::ostringstream out;
  out << "| scenario | algorithm | metric | unit | mean A | mean B | change | change % | p | "
         "significant |\n|---|---|---|---|---:|---:|---:|---:|---:|---|\n";
  for (const auto& r : rows)
    out << "| " << r.key.scenario << " | " << r.key.algorithm << " | " << r.key.metric << " | "
        << r.unit << " | " << mean_text(r.a) << " | " << mean_text(r.b) << " | " << num(r.change)
        << " | " << percent(r.relative_change) << " | "
        << (r.welch.defined ? num(r.welch.p_two_sided, 3) : "-") << " | "
        << to_string(r.significance) << " |\n";
  out << "\n" << kMethod << ", alpha " << num(o.alpha) << "; change = mean B - mean A.\n";
  return out.str();
}

nlohmann::json comparison_json(const std::vector<ComparisonRow>& rows, const CompareOptions& o,
                               const std::string& label_a, const std::string& label_b) {
  auto finite_or_null = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
  };
  auto side = [&](const std::optional<MetricStats>& s) {
    if (!s) return nlohmann::json();
    return nlohmann::json{{"n", s->n},
                          {"mean", finite_or_null(s->mean)},
                          {"std", finite_or_null(s->std)},
                          {"ci95_low", finite_or_null(s->ci95_low)},
                          {"ci95_high", finite_or_null(s->ci95_high)},
                          {"source", s->source},
                          {"run_ids", s->run_ids}};
  };
  nlohmann::json out{{"schema", "hikz-rig/comparison"},
                     {"schema_version", 1},
                     {"a", label_a},
                     {"b", label_b},
                     {"method", kMethod},
                     {"alpha", o.alpha},
                     {"rows", nlohmann::json::array()}};
  for (const auto& r : rows) {
    nlohmann::json row{{"scenario", r.key.scenario},
                       {"algorithm", r.key.algorithm},
                       {"metric", r.key.metric},
                       {"unit", r.unit},
                       {"a", side(r.a)},
                       {"b", side(r.b)},
                       {"change", finite_or_null(r.change)},
                       {"relative_change", finite_or_null(r.relative_change)},
                       {"significant", to_string(r.significance)}};
    if (r.welch.defined)
      row["welch"] = {{"t", r.welch.t}, {"df", r.welch.df}, {"p", r.welch.p_two_sided}};
    out["rows"].push_back(std::move(row));
  }
  return out;
}

}  // namespace rig::report
