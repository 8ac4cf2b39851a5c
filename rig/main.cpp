// The `rig` command: scenario runner, analysis tools and reports.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "rig/analysis/shm_command.h"
#include "rig/commands/demo.h"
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
  rig::add_analyze_commands(app);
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
