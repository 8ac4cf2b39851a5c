#include "rig/report/report_writer.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "hikz/spectrum.h"
#include "rig/report/run_series.h"
#include "rig/report/statistics.h"
#include "rig/report/svg_plot.h"
#include "rig/run/run_writer.h"

namespace rig::report {

namespace fs = std::filesystem;

DisplayUnit display_unit(const std::string& unit) {
  if (unit == "m") return {"mm", 1e3};
  if (unit == "rad") return {"mrad", 1e3};
  return {unit.empty() ? "1" : unit, 1.0};
}

namespace {

constexpr double kRadToDeg = 57.29577951308232;

// ---------------------------------------------------------------------------------------------
// Document model: tables and figures, rendered to HTML and Markdown side by side.

/// One table cell and where its number comes from.
struct Cell {
  std::string text;
  std::string field;                 ///< record.json (or campaign.json) field
  std::vector<std::string> run_ids;  ///< the run(s) the number comes from
  std::string source;                ///< "records", a campaign.json entry, a file column
  std::optional<double> value;       ///< the number as recorded (SI)
  std::string stat;                  ///< mean, std, ... for aggregates
};

struct Table {
  std::string id, title, caption;
  std::vector<std::string> columns;
  std::vector<std::vector<Cell>> rows;
};

struct Figure {
  std::string id, title, caption, svg, csv;
};

std::string csv_quote(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

/// Text for report.md: '<', '>' and '&' as entities, so that markup from a record (a scenario
/// name, a device's error text) is shown as text by Markdown viewers, which pass HTML through.
std::string md_text(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

/// A Markdown table cell: md_text with '|' escaped.
std::string md_escape(const std::string& s) {
  std::string out;
  for (char c : md_text(s)) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? sep : "") + v[i];
  return out;
}

/// Keeps a name usable in ids and file names.
std::string slug(const std::string& s) {
  std::string out;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_' || c == '.';
    out += ok ? c : '_';
  }
  return out;
}

class Document {
 public:
  Document(fs::path out, std::string title) : out_(std::move(out)), title_(std::move(title)) {
    fs::create_directories(out_ / "figures");
    fs::create_directories(out_ / "data");
  }

  void heading(int level, const std::string& id, const std::string& title) {
    html_ << "<h" << level << " id=\"" << xml_escape(id) << "\">" << xml_escape(title) << "</h"
          << level << ">\n";
    md_ << std::string(static_cast<std::size_t>(level), '#') << ' ' << md_text(title) << "\n\n";
    if (level <= 3) toc_.push_back({level, id, title});
  }

  void paragraph(const std::string& text) {
    html_ << "<p>" << xml_escape(text) << "</p>\n";
    md_ << md_text(text) << "\n\n";
  }

  void list(const std::vector<std::string>& items, const std::string& cls = "") {
    if (items.empty()) return;
    html_ << "<ul" << (cls.empty() ? "" : " class=\"" + cls + "\"") << ">\n";
    for (const auto& i : items) {
      html_ << "<li>" << xml_escape(i) << "</li>\n";
      md_ << "- " << md_text(i) << "\n";
    }
    html_ << "</ul>\n";
    md_ << "\n";
  }

  void open_details(const std::string& summary) {
    html_ << "<details><summary>" << xml_escape(summary) << "</summary>\n";
  }
  void close_details() { html_ << "</details>\n"; }

  void table(const Table& t) {
    const std::string csv_name = "data/" + t.id + ".csv";
    html_ << "<figure class=\"table\" id=\"" << xml_escape(t.id) << "\"><figcaption><b>"
          << xml_escape(t.title) << "</b> " << xml_escape(t.caption) << " <a href=\""
          << xml_escape(csv_name) << "\">CSV</a></figcaption>\n<table>\n<thead><tr>";
    for (const auto& c : t.columns) html_ << "<th>" << xml_escape(c) << "</th>";
    html_ << "</tr></thead>\n<tbody>\n";
    md_ << "**" << md_text(t.title) << "** " << md_text(t.caption) << "\n\n|";
    for (const auto& c : t.columns) md_ << ' ' << md_escape(c) << " |";
    md_ << "\n|";
    for (std::size_t i = 0; i < t.columns.size(); ++i) md_ << (i < 2 ? "---|" : "---:|");
    md_ << "\n";
    std::ostringstream csv;
    csv << "table,row,column,text,value,stat,field,source,run_ids\n";
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      html_ << "<tr>";
      md_ << '|';
      for (std::size_t c = 0; c < t.rows[r].size(); ++c) {
        const Cell& cell = t.rows[r][c];
        html_ << "<td";
        if (cell.run_ids.size() == 1) html_ << " data-run=\"" << xml_escape(cell.run_ids[0]) << '"';
        if (cell.run_ids.size() > 1)
          html_ << " data-runs=\"" << xml_escape(join(cell.run_ids, " ")) << '"';
        if (!cell.field.empty()) html_ << " data-field=\"" << xml_escape(cell.field) << '"';
        if (!cell.stat.empty()) html_ << " data-stat=\"" << xml_escape(cell.stat) << '"';
        if (!cell.source.empty()) html_ << " data-source=\"" << xml_escape(cell.source) << '"';
        if (cell.value) html_ << " data-value=\"" << format_number(*cell.value, 17) << '"';
        if (cell.value || !cell.field.empty()) {
          html_ << " title=\"" << xml_escape(trace_text(cell)) << '"';
        }
        html_ << '>' << xml_escape(cell.text) << "</td>";
        md_ << ' ' << md_escape(cell.text) << " |";
        csv << csv_quote(t.id) << ',' << r + 1 << ','
            << csv_quote(c < t.columns.size() ? t.columns[c] : "") << ',' << csv_quote(cell.text)
            << ',' << (cell.value ? format_number(*cell.value, 17) : "") << ','
            << csv_quote(cell.stat) << ',' << csv_quote(cell.field) << ','
            << csv_quote(cell.source) << ',' << csv_quote(join(cell.run_ids, " ")) << '\n';
      }
      html_ << "</tr>\n";
      md_ << '\n';
    }
    html_ << "</tbody></table></figure>\n";
    md_ << "\nEvery cell with its run ids and record field: [" << csv_name << "](" << csv_name
        << ").\n\n";
    run::write_file_atomically(out_ / csv_name, csv.str());
    ++tables_, ++csv_files_;
  }

