// `rig report` and `rig compare` end to end, on runs made by the real `rig run`.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <set>

#include "rig/io/csv_table.h"
#include "rig/report/svg_plot.h"
#include "tests/rig/report_fixture.h"

namespace {

namespace fs = std::filesystem;
using rig_test::json_at;
using rig_test::read_text;
using rig_test::run_rig;
using rig_test::shared_runs;

std::size_t count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) ++n;
  return n;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

/// The rows of a CSV file whose cells may be quoted ("a, b", "say ""x""") or hold no newline.
std::vector<std::vector<std::string>> quoted_csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string cell;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"')
        cell += '"', ++i;
      else if (c == '"')
        quoted = false;
      else
        cell += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      row.push_back(std::move(cell)), cell.clear();
    } else if (c == '\n') {
      row.push_back(std::move(cell)), cell.clear();
      rows.push_back(std::move(row)), row.clear();
    } else {
      cell += c;
    }
  }
  return rows;
}

/// The attributes ` name="value"` of one tag.
std::map<std::string, std::string> attributes(const std::string& tag) {
  std::map<std::string, std::string> out;
  const std::regex re(" ([a-z-]+)=\"([^\"]*)\"");
  for (std::sregex_iterator it(tag.begin(), tag.end(), re), e; it != e; ++it)
    out[(*it)[1]] = (*it)[2];
  return out;
}

/// A table cell holding a number or a record's text, with the provenance it has (docs/report.md,
/// "Tracing a number"): its own data-field, data-source and run attribute, else its row's
/// (<tr>); its own data-stat, else its column header's (<th>); data-runset resolved to the runs
/// the page's run-sets list gives it (put in data-runs).
struct TracedCell {
  std::map<std::string, std::string> attr;
  std::string text;
  std::string table, column;  ///< the table's id and the column's header
  std::size_t row = 0;        ///< 1-based, as in the table's CSV
  bool inherited = false;     ///< took an attribute from its row or column
  std::string get(const std::string& k) const {
    const auto it = attr.find(k);
    return it == attr.end() ? std::string() : it->second;
  }
};

std::vector<TracedCell> traced_cells(const std::string& html) {
  std::map<std::string, std::string> run_sets;
  const std::regex li("<li id=\"(runs-[0-9]+)\" data-runs=\"([^\"]*)\"");
  for (std::sregex_iterator it(html.begin(), html.end(), li), e; it != e; ++it)
    run_sets[(*it)[1]] = (*it)[2];
  std::vector<TracedCell> out;
  for (auto t = html.find("<table>"); t != std::string::npos; t = html.find("<table>", t + 1)) {
    const auto t_end = html.find("</table>", t);
    const auto head_end = html.find("</thead>", t);
    const auto figure = html.rfind("<figure class=\"table\" id=\"", t);
    const std::string table =
        attributes(html.substr(figure, html.find('>', figure) - figure))["id"];
    std::vector<std::map<std::string, std::string>> columns;
    std::vector<std::string> names;
    for (auto h = html.find("<th", t); h < head_end; h = html.find("<th", h + 1))
      if (html.compare(h, 4, "<th>") == 0 || html.compare(h, 4, "<th ") == 0) {
        const auto h_end = html.find('>', h);
        columns.push_back(attributes(html.substr(h, h_end - h)));
        names.push_back(html.substr(h_end + 1, html.find("</th>", h_end) - h_end - 1));
      }
    std::size_t row_number = 0;
    for (auto r = html.find("<tr", head_end); r < t_end; r = html.find("<tr", r + 1)) {
      ++row_number;
      const auto row = attributes(html.substr(r, html.find('>', r) - r));
      const auto r_end = html.find("</tr>", r);
      std::size_t column = 0;
      for (auto d = html.find("<td", r); d < r_end; d = html.find("<td", d + 1), ++column) {
        const auto tag_end = html.find('>', d);
        TracedCell c;
        c.attr = attributes(html.substr(d, tag_end - d));
        c.text = html.substr(tag_end + 1, html.find("</td>", tag_end) - tag_end - 1);
        c.table = table, c.row = row_number, c.column = column < names.size() ? names[column] : "";
        if (!c.attr.count("data-value") && !c.attr.count("data-stat") &&
            !c.attr.count("data-field"))
          continue;
        for (const char* k : {"data-field", "data-source"})
          if (!c.attr.count(k) && row.count(k)) c.attr[k] = row.at(k), c.inherited = true;
        if (!c.attr.count("data-run") && !c.attr.count("data-runs") && !c.attr.count("data-runset"))
          for (const char* k : {"data-run", "data-runs", "data-runset"})
            if (row.count(k)) c.attr[k] = row.at(k), c.inherited = true;
        if (!c.attr.count("data-stat") && column < columns.size() &&
            columns[column].count("data-stat"))
          c.attr["data-stat"] = columns[column].at("data-stat"), c.inherited = true;
        if (c.attr.count("data-runset")) {
          EXPECT_TRUE(run_sets.count(c.attr["data-runset"])) << c.attr["data-runset"];
          c.attr["data-runs"] = run_sets[c.attr["data-runset"]];
        }
        out.push_back(std::move(c));
      }
    }
  }
  return out;
}

