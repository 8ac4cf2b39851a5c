#pragma once
#include <CLI/CLI.hpp>

namespace rig::commands {
/// `rig history --scenario S --algorithm A --metric M [--last N] [--by
/// firmware|software|campaign|rig]
/// [--svg FILE] [--csv FILE] [--db FILE] [--table]`: how a metric changed over the last N runs,
/// from the results database: a sparkline and a table per version on the terminal, the points
/// as CSV and a chart as SVG.
void add_history_command(CLI::App& app);
}  // namespace rig::commands
