#pragma once
#include <CLI/CLI.hpp>

namespace rig::commands {
/// `rig report RESULTS... [--out DIR] [--title T] [--all-runs] [--algorithms a,b]`: writes
/// DIR/report.html (self-contained), DIR/report.md, DIR/figures/*.svg and DIR/data/*.csv from run
/// folders, folders of runs and campaign folders (docs/report.md). Exit code 0, or 1 when an
/// input cannot be read.
void add_report_command(CLI::App& app);
}  // namespace rig::commands
