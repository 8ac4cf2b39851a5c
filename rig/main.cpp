// The `rig` command: scenario runner, analysis tools and reports.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <string>

#include "rig/analysis/shm_command.h"
#include "rig/commands/calibrate.h"
#include "rig/commands/campaign.h"
#include "rig/commands/compare.h"
#include "rig/commands/demo.h"
#include "rig/commands/history.h"
#include "rig/commands/ports.h"
#include "rig/commands/replay.h"
#include "rig/commands/report.h"
#include "rig/commands/run.h"
#include "rig/commands/validate.h"
#include "rig/version.h"

int main(int argc, char** argv) {
  CLI::App app{"rig: hardware-in-the-loop test rig controller for motion tables"};
  app.require_subcommand(1);
  app.add_subcommand("version", "print the software version")->callback([] {
    std::cout << "rig " << rig::software_version() << "\n";
  });
  rig::commands::add_demo_command(app);
  rig::commands::add_validate_command(app);
  rig::commands::add_run_command(app);
  rig::commands::add_campaign_command(app);
  rig::commands::add_merge_command(app);
  rig::commands::add_history_command(app);
  rig::commands::add_replay_command(app);
  rig::commands::add_ports_command(app);
  rig::add_analyze_commands(app);
  rig::commands::add_report_command(app);
  rig::commands::add_compare_command(app);
  rig::commands::add_calibrate_command(app);
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    std::string names;
    for (const auto* sub : app.get_subcommands({})) {
      known |= sub->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::cerr << "rig: unknown command '" << argv[1] << "' (commands: " << names << ")\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "rig: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
