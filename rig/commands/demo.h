#pragma once
#include <CLI/CLI.hpp>

namespace rig::commands {
/// `rig demo`: every pipeline on the built-in scenarios of the simulated rig, with their errors.
void add_demo_command(CLI::App& app);
}  // namespace rig::commands
