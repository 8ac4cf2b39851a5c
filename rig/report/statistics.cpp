#include "rig/report/statistics.h"

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>
#include <set>

namespace rig::report {

std::map<MetricKey, MetricSamples> collect_samples(const ResultSet& set) {
  std::map<MetricKey, MetricSamples> out;
  for (const auto& run : set.runs) {
    const auto& rec = run.record;
    const std::string scenario =
        rec.contains("scenario") ? rec["scenario"].value("name", std::string()) : std::string();
    for (const auto& [alg, entry] : object_member(rec, "algorithms").items()) {
      for (const auto& [name, m] : object_member(entry, "metrics").items()) {
        if (!m.is_object()) continue;
        auto& s = out[{scenario, alg, name}];
        if (s.unit.empty()) s.unit = m.value("unit", std::string());
        const auto v = m.find("value");
        if (v != m.end() && v->is_number()) {
          s.samples.push_back({v->get<double>(), run.run_id, m.value("verdict", std::string())});
        } else {
          s.null_run_ids.push_back(run.run_id);
        }
      }
    }
  }
  return out;
}

double quantile_sorted(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double h = p * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

MetricStats summarize(const MetricSamples& samples) {
  MetricStats st;
  st.unit = samples.unit;
  st.source = "records";
  std::vector<double> v;
  std::size_t judged = 0, passed = 0;
  for (const auto& s : samples.samples) {
    v.push_back(s.value);
    st.run_ids.push_back(s.run_id);
    if (s.verdict == "PASS" || s.verdict == "FAIL" || s.verdict == "MISSING") ++judged;
    if (s.verdict == "PASS") ++passed;
  }
  st.n = v.size();
  st.pass_rate = judged > 0 ? static_cast<double>(passed) / static_cast<double>(judged)
                            : std::numeric_limits<double>::quiet_NaN();
  if (v.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    st.mean = st.std = st.median = st.p05 = st.p25 = st.p75 = st.p95 = st.min = st.max = nan;
    st.ci95_low = st.ci95_high = nan;
    return st;
  }
  const double n = static_cast<double>(v.size());
  double sum = 0;
  for (double x : v) sum += x;
  st.mean = sum / n;
  double ss = 0;
  for (double x : v) ss += (x - st.mean) * (x - st.mean);
  st.std = v.size() > 1 ? std::sqrt(ss / (n - 1)) : 0.0;
  std::sort(v.begin(), v.end());
  st.min = v.front(), st.max = v.back();
  st.median = quantile_sorted(v, 0.5);
  st.p05 = quantile_sorted(v, 0.05), st.p25 = quantile_sorted(v, 0.25);
  st.p75 = quantile_sorted(v, 0.75), st.p95 = quantile_sorted(v, 0.95);
  st.ci95_low = st.ci95_high = st.mean;
  if (v.size() > 1) {
    const boost::math::students_t dist(n - 1);
    const double half = boost::math::quantile(boost::math::complement(dist, 0.025)) * st.std /
                        std::sqrt(n);
    st.ci95_low = st.mean - half, st.ci95_high = st.mean + half;
  }
  return st;
}

namespace {

double number_or_nan(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>()
                                          : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

std::map<MetricKey, MetricStats> statistics_table(const ResultSet& set,
                                                  std::vector<std::string>* warnings) {
  const auto samples = collect_samples(set);
  std::map<MetricKey, MetricStats> table;
  for (const auto& [key, s] : samples) table[key] = summarize(s);

  std::map<std::string, std::string> campaign_of_run;
  for (const auto& r : set.runs) campaign_of_run[r.run_id] = r.campaign_id;
  for (const auto& c : set.campaigns) {
    const auto stats = c.json.value("statistics", nlohmann::json::array());
    for (std::size_t i = 0; i < stats.size(); ++i) {
      const auto& e = stats[i];
      if (!e.is_object()) continue;
      const MetricKey key{e.value("scenario", std::string()), e.value("algorithm", std::string()),
                          e.value("metric", std::string())};
      const auto it = table.find(key);
      std::vector<std::string> run_ids;
      bool only_this_campaign = true;
      if (it != table.end()) {
        run_ids = it->second.run_ids;
        for (const auto& id : run_ids) only_this_campaign &= campaign_of_run[id] == c.campaign_id;
      }
      if (!only_this_campaign) continue;  // mixed with other runs: the records' numbers stand
      MetricStats st;
      st.unit = e.value("unit", std::string());
      st.n = e.value("n", std::size_t{0});
      st.mean = number_or_nan(e, "mean"), st.std = number_or_nan(e, "std");
      st.median = number_or_nan(e, "median");
      st.p05 = number_or_nan(e, "p05"), st.p25 = number_or_nan(e, "p25");
      st.p75 = number_or_nan(e, "p75"), st.p95 = number_or_nan(e, "p95");
      st.min = number_or_nan(e, "min"), st.max = number_or_nan(e, "max");
      st.ci95_low = number_or_nan(e, "ci95_low"), st.ci95_high = number_or_nan(e, "ci95_high");
      st.pass_rate = number_or_nan(e, "pass_rate");
      st.run_ids = run_ids;
      st.source = (c.dir / "campaign.json").string() + ":statistics[" + std::to_string(i) + "]";
      if (warnings != nullptr && st.n != run_ids.size())
        warnings->push_back(st.source + ": n = " + std::to_string(st.n) + " but " +
                            std::to_string(run_ids.size()) + " run records hold " + key.scenario +
                            "/" + key.algorithm + "/" + key.metric);
      table[key] = std::move(st);
    }
  }
  return table;
}

WelchTest welch_t_test(double mean_a, double std_a, std::size_t n_a, double mean_b, double std_b,
                       std::size_t n_b) {
  WelchTest w;
  if (n_a < 2 || n_b < 2) return w;
  const double va = std_a * std_a / static_cast<double>(n_a);
  const double vb = std_b * std_b / static_cast<double>(n_b);
  const double se2 = va + vb;
  if (!(se2 > 0) || !std::isfinite(se2) || !std::isfinite(mean_a) || !std::isfinite(mean_b))
    return w;
  w.defined = true;
  w.t = (mean_b - mean_a) / std::sqrt(se2);
  // Welch-Satterthwaite degrees of freedom.
  w.df = se2 * se2 /
         (va * va / static_cast<double>(n_a - 1) + vb * vb / static_cast<double>(n_b - 1));
  const boost::math::students_t dist(w.df);
  w.p_two_sided = 2.0 * boost::math::cdf(boost::math::complement(dist, std::abs(w.t)));
  return w;
}

}  // namespace rig::report
