#pragma once
#include <CLI/CLI.hpp>

namespace rig::commands {
/// `rig validate FILE...`: loads and checks scenario files without moving anything. Prints
/// "FILE: OK (N steps, D s)" or one "FILE:LINE:COL: error: MESSAGE" line per problem (the format
/// editors jump to); `--json` prints the same as JSON. Exit code 0 when every file is valid, 2
/// otherwise.
void add_validate_command(CLI::App& app);
}  // namespace rig::commands
