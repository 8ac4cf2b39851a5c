#include "rig/report/report_writer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "hikz/spectrum.h"
#include "rig/campaign/campaign.h"
#include "rig/campaign/statistics.h"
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
  std::optional<double> low, high;   ///< an interval's ends (SI), for interval cells
  std::string cls;                   ///< HTML class ("best")
};

/// Aggregates over more runs than this name their runs by a run set (data-runset, the id of an
/// element listing them) instead of repeating every id on every cell.
constexpr std::size_t kInlineRuns = 5;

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
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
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
  Document(fs::path out, std::string title, std::string page = "report")
      : out_(std::move(out)), title_(std::move(title)), page_(std::move(page)) {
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

  void open_details(const std::string& summary, const std::string& id = "") {
    html_ << "<details" << (id.empty() ? "" : " id=\"" + xml_escape(id) + "\"") << "><summary>"
          << xml_escape(summary) << "</summary>\n";
  }

  /// A paragraph ending in a link to another file of the report.
  void link(const std::string& text, const std::string& href, const std::string& link_text) {
    html_ << "<p>" << xml_escape(text) << " <a href=\"" << xml_escape(href) << "\">"
          << xml_escape(link_text) << "</a>.</p>\n";
    std::string md_href = href;
    if (md_href.size() > 5 && md_href.substr(md_href.size() - 5) == ".html")
      md_href = md_href.substr(0, md_href.size() - 5) + ".md";
    md_ << md_text(text) << " [" << md_text(link_text) << "](" << md_href << ").\n\n";
  }
  void close_details() { html_ << "</details>\n"; }

  void table(const Table& t) {
    const std::string csv_name = "data/" + t.id + ".csv";
    html_ << "<figure class=\"table\" id=\"" << xml_escape(t.id) << "\"><figcaption><b>"
          << xml_escape(t.title) << "</b> " << xml_escape(t.caption) << " <a href=\""
          << xml_escape(csv_name) << "\">CSV</a></figcaption>\n<table>\n<thead><tr>";
    const std::vector<std::string> column_stats = column_stat(t);
    for (std::size_t c = 0; c < t.columns.size(); ++c) {
      html_ << "<th";
      if (c < column_stats.size() && !column_stats[c].empty())
        html_ << " data-stat=\"" << xml_escape(column_stats[c]) << '"';
      html_ << '>' << xml_escape(t.columns[c]) << "</th>";
    }
    html_ << "</tr></thead>\n<tbody>\n";
    md_ << "**" << md_text(t.title) << "** " << md_text(t.caption) << "\n\n|";
    for (const auto& c : t.columns) md_ << ' ' << md_escape(c) << " |";
    md_ << "\n|";
    for (std::size_t i = 0; i < t.columns.size(); ++i) md_ << (i < 2 ? "---|" : "---:|");
    md_ << "\n";
    std::ostringstream csv;
    csv << "table,row,column,text,value,stat,field,source,run_ids,low,high\n";
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      const RowTrace row = row_trace(t.rows[r]);
      html_ << "<tr";
      if (row.runs) write_runs(*row.runs);
      if (row.field) html_ << " data-field=\"" << xml_escape(*row.field) << '"';
      if (row.source) html_ << " data-source=\"" << xml_escape(*row.source) << '"';
      if (row.titled()) {
        Cell shared;
        shared.field = row.field.value_or(""), shared.source = row.source.value_or("");
        shared.run_ids = row.runs.value_or(std::vector<std::string>{});
        html_ << " title=\"" << xml_escape(trace_text(shared)) << '"';
      }
      html_ << '>';
      md_ << '|';
      for (std::size_t c = 0; c < t.rows[r].size(); ++c) {
        const Cell& cell = t.rows[r][c];
        html_ << "<td";
        if (!cell.cls.empty()) html_ << " class=\"" << xml_escape(cell.cls) << '"';
        // A traced cell writes the provenance its row does not give it (an empty attribute where
        // it has none and the row has one); an untraced cell (a label) writes what it has.
        const bool traced = is_traced(cell);
        const bool own_runs = !traced || !row.runs || cell.run_ids != *row.runs;
        const bool own_source = !traced || !row.source || cell.source != *row.source;
        bool own_field = !traced || !row.field || cell.field != *row.field;
        // Every traced cell keeps one attribute of its own (data-value, data-stat or data-field),
        // so that a reader can tell it from a label.
        const bool column_has_stat = c < column_stats.size() && !column_stats[c].empty();
        const bool own_stat =
            !cell.stat.empty() && (!column_has_stat || cell.stat != column_stats[c] || !cell.value);
        if (traced && !cell.value && !own_stat && !cell.field.empty()) own_field = true;
        if (own_runs && (!cell.run_ids.empty() || (traced && row.runs))) write_runs(cell.run_ids);
        if (own_field && (!cell.field.empty() || (traced && row.field)))
          html_ << " data-field=\"" << xml_escape(cell.field) << '"';
        if (own_stat) html_ << " data-stat=\"" << xml_escape(cell.stat) << '"';
        if (own_source && (!cell.source.empty() || (traced && row.source)))
          html_ << " data-source=\"" << xml_escape(cell.source) << '"';
        if (cell.value) html_ << " data-value=\"" << format_number(*cell.value, 17) << '"';
        if (cell.low) html_ << " data-low=\"" << format_number(*cell.low, 17) << '"';
        if (cell.high) html_ << " data-high=\"" << format_number(*cell.high, 17) << '"';
        // The tooltip: the cell's trace, or, in a row that has one, what the cell does not take
        // from its row (the statistic a column's header names is left to the header).
        if (traced) {
          Cell own;
          if (!row.titled()) {
            own = cell;
          } else {
            if (cell.field != row.field.value_or("")) own.field = cell.field;
            if (cell.source != row.source.value_or("")) own.source = cell.source;
            if (cell.run_ids != row.runs.value_or(std::vector<std::string>{}))
              own.run_ids = cell.run_ids;
            if (!own.field.empty() || !own.source.empty() || !own.run_ids.empty())
              own.stat = cell.stat;
          }
          const std::string tip = trace_text(own);
          if (!tip.empty()) html_ << " title=\"" << xml_escape(tip) << '"';
        }
        html_ << '>' << xml_escape(cell.text) << "</td>";
        md_ << ' ' << md_escape(cell.text) << " |";
        csv << csv_quote(t.id) << ',' << r + 1 << ','
            << csv_quote(c < t.columns.size() ? t.columns[c] : "") << ',' << csv_quote(cell.text)
            << ',' << (cell.value ? format_number(*cell.value, 17) : "") << ','
            << csv_quote(cell.stat) << ',' << csv_quote(cell.field) << ',' << csv_quote(cell.source)
            << ',' << csv_quote(join(cell.run_ids, " ")) << ','
            << (cell.low ? format_number(*cell.low, 17) : "") << ','
            << (cell.high ? format_number(*cell.high, 17) : "") << '\n';
      }
      html_ << "</tr>\n";
      md_ << '\n';
    }
    html_ << "</tbody></table></figure>\n";
    md_ << "\nEvery cell with its run ids and record field: [" << csv_name << "](" << csv_name
        << ").\n\n";
    io::write_file_atomically(out_ / csv_name, csv.str());
    ++tables_, ++csv_files_;
  }

  void figure(const Figure& f) {
    const std::string svg_name = "figures/" + f.id + ".svg";
    const std::string csv_name = "data/" + f.id + ".csv";
    html_ << "<figure class=\"plot\" id=\"fig-" << xml_escape(f.id) << "\">\n"
          << f.svg << "<figcaption>" << xml_escape(f.caption) << " <a href=\""
          << xml_escape(svg_name) << "\">SVG</a> <a href=\"" << xml_escape(csv_name)
          << "\">CSV</a></figcaption></figure>\n";
    md_ << "![" << md_text(f.title) << "](" << svg_name << ")\n\n"
        << md_text(f.caption) << " Data: [" << csv_name << "](" << csv_name << ").\n\n";
    io::write_file_atomically(out_ / svg_name,
                              "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n" + f.svg);
    io::write_file_atomically(out_ / csv_name, f.csv);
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
      << xml_escape(title_) << "</title>\n<style>\n"
      << kCss << "</style>\n</head>\n<body>\n"
      << "<nav id=\"toc\"><h2>Contents</h2>\n<ul>\n";
    for (const auto& e : toc_)
      h << "<li class=\"toc" << e.level << "\"><a href=\"#" << xml_escape(e.id) << "\">"
        << xml_escape(e.title) << "</a></li>\n";
    h << "</ul></nav>\n<main>\n<h1>" << xml_escape(title_) << "</h1>\n" << html_.str();
    if (!run_sets_.empty()) {
      // The runs behind every aggregate over more than kInlineRuns runs, once per set.
      h << "<details id=\"run-sets\"><summary>Run sets: the runs behind each aggregated number "
           "(a cell's data-runset names one)</summary>\n<ul class=\"run-sets\">\n";
      for (const auto& [runs, id] : run_sets_)
        h << "<li id=\"" << id << "\" data-runs=\"" << xml_escape(runs) << "\">" << id << ": "
          << xml_escape(runs) << "</li>\n";
      h << "</ul></details>\n";
    }
    h << "</main>\n</body>\n</html>\n";
    ReportSummary s;
    s.html = out_ / (page_ + ".html");
    s.markdown = out_ / (page_ + ".md");
    io::write_file_atomically(s.html, h.str());
    io::write_file_atomically(s.markdown, "# " + title_ + "\n\n" + md_.str());
    s.figures = figures_, s.tables = tables_, s.csv_files = csv_files_;
    return s;
  }

 private:
  struct TocEntry {
    int level;
    std::string id, title;
  };

  /// What a table row's traced cells share: the most common run list, field and source, each
  /// when two or more cells have it; written once on the <tr>.
  struct RowTrace {
    std::optional<std::vector<std::string>> runs;
    std::optional<std::string> field, source;
    bool titled() const { return runs || field || source; }
  };

  /// A cell that holds a number or a text from a record (it has a value or a field), as opposed
  /// to a label.
  static bool is_traced(const Cell& c) { return c.value.has_value() || !c.field.empty(); }

  static RowTrace row_trace(const std::vector<Cell>& cells) {
    auto most_common = [&](auto key) -> std::optional<decltype(key(cells.front()))> {
      using K = decltype(key(cells.front()));
      std::vector<std::pair<K, std::size_t>> counts;  // in order of first appearance
      for (const auto& c : cells) {
        if (!is_traced(c)) continue;
        K k = key(c);
        if (k.empty()) continue;
        auto it =
            std::find_if(counts.begin(), counts.end(), [&](const auto& e) { return e.first == k; });
        if (it == counts.end())
          counts.emplace_back(std::move(k), 1);
        else
          ++it->second;
      }
      std::optional<K> best;
      std::size_t n = 1;
      for (const auto& [k, m] : counts)
        if (m > n) best = k, n = m;
      return best;
    };
    RowTrace r;
    r.runs = most_common([](const Cell& c) { return c.run_ids; });
    r.field = most_common([](const Cell& c) { return c.field; });
    r.source = most_common([](const Cell& c) { return c.source; });
    return r;
  }

  /// Per column, the statistic every traced cell of the column is (mean, p05, ...), when two or
  /// more are and none is another; written once on the column's <th>.
  static std::vector<std::string> column_stat(const Table& t) {
    std::vector<std::string> stat(t.columns.size());
    std::vector<std::size_t> n(t.columns.size(), 0);
    std::vector<bool> mixed(t.columns.size(), false);
    for (const auto& row : t.rows)
      for (std::size_t c = 0; c < row.size() && c < t.columns.size(); ++c) {
        if (!is_traced(row[c])) continue;
        if (row[c].stat.empty() || (n[c] > 0 && row[c].stat != stat[c])) mixed[c] = true;
        stat[c] = row[c].stat, ++n[c];
      }
    for (std::size_t c = 0; c < stat.size(); ++c)
      if (mixed[c] || n[c] < 2) stat[c].clear();
    return stat;
  }

  /// data-run (one run), data-runs (up to kInlineRuns, or none: ""), else data-runset.
  void write_runs(const std::vector<std::string>& runs) {
    if (runs.size() == 1)
      html_ << " data-run=\"" << xml_escape(runs[0]) << '"';
    else if (runs.size() <= kInlineRuns)
      html_ << " data-runs=\"" << xml_escape(join(runs, " ")) << '"';
    else
      html_ << " data-runset=\"" << run_set(runs) << '"';
  }

  /// The id of the run set holding exactly these runs (made on first use).
  std::string run_set(const std::vector<std::string>& runs) {
    const std::string key = join(runs, " ");
    auto it = run_sets_.find(key);
    if (it == run_sets_.end())
      it = run_sets_.emplace(key, "runs-" + std::to_string(run_sets_.size() + 1)).first;
    return it->second;
  }

  static std::string trace_text(const Cell& c) {
    std::string t = c.field;
    if (!c.stat.empty()) t = t.empty() ? c.stat : c.stat + " of " + t;
    if (!c.source.empty()) t += (t.empty() ? "(" : " (") + c.source + ")";
    if (!c.run_ids.empty())
      t += (t.empty() ? "" : "; ") + (c.run_ids.size() == 1
                                          ? "run " + c.run_ids[0]
                                          : std::to_string(c.run_ids.size()) + " runs");
    return t;
  }

  static constexpr const char* kCss =
      R"(body{font-family:sans-serif;margin:0;color:#111;background:#fff}
