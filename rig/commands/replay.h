#pragma once
#include <CLI/CLI.hpp>

namespace rig::commands {
/// `rig replay --input FILE [--input MAGFILE] [--format FORMAT.yaml] [--algorithms A,B] --out DIR
/// [--json]`: runs the estimators on a recorded log and writes the same estimate CSVs and run
/// record as `rig run` (docs/replay.md). Without --format the input is a `rig run` folder (or its
/// imu.csv). Exit code 0 when every estimator ran, 2 for a bad format, log or argument, 3 when
/// an estimator failed.
void add_replay_command(CLI::App& app);
}  // namespace rig::commands
