#include "rig/commands/history.h"

#include <fmt/core.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>

#include "rig/campaign/statistics.h"
#include "rig/results/history_plot.h"
#include "rig/results/results_db.h"
#include "rig/run/run_writer.h"

namespace rig::commands {

namespace {

namespace fs = std::filesystem;

struct HistoryArgs {
  std::string db = "results/results.sqlite";
  results::HistoryQuery query;
  std::string by = "firmware";
  std::string svg;
  std::string csv;
  bool table = false;
};

std::string group_of(const results::HistoryPoint& p, const std::string& by) {
  if (by == "software") return p.software_version;
  if (by == "campaign") return p.campaign_id.empty() ? "(rig run)" : p.campaign_id;
  if (by == "rig") return p.rig;
  return p.firmware_version.empty() ? "(no firmware: " + p.rig + ")" : p.firmware_version;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string num(const std::optional<double>& v) {
  return v ? fmt::format("{:.6g}", *v) : std::string("-");
}

int history(const HistoryArgs& a) {
  if (!fs::exists(a.db)) {
    std::cerr << "rig history: no results database at " << a.db
              << " (runs and campaigns write it; see --db)\n";
    return 2;
  }
  results::ResultsDb db(a.db);
  const auto points = db.history(a.query);
  const auto& q = a.query;
  if (points.empty()) {
    std::cerr << "rig history: no runs of " << q.scenario << " with " << q.algorithm << " "
              << q.metric << " in " << a.db << "\n";
    return 1;
  }
  std::vector<std::optional<double>> values;
  std::vector<std::string> groups;
  for (const auto& p : points) {
    values.push_back(p.value);
    groups.push_back(group_of(p, a.by));
  }
  const std::string unit = points.back().unit;
  const std::string title = fmt::format("{} {} on {} ({}), last {} runs", q.algorithm, q.metric,
                                        q.scenario, unit, points.size());
  fmt::print("{}\n{} .. {}\n", title, points.front().started_utc, points.back().started_utc);
  const std::string line = results::sparkline(values);
  constexpr std::size_t kWidth = 100;
  for (std::size_t i = 0; i < line.size(); i += kWidth)
    fmt::print("  {}\n", line.substr(i, kWidth));

  // One row per group, in the order the groups first appear.
  std::vector<std::string> order;
  std::map<std::string, std::vector<double>> by_group;
  std::map<std::string, std::pair<std::size_t, std::size_t>> pass;  // passed, judged
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!by_group.count(groups[i])) order.push_back(groups[i]);
    auto& g = by_group[groups[i]];
    if (points[i].value) g.push_back(*points[i].value);
    if (points[i].verdict == "PASS" || points[i].verdict == "FAIL") {
      pass[groups[i]].second++;
      pass[groups[i]].first += points[i].verdict == "PASS";
    }
  }
  // the group column as wide as its longest label (two firmwares' names are ~45 characters),
  // within reason: a label longer than 64 is cut
  std::size_t width = std::max<std::size_t>(28, a.by.size());
  for (const auto& g : order) width = std::max(width, std::min<std::size_t>(g.size(), 64));
  fmt::print("{:<{}} {:>5} {:>12} {:>12} {:>12} {:>12} {:>12} {:>6}\n", a.by, width, "n", "mean",
             "std", "median", "min", "max", "pass");
  for (const auto& g : order) {
    const auto s = campaign::summarize(by_group[g]);
    const auto [passed, judged] = pass[g];
    fmt::print("{:<{}} {:>5} {:>12} {:>12} {:>12} {:>12} {:>12} {:>6}\n", g.substr(0, 64), width,
               s.n, num(s.mean), num(s.std), num(s.median), num(s.min), num(s.max),
               judged ? fmt::format("{:.0f}%", 100.0 * static_cast<double>(passed) /
                                                   static_cast<double>(judged))
                      : "-");
  }
  if (a.table) {
    fmt::print("\n{:<48} {:<20} {:>12} {:<10} {}\n", "run", "started", "value", "verdict", a.by);
    for (std::size_t i = 0; i < points.size(); ++i)
      fmt::print("{:<48} {:<20} {:>12} {:<10} {}\n", points[i].run_id, points[i].started_utc,
                 num(points[i].value), points[i].verdict, groups[i]);
  }
  if (!a.csv.empty()) {
    std::string out =
        "run_id,started_utc,scenario,algorithm,metric,value,unit,verdict,rig,software_version,"
        "firmware_version,campaign_id,seed\n";
    for (const auto& p : points)
      out +=
          fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}\n", csv_field(p.run_id),
                      p.started_utc, csv_field(p.scenario), csv_field(q.algorithm),
                      csv_field(q.metric), p.value ? fmt::format("{:.17g}", *p.value) : "",
                      csv_field(p.unit), p.verdict, csv_field(p.rig), csv_field(p.software_version),
                      csv_field(p.firmware_version), csv_field(p.campaign_id), p.seed);
    io::write_file_atomically(a.csv, out);
    fmt::print("csv: {}\n", a.csv);
  }
  if (!a.svg.empty()) {
    io::write_file_atomically(a.svg, results::svg_chart(values, groups, title, unit));
    fmt::print("svg: {}\n", a.svg);
  }
  return 0;
}
}  // namespace

void add_history_command(CLI::App& app) {
  auto a = std::make_shared<HistoryArgs>();
  auto* cmd = app.add_subcommand("history",
                                 "how a metric changed over past runs (from the results database)");
  cmd->add_option("--scenario,-s", a->query.scenario, "scenario name (e.g. exp1_x_plus)")
      ->required();
  cmd->add_option("--algorithm,-a", a->query.algorithm, "algorithm (e.g. hikz)")->required();
  cmd->add_option("--metric,-m", a->query.metric, "metric (e.g. final_position_error)")->required();
  cmd->add_option("--last", a->query.last, "the most recent N runs (0: all)")
      ->capture_default_str();
  cmd->add_option("--rig", a->query.rig, "only runs on this rig");
  cmd->add_option("--by", a->by, "group the table by firmware, software, campaign or rig")
      ->check(CLI::IsMember({"firmware", "software", "campaign", "rig"}))
      ->capture_default_str();
  cmd->add_option("--db", a->db, "results database")->capture_default_str();
  cmd->add_option("--svg", a->svg, "write a chart of the values to FILE");
  cmd->add_option("--csv", a->csv, "write the values to FILE");
  cmd->add_flag("--table", a->table, "list every run");
  cmd->callback([a] {
    const int rc = history(*a);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace rig::commands