fs::path make_report(const std::vector<fs::path>& inputs, const fs::path& out,
                     const std::string& extra = "") {
  // Built with a stream: GCC 12 warns falsely (-Wrestrict) on `" " + path.string()` here.
  std::ostringstream args;
  args << "report";
  for (const auto& p : inputs) args << ' ' << p.string();
  args << " --out " << out.string() << ' ' << extra;
  const auto r = run_rig(args.str());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return out / "report.html";
}

class ReportCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    out_ = std::make_unique<rig_test::TempDir>("rig-report-out");
    make_report({shared_runs().results}, out_->path() / "a");
    html_ = read_text(out_->path() / "a" / "report.html");
  }
  static void TearDownTestSuite() { out_.reset(); }
  static inline std::unique_ptr<rig_test::TempDir> out_;
  static inline std::string html_;
  fs::path dir() const { return out_->path() / "a"; }
};

TEST_F(ReportCommand, WritesHtmlMarkdownAndAStandaloneSvgAndCsvPerFigure) {
  ASSERT_FALSE(html_.empty());
  EXPECT_TRUE(fs::exists(dir() / "report.md"));
  std::size_t svg_files = 0;
  for (const auto& e : fs::directory_iterator(dir() / "figures")) {
    ++svg_files;
    const std::string svg = read_text(e.path());
    EXPECT_EQ(svg.rfind("<?xml", 0), 0u) << e.path();
    EXPECT_NE(svg.find("xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
    const std::string id = e.path().stem().string();
    EXPECT_TRUE(fs::exists(dir() / "data" / (id + ".csv"))) << id;
    EXPECT_NE(html_.find("id=\"fig-" + id + "\""), std::string::npos) << id;
  }
  EXPECT_EQ(count(html_, "<svg "), svg_files);
  // Two scenarios drawn in detail: 9 figures for the linear run (6 axes, 2 errors, flags), 11
  // for the shaker (its sine step adds displacement and spectrum), and at least one
  // distribution figure per scenario.
  EXPECT_GE(svg_files, 9u + 11u + 2u);
  for (const char* id : {"overview", "references", "distributions", "runs"})
    EXPECT_NE(html_.find(std::string("id=\"") + id + "\""), std::string::npos) << id;
}

TEST_F(ReportCommand, IsSelfContained) {
  // No script, stylesheet, font or image fetched from anywhere: the only URL is the SVG
  // namespace name, which is never fetched.
  EXPECT_EQ(html_.find("<script"), std::string::npos);
  EXPECT_EQ(html_.find("<link"), std::string::npos);
  EXPECT_EQ(html_.find("@import"), std::string::npos);
  EXPECT_EQ(html_.find("<img"), std::string::npos);
  std::string stripped =
      std::regex_replace(html_, std::regex("xmlns=\"http://www.w3.org/2000/svg\""), "");
  EXPECT_EQ(stripped.find("http://"), std::string::npos);
  EXPECT_EQ(stripped.find("https://"), std::string::npos);
  // Every link is to an anchor in the page or to a file the report wrote.
  const std::regex href("href=\"([^\"]*)\"");
  std::set<std::string> ids;
  const std::regex id_re(" id=\"([^\"]*)\"");
  for (std::sregex_iterator it(html_.begin(), html_.end(), id_re), e; it != e; ++it)
    ids.insert((*it)[1]);
  std::size_t links = 0;
  for (std::sregex_iterator it(html_.begin(), html_.end(), href), e; it != e; ++it, ++links) {
    const std::string target = (*it)[1];
    if (target.rfind('#', 0) == 0)
      EXPECT_TRUE(ids.count(target.substr(1))) << target;
    else
      EXPECT_TRUE(fs::exists(dir() / target)) << target;
  }
  EXPECT_GT(links, 30u);
}

TEST_F(ReportCommand, EveryTableNumberTracesToItsRunRecord) {
  // Records by run id, read independently of the report code.
  std::map<std::string, nlohmann::json> records;
  for (const auto& run : shared_runs().runs) {
    const auto j = nlohmann::json::parse(read_text(run / "record.json"));
    records[j["run_id"].get<std::string>()] = j;
  }
  // On the report and on the statistics page, every cell that holds a number, with the
  // provenance its row and column give it.
  std::size_t single = 0, means = 0;
  for (const char* page : {"report.html", "statistics.html"}) {
    for (const TracedCell& cell : traced_cells(read_text(dir() / page))) {
      if (!cell.attr.count("data-value")) continue;
      const std::string field = cell.get("data-field");
      const double value = std::stod(cell.get("data-value"));
      ASSERT_FALSE(field.empty()) << page << ": " << cell.text;
      const std::string run = cell.get("data-run");
      const std::string stat = cell.get("data-stat");
      if (!run.empty() &&
          (stat.empty() || stat == "mean" || stat == "median" || stat == "min" || stat == "max")) {
        // One run: the value is the record's field itself.
        ASSERT_TRUE(records.count(run)) << run;
        const auto v = json_at(records[run], field);
        ASSERT_TRUE(v.is_number()) << run << " " << field;
        EXPECT_DOUBLE_EQ(v.get<double>(), value) << page << ": " << field << " " << cell.text;
        ++single;
      }
      const auto runs = split(cell.get("data-runs"));
      if (runs.size() > 1 && stat == "mean") {
        double sum = 0;
        for (const auto& id : runs) {
          ASSERT_TRUE(records.count(id)) << id;
          sum += json_at(records[id], field).get<double>();
        }
        EXPECT_NEAR(sum / static_cast<double>(runs.size()), value,
                    1e-12 * std::max(1.0, std::abs(value)))
            << page << ": " << field << " " << cell.text;
        ++means;
      }
    }
  }
  EXPECT_GT(single, 100u);  // per-run metric tables and the thesis's numbers
  EXPECT_GT(means, 10u);    // exp1 over its two repetitions
}

TEST_F(ReportCommand, ARowsSharedProvenanceIsWrittenOnceOnTheRow) {
  // A statistics row (one metric of one algorithm) names its field, runs and source once on the
  // <tr>; its statistic cells carry only their value (the statistic is the column's).
  const std::string page = read_text(dir() / "statistics.html");
  const auto row = page.find("<tr data-runs=\"");
  ASSERT_NE(row, std::string::npos);
  const std::string tr = page.substr(row, page.find("</tr>", row) - row);
  EXPECT_EQ(count(tr, "data-field="), 1u) << tr;
  EXPECT_EQ(count(tr, "data-runs="), 1u) << tr;
  EXPECT_EQ(count(tr, "data-source="), 1u) << tr;
  EXPECT_EQ(count(tr, "data-value="), 9u) << tr;  // mean ... ci95 high (no pass rate: no limit)
  // and on every page, each cell holding a number or a record's text resolves to what its
  // table's CSV lists for it (the CSV names every cell's provenance in full)
  std::vector<TracedCell> cells;
  for (const char* p : {"report.html", "statistics.html", "runs.html"}) {
    const auto c = traced_cells(read_text(dir() / p));
    cells.insert(cells.end(), c.begin(), c.end());
  }
  std::size_t checked = 0, inherited = 0;
  for (const auto& e : fs::directory_iterator(dir() / "data")) {
    if (e.path().filename().string().rfind("table-", 0) != 0) continue;
    const auto rows = quoted_csv_rows(read_text(e.path()));
    ASSERT_FALSE(rows.empty()) << e.path();
    ASSERT_EQ(rows[0].size(), 11u)
        << e.path();  // table,row,column,text,value,stat,field,source,run_ids,low,high
    for (std::size_t r = 1; r < rows.size(); ++r) {
      ASSERT_EQ(rows[r].size(), 11u) << e.path() << " row " << r + 1;
      auto at = [&](std::size_t c) { return rows[r][c]; };
      if (at(4).empty() && at(6).empty()) continue;  // a label
      const auto it = std::find_if(cells.begin(), cells.end(), [&](const TracedCell& c) {
        return c.table == at(0) && std::to_string(c.row) == at(1) &&
               c.column == rig::report::xml_escape(at(2));
      });
      const std::string where = e.path().string() + " line " + std::to_string(r + 1);
      ASSERT_NE(it, cells.end()) << where;
      // (the page escapes text in attributes: compare what the CSV holds escaped the same way)
      EXPECT_EQ(it->get("data-value"), at(4)) << where;
      EXPECT_EQ(it->get("data-stat"), rig::report::xml_escape(at(5))) << where;
      EXPECT_EQ(it->get("data-field"), rig::report::xml_escape(at(6))) << where;
      EXPECT_EQ(it->get("data-source"), rig::report::xml_escape(at(7))) << where;
      EXPECT_EQ(it->get("data-runs").empty() ? it->get("data-run") : it->get("data-runs"),
                rig::report::xml_escape(at(8)))
          << where;
      ++checked;
      inherited += it->inherited;
    }
  }
  EXPECT_GT(checked, 500u);
  EXPECT_GT(inherited, 200u);  // most take something from their row or column
}

TEST_F(ReportCommand, PutsTheThesisNumbersBesideOurs) {
  const std::string md = read_text(dir() / "report.md");
  // Table 4.1: IKZ 0.2418 m and HIKZ 0.1132 m on experiment 1, in mm; Table 4.3: 6.2546 Hz.
  EXPECT_NE(md.find("thesis Table 4.1: ikz"), std::string::npos);
  EXPECT_NE(md.find("| 241.8 |"), std::string::npos);
  EXPECT_NE(md.find("113.2"), std::string::npos);
  EXPECT_NE(md.find("6.255"), std::string::npos);
  EXPECT_NE(html_.find("data-field=\"references[0].value\""), std::string::npos);
}

TEST_F(ReportCommand, TheShakerSpectrumPeaksAtTheCommandedFrequency) {
  fs::path csv;
  for (const auto& e : fs::directory_iterator(dir() / "data"))
    if (e.path().filename().string().find("shaker_6_25hz") != std::string::npos &&
        e.path().filename().string().find("sine1-psd") != std::string::npos)
      csv = e.path();
  ASSERT_FALSE(csv.empty());
  const auto table = rig::io::read_csv(csv);
  ASSERT_TRUE(table) << table.error().to_string();
  const auto f = table.value().numeric_column(1);
  const auto truth = table.value().numeric_column(2);  // first series: the truth
  ASSERT_TRUE(f && truth);
  EXPECT_NE(table.value().header()[2].find("truth.csv:"), std::string::npos);
  const auto peak =
      std::max_element(truth.value().begin(), truth.value().end()) - truth.value().begin();
  // 4.96 s of shaking: bins 0.2 Hz apart.
  EXPECT_NEAR(f.value()[static_cast<std::size_t>(peak)], 6.25, 0.21);
  // Every row names the run.
  for (std::size_t r = 0; r < table.value().row_count(); ++r)
    EXPECT_NE(table.value().cell(r, 0).find("shaker_6_25hz"), std::string::npos);
}

TEST_F(ReportCommand, GivesTheSameBytesForTheSameInputs) {
  make_report({shared_runs().results}, out_->path() / "b");
  EXPECT_EQ(read_text(out_->path() / "b" / "report.html"), html_);
  EXPECT_EQ(read_text(out_->path() / "b" / "report.md"), read_text(dir() / "report.md"));
}

TEST_F(ReportCommand, UsesACampaignsStatisticsWhenItHasThem) {
  // GIVEN a campaign folder holding exp1's two runs and a campaign.json whose statistics entry
  // for hikz's final position error carries the records' mean
  rig_test::TempDir campaign("rig-report-campaign");
  std::vector<double> v;
  nlohmann::json runs = nlohmann::json::array();
  for (int k = 0; k < 2; ++k) {
    const fs::path src = shared_runs().runs[static_cast<std::size_t>(k)];
    fs::copy(src, campaign.path() / src.filename(), fs::copy_options::recursive);
    const auto rec = nlohmann::json::parse(read_text(src / "record.json"));
    v.push_back(
        rec["algorithms"]["hikz"]["metrics"]["final_position_error"]["value"].get<double>());
    runs.push_back({{"run_id", rec["run_id"]},
                    {"scenario", "exp1_x_plus"},
                    {"repetition", k},
                    {"seed", rec["seed"]},
                    {"dir", src.filename().string()},
                    {"outcome", rec["outcome"]}});
  }
  const double mean = (v[0] + v[1]) / 2, sd = std::abs(v[0] - v[1]) / std::sqrt(2.0);
  const nlohmann::json c{
      {"schema", "hikz-rig/campaign"},
      {"schema_version", 1},
      {"campaign_id", "c-test"},
      {"state", "finished"},
      {"started_utc", "2026-12-14T00:00:00Z"},
      {"finished_utc", "2026-12-14T00:01:00Z"},
      {"rig", "sim"},
      {"repetitions", 2},
      {"shard", nullptr},
      {"scenarios", {{{"name", "exp1_x_plus"}, {"file", "scenarios/thesis/exp1_x_plus.yaml"}}}},
      {"runs", runs},
      {"statistics",
       {{{"scenario", "exp1_x_plus"},
         {"algorithm", "hikz"},
         {"metric", "final_position_error"},
         {"unit", "m"},
         {"n", 2},
         {"mean", mean},
         {"std", sd},
         {"median", mean},
         {"p05", v[0]},
         {"p25", v[0]},
         {"p75", v[1]},
         {"p95", v[1]},
         {"min", std::min(v[0], v[1])},
         {"max", std::max(v[0], v[1])},
         {"ci95_low", mean - 1},
         {"ci95_high", mean + 1},
         {"pass_rate", 1.0}}}},
      {"paired", nlohmann::json::array()}};
  rig_test::write_text(campaign.path() / "campaign.json", c.dump(2));
  // WHEN the report is made from the campaign folder
  make_report({campaign.path()}, campaign.path() / "report");
  const std::string html = read_text(campaign.path() / "report" / "report.html");
  // THEN that cell names the campaign entry as its source, and the others the records
  EXPECT_NE(html.find("data-source=\"" + (campaign.path() / "campaign.json").string() +
                      ":statistics[0]\""),
            std::string::npos);
  EXPECT_NE(html.find("data-source=\"records\""), std::string::npos);
  EXPECT_NE(html.find("Campaign c-test"), std::string::npos);
  // the campaign's made-up CI (mean +- 1 m) is shown, not a recomputed one
  std::size_t ci = 0;
  for (const auto& cell : traced_cells(html))
    if (cell.get("data-stat") == "ci95_low" &&
        cell.get("data-field") == "algorithms.hikz.metrics.final_position_error.value") {
      EXPECT_EQ(cell.get("data-source"),
                (campaign.path() / "campaign.json").string() + ":statistics[0]");
      EXPECT_EQ(cell.get("data-value"), rig::report::format_number(mean - 1, 17));
      ++ci;
    }
  EXPECT_EQ(ci, 1u);  // in the key metrics of exp1
}

TEST(ReportCommandErrors, NameTheFileAndWhereItIsWrong) {
  rig_test::TempDir d("rig-report-bad");
  auto r =
      run_rig("report " + (d.path() / "missing").string() + " --out " + (d.path() / "o").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find((d.path() / "missing").string() + ": no such file"), std::string::npos)
      << r.output;

  fs::create_directories(d.path() / "run");
  rig_test::write_text(d.path() / "run" / "record.json",
                       "{\n  \"schema\": \"hikz-rig/run-record\",\n  \"x\": [1,,2]\n}\n");
  r = run_rig("report " + (d.path() / "run").string() + " --out " + (d.path() / "o").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("record.json"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("line 3, column"), std::string::npos) << r.output;

  rig_test::write_text(d.path() / "run" / "record.json",
                       R"({"schema": "hikz-rig/run-record", "schema_version": 2})");
  r = run_rig("report " + (d.path() / "run").string() + " --out " + (d.path() / "o").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("schema_version must be 1"), std::string::npos) << r.output;
}

TEST(ReportCommandErrors, ARunWithABrokenSeriesIsReportedNotFatal) {
  // GIVEN a copy of a run whose truth.csv has a bad cell on line 3
  rig_test::TempDir d("rig-report-badcsv");
  const fs::path src = shared_runs().runs[0];
  const fs::path run = d.path() / src.filename();
  fs::copy(src, run, fs::copy_options::recursive);
  std::string truth = read_text(run / "truth.csv");
  const auto line3 = truth.find('\n', truth.find('\n') + 1) + 1;
  truth.replace(line3, truth.find(',', line3) - line3, "zero");
  rig_test::write_text(run / "truth.csv", truth);
  // WHEN the report is made
  const auto r = run_rig("report " + run.string() + " --out " + (d.path() / "o").string());
  // THEN it is written, with the run's metrics, and the warning names file, line and column
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("truth.csv: line 3, column 1"), std::string::npos) << r.output;
  const std::string html = read_text(d.path() / "o" / "report.html");
  EXPECT_NE(html.find("figures not drawn"), std::string::npos);
  EXPECT_NE(html.find("Metrics of run"), std::string::npos);
}

TEST(CompareCommand, FindsNoChangeBetweenASetAndItselfAndReportsMeansFromTheRecords) {
  const auto& runs = shared_runs();
  auto r =
      run_rig("compare " + runs.results.string() + " " + runs.results.string() + " --json", false);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["schema"], "hikz-rig/comparison");
  ASSERT_GT(j["rows"].size(), 50u);
  double v0 = 0, v1 = 0;
  for (int k = 0; k < 2; ++k) {
    const auto rec =
        nlohmann::json::parse(read_text(runs.runs[static_cast<std::size_t>(k)] / "record.json"));
    (k == 0 ? v0 : v1) =
        rec["algorithms"]["eskf"]["metrics"]["final_position_error"]["value"].get<double>();
  }
  bool found = false;
  for (const auto& row : j["rows"]) {
    if (row["change"].is_number()) {
      EXPECT_EQ(row["change"].get<double>(), 0.0);
    }
    EXPECT_NE(row["significant"], "yes");
    if (row["scenario"] == "exp1_x_plus" && row["algorithm"] == "eskf" &&
        row["metric"] == "final_position_error") {
      found = true;
      EXPECT_DOUBLE_EQ(row["a"]["mean"].get<double>(), (v0 + v1) / 2);
      EXPECT_EQ(row["a"]["n"], 2);
      EXPECT_EQ(row["significant"], "no");
    }
  }
  EXPECT_TRUE(found);
}

TEST(CompareCommand, PrintsTextAndMarkdownTablesThatStateTheTest) {
  const auto& runs = shared_runs();
  const std::string a = runs.runs[0].string(), b = runs.results.string();
  auto text = run_rig("compare " + a + " " + b, false);
  ASSERT_EQ(text.exit_code, 0) << text.output;
  EXPECT_NE(text.output.find("mean A"), std::string::npos);
  EXPECT_NE(text.output.find("Welch's t-test"), std::string::npos);
  // shaker rows exist only in B
  EXPECT_NE(text.output.find("shaker_6_25hz"), std::string::npos);
  auto md = run_rig("compare " + a + " " + b + " --md", false);
  ASSERT_EQ(md.exit_code, 0);
  EXPECT_NE(md.output.find("| scenario | algorithm | metric |"), std::string::npos);
  EXPECT_EQ(run_rig("compare " + a + " /nonexistent/x").exit_code, 1);
}

}  // namespace