nav#toc{position:fixed;top:0;left:0;bottom:0;width:200px;overflow-y:auto;background:#f4f4f4;border-right:1px solid #ccc;padding:8px;font-size:12px;box-sizing:border-box}
nav#toc ul{list-style:none;padding-left:0;margin:0}
nav#toc li.toc3{padding-left:12px}
nav#toc a{color:#124;text-decoration:none}
main{margin-left:208px;padding:8px 16px;max-width:1060px}
h1{font-size:22px}h2{font-size:18px;border-bottom:1px solid #ccc;margin-top:28px}h3{font-size:15px;margin-top:20px}
table{border-collapse:collapse;font-size:12px;margin:4px 0 12px 0}
th,td{border:1px solid #ccc;padding:2px 6px;text-align:right;white-space:nowrap}
th{background:#eee}td:first-child,td:nth-child(2){text-align:left}
figure{margin:8px 0 16px 0}figcaption{font-size:12px;color:#333;max-width:900px}
.warning{color:#8a1f11;background:#fbeae5;padding:4px}
details>summary{cursor:pointer;font-size:13px;margin:4px 0}
svg.figure{display:block}
td.best{font-weight:bold;background:#e8f4e8}
td.group{font-weight:bold}
figure.plot,figure.table:not(#table-headline){content-visibility:auto;contain-intrinsic-size:auto 330px}
#table-headline{font-size:11px}
p.summary{max-width:900px;font-size:14px;line-height:1.4}
ul.run-sets{font-size:10px;word-break:break-all}
)";

  fs::path out_;
  std::string title_, page_;
  std::ostringstream html_, md_;
  std::map<std::string, std::string> run_sets_;  // space-joined run ids -> element id
  std::vector<TocEntry> toc_;
  std::size_t figures_ = 0, tables_ = 0, csv_files_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Helpers over records.

const std::vector<std::string> kPreferredOrder = {"strapdown", "ikz",  "ikz_cf",
                                                  "hikz",      "eskf", "shm"};

std::vector<std::string> ordered(std::set<std::string> names) {
  std::vector<std::string> out;
  for (const auto& n : kPreferredOrder)
    if (names.erase(n)) out.push_back(n);
  out.insert(out.end(), names.begin(), names.end());
  return out;
}

std::string scenario_of(const RunEntry& r) { return r.record.scenario.name; }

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

// ---------------------------------------------------------------------------------------------
// Sections.

void overview_section(Document& doc, Document& runs_page, const ResultSet& set,
                      const ReportOptions& opt, const std::vector<std::string>& warnings) {
  doc.heading(2, "overview", "Overview");
  std::set<std::string> scenarios;
  for (const auto& r : set.runs) scenarios.insert(scenario_of(r));
  doc.paragraph(std::to_string(set.runs.size()) + " runs of " + std::to_string(scenarios.size()) +
                " scenarios, " + std::to_string(set.campaigns.size()) +
                " campaigns. Inputs: " + join(opt.inputs, ", ") + ".");
  doc.paragraph(
      "Every number traces to a run record: each table cell carries the run id(s) and the "
      "record.json field it comes from (data-run/data-runs and data-field attributes, shown on "
      "hover) and its CSV in data/ lists them; each figure's series names its run and file "
      "column, and its CSV carries the run id.");
  for (const auto& w : warnings) doc.warning(w);
  for (const auto& c : set.campaigns) {
    doc.paragraph("Campaign " + c.campaign_id + " (" + (c.dir / "campaign.json").string() +
                  "): state " + c.manifest.state + ", started " + c.manifest.started_utc +
                  ", finished " + c.manifest.finished_utc.value_or("?") + ", " +
                  std::to_string(c.manifest.runs.size()) + " runs listed.");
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
                      text_cell(std::to_string(rec.repetition), "repetition", id),
                      text_cell(std::to_string(rec.seed), "seed", id),
                      text_cell(rec.outcome, "outcome", id), text_cell(rec.reason, "reason", id),
                      text_cell(rec.rig.kind, "rig.kind", id), text_cell(r.campaign_id)});
  }
  // The list of every run is a page of its own: a campaign's hundreds of rows are not what the
  // report is read for.
  doc.link("Every run (" + std::to_string(t.rows.size()) +
               " rows: id, scenario, repetition, seed, outcome, reason, rig, campaign):",
           "runs.html", "runs.html");
  runs_page.heading(2, "runs-list", "Every run");
  runs_page.link("One row per run record. Back to", "report.html", "the report");
  runs_page.table(t);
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
    const auto& refs = references_of(r.record);
    for (std::size_t i = 0; i < refs.size(); ++i) {
      const record::ReferenceRecord& e = refs[i];
      Reference ref{scenario_of(r), e.source, e.algorithm, e.metric, e.unit, r.run_id, e.value, i};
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
    for (const auto& ref : refs)
      rows.insert({ref.scenario, ref.metric}), ref_algs.insert(ref.algorithm);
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
        if (it != stats.end())
          n = std::max(n, it->second.n), unit = unit.empty() ? it->second.unit : unit;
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

// ---------------------------------------------------------------------------------------------
// The headline: one table, scenario x pipeline, and what changed the most.

/// campaign.json's rule for which metrics are paired: errors, where smaller |value| is better.
bool is_error_metric(const std::string& m) { return campaign::is_error_metric(m); }
bool lower_is_better(const std::string& m) {
  return is_error_metric(m) || m.find("closure") != std::string::npos;
}

/// A metric's limits in the first record of the scenario that judges it.
std::optional<std::pair<double, double>> metric_limits(const ResultSet& set,
                                                       const std::string& scenario,
                                                       const std::string& metric) {
  for (const auto& r : set.runs) {
    if (scenario_of(r) != scenario) continue;
    for (const auto& [alg, a] : algorithms_of(r.record)) {
      const record::MetricRecord* m = a.find(metric);
      if (m != nullptr && (m->min || m->max))
        return std::make_pair(m->min.value_or(-std::numeric_limits<double>::infinity()),
                              m->max.value_or(std::numeric_limits<double>::infinity()));
    }
  }
  return std::nullopt;
}

/// The one metric a scenario is summarized by: the one it is judged by (a limit), else the first
/// published one that two or more pipelines have, else the first error metric of a fixed list
/// that it has, else the first published one.
std::string headline_metric(const std::string& scenario, const ResultSet& set,
                            const std::map<MetricKey, MetricStats>& stats) {
  auto pipelines = [&](const std::string& m) {
    std::size_t n = 0;
    for (const auto& [key, st] : stats)
      n += key.scenario == scenario && key.metric == m && st.n > 0;
    return n;
  };
  std::vector<std::string> refs;
  for (const auto& r : set.runs) {
    if (scenario_of(r) != scenario) continue;
    for (const auto& [alg, a] : algorithms_of(r.record))
      for (const auto& [m, v] : a.metrics)
        if ((v.min || v.max) && pipelines(m) > 0) return m;
    for (const auto& e : references_of(r.record)) refs.push_back(e.metric);
  }
  for (const auto& m : refs)
    if (pipelines(m) >= 2) return m;
  for (const char* m : {"peak_to_peak_error_1", "closure", "final_position_error",
                        "max_abs_yaw_error_turns", "position_rmse"})
    if (pipelines(m) > 0) return m;
  for (const auto& m : refs)
    if (pipelines(m) > 0) return m;
  return "";
}

struct Paired {
  bool found = false;
  std::size_t n = 0;
  double mean = 0;
  std::optional<double> low, high;
  std::string source;
};

/// The paired improvement of `alg` over `baseline` (mean over runs of |baseline| - |alg|): from
/// campaign.json's paired entry when a campaign has one, else computed the same way from the
/// records' values of the runs holding both.
Paired paired_of(const ResultSet& set, const std::map<MetricKey, MetricSamples>& samples,
                 const MetricKey& key, const std::string& baseline) {
  Paired p;
  for (const auto& c : set.campaigns) {
    const auto& entries = c.manifest.paired;
    for (std::size_t i = 0; i < entries.size(); ++i) {
      const record::PairedEntry& e = entries[i];
      if (e.scenario != key.scenario || e.metric != key.metric || e.algorithm != key.algorithm ||
          e.baseline != baseline || !e.mean_improvement)
        continue;
      p.found = true;
      p.n = e.n;
      p.mean = *e.mean_improvement;
      p.low = e.ci95_low;
      p.high = e.ci95_high;
      p.source = (c.dir / "campaign.json").string() + ":paired[" + std::to_string(i) + "]";
      return p;
    }
  }
  const auto a = samples.find(key), b = samples.find({key.scenario, baseline, key.metric});
  if (a == samples.end() || b == samples.end()) return p;
  std::map<std::string, double> base;
  for (const auto& s : b->second.samples) base[s.run_id] = s.value;
  std::vector<double> va, vb;
  for (const auto& s : a->second.samples) {
    const auto it = base.find(s.run_id);
    if (it != base.end()) va.push_back(s.value), vb.push_back(it->second);
  }
  if (va.empty()) return p;
  const auto ps = campaign::paired_improvement(va, vb);
  if (!ps.mean_improvement) return p;
  p.found = true;
  p.n = ps.n;
  p.mean = *ps.mean_improvement;
  p.low = ps.ci95_low, p.high = ps.ci95_high;
  p.source = "records (paired over runs as campaign.json's paired)";
  return p;
}

/// A number for a narrow cell: no decimals from 100 up, else 3 significant digits.
std::string compact_number(double v, const DisplayUnit& u) {
  const double x = v * u.factor;
  if (!std::isfinite(x)) return "";
  if (std::abs(x) >= 100) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", x);
    return buf;
  }
  return format_number(x, 3);
}

std::string signed_number(double v, const DisplayUnit& u) {
  const std::string t = compact_number(v, u);
  return v > 0 ? "+" + t : t;
}

void headline_section(Document& doc, const ResultSet& set,
                      const std::map<MetricKey, MetricStats>& stats,
                      const std::vector<std::string>& warnings) {
  const auto samples = collect_samples(set);
  std::set<std::string> scenarios;
  for (const auto& [key, st] : stats) scenarios.insert(key.scenario);
  doc.heading(2, "headline", "Headline");

  // Published values per (scenario, algorithm, metric): the first record carrying each.
  struct Pub {
    double value;
    std::string unit, source, run_id;
    std::size_t index;
  };
  std::map<MetricKey, Pub> published;
  for (const auto& r : set.runs) {
    const auto& refs = references_of(r.record);
    for (std::size_t i = 0; i < refs.size(); ++i) {
      const record::ReferenceRecord& e = refs[i];
      published.emplace(MetricKey{scenario_of(r), e.algorithm, e.metric},
                        Pub{e.value, e.unit, e.source, r.run_id, i});
    }
  }

  Table t;
  t.id = "table-headline";
  t.title = "Headline: each scenario's metric, per pipeline.";
  t.caption =
      "Median over runs and the 2.5-97.5 % range of the runs (display units); ★ the best "
      "pipeline of the scenario; the published value and the ratio ours / published (median over "
      "it); pass: PASS over judged runs; vs ikz, vs hikz: the paired improvement (mean over the "
      "same runs of |baseline error| - |pipeline error|, positive: better) and its 95 % interval, "
      "from campaign.json's paired entries or computed likewise from the records.";
  t.columns = {"scenario, metric [unit]",
               "pipeline",
               "n",
               "median",
               "95 % of runs",
               "published",
               "ratio",
               "pass",
               "vs ikz",
               "vs hikz"};

  struct Finding {
    std::string scenario, metric, alg, baseline;
    double rel = 0, value = 0;
    DisplayUnit du;
  };
  std::vector<Finding> gains;
  std::map<std::string, int> best_count;
  std::vector<std::string> failing;
  std::optional<Finding> farthest;
  std::size_t rows_scenarios = 0;

  for (const auto& scenario : scenarios) {
    const std::string metric = headline_metric(scenario, set, stats);
    if (metric.empty()) continue;
    std::set<std::string> algs;
    for (const auto& [key, st] : stats)
      if (key.scenario == scenario && key.metric == metric && st.n > 0) algs.insert(key.algorithm);
    const auto alg_list = ordered(algs);
    if (alg_list.empty()) continue;
    ++rows_scenarios;
    const std::string unit = stats.at({scenario, alg_list.front(), metric}).unit;
    const DisplayUnit du = display_unit(unit);
    // The best pipeline: smallest |median| for an error, nearest the middle of the limits for a
    // judged value, else nearest the published value.
    const auto limits = metric_limits(set, scenario, metric);
    std::string best;
    double best_score = std::numeric_limits<double>::infinity();
    for (const auto& a : alg_list) {
      const double m = stats.at({scenario, a, metric}).median;
      double score = std::numeric_limits<double>::quiet_NaN();
      if (lower_is_better(metric))
        score = std::abs(m);
      else if (limits && std::isfinite(limits->first) && std::isfinite(limits->second))
        score = std::abs(m - (limits->first + limits->second) / 2);
      else {
        const auto pub = published.find({scenario, a, metric});
        if (pub != published.end()) score = std::abs(m - pub->second.value);
      }
      if (std::isfinite(score) && score < best_score) best_score = score, best = a;
    }
    if (!best.empty()) ++best_count[best];
    std::size_t line = 0;
    for (const auto& a : alg_list) {
      const MetricKey key{scenario, a, metric};
      const auto& st = stats.at(key);
      const std::string field = metric_field(a, metric);
      // The scenario on its first line, the metric and unit on the second.
      std::vector<Cell> row{text_cell(line == 0   ? scenario
                                      : line == 1 ? metric + " [" + du.label + "]"
                                                  : ""),
                            text_cell(a == best ? a + " ★" : a),
                            text_cell(std::to_string(st.n), field, st.run_ids)};
      if (line == 0) row[0].cls = "group";
      if (alg_list.size() == 1) row[0].text = scenario + ": " + metric + " [" + du.label + "]";
      row[2].stat = "n", row[2].source = st.source;
      ++line;
      Cell med = value_cell(st.median, du, field, st.run_ids, st.source, "median");
      if (a == best) med.cls = row[1].cls = "best";
      row.push_back(med);
      // The runs' 2.5-97.5 % range, from the records' values.
      Cell range;
      const auto sm = samples.find(key);
      if (sm != samples.end() && !sm->second.samples.empty()) {
        std::vector<double> v;
        std::vector<std::string> ids;
        for (const auto& x : sm->second.samples) v.push_back(x.value), ids.push_back(x.run_id);
        std::sort(v.begin(), v.end());
        const double lo = campaign::quantile_of_sorted(v, 0.025),
                     hi = campaign::quantile_of_sorted(v, 0.975);
        range.text = "[" + compact_number(lo, du) + ", " + compact_number(hi, du) + "]";
        range.low = lo, range.high = hi;
        range.field = field, range.run_ids = ids, range.source = "records",
        range.stat = "p02.5-p97.5";
      }
      row.push_back(range);
      const auto pub = published.find(key);
      if (pub != published.end() && (pub->second.unit == unit || pub->second.unit.empty())) {
        const auto& pv = pub->second;
        row.push_back(value_cell(pv.value, du, "references[" + std::to_string(pv.index) + "].value",
                                 {pv.run_id}, pv.source, ""));
        Cell ratio;
        if (pv.value != 0 && std::isfinite(st.median)) {
          const double r = st.median / pv.value;
          ratio.text = format_number(r, 3);
          ratio.value = r;
          ratio.field = field + " / references[" + std::to_string(pv.index) + "].value";
          ratio.run_ids = st.run_ids, ratio.source = st.source + " / " + pv.source,
          ratio.stat = "median / published";
          const double dev = std::abs(std::log(std::abs(r)));
          if (r > 0 && (!farthest || dev > farthest->rel))
            farthest = Finding{scenario, metric, a, pv.source, dev, r, du};
        }
        row.push_back(ratio);
      } else {
        row.push_back(text_cell("")), row.push_back(text_cell(""));
      }
      Cell pass = value_cell(st.pass_rate, DisplayUnit{"1", 1.0}, field, st.run_ids, st.source,
                             "pass_rate");
      if (std::isfinite(st.pass_rate)) {
        pass.text = format_number(100.0 * st.pass_rate, 3) + " %";
        if (st.pass_rate < 1.0) failing.push_back(scenario + " " + a + " " + pass.text);
      }
      row.push_back(pass);
      for (const std::string baseline : {"ikz", "hikz"}) {
        if (a == baseline || !is_error_metric(metric) || !algs.count(baseline)) {
          row.push_back(text_cell(""));
          continue;
        }
        const Paired p = paired_of(set, samples, key, baseline);
        if (!p.found) {
          row.push_back(text_cell(""));
          continue;
        }
        Cell c = value_cell(p.mean, du, field, st.run_ids, p.source,
                            "paired improvement over " + baseline);
        c.text = signed_number(p.mean, du);
        if (p.low && p.high)
          c.text += " [" + compact_number(*p.low, du) + ", " + compact_number(*p.high, du) + "]";
        c.low = p.low, c.high = p.high;
        row.push_back(c);
        const double base_median = stats.at({scenario, baseline, metric}).median;
        if (base_median != 0 && std::isfinite(base_median))
          gains.push_back(
              {scenario, metric, a, baseline, p.mean / std::abs(base_median), p.mean, du});
      }
      t.rows.push_back(std::move(row));
    }
  }
  if (t.rows.empty()) {
    doc.paragraph("No run holds a metric to summarize.");
    return;
  }
  doc.table(t);

  // What changed the most, in words.
  std::string text =
      std::to_string(set.runs.size()) + " runs of " + std::to_string(scenarios.size()) +
      " scenarios" +
      (set.campaigns.empty() ? ""
                             : " in " + std::to_string(set.campaigns.size()) + " campaign(s)") +
      ". ";
  if (!best_count.empty()) {
    std::vector<std::pair<int, std::string>> bc;
    for (const auto& [a, n] : best_count) bc.push_back({-n, a});
    std::sort(bc.begin(), bc.end());
    text += bc.front().second + " is best in " + std::to_string(-bc.front().first) + " of " +
            std::to_string(rows_scenarios) + " scenarios";
    if (bc.size() > 1) {
      std::vector<std::string> rest;
      for (std::size_t i = 1; i < bc.size(); ++i)
        rest.push_back(bc[i].second + " " + std::to_string(-bc[i].first));
      text += " (" + join(rest, ", ") + ")";
    }
    text += ". ";
  }
  for (const std::string baseline : {"ikz", "hikz"}) {
    const Finding* top = nullptr;
    const Finding* worst = nullptr;
    for (const auto& g : gains) {
      if (g.baseline != baseline) continue;
      if (!top || g.rel > top->rel) top = &g;
      if (!worst || g.rel < worst->rel) worst = &g;
    }
    if (top && top->rel > 0)
      text += "The largest paired improvement over " + baseline + ": " + top->alg + " on " +
              top->scenario + " (" + top->metric + "), " + cell_number(top->value, top->du) + " " +
              top->du.label + " smaller, " + compact_number(100 * top->rel, DisplayUnit{"%", 1.0}) +
              " % of " + baseline + "'s median. ";
    if (worst && worst->rel < 0)
      text += "The largest loss against " + baseline + ": " + worst->alg + " on " +
              worst->scenario + ", " + cell_number(-worst->value, worst->du) + " " +
              worst->du.label + " larger (" +
              compact_number(-100 * worst->rel, DisplayUnit{"%", 1.0}) + " % of " + baseline +
              "'s median). ";
  }
  if (farthest)
    text += "Farthest from the published value: " + farthest->alg + " on " + farthest->scenario +
            " (" + farthest->metric + "), " + format_number(farthest->value, 3) + " times " +
            farthest->baseline + ". ";
  text += failing.empty() ? std::string("Every judged pipeline passed every run.")
                          : "Pass rate below 100 %: " + join(failing, ", ") + ".";
  if (!warnings.empty())
    text += " " + std::to_string(warnings.size()) + " warning(s): see the Overview.";
  doc.paragraph(text);
  doc.link(
      "Below: replays (if any), the published tables, distributions, runs in detail, then the "
      "overview "
      "with every run. Every metric's statistics:",
      "statistics.html", "statistics.html");
}

/// The metrics a scenario is judged or compared by: those its references and limits name,
/// else the first of a list that fits the scenario's kind.
std::vector<std::string> headline_metrics(const std::string& scenario, const ResultSet& set,
                                          const std::map<MetricKey, MetricStats>& stats) {
  std::set<std::string> names;
  for (const auto& r : set.runs) {
    if (scenario_of(r) != scenario) continue;
    for (const auto& e : references_of(r.record)) names.insert(e.metric);
    for (const auto& [alg, a] : algorithms_of(r.record))
      for (const auto& [m, v] : a.metrics)
        if (v.min || v.max) names.insert(m);
  }
  for (const char* m :
       {"peak_to_peak_error_1", "max_abs_yaw_error_turns", "final_position_error", "closure"}) {
    bool present = false;
    for (const auto& [key, st] : stats)
      present |= key.scenario == scenario && key.metric == m && st.n > 0;
    if (present) {
      names.insert(m);
      break;
    }
  }
  names.erase("");
  return {names.begin(), names.end()};
}

/// One row of a statistics table: n, then the named statistics, then the source.
std::vector<Cell> stats_row(const MetricKey& key, const MetricStats& st,
                            const std::vector<std::string>& names) {
  const DisplayUnit si{st.unit, 1.0};
  const std::string field = metric_field(key.algorithm, key.metric);
  std::vector<Cell> row{text_cell(key.algorithm), text_cell(key.metric), text_cell(st.unit),
                        text_cell(std::to_string(st.n), field, st.run_ids)};
  row.back().stat = "n", row.back().source = st.source;  // n is the source's, as the others
  const std::map<std::string, double> v{{"mean", st.mean},
                                        {"std", st.std},
                                        {"median", st.median},
                                        {"p05", st.p05},
                                        {"p95", st.p95},
                                        {"min", st.min},
                                        {"max", st.max},
                                        {"ci95_low", st.ci95_low},
                                        {"ci95_high", st.ci95_high},
                                        {"pass_rate", st.pass_rate}};
  for (const auto& name : names)
    row.push_back(value_cell(v.at(name), si, field, st.run_ids, st.source, name));
  row.push_back(text_cell(st.source));
  return row;
}

const std::vector<std::string> kAllStats = {"mean", "std", "median",   "p05",       "p95",
                                            "min",  "max", "ci95_low", "ci95_high", "pass_rate"};
const std::vector<std::string> kAllStatColumns = {
    "mean", "std", "median", "p05", "p95", "min", "max", "ci95 low", "ci95 high", "pass rate"};

/// Every metric of every scenario, on its own page (statistics.html): on the main page a
/// campaign's thousands of rows would bury everything else.
void statistics_page(Document& page, const std::map<MetricKey, MetricStats>& stats) {
  page.heading(2, "statistics", "Every metric's statistics");
  page.link(
      "Statistics of every metric, per scenario and algorithm, from the run records or from "
      "campaign.json where a campaign covers them (the source column says which). Back to",
      "report.html", "the report");
  std::set<std::string> scenarios;
  for (const auto& [key, st] : stats) scenarios.insert(key.scenario);
  for (const auto& scenario : scenarios) {
    page.heading(3, "stats-" + slug(scenario), scenario);
    Table t;
    t.id = "table-stats-" + slug(scenario);
    t.title = scenario + ": every metric.";
    t.caption = "Values in record units (SI).";
    t.columns = {"algorithm", "metric", "unit", "n"};
    t.columns.insert(t.columns.end(), kAllStatColumns.begin(), kAllStatColumns.end());
    t.columns.push_back("source");
    for (const auto& [key, st] : stats)
      if (key.scenario == scenario) t.rows.push_back(stats_row(key, st, kAllStats));
    page.table(t);
  }
}

/// Positive values spanning more than a decade get a log axis.
AxisScale scale_for(const std::vector<double>& values) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    if (v <= 0) return AxisScale::kLinear;
    lo = std::min(lo, v), hi = std::max(hi, v);
  }
  return spans_decades(lo, hi) ? AxisScale::kLog10 : AxisScale::kLinear;
}

void distributions_section(Document& doc, const ResultSet& set,
                           const std::map<MetricKey, MetricStats>& stats) {
  doc.heading(2, "distributions", "Distributions over runs");
  doc.paragraph(
      "Per scenario: box plots of the metrics the scenario is judged or compared by (box p25-p75, "
      "line at the median, whiskers p05-p95, one point per run; a log axis when the values span "
      "more than a decade), then (folded) those metrics' statistics and the overall accuracy "
      "metrics. Statistics come from the run records, or from campaign.json where a campaign "
      "covers them (the source column says which). CI95 is the Student-t interval of the mean.");
  doc.link("Every metric's statistics:", "statistics.html", "statistics.html");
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
        if (key.scenario == scenario && key.metric == metric && st.n > 0)
          algs.insert(key.algorithm);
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
      std::vector<double> all;
      for (const auto& g : bp.groups) {
        all.insert(all.end(), g.values.begin(), g.values.end());
        all.push_back(g.p05), all.push_back(g.p95);
      }
      bp.y_scale = scale_for(all);
      const DisplayUnit du = display_unit(unit);
      bp.title = scenario + ": " + metric;
      bp.y_label =
          metric + " [" + du.label + "]" + (bp.y_scale == AxisScale::kLog10 ? ", log" : "");
      doc.figure({bp.id, bp.title,
                  bp.title +
                      " over runs, per algorithm (record field algorithms.<algorithm>.metrics." +
                      metric + ".value; each point carries its run id).",
                  render_box_plot(bp), csv.str()});
    }
    // The metrics above and the overall accuracy metrics; every metric is on statistics.html.
    std::set<std::string> key_metrics;
    for (const auto& m : headline_metrics(scenario, set, stats)) key_metrics.insert(m);
    key_metrics.insert("position_rmse");
    const std::vector<std::string> names = {"mean", "std",      "median",    "p05",
                                            "p95",  "ci95_low", "ci95_high", "pass_rate"};
    Table t;
    t.id = "table-key-" + slug(scenario);
    t.title = scenario + ": key metrics.";
    t.caption = "Values in record units (SI); every metric: statistics.html.";
    t.columns = {"algorithm", "metric", "unit",     "n",         "mean",      "std",   "median",
                 "p05",       "p95",    "ci95 low", "ci95 high", "pass rate", "source"};
    for (const auto& [key, st] : stats)
      if (key.scenario == scenario && key_metrics.count(key.metric))
        t.rows.push_back(stats_row(key, st, names));
    if (t.rows.empty()) continue;
    doc.open_details("statistics of the key metrics (" + std::to_string(t.rows.size()) + " rows)");
    doc.table(t);
    doc.close_details();
  }
}

// ---------------------------------------------------------------------------------------------
// Per-run figures.

/// Points closer than this to the line through their neighbours are not drawn (pixels).
constexpr double kSimplifyPx = 0.5;

/// Wide CSV of series that share one x vector; long form (one row per point) otherwise.
std::string series_csv(const LinePlot& p, const std::string& x_name) {
  std::ostringstream o;
  bool shared = !p.series.empty();
  for (const auto& s : p.series) shared &= s.x == p.series.front().x;
  auto in_range = [&](double x) {
    return !p.x_range || (x >= p.x_range->first && x <= p.x_range->second);
  };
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

std::vector<Band> step_bands(const record::RunRecord& rec) {
  std::vector<Band> bands;
  for (const auto& s : steps_of(rec)) {
    if (s.kind == "rest") continue;
    bands.push_back({s.start_s, s.end_s, s.kind + (s.label.empty() ? "" : " " + s.label)});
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

/// A run's CSV series, or a warning in the report and the warnings list ("WHAT: figures not
/// drawn: why") when they cannot be read.
std::optional<RunSeries> series_or_warning(Document& doc, const RunEntry& run,
                                           const ReportOptions& opt, const std::string& what,
                                           std::vector<std::string>& warnings) {
  try {
    return load_run_series(run, opt.algorithms);
  } catch (const ResultsError& e) {
    const std::string w = what + ": figures not drawn: " + e.what();
    warnings.push_back(w);
    doc.warning(w);
    return std::nullopt;
  }
}

void run_section(Document& doc, const RunEntry& run, const ReportOptions& opt,
                 std::vector<std::string>& warnings) {
  const std::string rid = run.run_id;
  const std::string fid = "run-" + slug(rid);
  doc.heading(3, fid, "Run " + rid);
  const auto& rec = run.record;
  doc.paragraph("Scenario " + scenario_of(run) + ", repetition " + std::to_string(rec.repetition) +
                ", seed " + std::to_string(rec.seed) + ", outcome " + rec.outcome +
                (rec.reason.empty() ? "" : " (" + rec.reason + ")") + ", folder " +
                run.dir.string() + ".");

  // Every metric of this run, one column per algorithm.
  {
    Table t;
    t.id = "table-" + fid;
    t.title = "Metrics of run " + rid + ".";
    t.caption = "Values in display units (mm for m, mrad for rad).";
    std::set<std::string> algs, metric_names;
    std::map<std::string, std::string> units;
    for (const auto& [alg, a] : algorithms_of(rec)) {
      algs.insert(alg);
      for (const auto& [m, v] : a.metrics) {
        metric_names.insert(m);
        units[m] = v.unit;
      }
    }
    const auto alg_list = ordered(algs);
    t.columns = {"metric", "unit"};
    for (const auto& a : alg_list) t.columns.push_back(a);
    for (const auto& m : metric_names) {
      const DisplayUnit du = display_unit(units[m]);
      std::vector<Cell> row{text_cell(m), text_cell(du.label)};
      for (const auto& a : alg_list) {
        const record::MetricRecord* metric = rec.metric(a, m);
        if (metric == nullptr || !metric->value) {
          row.push_back(text_cell(metric == nullptr ? "" : "null",
                                  metric == nullptr ? "" : metric_field(a, m), {rid}));
          continue;
        }
        Cell c = value_cell(*metric->value, du, metric_field(a, m), {rid}, "", "");
        if (metric->verdict == scoring::Verdict::kPass ||
            metric->verdict == scoring::Verdict::kFail)
          c.text += std::string(" ") + scoring::to_string(metric->verdict);
        row.push_back(c);
      }
      t.rows.push_back(std::move(row));
    }
    if (!t.rows.empty()) doc.table(t);
  }

  const auto loaded = series_or_warning(doc, run, opt, "run " + rid, warnings);
  if (!loaded) return;
  const RunSeries& series = *loaded;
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
  auto base_plot = [&](const std::string& id, const std::string& title,
                       const std::string& y_label) {
    LinePlot p;
    p.id = fid + "-" + id;
    p.title = title;
    p.x_label = "t [s]";
    p.y_label = y_label;
    p.bands = bands;
    p.simplify_px = kSimplifyPx;
    return p;
  };
  const std::string files_note =
      " Series: truth from truth.csv, each algorithm from its estimates_<algorithm>.csv (as "
      "recorded, before the scorer's heading alignment); shaded: commanded motion steps.";

  // Position and attitude per axis against the truth (thesis figs. 4.7-4.13).
  struct Quantity {
    std::string column, label, unit;
    double factor;
  };
  const std::vector<Quantity> quantities = {
      {"px", "north position p_x", "m", 1.0}, {"py", "east position p_y", "m", 1.0},
      {"pz", "down position p_z", "m", 1.0},  {"roll", "roll", "deg", kRadToDeg},
      {"pitch", "pitch", "deg", kRadToDeg},   {"yaw", "yaw", "deg", kRadToDeg}};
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
    doc.figure({p.id, p.title,
                p.title + " of each algorithm against the commanded truth." + files_note,
                render_line_plot(p), series_csv(p, "t_s")});
  }

  // Error over time: position error norm and attitude error angle.
  {
    LinePlot pe = base_plot("position-error", rid + ": position error", "|p - p_truth| [m]");
    LinePlot ae =
        base_plot("attitude-error", rid + ": attitude error", "attitude error angle [deg]");
    const auto &tx = series.truth.column("px"), &ty = series.truth.column("py"),
               &tz = series.truth.column("pz");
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
        const double dot =
            std::abs(ew[i] * qw[i] + eqx[i] * qx[i] + eqy[i] * qy[i] + eqz[i] * qz[i]);
        aerr[i] = 2.0 * std::acos(std::min(1.0, dot)) * kRadToDeg;
      }
      pe.series.push_back({a, t, perr, est.file + ":px,py,pz - truth.csv:px,py,pz", rid, false});
      ae.series.push_back(
          {a, t, aerr, est.file + ":qw,qx,qy,qz vs truth.csv:qw,qx,qy,qz", rid, false});
    }
    // Errors of pipelines a decade or more apart (strapdown's metres, eskf's millimetres) are
    // only both readable on a log axis.
    for (LinePlot* p : {&pe, &ae}) {
      std::vector<double> medians;
      for (const auto& s : p->series) {
        std::vector<double> v;
        for (double y : s.y)
          if (std::isfinite(y) && y > 0) v.push_back(y);
        if (!v.empty()) {
          std::sort(v.begin(), v.end());
          medians.push_back(v[v.size() / 2]);
        }
      }
      if (medians.size() >= 2 && spans_decades(*std::min_element(medians.begin(), medians.end()),
                                               *std::max_element(medians.begin(), medians.end()))) {
        p->y_scale = AxisScale::kLog10;
        p->log_decades = 5;
        p->y_label += ", log";
      }
    }
    if (!pe.series.empty()) {
      doc.figure({pe.id, pe.title,
                  pe.title + ": distance between estimated and true position." + files_note,
                  render_line_plot(pe), series_csv(pe, "t_s")});
      doc.figure({ae.id, ae.title,
                  ae.title + ": rotation angle between estimated and true attitude." + files_note,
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
    for (const auto& s : steps_of(rec))
      if (s.kind == "rest") rest.intervals.emplace_back(s.start_s, s.end_s);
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
  int sine_k = 0;
  for (const auto& s : steps_of(rec)) {
    if (s.kind != "sine") continue;
    ++sine_k;
    const double t0 = s.start_s, t1 = s.end_s;
    const auto f_it = s.commanded.find("frequency_hz");
    const double f_cmd = f_it != s.commanded.end() ? f_it->second : 0.0;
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
    LinePlot psd = base_plot("sine" + k + "-psd",
                             rid + ": displacement power spectrum, sine step " + k, "PSD [m^2/Hz]");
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
      psd.series.push_back(
          {name, spec.frequency_hz, spec.psd, source + " (Hann, mean removed)", rid, dashed});
    };
    add("truth", series.truth.column(axis), "truth.csv:" + axis, true);
    for (const auto& a : algs)
      add(a, on_truth_time(series.estimates.at(a), axis, t),
          series.estimates.at(a).file + ":" + axis, false);
    doc.figure(
        {disp.id, disp.title,
         disp.title + " (" + format_number(f_cmd, 4) +
             " Hz commanded), truth and every algorithm, each minus its mean over the step." +
             files_note,
         render_line_plot(disp), series_csv(disp, "t_s")});
    doc.figure({psd.id, psd.title,
                psd.title +
                    ": one-sided modified periodogram (hikz::power_spectrum, Hann window) of the "
                    "displacement along " +
                    axis + " over the step [" + format_number(t0, 4) + ", " + format_number(t1, 4) +
                    "] s.",
                render_line_plot(psd), series_csv(psd, "f_hz")});
  }
}

// ---------------------------------------------------------------------------------------------
// Replays: a recording run through the pipelines, no ground truth.

bool is_replay(const RunEntry& r) { return r.record.replay.has_value(); }

/// Heading without its +-180 deg jumps, for drawing.
std::vector<double> unwrapped_deg(const std::vector<double>& yaw_rad) {
  std::vector<double> out(yaw_rad.size());
  double offset = 0;
  for (std::size_t i = 0; i < yaw_rad.size(); ++i) {
    if (i > 0 && std::isfinite(yaw_rad[i]) && std::isfinite(yaw_rad[i - 1])) {
      const double d = yaw_rad[i] - yaw_rad[i - 1];
      if (d > 3.141592653589793) offset -= 2 * 3.141592653589793;
      if (d < -3.141592653589793) offset += 2 * 3.141592653589793;
    }
    out[i] = (yaw_rad[i] + offset) * kRadToDeg;
  }
  return out;
}

void replay_section(Document& doc, const RunEntry& run, const ReportOptions& opt,
                    std::vector<std::string>& warnings) {
  const std::string rid = run.run_id;
  const std::string fid = "replay-" + slug(rid);
  const auto& rec = run.record;
  doc.heading(3, fid, "Replay " + rid);
  std::vector<std::string> inputs;
  if (rec.replay) inputs = rec.replay->inputs;
  doc.paragraph(
      "Recording " + (inputs.empty() ? scenario_of(run) : join(inputs, ", ")) +
      " replayed through every pipeline (no ground truth: the walk is judged by its closure, "
      "the distance from its end back to its start over its path length), folder " +
      run.dir.string() + ".");
  const auto loaded = series_or_warning(doc, run, opt, "replay " + rid, warnings);
  if (!loaded) return;
  const RunSeries& series = *loaded;
  std::vector<std::string> algs;
  {
    std::set<std::string> names;
    for (const auto& [a, f] : series.estimates)
      if (f.has("t") && f.has("px") && f.has("py") && f.has("pz") && f.column("t").size() >= 2)
        names.insert(a);
    algs = ordered(names);
  }
  if (algs.empty()) {
    doc.warning("replay " + rid + ": no estimate with t, px, py, pz; no figures");
    return;
  }
  double t0 = std::numeric_limits<double>::infinity(), t1 = -t0;
  for (const auto& a : algs) {
    const auto& t = series.estimates.at(a).column("t");
    t0 = std::min(t0, t.front()), t1 = std::max(t1, t.back());
  }
  auto rel_time = [&](const std::vector<double>& t) {
    std::vector<double> out(t.size());
    for (std::size_t i = 0; i < t.size(); ++i) out[i] = t[i] - t0;
    return out;
  };
  const auto& metrics_of =
      [&](const std::string& a) -> const std::map<std::string, record::MetricRecord>& {
    static const std::map<std::string, record::MetricRecord> none;
    const auto& algorithms = algorithms_of(rec);
    const auto it = algorithms.find(a);
    return it == algorithms.end() ? none : it->second.metrics;
  };
  auto metric_value = [&](const std::string& a, const std::string& m) -> std::optional<double> {
    const record::MetricRecord* v = rec.metric(a, m);
    return v ? v->value : std::nullopt;
  };

  // Top-down path, east to the right and north up, one unit per unit.
  {
    LinePlot p;
    p.id = fid + "-path";
    p.title = rid + ": path seen from above";
    p.x_label = "east p_y [m]";
    p.y_label = "north p_x [m]";
    p.equal_aspect = true;
    p.simplify_px = kSimplifyPx;
    p.height = 520;
    // A pipeline whose path is far larger than that of the best one (smallest closure) - the
    // strapdown's kilometres - would shrink every other path to a dot: it does not set the range
    // and is marked off scale.
    std::vector<double> extents;
    std::vector<std::array<double, 4>> boxes;
    for (const auto& a : algs) {
      const auto &x = series.estimates.at(a).column("py"), &y = series.estimates.at(a).column("px");
      std::array<double, 4> b{
          std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
      for (std::size_t i = 0; i < x.size(); ++i)
        if (std::isfinite(x[i]) && std::isfinite(y[i]))
          b[0] = std::min(b[0], x[i]), b[1] = std::max(b[1], x[i]), b[2] = std::min(b[2], y[i]),
          b[3] = std::max(b[3], y[i]);
      boxes.push_back(b);
      extents.push_back(std::max(b[1] - b[0], b[3] - b[2]));
    }
    double ref = 0, best_closure = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < algs.size(); ++k) {
      const auto c = metric_value(algs[k], "horizontal_closure");
      if (c && std::abs(*c) < best_closure) best_closure = std::abs(*c), ref = extents[k];
    }
    if (!(ref > 0)) {
      std::vector<double> sorted_ext = extents;
      std::sort(sorted_ext.begin(), sorted_ext.end());
      ref = sorted_ext[(sorted_ext.size() - 1) / 2];
    }
    double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo;
    std::vector<bool> off(algs.size(), false);
    for (std::size_t k = 0; k < algs.size(); ++k) {
      off[k] = ref > 0 && extents[k] > 4 * ref;
      if (!off[k]) xlo = std::min(xlo, boxes[k][0]), xhi = std::max(xhi, boxes[k][1]);
    }
    double ylo = std::numeric_limits<double>::infinity(), yhi = -ylo;
    for (std::size_t k = 0; k < algs.size(); ++k)
      if (!off[k]) ylo = std::min(ylo, boxes[k][2]), yhi = std::max(yhi, boxes[k][3]);
    if (xhi > xlo && yhi > ylo) {
      const double pad = 0.03 * std::max(xhi - xlo, yhi - ylo);
      p.x_range = std::make_pair(xlo - pad, xhi + pad);
      p.y_range = std::make_pair(ylo - pad, yhi + pad);
    }
    p.clip_span_ratio = 0;
    std::ostringstream csv;
    csv << "run_id,series,source,t_s,east_py_m,north_px_m\n";
    bool start_marked = false;
    for (std::size_t k = 0; k < algs.size(); ++k) {
      const auto& a = algs[k];
      const auto& est = series.estimates.at(a);
      const auto &x = est.column("py"), &y = est.column("px"), &t = est.column("t");
      const auto closure = metric_value(a, "horizontal_closure"),
                 dist = metric_value(a, "horizontal_closure_distance");
      // The legend carries each path's closure: fraction of the path length and distance.
      std::string name = a;
      if (closure) name += " " + format_number(100 * *closure, 2) + " %";
      if (dist && !off[k]) name += ", " + compact_number(*dist, DisplayUnit{"m", 1.0}) + " m";
      if (off[k]) name += " (off)";
      p.series.push_back({name, x, y, est.file + ":py,px", rid, false});
      for (std::size_t i = 0; i < x.size(); ++i)
        csv << rid << ',' << a << ',' << est.file << ":py;px," << format_number(t[i] - t0, 10)
            << ',' << format_number(x[i], 9) << ',' << format_number(y[i], 9) << '\n';
      if (off[k] || x.empty()) continue;
      if (!start_marked) {
        p.markers.push_back({x.front(), y.front(), "start", "#000000", true});
        start_marked = true;
      }
      p.markers.push_back({x.back(), y.back(), "", series_colour(a, k), false});
    }
    // The legend names carry the closure: colour each path by its pipeline's name.
    for (std::size_t k = 0; k < p.series.size(); ++k)
      p.colours.push_back(series_colour(algs[k], k));
    doc.figure(
        {p.id, p.title,
         p.title +
             ": each pipeline's horizontal position (estimates_<pipeline>.csv: py east, px north), "
             "the start (filled) and each end (ring) marked; the legend gives each path's "
             "horizontal closure, as a fraction of its path length and as a distance "
             "(record.json: algorithms.<pipeline>.metrics.horizontal_closure and "
             "horizontal_closure_distance). (off): a path more than 4 times the size of the "
             "best one's, drawn but not setting the scale.",
         render_line_plot(p), csv.str()});
  }

  auto time_plot = [&](const std::string& id, const std::string& title, const std::string& y_label,
                       const std::string& column, auto transform, const std::string& what) {
    LinePlot p;
    p.id = fid + "-" + id;
    p.title = rid + ": " + title;
    p.x_label = "t - t_start [s]";
    p.y_label = y_label;
    p.simplify_px = kSimplifyPx;
    for (const auto& a : algs) {
      const auto& est = series.estimates.at(a);
      if (!est.has(column)) continue;
      p.series.push_back({a, rel_time(est.column("t")), transform(est.column(column)),
                          est.file + ":" + column, rid, false});
    }
    if (p.series.empty()) return;
    doc.figure({p.id, p.title, p.title + " of each pipeline: " + what, render_line_plot(p),
                series_csv(p, "t_s")});
  };
  time_plot(
      "height", "height over time", "height -p_z [m]", "pz",
      [](const std::vector<double>& v) { return scaled(v, -1.0); },
      "minus the down position p_z (estimates_<pipeline>.csv:pz); a level walk stays near 0.");
  time_plot("heading", "heading over time", "heading [deg], unwrapped", "yaw", unwrapped_deg,
            "yaw (estimates_<pipeline>.csv:yaw) unwrapped, so a turn is a step rather than a jump "
            "at +-180 deg.");

  // Stance and still flags, one strip per pipeline and flag.
  {
    FlagStrips f;
    f.id = fid + "-flags";
    f.title = rid + ": stance and still flags";
    f.x_label = "t - t_start [s]";
    f.x_min = 0, f.x_max = t1 - t0;
    std::ostringstream csv;
    csv << "run_id,row,source,t_on_s,t_off_s\n";
    for (const auto& a : algs) {
      const auto& est = series.estimates.at(a);
      for (const char* flag : {"stance", "still", "yaw_correction"}) {
        if (!est.has(flag)) continue;
        auto iv = flag_intervals(rel_time(est.column("t")), est.column(flag));
        if (iv.empty()) continue;
        f.rows.push_back({a + " " + flag, iv, est.file + ":" + flag, rid});
      }
    }
    for (const auto& row : f.rows)
      for (const auto& [on, off] : row.intervals)
        csv << rid << ',' << csv_quote(row.name) << ',' << csv_quote(row.source) << ','
            << format_number(on, 10) << ',' << format_number(off, 10) << '\n';
    if (!f.rows.empty())
      doc.figure({f.id, f.title,
                  f.title +
                      ": stance (foot at rest, zero-velocity update) and still (zero rate) of each "
                      "pipeline that has them; a pipeline whose flag is never set has no strip.",
                  render_flag_strips(f), csv.str()});
  }

  // The replay's metrics, one column per pipeline.
  Table t;
  t.id = "table-" + fid;
  t.title = "Metrics of replay " + rid + ".";
  t.caption = "Values in display units (mm for m).";
  std::set<std::string> names;
  std::map<std::string, std::string> units;
  for (const auto& a : algs)
    for (const auto& [m, v] : metrics_of(a)) {
      names.insert(m);
      units[m] = v.unit;
    }
  t.columns = {"metric", "unit"};
  for (const auto& a : algs) t.columns.push_back(a);
  for (const auto& m : names) {
    const DisplayUnit du = display_unit(units[m]);
    std::vector<Cell> row{text_cell(m), text_cell(du.label)};
    for (const auto& a : algs) {
      const auto v = metric_value(a, m);
      row.push_back(v ? value_cell(*v, du, metric_field(a, m), {rid}, "", "") : text_cell(""));
    }
    t.rows.push_back(std::move(row));
  }
  if (!t.rows.empty()) doc.table(t);
}

}  // namespace

ReportSummary write_report(const ResultSet& set, const ReportOptions& opt) {
  std::error_code ec;
  fs::create_directories(opt.out_dir, ec);
  if (ec) throw ResultsError(opt.out_dir.string() + ": cannot create the folder: " + ec.message());
  Document doc(opt.out_dir, opt.title);
  std::vector<std::string> warnings = set.warnings;
  const auto stats = statistics_table(set, &warnings);
  // First screen: the headline table; the run list is last, folded.
  headline_section(doc, set, stats, warnings);
  std::vector<std::string> run_warnings;
  std::vector<const RunEntry*> replays;
  for (const auto& r : set.runs)
    if (is_replay(r)) replays.push_back(&r);
  if (!replays.empty()) {
    doc.heading(2, "replays", "Replays");
    for (const auto* r : replays) replay_section(doc, *r, opt, run_warnings);
  }
  references_section(doc, set, stats);
  distributions_section(doc, set, stats);

  doc.heading(2, "runs", "Runs in detail");
  std::set<std::string> drawn_scenarios;
  std::vector<const RunEntry*> detail;
  for (const auto& r : set.runs)
    if (!is_replay(r) && (opt.all_runs || drawn_scenarios.insert(scenario_of(r)).second))
      detail.push_back(&r);
  doc.paragraph(
      opt.all_runs
          ? "Every run."
          : "The first run (by run id) of each scenario; `rig report --all-runs` draws every run.");
  for (const auto* r : detail) run_section(doc, *r, opt, run_warnings);
  Document runs_page(opt.out_dir, opt.title + ": every run", "runs");
  overview_section(doc, runs_page, set, opt, warnings);
  const ReportSummary rs = runs_page.finish();

  Document page(opt.out_dir, opt.title + ": every metric", "statistics");
  statistics_page(page, stats);
  const ReportSummary ps = page.finish();
  ReportSummary s = doc.finish();
  s.figures += ps.figures + rs.figures, s.tables += ps.tables + rs.tables,
      s.csv_files += ps.csv_files + rs.csv_files;
  s.warnings = warnings;
  s.warnings.insert(s.warnings.end(), run_warnings.begin(), run_warnings.end());
  return s;
}

}  // namespace rig::report
