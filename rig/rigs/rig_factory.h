#pragma once
// Makes the rig a scenario runs on from its name and options on the command line.
#include <memory>
#include <string>
#include <vector>

#include "rig/run/rig_backend.h"

namespace rig::rigs {

struct RigOptions {
  std::string kind = "sim";  ///< sim, firmware-sim, serial
  std::string table_port;    ///< serial: path or USB serial number of the table controller
  std::string imu_port;      ///< serial: path or USB serial number of the IMU streamer
  std::string rig_config;    ///< serial / firmware-sim: rig config YAML (docs/serial.md)
  /// sim, firmware-sim: faults to inject, each `KIND,key=value,...` (docs/emulator.md;
  /// rig/sim/sim_faults.h for what the sim rig makes of them); the serial rig refuses them.
  std::vector<std::string> faults;
  /// serial: an alarm the table controller still holds from before the run (the e-stop that
  /// ended the last one) is cleared (`--clear-alarm`); otherwise the run is refused, unless
  /// `ask_at_terminal` and the operator answers yes on standard input.
  bool clear_alarm = false;
  bool ask_at_terminal = false;
};

/// Throws std::invalid_argument naming the known rigs, or a fault spec that does not parse.
std::unique_ptr<RigBackend> make_rig(const RigOptions& options);
inline std::unique_ptr<RigBackend> make_rig(const std::string& kind) {
  RigOptions o;
  o.kind = kind;
  return make_rig(o);
}

}  // namespace rig::rigs
