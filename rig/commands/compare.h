#pragma once
#include <CLI/CLI.hpp>

namespace rig::commands {
/// `rig compare A B [--md | --json] [--alpha P] [--significant-only]`: per scenario, algorithm
/// and metric, the mean of A, the mean of B, the change and whether it is significant (Welch's
/// t-test). A and B are campaign folders, run folders or folders of runs (docs/report.md).
void add_compare_command(CLI::App& app);
}  // namespace rig::commands