namespace {

std::size_t occurrences(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) ++n;
  return n;
}

TEST(ReportOfAReplay, DrawsTheWalksPathHeightHeadingAndFlags) {
  // GIVEN the OpenShoe walk data_inert_30.txt replayed through every pipeline
  const fs::path input = fs::path(RIG_SHARED_DATA_DIR) / "openshoe_walks" / "data_inert_30.txt";
  ASSERT_TRUE(fs::exists(input)) << "missing data set " << input << " (RIG_SHARED_DATA_DIR)";
  rig_test::TempDir d("rig-report-replay");
  const auto replay =
      run_rig("replay --input " + input.string() + " --format " + std::string(RIG_SOURCE_DIR) +
              "/scenarios/formats/openshoe_walks.yaml --out " + (d.path() / "walk").string());
  ASSERT_EQ(replay.exit_code, 0) << replay.output;
  // WHEN it is reported
  const auto r = run_rig("report " + (d.path() / "walk").string() + " --out " +
                         (d.path() / "report").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
  const std::string html = read_text(d.path() / "report" / "report.html");
  // THEN the replay has its section with the path seen from above, height, heading and flags
  EXPECT_NE(html.find("<h2 id=\"replays\""), std::string::npos);
  for (const char* fig : {"-path", "-height", "-heading", "-flags"})
    EXPECT_NE(html.find("id=\"fig-replay-walk" + std::string(fig) + "\""), std::string::npos)
        << fig;
  // and the path figure has a line per pipeline, the start and every end marked, and the
  // closure in its legend
  const auto a = html.find("id=\"fig-replay-walk-path\""), b = html.find("</figure>", a);
  const std::string path = html.substr(a, b - a);
  EXPECT_EQ(occurrences(path, "<g class=\"series\""), 5u);
  EXPECT_EQ(occurrences(path, "<g class=\"marker\""), 1u + 5u - occurrences(path, " (off)</text>"));
  EXPECT_NE(path.find(">start<"), std::string::npos);
  EXPECT_NE(path.find("eskf 0.68 %"), std::string::npos)
      << "eskf's horizontal closure, 0.68 % of its path";
  EXPECT_NE(path.find("data-source=\"estimates_eskf.csv:py,px\""), std::string::npos);
  // and the headline table summarizes the walk by its closure
  EXPECT_NE(html.find("id=\"table-headline\""), std::string::npos);
  EXPECT_NE(html.find("data-field=\"algorithms.eskf.metrics.closure.value\""), std::string::npos);
}

}  // namespace
