// The `rig` command: scenario runner, analysis tools and reports.
#include <CLI/CLI.hpp>
#include <iostream>

#include "rig/analysis/shm_command.h"

int main(int argc, char** argv) {
  CLI::App app{"rig: hardware-in-the-loop test rig controller for motion tables"};
  app.require_subcommand(1);
  auto* version = app.add_subcommand("version", "print the software version");
  rig::add_analyze_commands(app);
  CLI11_PARSE(app, argc, argv);
  if (version->parsed()) std::cout << "rig " << RIG_VERSION << "\n";
  return 0;
}
