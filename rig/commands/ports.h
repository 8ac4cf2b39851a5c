#pragma once
#include <CLI/CLI.hpp>

namespace rig::commands {

/// `rig ports`: the serial ports of this machine with their USB identities.
void add_ports_command(CLI::App& app);

}  // namespace rig::commands
