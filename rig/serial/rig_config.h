#pragma once
// The bench description for the `serial` rig: which ports the devices are on and the
// mechanics of each table axis (step scale, travel, rate and acceleration limits). From a YAML
// file (--rig-config; docs/serial.md) or, without one, derived from the scenario's tables.
#include <optional>
#include <string>

#include "rig/scenario/scenario.h"
#include "rig/serial/table_driver.h"

namespace rig::serial {

struct RigConfig {
  std::string table_port;  ///< path or USB serial number
  std::string imu_port;
  std::optional<AxisMechanics> linear_x, linear_y, rotary, shaker;
  std::string file;  ///< where it came from ("" when derived)
};

/// Reads a rig config YAML. Throws RigError naming the file, line and column of a bad key.
RigConfig load_rig_config(const std::string& path);

/// Mechanics derived from the scenario's tables (the shaker's stepper, belt and microstepping;
/// 80000 steps/m on a linear axis, 3200 steps/rev on the rotary plate): axis 0 is the shaker or
/// the linear x axis, axis 1 the rotary plate (or the linear y axis).
RigConfig default_rig_config(const scenario::Scenario& s);

/// Fills the axes a config leaves out from the scenario's defaults.
void complete_from_scenario(RigConfig& c, const scenario::Scenario& s);

}  // namespace rig::serial
