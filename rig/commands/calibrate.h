#pragma once
#include <CLI/CLI.hpp>

namespace rig::commands {
/// `rig calibrate imu-bias|six-position|mag|allan LOG...`: accelerometer and gyroscope biases of
/// a static log, the six-position test (accel bias and scale per axis), hard/soft-iron
/// calibration of a tumble (min/max and ellipsoid fit, scored against the WMM field at the site)
/// and the Allan deviation of a static log (allan.csv, allan.svg). Each writes its section of
/// one calibration YAML (docs/calibration.md), keeping the others. Exit code 0 on success, 2 for
/// input that cannot be calibrated (the message names file, line and column where there is one).
void add_calibrate_command(CLI::App& app);
}  // namespace rig::commands
