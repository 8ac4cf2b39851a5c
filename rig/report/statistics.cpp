#include "rig/report/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace rig::report {

std::map<MetricKey, MetricSamples> collect_samples(const ResultSet& set) {
  std::map<MetricKey, MetricSamples> out;
  std::map<std::string, std::vector<const RunEntry*>> runs_of;  // by scenario
  for (const auto& run : set.runs) {
    const auto& rec = run.record;
    const std::string& scenario = rec.scenario.name;
    runs_of[scenario].push_back(&run);
    for (const auto& [alg, entry] : algorithms_of(rec)) {
      for (const auto& [name, m] : entry.metrics) {
        auto& s = out[{scenario, alg, name}];
        if (s.unit.empty()) s.unit = m.unit;
        if (m.value) {
          s.samples.push_back({*m.value, run.run_id, scoring::to_string(m.verdict)});
        } else {
          s.null_run_ids.push_back(run.run_id);
        }
      }
    }
  }
  // The pass rate counts every run of the scenario, one without the metric too
  // (campaign::pass_rate).
  for (auto& [key, samples] : out) {
    for (const RunEntry* run : runs_of[key.scenario]) {
      const record::MetricRecord* m = run->record.metric(key.algorithm, key.metric);
      samples.verdicts.add(m ? scoring::to_string(m->verdict) : std::string());
    }
  }
  return out;
}

MetricStats summarize(const MetricSamples& samples) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const auto or_nan = [](const std::optional<double>& v) { return v ? *v : kNaN; };
  MetricStats st;
  st.unit = samples.unit;
  st.source = "records";
  std::vector<double> v;
  for (const auto& s : samples.samples) {
    v.push_back(s.value);
    st.run_ids.push_back(s.run_id);
  }
  const campaign::SampleSummary sum = campaign::summarize(v);
  st.n = sum.n;
  st.mean = or_nan(sum.mean), st.std = or_nan(sum.std), st.median = or_nan(sum.median);
  st.p05 = or_nan(sum.p05), st.p25 = or_nan(sum.p25), st.p75 = or_nan(sum.p75),
  st.p95 = or_nan(sum.p95);
  st.min = or_nan(sum.min), st.max = or_nan(sum.max);
  st.ci95_low = or_nan(sum.ci95_low), st.ci95_high = or_nan(sum.ci95_high);
  st.pass_rate = or_nan(campaign::pass_rate(samples.verdicts));
  return st;
}

namespace {

double number_or_nan(const std::optional<double>& v) {
  return v ? *v : std::numeric_limits<double>::quiet_NaN();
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
    const auto& stats = c.manifest.statistics;
    for (std::size_t i = 0; i < stats.size(); ++i) {
      const record::StatisticEntry& e = stats[i];
      const MetricKey key{e.scenario, e.algorithm, e.metric};
      const auto it = table.find(key);
      std::vector<std::string> run_ids;
      bool only_this_campaign = true;
      if (it != table.end()) {
        run_ids = it->second.run_ids;
        for (const auto& id : run_ids) only_this_campaign &= campaign_of_run[id] == c.campaign_id;
      }
      if (!only_this_campaign) continue;  // mixed with other runs: the records' numbers stand
      MetricStats st;
      st.unit = e.unit;
      st.n = e.n;
      st.mean = number_or_nan(e.mean), st.std = number_or_nan(e.std);
      st.median = number_or_nan(e.median);
      st.p05 = number_or_nan(e.p05), st.p25 = number_or_nan(e.p25);
      st.p75 = number_or_nan(e.p75), st.p95 = number_or_nan(e.p95);
      st.min = number_or_nan(e.min), st.max = number_or_nan(e.max);
      st.ci95_low = number_or_nan(e.ci95_low), st.ci95_high = number_or_nan(e.ci95_high);
      st.pass_rate = number_or_nan(e.pass_rate);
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

}  // namespace rig::report
