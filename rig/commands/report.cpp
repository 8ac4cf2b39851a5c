#include "rig/commands/report.h"

#include <fmt/core.h>

#include <iostream>
#include <memory>

#include "rig/report/report_writer.h"

namespace rig::commands {

namespace {
struct ReportArgs {
  std::vector<std::string> results;
  std::string out = "report";
  std::string title = "Rig results";
  std::vector<std::string> algorithms;
  bool all_runs = false;
};

int run(const ReportArgs& a) {
  std::vector<std::filesystem::path> paths(a.results.begin(), a.results.end());
  try {
    const report::ResultSet set = report::load_results(paths);
    report::ReportOptions opt;
    opt.out_dir = a.out;
    opt.title = a.title;
    opt.all_runs = a.all_runs;
    opt.algorithms = a.algorithms;
    opt.inputs = a.results;
    const auto s = report::write_report(set, opt);
    for (const auto& w : s.warnings) std::cerr << "rig report: warning: " << w << "\n";
    fmt::print("report: {} ({} runs, {} figures, {} tables, {} CSV files)\nmarkdown: {}\n",
               s.html.string(), set.runs.size(), s.figures, s.tables, s.csv_files,
               s.markdown.string());
  } catch (const report::ResultsError& e) {
    std::cerr << "rig report: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
}  // namespace

void add_report_command(CLI::App& app) {
  auto args = std::make_shared<ReportArgs>();
  auto* cmd =
      app.add_subcommand("report", "write an HTML and Markdown report of runs and campaigns");
  cmd->add_option("results", args->results, "run folders, folders of runs, campaign folders")
      ->required();
  cmd->add_option("--out,-o", args->out, "output folder")->capture_default_str();
  cmd->add_option("--title", args->title, "report title")->capture_default_str();
  cmd->add_option("--algorithms", args->algorithms,
                  "estimates drawn in the run figures (default: all)")
      ->delimiter(',');
  cmd->add_flag("--all-runs", args->all_runs,
                "draw the time series of every run (default: the first run of each scenario)");
  cmd->callback([args] {
    const int rc = run(*args);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace rig::commands
