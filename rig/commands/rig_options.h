#pragma once
// The options that name a rig on the command line, one set for every command that drives one
// (`rig run`, `rig campaign`): which rig, how to reach a bench, faults to inject, and whether a
// latched alarm may be cleared.
#include <CLI/CLI.hpp>

#include "rig/rigs/rig_factory.h"

namespace rig::commands {

/// Adds --rig, --table-port, --imu-port, --rig-config, --fault and --clear-alarm to `cmd`,
/// filling `options`. `unattended`: the help says what a campaign does with them (one run at a
/// time on the rigs with tables, no prompt for a latched alarm).
void add_rig_options(CLI::App& cmd, rigs::RigOptions& options, bool unattended);

}  // namespace rig::commands
