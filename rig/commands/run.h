#pragma once
#include <CLI/CLI.hpp>

namespace rig::commands {
/// `rig run FILE [--rig sim] [--results DIR] [--repetition K] [--json]`: validates the scenario,
/// runs it once on the chosen rig, scores every algorithm and writes results/<run-id>/ and a row
/// in the results database (RESULTS/results.sqlite unless --db FILE or --no-db). Prints
/// where the record is (or, with --json, the record itself). Exit code 0 for PASS, 1 for FAIL,
/// 2 for a scenario that does not validate, 3 for ERROR.
void add_run_command(CLI::App& app);
}  // namespace rig::commands
