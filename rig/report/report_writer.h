#pragma once
// `rig report`: a self-contained report.html (inline CSS and SVG, no script, no external
// resource), report.md, every figure as a standalone SVG and the CSV behind every figure and
// table. Every number traces to a run record: table cells carry data-run(s)/data-field
// attributes (record.json field, or campaign.json entry), or take them from their row where the
// row's cells share them, and every CSV carries run ids.
#include <filesystem>
#include <string>
#include <vector>

#include "rig/report/result_set.h"

namespace rig::report {

struct ReportOptions {
  std::filesystem::path out_dir;  ///< gets report.html, report.md, figures/, data/
  std::string title = "Rig results";
  /// Time-series figures for every run; by default only for the first run (by run id) of each
  /// scenario, since a campaign of many runs would otherwise give thousands of figures.
  bool all_runs = false;
  std::vector<std::string> algorithms;  ///< estimates drawn in the figures (empty: all)
  std::vector<std::string> inputs;      ///< the paths given, listed in the overview
};

struct ReportSummary {
  std::filesystem::path html, markdown;
  std::size_t figures = 0, tables = 0, csv_files = 0;
  std::vector<std::string> warnings;
};

/// Writes the report. Throws ResultsError for an output folder that cannot be written; a run
/// whose series cannot be read is reported in the document (and in warnings), not fatal.
ReportSummary write_report(const ResultSet& set, const ReportOptions& options);

/// The display unit of a record unit and the factor to it: m -> mm, rad -> mrad, else as is.
struct DisplayUnit {
  std::string label;
  double factor = 1.0;
};
DisplayUnit display_unit(const std::string& unit);

}  // namespace rig::report
