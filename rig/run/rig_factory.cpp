#include "rig/run/rig_factory.h"

#include <stdexcept>

#include "rig/serial/firmware_sim_rig.h"
#include "rig/serial/serial_rig.h"
#include "rig/sim/sim_rig.h"

namespace rig::run {

std::unique_ptr<RigBackend> make_rig(const RigOptions& a) {
  if (a.kind == "sim") return std::make_unique<sim::SimRig>();
  if (a.kind == "serial") {
    serial::SerialRigOptions o;
    o.table_port = a.table_port;
    o.imu_port = a.imu_port;
    o.rig_config = a.rig_config;
    return std::make_unique<serial::SerialRig>(o);
  }
  if (a.kind == "firmware-sim") {
    serial::FirmwareSimOptions o;
    o.rig_config = a.rig_config;
    return std::make_unique<serial::FirmwareSimRig>(o);
  }
  throw std::invalid_argument("unknown rig '" + a.kind + "' (known: sim, firmware-sim, serial)");
}

}  // namespace rig::run