  void figure(const Figure& f) {
    const std::string svg_name = "figures/" + f.id + ".svg";
    const std::string csv_name = "data/" + f.id + ".csv";
    html_ << "<figure class=\"plot\" id=\"fig-" << xml_escape(f.id) << "\">\n"
          << f.svg << "<figcaption>" << xml_escape(f.caption) << " <a href=\""
          << xml_escape(svg_name) << "\">SVG</a> <a href=\"" << xml_escape(csv_name)
          << "\">CSV</a></figcaption></figure>\n";
    md_ << "![" << md_text(f.title) << "](" << svg_name << ")\n\n" << md_text(f.caption) << " Data: [" << csv_name
        << "](" << csv_name << ").\n\n";
    run::write_file_atomically(out_ / svg_name, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n" + f.svg);
    run::write_file_atomically(out_ / csv_name, f.csv);
    ++figures_, ++csv_files_;
  }

  void warning(const std::string& text) {
    html_ << "<p class=\"warning\">" << xml_escape(text) << "</p>\n";
    md_ << "> **warning:** " << md_text(text) << "\n\n";
  }

  ReportSummary finish() {
    std::ostringstream h;
    h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>"
      << xml_escape(title_) << "</title>\n<style>\n" << kCss << "</style>\n</head>\n<body>\n"
      << "<nav id=\"toc\"><h2>Contents</h2>\n<ul>\n";
    for (const auto& e : toc_)
      h << "<li class=\"toc" << e.level << "\"><a href=\"#" << xml_escape(e.id) << "\">"
        << xml_escape(e.title) << "</a></li>\n";
    h << "</ul></nav>\n<main>\n<h1>" << xml_escape(title_) << "</h1>\n"
      << html_.str() << "</main>\n</body>\n</html>\n";
    ReportSummary s;
    s.html = out_ / "report.html";
    s.markdown = out_ / "report.md";
    run::write_file_atomically(s.html, h.str());
    run::write_file_atomically(s.markdown, "# " + title_ + "\n\n" + md_.str());
    s.figures = figures_, s.tables = tables_, s.csv_files = csv_files_;
    return s;
  }

 private:
  struct TocEntry {
    int level;
    std::string id, title;
  };

  static std::string trace_text(const Cell& c) {
    std::string t = c.field;
    if (!c.stat.empty()) t = c.stat + " of " + t;
    if (!c.source.empty()) t += " (" + c.source + ")";
    if (!c.run_ids.empty())
      t += c.run_ids.size() == 1 ? "; run " + c.run_ids[0]
                                 : "; " + std::to_string(c.run_ids.size()) + " runs";
    return t;
  }

  static constexpr const char* kCss = R"(body{font-family:sans-serif;margin:0;color:#111;background:#fff}
nav#toc{position:fixed;top:0;left:0;bottom:0;width:250px;overflow-y:auto;background:#f4f4f4;border-right:1px solid #ccc;padding:8px;font-size:12px;box-sizing:border-box}
nav#toc ul{list-style:none;padding-left:0;margin:0}
nav#toc li.toc3{padding-left:12px}
nav#toc a{color:#124;text-decoration:none}
main{margin-left:260px;padding:8px 16px;max-width:1000px}
h1{font-size:22px}h2{font-size:18px;border-bottom:1px solid #ccc;margin-top:28px}h3{font-size:15px;margin-top:20px}
table{border-collapse:collapse;font-size:12px;margin:4px 0 12px 0}
th,td{border:1px solid #ccc;padding:2px 6px;text-align:right;white-space:nowrap}
th{background:#eee}td:first-child,td:nth-child(2){text-align:left}
figure{margin:8px 0 16px 0}figcaption{font-size:12px;color:#333;max-width:900px}
.warning{color:#8a1f11;background:#fbeae5;padding:4px}
details>summary{cursor:pointer;font-size:13px;margin:4px 0}
svg.figure{display:block}
)";

  fs::path out_;
  std::string title_;
  std::ostringstream html_, md_;
  std::vector<TocEntry> toc_;
  std::size_t figures_ = 0, tables_ = 0, csv_files_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Helpers over records.

const std::vector<std::string> kPreferredOrder = {"strapdown", "ikz", "ikz_cf", "hikz", "eskf", "shm"};

std::vector<std::string> ordered(std::set<std::string> names) {
  std::vector<std::string> out;
  for (const auto& n : kPreferredOrder)
    if (names.erase(n)) out.push_back(n);
  out.insert(out.end(), names.begin(), names.end());
  return out;
}

std::string scenario_of(const RunEntry& r) {
  return r.record.contains("scenario") ? r.record["scenario"].value("name", std::string()) : "";
}

std::string cell_number(double v, const DisplayUnit& u) {
  return std::isfinite(v) ? format_number(v * u.factor, 4) : "";
}

Cell value_cell(double v, const DisplayUnit& u, std::string field, std::vector<std::string> runs,
                std::string source, std::string stat) {
  Cell c;
  c.text = cell_number(v, u);
  if (std::isfinite(v)) c.value = v;
  c.field = std::move(field), c.run_ids = std::move(runs), c.source = std::move(source);
  c.stat = std::move(stat);
  return c;
}

Cell text_cell(std::string text, std::string field = "", std::vector<std::string> runs = {}) {
  Cell c;
  c.text = std::move(text), c.field = std::move(field), c.run_ids = std::move(runs);
  return c;
}

std::string json_text(const nlohmann::json& j) {
  if (j.is_string()) return j.get<std::string>();
  if (j.is_null()) return "";
  return j.dump();
}

// ---------------------------------------------------------------------------------------------
// Sections.

void overview_section(Document& doc, const ResultSet& set, const ReportOptions& opt,
                      const std::vector<std::string>& warnings) {
  doc.heading(2, "overview", "Overview");
  std::set<std::string> scenarios;
  for (const auto& r : set.runs) scenarios.insert(scenario_of(r));
  doc.paragraph(std::to_string(set.runs.size()) + " runs of " + std::to_string(scenarios.size()) +
                " scenarios, " + std::to_string(set.campaigns.size()) + " campaigns. Inputs: " +
                join(opt.inputs, ", ") + ".");
  doc.paragraph(
      "Every number traces to a run record: each table cell carries the run id(s) and the "
      "record.json field it comes from (data-run/data-runs and data-field attributes, shown on "
      "hover) and its CSV in data/ lists them; each figure's series names its run and file "
      "column, and its CSV carries the run id.");
  for (const auto& w : warnings) doc.warning(w);
  for (const auto& c : set.campaigns) {
    doc.paragraph("Campaign " + c.campaign_id + " (" + (c.dir / "campaign.json").string() +
                  "): state " + c.json.value("state", std::string("?")) + ", started " +
                  c.json.value("started_utc", std::string("?")) + ", finished " +
                  c.json.value("finished_utc", std::string("?")) + ", " +
                  std::to_string(c.json.value("runs", nlohmann::json::array()).size()) +
                  " runs listed.");
  }
  Table t;
  t.id = "table-runs";
  t.title = "Runs.";
  t.caption = "One row per run record.";
  t.columns = {"run id", "scenario", "repetition", "seed", "outcome", "reason", "rig", "campaign"};
  for (const auto& r : set.runs) {
    const auto& rec = r.record;
    const std::vector<std::string> id{r.run_id};
    t.rows.push_back({text_cell(r.run_id, "run_id", id),
                      text_cell(scenario_of(r), "scenario.name", id),
                      text_cell(json_text(rec.value("repetition", nlohmann::json())), "repetition", id),
                      text_cell(json_text(rec.value("seed", nlohmann::json())), "seed", id),
                      text_cell(rec.value("outcome", std::string()), "outcome", id),
                      text_cell(rec.value("reason", std::string()), "reason", id),
                      text_cell(rec.contains("rig") ? rec["rig"].value("kind", std::string()) : "",
                                "rig.kind", id),
                      text_cell(r.campaign_id)});
  }
  doc.table(t);
}

/// A reference number and where it sits.
struct Reference {
  std::string scenario, source, algorithm, metric, unit, run_id;
  double value = 0;
  std::size_t index = 0;  ///< position in record.json's references
};

void references_section(Document& doc, const ResultSet& set,
                        const std::map<MetricKey, MetricStats>& stats) {
  // The first record of each scenario that carries a reference speaks for it.
  std::map<std::string, std::vector<Reference>> by_source;
  std::set<std::tuple<std::string, std::string, std::string, std::string>> seen;
  for (const auto& r : set.runs) {
    const auto refs = r.record.value("references", nlohmann::json::array());
    for (std::size_t i = 0; i < refs.size(); ++i) {
      const auto& e = refs[i];
      if (!e.is_object() || !e.contains("value") || !e["value"].is_number()) continue;
      Reference ref{scenario_of(r),
                    e.value("source", std::string()),
                    e.value("algorithm", std::string()),
                    e.value("metric", std::string()),
                    e.value("unit", std::string()),
                    r.run_id,
                    e["value"].get<double>(),
                    i};
      if (!seen.insert({ref.scenario, ref.source, ref.algorithm, ref.metric}).second) continue;
      by_source[ref.source].push_back(ref);
    }
  }
  doc.heading(2, "references", "Published numbers beside ours");
  if (by_source.empty()) {
    doc.paragraph("No run record carries references.");
    return;
  }
  doc.paragraph(
      "Each table gathers the records' references from one source (the thesis's tables 4.1-4.4) "
      "and puts our distribution over runs beside them: mean ± sample standard deviation over "
      "the runs (one value when there is one run), in the unit of the row.");
  std::size_t k = 0;
  for (const auto& [source, refs] : by_source) {
    ++k;
    std::set<std::pair<std::string, std::string>> rows;  // scenario, metric
    std::set<std::string> ref_algs, our_algs;
    for (const auto& ref : refs) rows.insert({ref.scenario, ref.metric}), ref_algs.insert(ref.algorithm);
    for (const auto& [key, st] : stats)
      if (rows.count({key.scenario, key.metric}) && st.n > 0) our_algs.insert(key.algorithm);
    const auto ours = ordered(our_algs), theirs = ordered(ref_algs);
    Table t;
    t.id = "table-ref-" + std::to_string(k);
    t.title = source + " and ours.";
    t.caption = "Columns \"ours\" are mean ± std over n runs; \"" + source +
                "\" columns are the published values.";
    t.columns = {"scenario", "metric", "unit", "n"};
    for (const auto& a : ours) t.columns.push_back("ours: " + a);
    for (const auto& a : theirs) t.columns.push_back(source + ": " + a);
    for (const auto& [scenario, metric] : rows) {
      std::string unit;
      std::size_t n = 0;
      for (const auto& ref : refs)
        if (ref.scenario == scenario && ref.metric == metric) unit = ref.unit;
      for (const auto& a : ours) {
        const auto it = stats.find({scenario, a, metric});
        if (it != stats.end()) n = std::max(n, it->second.n), unit = unit.empty() ? it->second.unit : unit;
      }
      const DisplayUnit du = display_unit(unit);
      std::vector<Cell> row{text_cell(scenario), text_cell(metric), text_cell(du.label),
                            text_cell(std::to_string(n))};
      for (const auto& a : ours) {
        const auto it = stats.find({scenario, a, metric});
        if (it == stats.end() || it->second.n == 0) {
          row.push_back(text_cell(""));
          continue;
        }
        const auto& st = it->second;
        Cell c = value_cell(st.mean, display_unit(st.unit), metric_field(a, metric), st.run_ids,
                            st.source, "mean");
        if (st.n > 1) c.text += " ± " + cell_number(st.std, display_unit(st.unit));
        if (st.unit != unit && !unit.empty()) c.text += " " + display_unit(st.unit).label;
        row.push_back(c);
      }
      for (const auto& a : theirs) {
        const auto it = std::find_if(refs.begin(), refs.end(), [&](const Reference& r) {
          return r.scenario == scenario && r.metric == metric && r.algorithm == a;
        });
        if (it == refs.end()) {
          row.push_back(text_cell(""));
          continue;
        }
        row.push_back(value_cell(it->value, display_unit(it->unit),
                                 "references[" + std::to_string(it->index) + "].value",
                                 {it->run_id}, source, ""));
      }
      t.rows.push_back(std::move(row));
    }
    doc.table(t);
  }
}

/// The metrics a scenario is judged or compared by: those its references and limits name,
/// else the first of a list that fits the scenario's kind.
std::vector<std::string> headline_metrics(const std::string& scenario, const ResultSet& set,
                                          const std::map<MetricKey, MetricStats>& stats) {
  std::set<std::string> names;
  for (const auto& r : set.runs) {
    if (scenario_of(r) != scenario) continue;
    for (const auto& e : r.record.value("references", nlohmann::json::array()))
      if (e.is_object()) names.insert(e.value("metric", std::string()));
    for (const auto& [alg, a] : object_member(r.record, "algorithms").items())
      for (const auto& [m, v] : object_member(a, "metrics").items())
        if (v.is_object() && ((v.contains("min") && !v["min"].is_null()) ||
                              (v.contains("max") && !v["max"].is_null())))
          names.insert(m);
  }
  for (const char* m : {"peak_to_peak_error_1", "max_abs_yaw_error_turns", "final_position_error"}) {
    bool present = false;
    for (const auto& [key, st] : stats) present |= key.scenario == scenario && key.metric == m && st.n > 0;
    if (present) {
      names.insert(m);
      break;
    }
  }
  names.erase("");
  return {names.begin(), names.end()};
}

void distributions_section(Document& doc, const ResultSet& set,
                           const std::map<MetricKey, MetricStats>& stats) {
  doc.heading(2, "distributions", "Distributions over runs");
  doc.paragraph(
      "Per scenario: box plots of the metrics the scenario is judged or compared by (box p25-p75, "
      "line at the median, whiskers p05-p95, one point per run), then every metric's statistics. "
      "Statistics come from the run records, or from campaign.json where a campaign covers them "
      "(the source column says which). CI95 is the Student-t interval of the mean.");
  const auto samples = collect_samples(set);
  std::set<std::string> scenarios;
  for (const auto& [key, st] : stats) scenarios.insert(key.scenario);
  for (const auto& scenario : scenarios) {
    doc.heading(3, "dist-" + slug(scenario), scenario);
    for (const auto& metric : headline_metrics(scenario, set, stats)) {
      BoxPlot bp;
      bp.id = "dist-" + slug(scenario) + "-" + slug(metric);
      std::string unit;
      std::ostringstream csv;
      csv << "run_id,scenario,algorithm,metric,unit,value,field\n";
      std::set<std::string> algs;
      for (const auto& [key, st] : stats)
        if (key.scenario == scenario && key.metric == metric && st.n > 0) algs.insert(key.algorithm);
      for (const auto& a : ordered(algs)) {
        const auto& st = stats.at({scenario, a, metric});
        unit = st.unit;
        const DisplayUnit du = display_unit(st.unit);
        BoxGroup g;
        g.name = a;
        g.source = metric_field(a, metric);
        g.p05 = st.p05 * du.factor, g.p25 = st.p25 * du.factor, g.median = st.median * du.factor;
        g.p75 = st.p75 * du.factor, g.p95 = st.p95 * du.factor;
        const auto it = samples.find({scenario, a, metric});
        if (it != samples.end()) {
          for (const auto& s : it->second.samples) {
            g.values.push_back(s.value * du.factor);
            g.run_ids.push_back(s.run_id);
            csv << s.run_id << ',' << csv_quote(scenario) << ',' << a << ',' << metric << ','
                << st.unit << ',' << format_number(s.value, 17) << ',' << g.source << '\n';
          }
        }
        bp.groups.push_back(std::move(g));
      }
      if (bp.groups.empty()) continue;
      const DisplayUnit du = display_unit(unit);
      bp.title = scenario + ": " + metric;
      bp.y_label = metric + " [" + du.label + "]";
      doc.figure({bp.id, bp.title,
                  bp.title + " over runs, per algorithm (record field algorithms.<algorithm>.metrics." +
                      metric + ".value; each point carries its run id).",
                  render_box_plot(bp), csv.str()});
    }
    Table t;
    t.id = "table-stats-" + slug(scenario);
    t.title = scenario + ": every metric.";
    t.caption = "Values in record units (SI).";
    t.columns = {"algorithm", "metric", "unit", "n", "mean", "std", "median", "p05", "p95",
                 "min", "max", "ci95 low", "ci95 high", "pass rate", "source"};
    for (const auto& [key, st] : stats) {
      if (key.scenario != scenario) continue;
      const DisplayUnit si{st.unit, 1.0};
      const std::string field = metric_field(key.algorithm, key.metric);
      std::vector<Cell> row{text_cell(key.algorithm), text_cell(key.metric), text_cell(st.unit),
                            text_cell(std::to_string(st.n), field, st.run_ids)};
      row.back().stat = "n";
      for (const auto& [name, v] :
           std::vector<std::pair<std::string, double>>{{"mean", st.mean}, {"std", st.std},
                                                       {"median", st.median}, {"p05", st.p05},
                                                       {"p95", st.p95}, {"min", st.min},
                                                       {"max", st.max}, {"ci95_low", st.ci95_low},
                                                       {"ci95_high", st.ci95_high},
                                                       {"pass_rate", st.pass_rate}})
        row.push_back(value_cell(v, si, field, st.run_ids, st.source, name));
      row.push_back(text_cell(st.source));
      t.rows.push_back(std::move(row));
    }
    doc.open_details("statistics of every metric (" + std::to_string(t.rows.size()) + " rows)");
    doc.table(t);
    doc.close_details();
  }
}

// ---------------------------------------------------------------------------------------------
// Per-run figures.

/// Wide CSV of series that share one x vector; long form (one row per point) otherwise.
std::string series_csv(const LinePlot& p, const std::string& x_name) {
  std::ostringstream o;
  bool shared = !p.series.empty();
  for (const auto& s : p.series) shared &= s.x == p.series.front().x;
  auto in_range = [&](double x) { return !p.x_range || (x >= p.x_range->first && x <= p.x_range->second); };
  if (shared) {
    o << "run_id," << x_name;
    for (const auto& s : p.series) o << ',' << csv_quote(s.name + " [" + s.source + "]");
    o << '\n';
    const auto& x = p.series.front().x;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!in_range(x[i])) continue;
      o << p.series.front().run_id << ',' << format_number(x[i], 10);
      for (const auto& s : p.series) o << ',' << (i < s.y.size() ? format_number(s.y[i], 9) : "");
      o << '\n';
    }
  } else {
    o << "run_id,series,source," << x_name << ",y\n";
    for (const auto& s : p.series)
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
        if (in_range(s.x[i]))
          o << s.run_id << ',' << csv_quote(s.name) << ',' << csv_quote(s.source) << ','
            << format_number(s.x[i], 10) << ',' << format_number(s.y[i], 9) << '\n';
  }
  return o.str();
}

std::vector<Band> step_bands(const nlohmann::json& rec) {
  std::vector<Band> bands;
  for (const auto& s : rec.value("steps", nlohmann::json::array())) {
    if (!s.is_object() || s.value("kind", std::string()) == "rest") continue;
    const std::string label = s.value("label", std::string());
    bands.push_back({s.value("start_s", 0.0), s.value("end_s", 0.0),
                     s.value("kind", std::string()) + (label.empty() ? "" : " " + label)});
  }
  return bands;
}

std::vector<double> scaled(const std::vector<double>& v, double f) {
  std::vector<double> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = v[i] * f;
  return out;
}

/// The estimate's column on the truth's time base (they normally share it sample for sample).
std::vector<double> on_truth_time(const SeriesFile& est, const std::string& col,
                                  const std::vector<double>& t_truth) {
  const auto& t = est.column("t");
  const auto& y = est.column(col);
  if (t == t_truth) return y;
  return interpolate(t, y, t_truth);
}

void run_section(Document& doc, const RunEntry& run, const ReportOptions& opt,
                 std::vector<std::string>& warnings) {
  const std::string rid = run.run_id;
  const std::string fid = "run-" + slug(rid);
  doc.heading(3, fid, "Run " + rid);
  const auto& rec = run.record;
  doc.paragraph("Scenario " + scenario_of(run) + ", repetition " +
                json_text(rec.value("repetition", nlohmann::json())) + ", seed " +
                json_text(rec.value("seed", nlohmann::json())) + ", outcome " +
                rec.value("outcome", std::string()) +
                (rec.value("reason", std::string()).empty() ? "" : " (" + rec["reason"].get<std::string>() + ")") +
                ", folder " + run.dir.string() + ".");

  // Every metric of this run, one column per algorithm.
  {
    Table t;
    t.id = "table-" + fid;
    t.title = "Metrics of run " + rid + ".";
    t.caption = "Values in display units (mm for m, mrad for rad).";
    std::set<std::string> algs, metric_names;
    std::map<std::string, std::string> units;
    for (const auto& [alg, a] : object_member(rec, "algorithms").items()) {
      algs.insert(alg);
      for (const auto& [m, v] : object_member(a, "metrics").items()) {
        metric_names.insert(m);
        if (v.is_object()) units[m] = v.value("unit", std::string());
      }
    }
    const auto alg_list = ordered(algs);
    t.columns = {"metric", "unit"};
    for (const auto& a : alg_list) t.columns.push_back(a);
    for (const auto& m : metric_names) {
      const DisplayUnit du = display_unit(units[m]);
      std::vector<Cell> row{text_cell(m), text_cell(du.label)};
      for (const auto& a : alg_list) {
        const auto& metrics = object_member(object_member(object_member(rec, "algorithms"), a), "metrics");
        const auto it = metrics.find(m);
        if (it == metrics.end() || !it->is_object() || !(*it)["value"].is_number()) {
          row.push_back(text_cell(it == metrics.end() ? "" : "null", it == metrics.end() ? "" : metric_field(a, m), {rid}));
          continue;
        }
        Cell c = value_cell((*it)["value"].get<double>(), du, metric_field(a, m), {rid}, "", "");
        const std::string verdict = it->value("verdict", std::string());
        if (verdict == "PASS" || verdict == "FAIL") c.text += " " + verdict;
        row.push_back(c);
      }
      t.rows.push_back(std::move(row));
    }
    if (!t.rows.empty()) doc.table(t);
  }

  RunSeries series;
  try {
    series = load_run_series(run, opt.algorithms);
  } catch (const ResultsError& e) {
    const std::string w = "run " + rid + ": figures not drawn: " + e.what();
    warnings.push_back(w);
    doc.warning(w);
    return;
  }
  const auto& t = series.truth.column("t");
  if (t.size() < 2) {
    doc.warning("run " + rid + ": the truth has fewer than two samples; no figures");
    return;
  }
  const auto bands = step_bands(rec);
  std::vector<std::string> algs;
  for (const auto& [a, f] : series.estimates) algs.push_back(a);
  {
    std::set<std::string> s(algs.begin(), algs.end());
    algs = ordered(s);
  }
  auto base_plot = [&](const std::string& id, const std::string& title, const std::string& y_label) {
    LinePlot p;
    p.id = fid + "-" + id;
    p.title = title;
    p.x_label = "t [s]";
    p.y_label = y_label;
    p.bands = bands;
    return p;
  };
  const std::string files_note = " Series: truth from truth.csv, each algorithm from its estimates_<algorithm>.csv (as recorded, before the scorer's heading alignment); shaded: commanded motion steps.";

  // Position and attitude per axis against the truth (thesis figs. 4.7-4.13).
  struct Quantity {
    std::string column, label, unit;
    double factor;
  };
  const std::vector<Quantity> quantities = {
      {"px", "north position p_x", "m", 1.0},      {"py", "east position p_y", "m", 1.0},
      {"pz", "down position p_z", "m", 1.0},       {"roll", "roll", "deg", kRadToDeg},
      {"pitch", "pitch", "deg", kRadToDeg},        {"yaw", "yaw", "deg", kRadToDeg}};
  for (const auto& q : quantities) {
    LinePlot p = base_plot(q.column, rid + ": " + q.label, q.label + " [" + q.unit + "]");
    p.series.push_back({"truth", t, scaled(series.truth.column(q.column), q.factor),
                        "truth.csv:" + q.column, rid, true});
    for (const auto& a : algs) {
      const auto& est = series.estimates.at(a);
      if (!est.has(q.column)) continue;
      p.series.push_back({a, t, scaled(on_truth_time(est, q.column, t), q.factor),
                          est.file + ":" + q.column, rid, false});
    }
    doc.figure({p.id, p.title, p.title + " of each algorithm against the commanded truth." + files_note,
                render_line_plot(p), series_csv(p, "t_s")});
  }

  // Error over time: position error norm and attitude error angle.
  {
    LinePlot pe = base_plot("position-error", rid + ": position error", "|p - p_truth| [m]");
    LinePlot ae = base_plot("attitude-error", rid + ": attitude error", "attitude error angle [deg]");
    const auto &tx = series.truth.column("px"), &ty = series.truth.column("py"), &tz = series.truth.column("pz");
    const auto &qw = series.truth.column("qw"), &qx = series.truth.column("qx"),
               &qy = series.truth.column("qy"), &qz = series.truth.column("qz");
    for (const auto& a : algs) {
      const auto& est = series.estimates.at(a);
      const auto ex = on_truth_time(est, "px", t), ey = on_truth_time(est, "py", t),
                 ez = on_truth_time(est, "pz", t);
      const auto ew = on_truth_time(est, "qw", t), eqx = on_truth_time(est, "qx", t),
                 eqy = on_truth_time(est, "qy", t), eqz = on_truth_time(est, "qz", t);
      std::vector<double> perr(t.size()), aerr(t.size());
      for (std::size_t i = 0; i < t.size(); ++i) {
        perr[i] = std::hypot(ex[i] - tx[i], ey[i] - ty[i], ez[i] - tz[i]);
        // Rotation angle between the two attitudes: 2 acos |<q_est, q_truth>|.
        const double dot = std::abs(ew[i] * qw[i] + eqx[i] * qx[i] + eqy[i] * qy[i] + eqz[i] * qz[i]);
        aerr[i] = 2.0 * std::acos(std::min(1.0, dot)) * kRadToDeg;
      }
      pe.series.push_back({a, t, perr, est.file + ":px,py,pz - truth.csv:px,py,pz", rid, false});
      ae.series.push_back({a, t, aerr, est.file + ":qw,qx,qy,qz vs truth.csv:qw,qx,qy,qz", rid, false});
    }
    if (!pe.series.empty()) {
      doc.figure({pe.id, pe.title, pe.title + ": distance between estimated and true position." + files_note,
                  render_line_plot(pe), series_csv(pe, "t_s")});
      doc.figure({ae.id, ae.title, ae.title + ": rotation angle between estimated and true attitude." + files_note,
                  render_line_plot(ae), series_csv(ae, "t_s")});
    }
  }

  // Zero-velocity (stance), zero-rate (still) and yaw-correction flags on the time axis.
  {
    FlagStrips fs_;
    fs_.id = fid + "-flags";
    fs_.title = rid + ": estimator flags";
    fs_.x_min = t.front(), fs_.x_max = t.back();
    std::ostringstream csv;
    csv << "run_id,row,source,t_on_s,t_off_s\n";
    FlagRow rest{"commanded rest", {}, "record.json:steps[kind=rest]", rid};
    for (const auto& s : rec.value("steps", nlohmann::json::array()))
      if (s.is_object() && s.value("kind", std::string()) == "rest")
        rest.intervals.emplace_back(s.value("start_s", 0.0), s.value("end_s", 0.0));
    fs_.rows.push_back(rest);
    for (const auto& a : algs) {
      const auto& est = series.estimates.at(a);
      for (const char* flag : {"stance", "still", "yaw_correction"}) {
        if (!est.has(flag)) continue;
        fs_.rows.push_back({a + " " + flag, flag_intervals(est.column("t"), est.column(flag)),
                            est.file + ":" + flag, rid});
      }
    }
    for (const auto& row : fs_.rows)
      for (const auto& [on, off] : row.intervals)
        csv << rid << ',' << csv_quote(row.name) << ',' << csv_quote(row.source) << ','
            << format_number(on, 10) << ',' << format_number(off, 10) << '\n';
    doc.figure({fs_.id, fs_.title,
                fs_.title + ": stance (zero velocity, ZUPT), still (zero rate, ZARUT) and "
                            "yaw_correction flags of each algorithm, and the commanded rests.",
                render_flag_strips(fs_), csv.str()});
  }

  // Shaking-table steps: displacement along the shaking axis and its power spectrum
  // (thesis figs. 4.17-4.20).
  const auto steps = rec.value("steps", nlohmann::json::array());
  int sine_k = 0;
  for (const auto& s : steps) {
    if (!s.is_object() || s.value("kind", std::string()) != "sine") continue;
    ++sine_k;
    const double t0 = s.value("start_s", 0.0), t1 = s.value("end_s", 0.0);
    const double f_cmd = s.contains("commanded") ? s["commanded"].value("frequency_hz", 0.0) : 0.0;
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < t.size(); ++i)
      if (t[i] >= t0 && t[i] <= t1) idx.push_back(i);
    if (idx.size() < 16) continue;
    const double fs_hz = static_cast<double>(idx.size() - 1) / (t[idx.back()] - t[idx.front()]);
    // The shaking axis is the truth's axis of largest motion during the step.
    std::string axis = "px";
    double best = -1;
    for (const char* c : {"px", "py", "pz"}) {
      const auto& y = series.truth.column(c);
      double lo = y[idx.front()], hi = lo;
      for (std::size_t i : idx) lo = std::min(lo, y[i]), hi = std::max(hi, y[i]);
      if (hi - lo > best) best = hi - lo, axis = c;
    }
    const std::string k = std::to_string(sine_k);
    LinePlot disp = base_plot("sine" + k + "-displacement",
                              rid + ": displacement along " + axis + ", sine step " + k,
                              "displacement - mean over the step [mm]");
    disp.x_range = std::make_pair(t0 - 0.5, t1 + 0.5);
    LinePlot psd = base_plot("sine" + k + "-psd", rid + ": displacement power spectrum, sine step " + k,
                             "PSD [m^2/Hz]");
    psd.bands.clear();
    psd.x_label = "f [Hz]";
    psd.y_scale = AxisScale::kLog10;
    const double nyquist = fs_hz / 2;
    psd.x_range = std::make_pair(0.0, std::min(nyquist, f_cmd > 0 ? 3.0 * f_cmd : nyquist));
    auto add = [&](const std::string& name, const std::vector<double>& y, const std::string& source,
                   bool dashed) {
      double mean = 0;
      std::vector<double> seg;
      for (std::size_t i : idx) seg.push_back(y[i]), mean += y[i];
      mean /= static_cast<double>(seg.size());
      std::vector<double> d(y.size());
      for (std::size_t i = 0; i < y.size(); ++i) d[i] = (y[i] - mean) * 1e3;
      disp.series.push_back({name, t, d, source, rid, dashed});
      bool finite = true;
      for (double v : seg) finite &= std::isfinite(v);
      if (!finite) return;
      const auto spec = hikz::power_spectrum(seg, fs_hz);
      psd.series.push_back({name, spec.frequency_hz, spec.psd, source + " (Hann, mean removed)", rid, dashed});
    };
    add("truth", series.truth.column(axis), "truth.csv:" + axis, true);
    for (const auto& a : algs) add(a, on_truth_time(series.estimates.at(a), axis, t), series.estimates.at(a).file + ":" + axis, false);
    doc.figure({disp.id, disp.title,
                disp.title + " (" + format_number(f_cmd, 4) + " Hz commanded), truth and every algorithm, each minus its mean over the step." + files_note,
                render_line_plot(disp), series_csv(disp, "t_s")});
    doc.figure({psd.id, psd.title,
                psd.title + ": one-sided modified periodogram (hikz::power_spectrum, Hann window) of the displacement along " +
                    axis + " over the step [" + format_number(t0, 4) + ", " + format_number(t1, 4) + "] s.",
                render_line_plot(psd), series_csv(psd, "f_hz")});
  }
}

}  // namespace

ReportSummary write_report(const ResultSet& set, const ReportOptions& opt) {
  std::error_code ec;
  fs::create_directories(opt.out_dir, ec);
  if (ec) throw ResultsError(opt.out_dir.string() + ": cannot create the folder: " + ec.message());
  Document doc(opt.out_dir, opt.title);
  std::vector<std::string> warnings = set.warnings;
  const auto stats = statistics_table(set, &warnings);
  overview_section(doc, set, opt, warnings);
  references_section(doc, set, stats);
  distributions_section(doc, set, stats);

  doc.heading(2, "runs", "Runs in detail");
  std::set<std::string> drawn_scenarios;
  std::vector<const RunEntry*> detail;
  for (const auto& r : set.runs)
    if (opt.all_runs || drawn_scenarios.insert(scenario_of(r)).second) detail.push_back(&r);
  doc.paragraph(opt.all_runs ? "Every run." : "The first run (by run id) of each scenario; `rig report --all-runs` draws every run.");
  std::vector<std::string> run_warnings;
  for (const auto* r : detail) run_section(doc, *r, opt, run_warnings);
  ReportSummary s = doc.finish();
  s.warnings = warnings;
  s.warnings.insert(s.warnings.end(), run_warnings.begin(), run_warnings.end());
  return s;
}

}  // namespace rig::report
