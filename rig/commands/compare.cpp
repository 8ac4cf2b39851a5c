#include "rig/commands/compare.h"

#include <iostream>
#include <memory>

#include "rig/report/compare.h"

namespace rig::commands {

namespace {
struct CompareArgs {
  std::string a, b;
  bool md = false, json = false, significant_only = false;
  double alpha = 0.05;
};

int run(const CompareArgs& args) {
  try {
    const auto set_a = report::load_results({args.a});
    const auto set_b = report::load_results({args.b});
    std::vector<std::string> warnings;
    const auto stats_a = report::statistics_table(set_a, &warnings);
    const auto stats_b = report::statistics_table(set_b, &warnings);
    for (const auto& w : set_a.warnings) std::cerr << "rig compare: warning: " << w << "\n";
    for (const auto& w : set_b.warnings) std::cerr << "rig compare: warning: " << w << "\n";
    for (const auto& w : warnings) std::cerr << "rig compare: warning: " << w << "\n";
    report::CompareOptions opt;
    opt.alpha = args.alpha;
    opt.significant_only = args.significant_only;
    const auto rows = report::compare_statistics(stats_a, stats_b, opt);
    if (args.json) {
      std::cout << report::comparison_json(rows, opt, args.a, args.b).dump(2) << "\n";
    } else if (args.md) {
      std::cout << "A: `" << args.a << "` (" << set_a.runs.size() << " runs), B: `" << args.b
                << "` (" << set_b.runs.size() << " runs)\n\n"
                << report::comparison_markdown(rows, opt);
    } else {
      std::cout << "A: " << args.a << " (" << set_a.runs.size() << " runs)\nB: " << args.b << " ("
                << set_b.runs.size() << " runs)\n"
                << report::comparison_text(rows, opt);
    }
  } catch (const report::ResultsError& e) {
    std::cerr << "rig compare: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
}  // namespace

void add_compare_command(CLI::App& app) {
  auto args = std::make_shared<CompareArgs>();
  auto* cmd = app.add_subcommand("compare", "what changed between two campaigns or sets of runs");
  cmd->add_option("a", args->a, "baseline: campaign folder, run folder or folder of runs")
      ->required();
  cmd->add_option("b", args->b, "the one compared with it")->required();
  auto* md = cmd->add_flag("--md", args->md, "Markdown table");
  cmd->add_flag("--json", args->json, "JSON (schema hikz-rig/comparison)")->excludes(md);
  cmd->add_option("--alpha", args->alpha, "significance level of the two-sided Welch t-test")
      ->capture_default_str()
      ->check(CLI::Range(1e-9, 0.5));
  cmd->add_flag("--significant-only", args->significant_only, "list only significant changes");
  cmd->callback([args] {
    const int rc = run(*args);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace rig::commands
